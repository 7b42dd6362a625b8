#include "relief/tools/merge_tool.h"

#include "relief/error.h"
#include "relief/film/film.h"
#include "relief/film/render_parts.h"

namespace relief {

void run_merge(const MergeOptions& o, std::ostream& log) {
  if (o.parts.empty()) throw Error("merge: give the part EXR files to merge");
  if (o.output.empty()) throw Error("merge: -o OUT.exr or OUT.png is required");
  OutputOptions out;
  out.exposure = o.exposure;
  out.tone_map = parse_tone_map(o.tonemap);
  // Headers first (every check before any pixel is read), then one part at a time in pass order:
  // memory for the sums and one part, however many parts there are.
  std::vector<RenderPartHeader> headers;
  for (const std::string& path : o.parts) headers.push_back(read_render_part_header(path));
  const MergePlan plan = plan_merge(headers, o.parts);
  if (!plan.missing.empty()) {
    const std::string what = "passes " + describe_ranges(plan.missing) + " (FIRST:COUNT) of the " +
                             std::to_string(plan.planned_spp) + " planned are in no part";
    if (!o.allow_missing) throw Error("merge: " + what + "; render them with --passes, or pass --allow-missing");
    log << "relief: warning: " << what << "; writing the image of the " << plan.present << " present\n";
  }
  PartSum sum(headers[0]);
  for (size_t k : plan.order) {
    const RenderPart part = read_render_part(o.parts[k]);
    if (!(part.header() == headers[k])) throw file_error(o.parts[k], "render part changed while being merged");
    sum.add(part.acc);
  }
  const Accumulation merged = sum.result(plan);
  out.samples_per_pixel = merged.sample_count();
  for (const std::string& f : write_film(merged.to_film(), o.output, out))
    if (!o.quiet) log << "wrote " << f << "\n";
}

}  // namespace relief
