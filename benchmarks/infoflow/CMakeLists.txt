# A tiny command-line wrapper around OpenCV's information-flow matting
# (cv::alphamat::infoFlow, opencv_contrib).  Benchmark-only; built on demand
# by benchmarks/peers.py into benchmarks/_work/infoflow-build.
cmake_minimum_required(VERSION 3.16)
project(defocusmatte_infoflow LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(OpenCV REQUIRED COMPONENTS core imgcodecs alphamat)

add_executable(infoflow infoflow.cc)
target_link_libraries(infoflow PRIVATE ${OpenCV_LIBS})
