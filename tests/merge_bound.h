// Comparing a merged render (film/render_parts.h) with the single-machine render of the same
// settings, value by value, against merge_error_bound: shared by render_parts_test and the Slurm
// test's checker (tests/slurm/merge_check.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace relief::test {

// What the bound needs to know of Σ|x|/n for a value: radiance and depth are averages of
// non-negative samples, so Σ|x| = Σx, which the single render's float sum s underestimates by at
// most γ_{n−1}Σx, and its average v = fl(s·fl(1/n)) by two more roundings: Σ|x|/n ≤
// v(1+u)²/(1−γ_n). Unit vectors (normals, tangents; albedo in [0,1] too) have every sample
// component |x| ≤ 1 (normalised in float: a few ulps over at most), so Σ|x|/n ≤ 1 + 2^−20.
enum class SampleSign { NonNegative, UnitBounded };

struct MergeBoundCheck {
  size_t values = 0, outside = 0, differing = 0;
  double worst_ratio = 0;  // max |merged − single| / bound
  std::string first_outside;  // "CHANNEL[i]: merged M, single S, bound B" of the first value outside
};

// Adds `count` values of one plane (or interleaved planes of one kind) to `c`.
void check_merge_values(const std::string& channel, const float* merged, const float* single, size_t count, uint32_t n,
                        SampleSign sign, MergeBoundCheck& c);

}  // namespace relief::test
