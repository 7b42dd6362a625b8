#include "relief/image/exr_layers.h"

#include <algorithm>
#include <map>

#include "relief/error.h"

namespace relief {

namespace {

// Position of a channel suffix in write_exr's order; unknown suffixes sort after, by name.
int suffix_rank(const std::string& s) {
  static const char* order[] = {"R", "G", "B", "A", "U", "V", "Y"};
  for (int i = 0; i < 7; ++i)
    if (s == order[i]) return i;
  return 7;
}

bool is_colour_channel(const std::string& s) { return s == "R" || s == "G" || s == "B" || s == "A" || s == "Y"; }

}  // namespace

std::vector<NamedImage> read_exr_layers(const std::string& path, const ImageLimits& limits) {
  // The planes come from read_exr_channels (image.h: header checked against the limits before
  // OpenEXR sizes anything); here they are only grouped into layers and interleaved.
  const ExrChannels exr = read_exr_channels(path, limits);
  // layer name -> (suffix, full channel name)
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> layers;
  for (const auto& [name, plane] : exr.channels) {
    const size_t dot = name.rfind('.');
    if (dot != std::string::npos) layers[name.substr(0, dot)].push_back({name.substr(dot + 1), name});
    else if (is_colour_channel(name)) layers[""].push_back({name, name});
    else layers[name].push_back({"", name});
  }
  if (layers.empty()) throw file_error(path, "EXR has no channels");
  std::vector<NamedImage> out;
  const size_t pixels = size_t(exr.width) * exr.height;
  for (auto& [layer, channels] : layers) {
    std::sort(channels.begin(), channels.end(), [](const auto& a, const auto& b) {
      const int ra = suffix_rank(a.first), rb = suffix_rank(b.first);
      return ra != rb ? ra < rb : a.first < b.first;
    });
    NamedImage& named = out.emplace_back(NamedImage{layer, Image(exr.width, exr.height, int(channels.size()))});
    const size_t c = channels.size();
    for (size_t k = 0; k < c; ++k) {
      const std::vector<float>& plane = exr.channels.at(channels[k].second);
      for (size_t p = 0; p < pixels; ++p) named.image.pixels[p * c + k] = plane[p];
    }
  }
  return out;
}

}  // namespace relief
