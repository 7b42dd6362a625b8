// The image `relief view` displays for an accumulation: the beauty pass through the film's display
// transform (exposure, tone map, sRGB: film/film.h to_display) or one AOV as `relief render` writes
// its AOV PNGs (aov_to_png), from the averages Accumulation::to_film computes. So a frame's pixels
// are those of the file `relief render -o x.png` (x.NAME.png for an AOV) writes.
#pragma once

#include <string>

#include "relief/film/accumulation.h"
#include "relief/image/image.h"

namespace relief {

// `aov`: "beauty" or an AOV name that `acc` accumulates; `tonemap`: clamp | aces | reinhard.
Image frame_image(const Accumulation& acc, const std::string& aov, float exposure, const std::string& tonemap);

}  // namespace relief
