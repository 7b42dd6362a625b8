#include "relief/tools/view/frame_image.h"

#include "relief/error.h"

namespace relief {

Image frame_image(const Accumulation& acc, const std::string& aov, float exposure, const std::string& tonemap) {
  // The same products as Accumulation::to_film (sum times the float reciprocal of the count), for
  // the one layer shown rather than every AOV.
  const float inv = acc.sample_count() ? 1.f / float(acc.sample_count()) : 0.f;
  if (aov == "beauty") {
    Image radiance(acc.width, acc.height, 3);
    for (size_t i = 0; i < acc.radiance.size(); ++i) radiance.pixels[i] = acc.radiance[i] * inv;
    OutputOptions out;
    out.exposure = exposure;
    out.tone_map = parse_tone_map(tonemap);
    return to_display(radiance, out);
  }
  for (size_t a = 0; a < acc.aov_kinds.size(); ++a) {
    if (aov != aov_name(acc.aov_kinds[a])) continue;
    Image layer(acc.width, acc.height, aov_channels(acc.aov_kinds[a]));
    for (size_t i = 0; i < acc.aovs[a].size(); ++i) layer.pixels[i] = acc.aovs[a][i] * inv;
    return aov_to_png(layer, acc.aov_kinds[a]);
  }
  throw Error("view: the accumulation has no AOV '" + aov + "'");
}

}  // namespace relief
