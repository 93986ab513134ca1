// The closed-form matting Laplacian (Levin, Lischinski and Weiss, PAMI 2008)
// as a quadratic prior on alpha: 1/2 weight alpha^T L alpha.
#pragma once

#include <Eigen/Sparse>

#include <vector>

#include "solver/unknowns.h"

namespace dm {

class MattingLaplacian {
 public:
  // L from the 3x3 windows of `image` (H x W x C, the pinhole image) that hold
  // at least one free alpha; epsilon regularises each window's covariance.
  // With `window_scale` (H x W, >= 0) each window's share of L is scaled by
  // the value at its centre pixel (null: 1 everywhere).
  void Build(const float* image, const Unknowns& u, double epsilon, const float* window_scale = nullptr);
  bool empty() const { return L_.nonZeros() == 0; }

  // 1/2 alpha^T L alpha
  double Cost(const float* alpha) const;
  // out_alpha += weight L p_alpha  (the gradient for p = alpha, J^T J p otherwise)
  void AddTimes(const float* p_alpha, double weight, float* out_alpha) const;
  // diag_alpha[i] += weight L_ii
  void AddDiagonal(double weight, float* diag_alpha) const;

 private:
  Eigen::SparseMatrix<float, Eigen::RowMajor> L_;
};

}  // namespace dm
