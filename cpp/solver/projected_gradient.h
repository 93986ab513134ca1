// The paper's own minimiser (§7.1): projected gradient descent with a
// step-doubling / step-halving trust region.
#pragma once

#include "solver/problem.h"
#include "solver/unknowns.h"

namespace dm {

// Improves `u` (free entries only, kept in [0, 1]) for one resolution level.
// Each iteration moves along d = -grad Q (alpha entries weighted by
// options.alpha_step_weight, the paper's beta_alpha), normalised: u' =
// clamp(u + S d / |d|).  From the last step's radius S it doubles S while
// the cost keeps falling, or halves it until the cost falls, and takes the
// lowest cost seen.  Stops when S < 1e-10 (step_tolerance), when a step
// lowers the cost by less than options.function_tolerance (the paper's 0.1%)
// or after max_iterations.  Adds to `summary` as MinimizeLevel does.
void MinimizeLevelProjectedGradient(const MattingInput& input, const SolveOptions& options, Unknowns* u,
                                    SolveSummary* summary);

}  // namespace dm
