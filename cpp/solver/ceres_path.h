// The same matting problem as explicit Ceres residual blocks with analytic
// Jacobian blocks (paper §7 as a sparse nonlinear least-squares problem).
#pragma once

#include <memory>
#include <vector>

#include "solver/problem.h"
#include "solver/unknowns.h"

namespace ceres {
class CostFunction;
class Problem;
}

namespace dm {

// One parameter block of 1 + 2C doubles [alpha, F_0.., B_0..] per pixel with a
// free entry (its fixed entries held by a SubsetManifold), bounds [0, 1] on
// every entry; one residual block of C rows per sensor and pixel whose
// composite depends on a free entry; one residual block per regularisation
// row.  Jacobian memory grows with r^2 per pixel: see EstimatedJacobianBytes.
class CeresMattingProblem {
 public:
  CeresMattingProblem(const MattingInput& input, const SolveOptions& options, const Unknowns& start);
  ~CeresMattingProblem();

  ceres::Problem& problem() { return *problem_; }
  // The parameter block of pixel i, or null where the pixel has no free entry.
  double* block_of_pixel(size_t i) { return block_of_pixel_[i] < 0 ? nullptr : blocks_[block_of_pixel_[i]].data(); }
  // Copies the blocks back into `u` (free entries only).
  void Extract(Unknowns* u) const;
  // Blocks of the residuals of one sensor pixel, for gradient checking.
  size_t num_data_blocks() const { return data_blocks_.size(); }
  const std::vector<double*>& data_block_parameters(size_t k) const { return data_blocks_[k]; }
  const ceres::CostFunction* data_cost(size_t k) const { return data_costs_[k]; }

 private:
  void AddParameterBlocks(const Unknowns& u);
  void AddDataRows(const MattingInput& in, const Unknowns& u);
  void AddRegularizationRows(const MattingInput& in, const SolveOptions& options, const Unknowns& u);

  std::unique_ptr<ceres::Problem> problem_;
  UnknownLayout layout_;
  std::vector<int> block_of_pixel_;           // -1: the pixel has no free entry
  std::vector<std::vector<double>> blocks_;   // parameter storage
  std::vector<std::vector<double*>> data_blocks_;
  std::vector<const ceres::CostFunction*> data_costs_;
};

// Doubles in the Jacobian of the data rows: what the Ceres path would allocate.
double EstimatedJacobianBytes(const MattingInput& input, const Unknowns& start);

// Solves one level with Ceres (Levenberg-Marquardt or dogleg); `u` in, out.
void MinimizeLevelCeres(const MattingInput& input, const SolveOptions& options, Unknowns* u,
                        SolveSummary* summary);

// Cost 1/2 |r|^2 and gradient J^T r of the Ceres problem at `u`, in u's
// layout (zero at fixed entries); for testing the Jacobian blocks.
double CeresCostAndGradient(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                            std::vector<double>* gradient);

// Runs ceres::GradientChecker on up to `max_blocks` data residual blocks and
// returns the largest relative error between analytic and numeric Jacobians.
double CheckCeresJacobians(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                           int max_blocks);

}  // namespace dm
