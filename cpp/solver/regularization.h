// Regularisation rows (paper §7.2): each a weighted linear or quadratic
// function of one or two unknowns, so their Jacobians are explicit and sparse.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "solver/initial.h"
#include "solver/options.h"
#include "solver/unknowns.h"

namespace dm {

// G = I_B - I_F (x) disk(r_F), what the background-frequency rows match
// (H x W x C); empty when the rig lacks either focused sensor.
std::vector<float> BackgroundFrequencyTarget(const MattingInput& input, const SensorRoles& roles,
                                             int num_threads);

class Regularization {
 public:
  // Rows for the free entries of `u`.  `pinhole` (H x W x C) relaxes alpha
  // coherence at its edges; `background_target` (H x W x C, may be null) is G
  // of the background-frequency rows.  Rows whose weight depends on alpha
  // (F coherence) take it from `u` now; call Build again to refresh them.
  void Build(const Unknowns& u, const float* pinhole, const float* background_target,
             const RegularizationWeights& weights, int num_threads);

  // Writes every row's residual at `values` into `rows`; returns 1/2 |rows|^2
  // per term in `costs` (added to existing entries).
  void Residuals(const std::vector<float>& values, std::vector<float>* rows, TermCosts* costs) const;
  // rows_out = J p.
  void JacobianTimes(const std::vector<float>& values, const std::vector<float>& p,
                     std::vector<float>* rows_out) const;
  // g += J^T rows.
  void AddJacobianTransposeTimes(const std::vector<float>& values, const std::vector<float>& rows,
                                 std::vector<float>* g) const;
  // out += J^T J p, as parallel stencils over the planes of u.
  void AddNormalTimes(const std::vector<float>& values, const std::vector<float>& p,
                      std::vector<float>* out) const;
  // diag += diagonal of J^T J (per entry of u).
  void AddDiagonal(const std::vector<float>& values, std::vector<float>* diag) const;

  size_t num_rows() const { return pairs_.size() + singles_.size(); }

  // r = w (u[b] - u[a] - target)
  struct PairRow { unsigned a, b; float weight, target; unsigned char term; };
  // r = w (u[a] - u[a]^2)
  struct SingleRow { unsigned a; float weight; };
  const std::vector<PairRow>& pairs() const { return pairs_; }
  const std::vector<SingleRow>& singles() const { return singles_; }

 private:
  enum Term { kAlphaCoherence, kForegroundCoherence, kBackgroundCoherence, kBackgroundFrequency,
              kDiscrimination, kNumTerms };
  static const char* TermName(int term);

  std::vector<PairRow> pairs_;
  std::vector<SingleRow> singles_;
  // The pair rows again as stencils (each pair joins an entry to its right or
  // lower neighbour of the same kind): summed squared weights per entry, so
  // that J^T J p is a gather that runs in parallel.
  UnknownLayout layout_;
  std::vector<float> right_w2_, down_w2_;
  int threads_ = 1;
};

}  // namespace dm
