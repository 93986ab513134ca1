// The filter-based defocus model (paper Eq. 5) with its exact derivatives.
#pragma once

#include <vector>

#include "core/camera.h"
#include "core/disk.h"
#include "core/image.h"

namespace dm {

// C_s(alpha, F, B) = (alpha F) (x) h_s + (1 - alpha (x) h_s) (B (x) g_s) for
// every sensor s of a rig, on images of a fixed size.  The residual rows are
// e_s = w_s (C_s - I_s), the cost Q = 1/2 |e|^2 and its gradient J^T e.
//
// Layout: alpha is H x W; fg, bg, images and residuals are H x W x C,
// interleaved (see image.h).  Sensor-indexed arrays are passed as arrays of
// pointers, one per sensor, in the rig's order.  Kernels shared by several
// sensors are filtered once.  Not thread-safe: one model per thread.
class CompositeModel {
 public:
  // Throws std::invalid_argument for an invalid rig or non-positive sizes.
  CompositeModel(const Rig& rig, int height, int width, int channels, int num_threads = 0);

  int height() const { return height_; }
  int width() const { return width_; }
  int channels() const { return channels_; }
  int num_sensors() const { return static_cast<int>(rig_.sensors.size()); }
  const Rig& rig() const { return rig_; }

  // Sets the point of linearisation: copies the three unknown images and
  // filters them.  All later calls refer to this point.
  void SetScene(const float* alpha, const float* fg, const float* bg);

  // Planes of the current scene filtered for sensor s: the packed
  // [alpha F_0 .. alpha F_(C-1), alpha] (x) h_s image (stride C + 1), and
  // B (x) g_s (stride C).  Valid until the next SetScene.
  const float* FilteredForeground(int sensor) const { return fg_blurs_[fg_index_[sensor]].filtered.data(); }
  const float* FilteredBackground(int sensor) const { return bg_blurs_[bg_index_[sensor]].filtered.data(); }
  const DiskKernel& ForegroundKernel(int sensor) const { return fg_blurs_[fg_index_[sensor]].kernel; }
  const DiskKernel& BackgroundKernel(int sensor) const { return bg_blurs_[bg_index_[sensor]].kernel; }
  int num_threads() const { return threads_; }

  // Per-pixel weights on the data rows: one H x W array per sensor (null:
  // 1 everywhere), values in [0, 1], e.g. 0 where a sensor did not see the
  // pinhole's pixel.  Every row of sensor s at pixel i is then scaled by
  // w_s m_s(i) in the residuals and in all products below.  An empty vector
  // (the default) is no weights.  The arrays must outlive the model's use.
  void SetPixelWeights(const std::vector<const float*>& weights);
  // Sensor s's weight array, or null (1 everywhere).
  const float* PixelWeights(int sensor) const {
    return pixel_weights_.empty() ? nullptr : pixel_weights_[sensor];
  }

  // The composite of sensor s (H x W x C).
  void Composite(int sensor, float* out) const;
  // Writes e_s = w_s m_s (C_s - I_s) for every sensor and returns Q = 1/2 |e|^2.
  // `residuals` may be null to get the cost only.
  double Residuals(const float* const* images, float* const* residuals) const;
  // out_s = J_s v for a step v = (d_alpha, d_fg, d_bg); out_s includes w_s.
  void JacobianTimes(const float* d_alpha, const float* d_fg, const float* d_bg,
                     float* const* out) const;
  // (g_alpha, g_fg, g_bg) = J^T y for one H x W x C array y_s per sensor.
  void JacobianTransposeTimes(const float* const* y, float* g_alpha, float* g_fg,
                              float* g_bg) const;

  // (out_alpha, out_fg, out_bg) = J^T J v for a step v = (d_alpha, d_fg, d_bg):
  // JacobianTimes then JacobianTransposeTimes, fused (J v is never stored).
  void NormalTimes(const float* d_alpha, const float* d_fg, const float* d_bg, float* out_alpha,
                   float* out_fg, float* out_bg) const;

 private:
  struct Blur {
    DiskKernel kernel;
    std::vector<float> filtered;  // the scene's plane(s) filtered by this kernel
  };

  size_t pixels() const { return static_cast<size_t>(height_) * width_; }
  static int FindOrAdd(std::vector<Blur>* blurs, double radius);
  // The step's packed [d(alpha F), d alpha] and d_bg filtered by every kernel:
  // pointers per fg / bg blur (to the inputs themselves for an identity kernel).
  void FilterStep(const float* d_alpha, const float* d_fg, const float* d_bg,
                  std::vector<const float*>* dp, std::vector<const float*>* db) const;
  // Zeroed accumulators of the adjoint inputs, one per fg / bg blur.
  void ResetAccumulators() const;
  // J^T from the accumulated adjoint inputs (acc_h_: [sum w y, sum w <y, B (x) g>]
  // per fg blur; acc_g_: sum w y (1 - alpha (x) h) per bg blur).
  void ApplyAdjoints(float* g_alpha, float* g_fg, float* g_bg) const;

  Rig rig_;
  int height_, width_, channels_, threads_;
  std::vector<Blur> fg_blurs_;  // packed [alpha F_0 .. alpha F_(C-1), alpha] (x) h
  std::vector<Blur> bg_blurs_;  // B (x) g
  std::vector<int> fg_index_, bg_index_;  // per sensor
  std::vector<const float*> pixel_weights_;  // empty, or one per sensor (null: 1)
  std::vector<float> alpha_, fg_, bg_;
  // Workspace reused across calls (allocating it each time costs page faults).
  mutable std::vector<float> packed_;
  mutable std::vector<std::vector<float>> work_h_, work_g_, acc_h_, acc_g_, adjoint_h_, adjoint_g_;
};

}  // namespace dm
