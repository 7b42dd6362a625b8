// relief_merge_check MERGED.exr SINGLE.exr: the Slurm test's comparison (tests/slurm/slurm_test.sh)
// of a merged render with the single-machine render of the same settings. Every channel of the
// single render must be in the merged file with the same size and relief:spp, and every value
// within merge_error_bound (film/render_parts.h; tests/merge_bound.h for what it assumes of
// each channel's samples). Prints the counts and the worst |diff|/bound; exit 0 when all are
// within the bound, 1 otherwise, 2 on bad input.
#include <cstdio>
#include <exception>
#include <string>

#include "merge_bound.h"
#include "relief/image/image.h"

int main(int argc, char** argv) {
  using namespace relief;
  if (argc != 3) {
    std::fprintf(stderr, "usage: relief_merge_check MERGED.exr SINGLE.exr\n");
    return 2;
  }
  try {
    const ExrChannels merged = read_exr_channels(argv[1]), single = read_exr_channels(argv[2]);
    if (merged.width != single.width || merged.height != single.height) {
      std::fprintf(stderr, "merge_check: %s is %dx%d, %s is %dx%d\n", argv[1], merged.width, merged.height, argv[2],
                   single.width, single.height);
      return 1;
    }
    const auto spp_m = merged.attributes.find("relief:spp"), spp_s = single.attributes.find("relief:spp");
    if (spp_m == merged.attributes.end() || spp_s == single.attributes.end() || spp_m->second != spp_s->second) {
      std::fprintf(stderr, "merge_check: the files' relief:spp differ or are missing\n");
      return 1;
    }
    const uint32_t n = uint32_t(std::stoul(spp_s->second));
    test::MergeBoundCheck c;
    for (const auto& [name, plane] : single.channels) {
      const auto it = merged.channels.find(name);
      if (it == merged.channels.end()) {
        std::fprintf(stderr, "merge_check: %s has no channel %s\n", argv[1], name.c_str());
        return 1;
      }
      // R, G, B (radiance) and depth: non-negative samples; the vector AOVs and albedo: |x| ≤ 1.
      // UV has neither (texture coordinates can be anything), so no bound can be stated for it.
      test::SampleSign sign;
      if (name == "R" || name == "G" || name == "B" || name == "depth") sign = test::SampleSign::NonNegative;
      else if (name.rfind("uv.", 0) != 0) sign = test::SampleSign::UnitBounded;
      else {
        std::fprintf(stderr, "merge_check: channel %s has no stated bound; render without the uv AOV\n", name.c_str());
        return 2;
      }
      test::check_merge_values(name, it->second.data(), plane.data(), plane.size(), n, sign, c);
    }
    std::printf("merge_check: %zu values, %zu differ from the single render, %zu outside the bound, worst |diff|/bound %.3f\n",
                c.values, c.differing, c.outside, c.worst_ratio);
    if (c.outside) std::printf("merge_check: first outside: %s\n", c.first_outside.c_str());
    return c.outside == 0 && c.values > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "merge_check: %s\n", e.what());
    return 2;
  }
}
