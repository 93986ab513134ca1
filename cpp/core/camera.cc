#include "core/camera.h"

#include <cmath>

#include "core/check.h"

namespace dm {

double PsfRadius(double focal_mm, double fnumber, double pixel_um, double focus_depth_m,
                 double object_depth_m) {
  const double f = focal_mm * 1e-3, sigma = pixel_um * 1e-6;
  DM_CHECK(std::isfinite(f) && f > 0, "focal length must be positive");
  DM_CHECK(std::isfinite(fnumber) && fnumber > 0, "f-number must be positive");
  DM_CHECK(std::isfinite(sigma) && sigma > 0, "pixel pitch must be positive");
  DM_CHECK(std::isfinite(focus_depth_m) && focus_depth_m > f,
           "focus depth must be finite and beyond the focal length");
  DM_CHECK(std::isfinite(object_depth_m) && object_depth_m > f,
           "object depth must be finite and beyond the focal length");
  const double zf = focus_depth_m, zr = object_depth_m;
  return f / (2.0 * sigma * fnumber) * std::abs(zr * (zf - f) / (zf * (zr - f)) - 1.0);
}

void CameraSpec::Check() const {
  const double values[] = {focal_mm, pixel_um, fg_depth_m, bg_depth_m, lens_fnumber, pinhole_fnumber};
  for (double v : values) DM_CHECK(std::isfinite(v) && v > 0, "camera values must be positive numbers");
  DM_CHECK(fg_depth_m > focal_mm * 1e-3, "foreground depth must lie beyond the focal length");
  DM_CHECK(bg_depth_m > fg_depth_m, "background depth (" << bg_depth_m
                                     << " m) must be behind the foreground (" << fg_depth_m << " m)");
}

double CameraSpec::ForegroundRadius() const {
  Check();
  return PsfRadius(focal_mm, lens_fnumber, pixel_um, bg_depth_m, fg_depth_m);
}

double CameraSpec::BackgroundRadius() const {
  Check();
  return PsfRadius(focal_mm, lens_fnumber, pixel_um, fg_depth_m, bg_depth_m);
}

Rig Rig::ThreeSensor(double rf, double rb, double pinhole_weight) {
  Rig rig;
  rig.sensors = {Sensor{"pinhole", 0.0, 0.0, pinhole_weight},
                 Sensor{"foreground", 0.0, rb, 1.0},
                 Sensor{"background", rf, 0.0, 1.0}};
  rig.Check();
  return rig;
}

void Rig::Check() const {
  DM_CHECK(!sensors.empty(), "a rig needs at least one sensor");
  for (const Sensor& s : sensors) {
    DM_CHECK(std::isfinite(s.fg_radius) && s.fg_radius >= 0 && s.fg_radius <= 1024,
             "sensor radii must be finite, >= 0 and <= 1024 px (got " << s.fg_radius << ")");
    DM_CHECK(std::isfinite(s.bg_radius) && s.bg_radius >= 0 && s.bg_radius <= 1024,
             "sensor radii must be finite, >= 0 and <= 1024 px (got " << s.bg_radius << ")");
    DM_CHECK(std::isfinite(s.weight) && s.weight >= 0, "sensor weights must be finite and >= 0");
  }
}

}  // namespace dm
