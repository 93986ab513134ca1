// Per-pixel confidence of a solved matte: the standard deviation of alpha
// implied by the local Gauss-Newton information of the data (NOTES §4,
// alpha_sigma.png; issue 18).
#pragma once

#include <vector>

#include "solver/problem.h"
#include "solver/unknowns.h"

namespace dm {

// Ridge added to every pixel's data block before it is inverted (units of
// J^T J: squared weighted residual per squared unknown) and the cap of the
// result; fixed a priori, not tuned.
constexpr double kAlphaSigmaRidge = 1e-6;
constexpr double kAlphaSigmaCap = 0.5;

// The standard deviation of N(alpha, sigma^2) truncated to [0, 1]: at most
// sigma, and smaller as alpha nears a bound (sigma * sqrt(1 - 2 / pi) at one
// as sigma -> 0; 1 / sqrt(12), the uniform's, as sigma -> infinity).
double BoundedSigma(double alpha, double sigma);

struct AlphaSigma {
  std::vector<float> sigma;     // H x W; 0 where the trimap is known or alpha is not free
  double noise_variance = 0.0;  // sigma_n^2 of the weighted data residuals
};

// At the point u of the problem `input` (usually the finest level's final
// solution), for each unknown pixel i with alpha free:
//   sigma_alpha(i) = min(cap, sqrt(sigma_n^2 [(H_i + ridge I)^-1]_alpha,alpha))
// where H_i is pixel i's block of J^T J of the DATA rows only (the pixel's
// free variables among alpha, F_c, B_c; the rows of every sensor, weights
// included; LevelObjective::BlockDiagonal with exact kernels, no
// regularisation) and
//   sigma_n^2 = sum_s sum_{i unknown} sum_c r_s(i, c)^2 / (number of those rows),
// the mean squared weighted residual r_s = w_s m_s (model_s - I_s) over the
// unknown region (m_s the input's pixel weights, 1 without them; rows a
// weight of 0 drops are not counted; no degrees-of-freedom correction).  That sigma is then
// bounded (BoundedSigma) at the pixel's alpha: alpha cannot leave [0, 1].
AlphaSigma ComputeAlphaSigma(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                             double ridge = kAlphaSigmaRidge, double cap = kAlphaSigmaCap);

}  // namespace dm
