// What `defocusmatte-cli solve` reads and the matte folder it writes
// (NOTES §4: alpha.png 16-bit grey, foreground.png / background.png 16-bit
// straight colour, trimap.png 0/128/255, rgba.png, preview.png, alpha_sigma.png 16-bit grey
// linear (the standard deviation of alpha, 0 where known), report.json).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "io/image_io.h"
#include "io/matte_images.h"
#include "solver/problem.h"

namespace dm::cli {

struct SolveInputs {
  Image pinhole, foreground, background;  // RGB (an alpha channel is dropped), linear
  std::vector<uint8_t> trimap;            // H*W of kTrimapBackground / kTrimapForeground / kTrimapUnknown
};

// Reads the three images (RGB or RGBA, one size) and the trimap (the first
// channel as a share of full scale rounded to 8 bits: 0 background, 255
// foreground, anything else unknown, as defocusmatte.trimap.read_trimap; a
// float file whose maximum exceeds 1 holds 0..255; the images' size, some
// known pixels).  Throws std::invalid_argument with a one-line reason.
SolveInputs ReadSolveInputs(const std::string& pinhole, const std::string& foreground,
                            const std::string& background, const std::string& trimap, Encoding encoding);

// Members that a command adds to report.json: (key, JSON value) pairs, in order.
using ReportFields = std::vector<std::pair<std::string, std::string>>;

// Writes every file of MatteFiles() (io/matte_images.h) into the existing folder `dir` (a staged
// output folder): the images of `result` (WriteMatteImages) and report.json, which holds `extra`
// and then the radii, the size, the trimap's unknown share and the solve
// summary.  Throws Interrupted between files after Ctrl-C.
void WriteMatteFolder(const std::string& dir, const MattingResult& result, const SolveInputs& inputs,
                      double rf, double rb, const ReportFields& extra);

}  // namespace dm::cli
