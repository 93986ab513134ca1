// Matrix-free projected Levenberg-Marquardt on the data and regularisation rows.
#pragma once

#include <vector>

#include "solver/problem.h"
#include "solver/unknowns.h"

namespace dm {

// Improves `u` (free entries only, kept in [0, 1]) for one resolution level.
// Each step solves (J^T J + mu D) p = -J^T r by conjugate gradients
// preconditioned with the 7x7 (1 + 2C) block of every pixel, using only the
// model's products J v and J^T w; variables at a bound whose gradient pushes
// outward are held for that step.  Adds to `summary` (iterations, history,
// term costs, termination).  `level` counts pyramid levels above the full
// size (0 = full size): coarser levels stop at a looser alpha_tolerance.
void MinimizeLevel(const MattingInput& input, const SolveOptions& options, int level, Unknowns* u,
                   SolveSummary* summary);

// The matrix-free objective at `u`, for tests: total cost, gradient J^T r and
// J^T J d for a direction d (all rows: data, regularisation, Laplacian), each
// in the layout of u; entries that are not free are zero.
struct ObjectiveProbe {
  double cost = 0.0;
  std::vector<float> gradient, normal_times;
  std::vector<float> regularization_diagonal;  // what the preconditioner adds to each entry's diagonal
};
ObjectiveProbe ProbeObjective(const MattingInput& input, const SolveOptions& options, const Unknowns& u,
                              const std::vector<float>& direction);

// Cost of every term at `u` (data rows per sensor + regularisation terms).
TermCosts EvaluateTerms(const MattingInput& input, const SolveOptions& options, const Unknowns& u);

}  // namespace dm
