#include "relief/tools/merge_tool.h"

#include "relief/error.h"
#include "relief/render/film.h"
#include "relief/render/render_parts.h"

namespace relief {

void run_merge(const MergeOptions& o, std::ostream& log) {
  if (o.parts.empty()) throw Error("merge: give the part EXR files to merge");
  if (o.output.empty()) throw Error("merge: -o OUT.exr or OUT.png is required");
  OutputOptions out;
  out.exposure = o.exposure;
  out.tone_map = parse_tone_map(o.tonemap);
  std::vector<RenderPart> parts;
  for (const std::string& path : o.parts) parts.push_back(read_render_part(path));
  const MergedRender merged = merge_render_parts(parts, o.parts);
  if (!merged.missing.empty()) {
    const std::string what = "passes " + describe_ranges(merged.missing) + " (FIRST:COUNT) of the " +
                             std::to_string(merged.planned_spp) + " planned are in no part";
    if (!o.allow_missing) throw Error("merge: " + what + "; render them with --passes, or pass --allow-missing");
    log << "relief: warning: " << what << "; writing the image of the " << merged.acc.sample_count() << " present\n";
  }
  out.samples_per_pixel = merged.acc.sample_count();
  for (const std::string& f : write_film(merged.acc.to_film(), o.output, out))
    if (!o.quiet) log << "wrote " << f << "\n";
}

}  // namespace relief
