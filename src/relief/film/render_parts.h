// Render parts: one frame rendered across machines. Each machine renders a range of the frame's
// one-sample passes (`relief render --passes FIRST:COUNT`), with exactly the random numbers those
// samples have in the whole render (same seed, same planned spp, so the same Sobol' budget), and
// writes the raw per-pixel sums of its range to a part EXR; `relief merge` checks the parts belong
// together, adds their sums and writes the image.
//
// A part EXR holds float sums (not averages): R, G, B and one layer per AOV, named as the normal
// EXR output names them (film/film.cpp), and string header attributes:
//   relief:part           format version ("1")
//   relief:settings_hash  render_settings_hash, 16 hex digits (EXR has no 64-bit integer attribute)
//   relief:pass_first     FIRST, relief:pass_count COUNT: the sums hold passes [FIRST, FIRST+COUNT)
//   relief:planned_spp    the whole render's spp
//   relief:sample_budget_log2  the Sobol' budget the samples were laid out for
//   relief:aovs           the AOV list, comma-separated ("" for none)
//
// How close the merge is to a single-machine render (Higham, "Accuracy and Stability of Numerical
// Algorithms", 2nd ed., §4.2, recursive summation): adding n floats x_1..x_n in order gives a
// computed sum s with |s − Σx| ≤ γ_{n−1} Σ|x_i|, γ_k = k·u/(1−k·u), u = 2^−24. The single render
// sums a pixel's n samples in sample order in float. Each part sums its m_k samples in float
// (error ≤ γ_{m_k−1} Σ_k|x|); the merge adds the K part sums in double, in pass order (error
// ≤ γ^double_{K−1}·Σ|x|·(1+γ_n), ~2^−53 per part: negligible) and rounds once to float (≤ u·|Σ|). So
// |merged sum − single sum| ≤ (2γ_{n−1} + u(1+γ_n) + tiny)·Σ|x| ≤ 2γ_n·Σ|x|, and the averages
// (both sums times the same float 1/n, each product rounded) differ by at most
//   2γ_n·(1+u)·Σ|x|/n + u·(|v_merged| + |v_single|)       (merge_error_bound below).
// A merge of one part [0, n) performs exactly the single render's additions: bit-identical.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "relief/image/image.h"
#include "relief/film/accumulation.h"

namespace relief {

// A range of passes [first, first + count).
struct PassRange {
  uint32_t first = 0, count = 0;
  uint32_t end() const { return first + count; }
};

// Parses FIRST:COUNT for `flag`; requires COUNT ≥ 1 and FIRST + COUNT ≤ planned_spp.
PassRange parse_pass_range(const std::string& flag, const std::string& text, int planned_spp);

// An accumulation for rendering the passes of `range` of a render of `planned_spp` samples:
// zero sums, first_sample = samples_done = range.first. render_progressive with
// RenderControl::stop_at_samples = range.end() then adds exactly those samples.
Accumulation start_render_part(int width, int height, const std::vector<Aov>& aovs, uint64_t settings_hash,
                               PassRange range);

// What a part's header says (and, for a rendered part, its accumulation).
struct RenderPartHeader {
  uint64_t settings_hash = 0;
  int width = 0, height = 0;
  std::vector<Aov> aovs;
  PassRange range;
  uint32_t planned_spp = 0, sample_budget_log2 = 0;
  bool operator==(const RenderPartHeader& o) const {
    return settings_hash == o.settings_hash && width == o.width && height == o.height && aovs == o.aovs &&
           range.first == o.range.first && range.count == o.range.count && planned_spp == o.planned_spp &&
           sample_budget_log2 == o.sample_budget_log2;
  }
};

// One part as read back: its sums (acc.first_sample .. acc.samples_done) and the render's spp.
struct RenderPart {
  Accumulation acc;
  uint32_t planned_spp = 0;
  PassRange range() const { return {acc.first_sample, acc.sample_count()}; }
  RenderPartHeader header() const;
};

// Writes a part EXR (the passes of `acc` so far; sample_count() ≥ 1).
void write_render_part(const std::string& path, const Accumulation& acc, uint32_t planned_spp);
// Throw relief::Error "NAME: problem" for anything that is not a well-formed part EXR (its
// attributes, and every channel they call for). The header reads leave the pixels unread.
RenderPart decode_render_part(const unsigned char* data, size_t size, const std::string& name,
                              const ImageLimits& limits = {});
RenderPart read_render_part(const std::string& path, const ImageLimits& limits = {});
RenderPartHeader read_render_part_header(const std::string& path, const ImageLimits& limits = {});

// Which parts go together, in which order (by first pass, so the merge is the same whatever
// order the files were named in), and which passes none holds.
struct MergePlan {
  std::vector<size_t> order;       // indices into the headers, by first pass
  std::vector<PassRange> missing;  // ranges of [0, planned_spp) no part covers, in order
  uint32_t planned_spp = 0;
  uint32_t present = 0;            // passes the parts hold
};
// Checks the parts against the first: a different settings hash, size, AOV list, planned spp or
// sample budget is an error naming the file (`names`, one per part), as are two parts whose
// ranges overlap (both named). Missing passes are reported in the plan, not thrown.
MergePlan plan_merge(const std::vector<RenderPartHeader>& headers, const std::vector<std::string>& names);

// The merge's sums: each part added in double in plan order, rounded once to float at the end.
// Holds one image of doubles, so a merge reads one part at a time.
class PartSum {
 public:
  explicit PartSum(const RenderPartHeader& first);
  void add(const Accumulation& part);  // of the plan's headers, in plan order
  // first_sample 0, samples_done = plan.present.
  Accumulation result(const MergePlan& plan) const;

 private:
  RenderPartHeader header_;
  std::vector<double> radiance_;
  std::vector<std::vector<double>> aovs_;
};

struct MergedRender {
  Accumulation acc;                  // first_sample 0, samples_done = the passes present
  uint32_t planned_spp = 0;
  std::vector<PassRange> missing;    // ranges of [0, planned_spp) no part covers, in order
};
// plan_merge and PartSum over parts already in memory.
MergedRender merge_render_parts(const std::vector<RenderPart>& parts, const std::vector<std::string>& names);

// "0:4, 9:3" (FIRST:COUNT, as --passes takes them).
std::string describe_ranges(const std::vector<PassRange>& ranges);

// The bound above on |merged − single| for one pixel value of an n-sample render: `mean_abs` is
// Σ|x|/n (for radiance, ≥ 0, the value itself up to rounding), the two values as computed.
double merge_error_bound(double mean_abs, uint32_t n, double merged, double single);

}  // namespace relief
