cmake_minimum_required(VERSION 3.18)

# The one version number is pyproject.toml's: scikit-build-core passes it in;
# a plain CMake build reads it from there.
if(DEFINED SKBUILD_PROJECT_VERSION_FULL)
  set(DM_VERSION "${SKBUILD_PROJECT_VERSION_FULL}")
elseif(DEFINED SKBUILD_PROJECT_VERSION)
  set(DM_VERSION "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" DM_VERSION_LINE
       REGEX "^version *= *\"[^\"]+\"" LIMIT_COUNT 1)
  string(REGEX REPLACE "^version *= *\"([^\"]+)\".*" "\\1" DM_VERSION "${DM_VERSION_LINE}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml")
endif()
if(NOT DM_VERSION MATCHES "^[0-9]+(\\.[0-9]+)*")
  message(FATAL_ERROR "cannot read the version from pyproject.toml (got '${DM_VERSION}')")
endif()
string(REGEX MATCH "^[0-9]+(\\.[0-9]+)*" DM_VERSION_NUMBERS "${DM_VERSION}")  # 1.2.3 of 1.2.3rc1
project(defocusmatte LANGUAGES CXX VERSION ${DM_VERSION_NUMBERS})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc photo)
find_package(OpenImageIO REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)  # header-only, the CLI's option parsing

# Layered core: core (model) <- solver (Ceres) ; io (files) ; cli and bindings on top.
add_library(dm_core STATIC
  cpp/core/parallel.cc cpp/core/disk.cc cpp/core/convolve.cc cpp/core/camera.cc
  cpp/core/model.cc)
target_include_directories(dm_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(dm_core PUBLIC OpenMP::OpenMP_CXX)

file(GLOB DM_SOLVER_SOURCES CONFIGURE_DEPENDS cpp/solver/*.cc)
add_library(dm_solver STATIC ${DM_SOLVER_SOURCES})
target_link_libraries(dm_solver PUBLIC dm_core Ceres::ceres Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(dm_solver PUBLIC ${OpenCV_INCLUDE_DIRS})

file(GLOB DM_IO_SOURCES CONFIGURE_DEPENDS cpp/io/*.cc)
add_library(dm_io STATIC ${DM_IO_SOURCES})
target_link_libraries(dm_io PUBLIC dm_core OpenImageIO::OpenImageIO)

file(GLOB DM_CLI_SOURCES CONFIGURE_DEPENDS cpp/cli/*.cc)
add_executable(defocusmatte-cli ${DM_CLI_SOURCES})
target_link_libraries(defocusmatte-cli PRIVATE dm_solver dm_io CLI11::CLI11)
target_compile_definitions(defocusmatte-cli PRIVATE DM_VERSION="${DM_VERSION}")

if(SKBUILD)
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB DM_BINDING_SOURCES CONFIGURE_DEPENDS cpp/bindings/*.cc)
  pybind11_add_module(_core ${DM_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE dm_solver dm_io)
  install(TARGETS _core DESTINATION defocusmatte)
  if(NOT SKBUILD_STATE STREQUAL "editable")
    install(TARGETS defocusmatte-cli DESTINATION ${SKBUILD_SCRIPTS_DIR})
  endif()
else()
  install(TARGETS defocusmatte-cli DESTINATION bin)
endif()
