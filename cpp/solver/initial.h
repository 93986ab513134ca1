// Free variables and initial estimates (paper §3, Fig. 5).
#pragma once

#include <vector>

#include "solver/problem.h"
#include "solver/unknowns.h"

namespace dm {

// Which sensor plays which role; -1 where the rig has none.
struct SensorRoles {
  int pinhole = -1;             // both planes sharp
  int foreground_focused = -1;  // foreground sharp, background blurred
  int background_focused = -1;  // background sharp, foreground blurred (largest blur)
};
SensorRoles FindRoles(const Rig& rig);

// Marks what the solver may change -- alpha and F in the unknown region, B
// there and behind known foreground within the largest blur radius of any
// non-foreground pixel -- and fills every entry: known pixels get alpha 0/1,
// F = pinhole in the foreground, B = pinhole in the background; the rest as
// options.initial says (see InitialEstimate).
Unknowns InitialUnknowns(const MattingInput& input, const SolveOptions& options);

// Per pixel (H x W), how far the background shows texture at the scale the
// foreground-focused sensor blurs it, in [0, 1): d2 / (d2 + 1e-3 C), d2 the
// Gaussian-windowed (sigma 1 px) |D|^2, D = I_B - I_B (x) disk(r_B) of the
// background-focused sensor.  Near 0 where the data barely constrain alpha
// (B can absorb it).  All 0 when the rig lacks either focused sensor.
std::vector<float> BackgroundTexture(const MattingInput& input, int threads);

}  // namespace dm
