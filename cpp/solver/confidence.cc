#include "solver/confidence.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "solver/objective.h"

namespace dm {

double BoundedSigma(double alpha, double sigma) {
  if (!(sigma > 1e-12)) return sigma;
  const double a = (0.0 - alpha) / sigma, b = (1.0 - alpha) / sigma;
  const auto pdf = [](double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI); };
  const auto cdf = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  const double mass = cdf(b) - cdf(a);
  if (!(mass > 1e-300)) return sigma;
  const double shift = (pdf(a) - pdf(b)) / mass;
  const double variance = 1.0 + (a * pdf(a) - b * pdf(b)) / mass - shift * shift;
  return sigma * std::sqrt(std::max(variance, 0.0));
}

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
  double sum = 0.0, rows = 0.0;  // rows: the data rows counted (not those a pixel weight of 0 drops)
  const auto& residuals = objective.data_residuals();
  for (size_t s = 0; s < residuals.size(); ++s) {
    const auto& r = residuals[s];
    const float* m = input.pixel_weights.empty() ? nullptr : input.pixel_weights[s];
    for (size_t i = 0; i < n; ++i)
      if (unknown[i]) {
        for (int c = 0; c < C; ++c) sum += double(r[i * C + c]) * r[i * C + c];
        rows += (m && !(m[i] > 0.0f)) ? 0.0 : double(C);
      }
  }
  out.noise_variance = rows > 0 ? sum / rows : 0.0;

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
    out.sigma[i] = static_cast<float>(BoundedSigma(u.values[L.alpha(i)], std::min(sigma, cap)));
  }
  return out;
}

}  // namespace dm
