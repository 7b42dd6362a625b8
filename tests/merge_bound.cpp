#include "merge_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relief/film/render_parts.h"

namespace relief::test {

void check_merge_values(const std::string& channel, const float* merged, const float* single, size_t count, uint32_t n,
                        SampleSign sign, MergeBoundCheck& c) {
  const double u = std::ldexp(1.0, -24), gamma_n = n * u / (1 - n * u);
  for (size_t i = 0; i < count; ++i) {
    const double m = merged[i], s = single[i];
    const double mean_abs =
        sign == SampleSign::NonNegative ? std::abs(s) * (1 + u) * (1 + u) / (1 - gamma_n) : 1 + std::ldexp(1.0, -20);
    // A non-finite value is outside any bound (the renderer's samples are finite).
    const double diff = std::isfinite(m) && std::isfinite(s) ? std::abs(m - s) : std::numeric_limits<double>::infinity();
    const double bound = merge_error_bound(mean_abs, n, m, s);
    ++c.values;
    c.differing += diff != 0;
    if (diff > bound && c.outside++ == 0)
      c.first_outside = channel + "[" + std::to_string(i) + "]: merged " + std::to_string(m) + ", single " +
                        std::to_string(s) + ", bound " + std::to_string(bound);
    if (bound > 0 && std::isfinite(diff)) c.worst_ratio = std::max(c.worst_ratio, diff / bound);
  }
}

}  // namespace relief::test
