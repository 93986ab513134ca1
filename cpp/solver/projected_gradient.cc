#include "solver/projected_gradient.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/interrupt.h"
#include "solver/objective.h"

namespace dm {

void MinimizeLevelProjectedGradient(const MattingInput& input, const SolveOptions& options, Unknowns* u,
                                    SolveSummary* summary) {
  LevelObjective objective(input, options, *u);
  const UnknownLayout& L = u->layout;
  const size_t size = L.size(), n = L.pixels();
  objective.RebuildRegularization(*u);
  double cost = objective.Evaluate(u->values, nullptr);
  summary->cost_history.push_back(cost);
  summary->termination = "max_iterations";
  std::vector<float> g, d(size), trial(size), best(size);
  double radius = 1.0;  // S, carried from one iteration to the next
  auto step_to = [&](double s, std::vector<float>* out) {
    ThrowIfInterrupted();
    for (size_t k = 0; k < size; ++k)
      (*out)[k] = u->free[k] ? std::clamp(u->values[k] + static_cast<float>(s) * d[k], 0.0f, 1.0f) : u->values[k];
    return objective.Evaluate(*out, nullptr);
  };
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    ThrowIfInterrupted();
    ++summary->iterations;
    objective.Gradient(u->values, &g);
    double norm2 = 0.0;
    for (size_t k = 0; k < size; ++k) {
      d[k] = CanMove(u->free[k], u->values[k], g[k]) ? -g[k] * static_cast<float>(k < n ? options.alpha_step_weight : 1.0) : 0.0f;
      norm2 += double(d[k]) * d[k];
    }
    if (!(norm2 > 1e-30)) {
      summary->termination = "gradient_tolerance";
      break;
    }
    const float inv_norm = static_cast<float>(1.0 / std::sqrt(norm2));
    for (float& v : d) v *= inv_norm;
    double best_cost = cost, best_radius = 0.0;
    double c = step_to(radius, &trial);
    if (c < best_cost) {  // not overshot: double while the cost keeps falling
      best_cost = c, best_radius = radius;
      best.swap(trial);
      for (int doubling = 0; doubling < 40; ++doubling) {
        c = step_to(2.0 * radius, &trial);
        if (!(c < best_cost)) break;
        radius *= 2.0;
        best_cost = c, best_radius = radius;
        best.swap(trial);
      }
    } else {  // overshot: halve until the cost falls
      while (radius >= 1e-10) {  // the paper: S "very small"
        radius *= 0.5;
        c = step_to(radius, &trial);
        if (c < best_cost) {
          best_cost = c, best_radius = radius;
          best.swap(trial);
          break;
        }
      }
    }
    if (options.log_iterations)
      LogLine(options, "[%dx%d] step %d  cost %.5e -> %.5e  radius %.3e", L.width, L.height, iteration,
                   cost, best_cost, best_radius > 0 ? best_radius : radius);
    if (best_radius == 0.0) {
      objective.Evaluate(u->values, nullptr);  // back to the current point
      summary->termination = "step_tolerance";
      break;
    }
    const double relative = (cost - best_cost) / std::max(cost, 1e-300);
    u->values.swap(best);
    best.resize(size);
    cost = best_cost;
    summary->cost_history.push_back(cost);
    objective.RebuildAfterAcceptedStep(*u);
    cost = objective.Evaluate(u->values, nullptr);  // the model state of the accepted point
    if (relative < options.function_tolerance) {
      summary->termination = "function_tolerance";
      break;
    }
  }
}

}  // namespace dm
