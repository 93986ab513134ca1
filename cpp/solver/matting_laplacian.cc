#include "solver/matting_laplacian.h"

#include <Eigen/Dense>

#include "solver/interrupt.h"

namespace dm {

void MattingLaplacian::Build(const float* image, const Unknowns& u, double epsilon, const float* window_scale) {
  const int H = u.layout.height, W = u.layout.width, C = u.layout.channels;
  const int window = 9;
  size_t windows = 0;  // reserved exactly: the estimate in memory.cc counts on it
  for (int cy = 1; cy + 1 < H; ++cy)
    for (int cx = 1; cx + 1 < W; ++cx) {
      bool any_free = false;
      for (int k = 0; k < window && !any_free; ++k)
        any_free = u.free[u.layout.alpha((cy - 1 + k / 3) * W + (cx - 1 + k % 3))];
      windows += any_free;
    }
  std::vector<Eigen::Triplet<float>> triplets;
  triplets.reserve(windows * window * window);
  for (int cy = 1; cy + 1 < H; ++cy) {
    ThrowIfInterrupted();
    for (int cx = 1; cx + 1 < W; ++cx) {
      int idx[9];
      bool any_free = false;
      for (int k = 0; k < window; ++k) {
        idx[k] = (cy - 1 + k / 3) * W + (cx - 1 + k % 3);
        any_free = any_free || u.free[u.layout.alpha(idx[k])];
      }
      if (!any_free) continue;
      Eigen::MatrixXd colours(window, C);
      for (int k = 0; k < window; ++k)
        for (int c = 0; c < C; ++c) colours(k, c) = image[static_cast<size_t>(idx[k]) * C + c];
      const Eigen::RowVectorXd mean = colours.colwise().mean();
      const Eigen::MatrixXd centred = colours.rowwise() - mean;
      Eigen::MatrixXd cov = centred.transpose() * centred / window;
      cov += Eigen::MatrixXd::Identity(C, C) * (epsilon / window);
      const Eigen::MatrixXd inv = cov.ldlt().solve(Eigen::MatrixXd::Identity(C, C));
      const Eigen::MatrixXd affinity = (centred * inv * centred.transpose()).array() + 1.0;
      const double scale = window_scale ? double(window_scale[idx[4]]) : 1.0;
      for (int a = 0; a < window; ++a)
        for (int b = 0; b < window; ++b)
          triplets.emplace_back(idx[a], idx[b],
                                static_cast<float>(scale * ((a == b ? 1.0 : 0.0) - affinity(a, b) / window)));
    }
  }
  L_.resize(static_cast<Eigen::Index>(u.layout.pixels()), static_cast<Eigen::Index>(u.layout.pixels()));
  L_.setFromTriplets(triplets.begin(), triplets.end());
  L_.makeCompressed();
}

double MattingLaplacian::Cost(const float* alpha) const {
  double sum = 0.0;
  for (Eigen::Index r = 0; r < L_.outerSize(); ++r) {
    double row = 0.0;
    for (Eigen::SparseMatrix<float, Eigen::RowMajor>::InnerIterator it(L_, r); it; ++it)
      row += double(it.value()) * alpha[it.col()];
    sum += row * alpha[r];
  }
  return 0.5 * sum;
}

void MattingLaplacian::AddTimes(const float* p, double weight, float* out) const {
  for (Eigen::Index r = 0; r < L_.outerSize(); ++r) {
    float row = 0.0f;
    for (Eigen::SparseMatrix<float, Eigen::RowMajor>::InnerIterator it(L_, r); it; ++it)
      row += it.value() * p[it.col()];
    out[r] += static_cast<float>(weight) * row;
  }
}

void MattingLaplacian::AddDiagonal(double weight, float* diag) const {
  for (Eigen::Index r = 0; r < L_.outerSize(); ++r)
    diag[r] += static_cast<float>(weight * L_.coeff(r, r));
}

}  // namespace dm
