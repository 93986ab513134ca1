#include "solver/confidence.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "solver/objective.h"

namespace dm {

AlphaSigma ComputeAlphaSigma(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                             double ridge, double cap) {
  DM_CHECK(ridge >= 0 && std::isfinite(ridge), "the ridge must be finite and >= 0");
  const UnknownLayout& L = u.layout;
  const size_t n = L.pixels();
  const int C = L.channels, K = L.block_size();
  // The data rows only: no regularisation is built, and nothing that only
  // the regularisation needs is computed.
  SolveOptions data_only = options;
  data_only.regularization.matting_laplacian = 0.0;
  data_only.regularization.background_frequency = 0.0;
  LevelObjective objective(input, data_only, u);
  objective.Evaluate(u.values, nullptr);

  AlphaSigma out;
  out.sigma.assign(n, 0.0f);
  std::vector<uint8_t> unknown(n);
  size_t count = 0;
  for (size_t i = 0; i < n; ++i) {
    unknown[i] = input.trimap[i] != kTrimapForeground && input.trimap[i] != kTrimapBackground &&
                 u.free[L.alpha(i)];
    count += unknown[i];
  }
  if (count == 0) return out;
  double sum = 0.0;
  const auto& residuals = objective.data_residuals();
  for (const auto& r : residuals)
    for (size_t i = 0; i < n; ++i)
      if (unknown[i])
        for (int c = 0; c < C; ++c) sum += double(r[i * C + c]) * r[i * C + c];
  out.noise_variance = sum / (double(residuals.size()) * C * count);

  std::vector<float> blocks;
  objective.BlockDiagonal(u.values, &blocks, /*regularization=*/false, /*exact_kernels=*/true);
  const long long nn = static_cast<long long>(n);
#pragma omp parallel for schedule(static) num_threads(objective.threads())
  for (long long i = 0; i < nn; ++i) {
    if (!unknown[i]) continue;
    // the pixel's free variables, alpha first
    int index[1 + 2 * 16], m = 0;  // 16 channels at most (MattingInput::Check)
    for (int k = 0; k < K; ++k)
      if (u.free[L.block_var(i, k)]) index[m++] = k;
    Eigen::MatrixXd H(m, m);
    const float* blk = blocks.data() + i * K * K;
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) H(a, b) = blk[index[a] * K + index[b]];
    H.diagonal().array() += ridge;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(m);
    e(0) = 1.0;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
    double var = ldlt.info() == Eigen::Success ? ldlt.solve(e)(0) : 0.0;
    double sigma = !(var > 0) || !std::isfinite(var) ? cap : std::sqrt(out.noise_variance * var);
    out.sigma[i] = static_cast<float>(std::min(sigma, cap));
  }
  return out;
}

}  // namespace dm
