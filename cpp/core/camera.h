// Lens geometry (paper Eq. 2) and sensor rigs.
#pragma once

#include <string>
#include <vector>

namespace dm {

// Eq. 2: radius in pixels of the circle of confusion of a point at
// `object_depth_m` for a lens of focal length `focal_mm` and f-number
// `fnumber` focused at `focus_depth_m`, on pixels `pixel_um` wide.
// Depths are positive distances in front of the lens and must exceed f.
double PsfRadius(double focal_mm, double fnumber, double pixel_um, double focus_depth_m,
                 double object_depth_m);

// The capture settings of the paper's three-sensor camera (CAMERA.json).
struct CameraSpec {
  double focal_mm = 50.0;        // focal length of every lens
  double pixel_um = 19.8;        // pixel pitch after any binning
  double fg_depth_m = 2.0;       // depth of the foreground plane
  double bg_depth_m = 3.0;       // depth of the background plane
  double lens_fnumber = 1.6;     // aperture of the foreground/background sensors
  double pinhole_fnumber = 12.0; // aperture of the pinhole sensor (modelled as a pinhole)

  // Throws std::invalid_argument for non-finite or non-positive values, or a
  // background depth that is not behind the foreground.
  void Check() const;
  // Blur of the foreground plane in the background-focused sensor.
  double ForegroundRadius() const;
  // Blur of the background plane in the foreground-focused sensor.
  double BackgroundRadius() const;
};

// One sensor of the rig: its image is Eq. 5 with h = disk(fg_radius) and
// g = disk(bg_radius); its residual rows are multiplied by `weight`.
struct Sensor {
  std::string name;         // for reports only
  double fg_radius = 0.0;   // blur of the foreground plane (h), pixels
  double bg_radius = 0.0;   // blur of the background plane (g), pixels
  double weight = 1.0;      // residual weight (beta_P for the pinhole)
};

struct Rig {
  std::vector<Sensor> sensors;

  // The paper's rig: pinhole (weight pinhole_weight), foreground-focused
  // (background blurred by rb), background-focused (foreground blurred by rf).
  static Rig ThreeSensor(double rf, double rb, double pinhole_weight = 0.25);
  // Throws std::invalid_argument unless there is at least one sensor and
  // every radius and weight is finite and non-negative (radii <= 1024).
  void Check() const;
};

}  // namespace dm
