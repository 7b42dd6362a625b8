#include "relief/image/exr_layers.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

#include <algorithm>
#include <filesystem>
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
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw file_error(path, "no such file");
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int64_t w64 = int64_t(dw.max.x) - dw.min.x + 1, h64 = int64_t(dw.max.y) - dw.min.y + 1;
    check_image_dimensions(w64, h64, path, limits);
    const int w = int(w64), h = int(h64);
    // layer name -> (suffix, full channel name)
    std::map<std::string, std::vector<std::pair<std::string, std::string>>> layers;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
      const std::string name = it.name();
      const size_t dot = name.rfind('.');
      if (dot != std::string::npos) layers[name.substr(0, dot)].push_back({name.substr(dot + 1), name});
      else if (is_colour_channel(name)) layers[""].push_back({name, name});
      else layers[name].push_back({"", name});
    }
    if (layers.empty()) throw file_error(path, "EXR has no channels");
    std::vector<NamedImage> out;
    for (auto& [layer, channels] : layers) {
      std::sort(channels.begin(), channels.end(), [](const auto& a, const auto& b) {
        const int ra = suffix_rank(a.first), rb = suffix_rank(b.first);
        return ra != rb ? ra < rb : a.first < b.first;
      });
      out.push_back({layer, Image(w, h, int(channels.size()))});
    }
    Imf::FrameBuffer fb;
    size_t li = 0;
    for (const auto& [layer, channels] : layers) {
      Image& img = out[li++].image;
      const size_t xs = sizeof(float) * size_t(img.channels), ys = xs * size_t(w);
      // The frame buffer is addressed in data-window coordinates: shift the base by its origin.
      char* base = reinterpret_cast<char*>(img.pixels.data()) - ptrdiff_t(dw.min.x) * ptrdiff_t(xs) -
                   ptrdiff_t(dw.min.y) * ptrdiff_t(ys);
      for (size_t c = 0; c < channels.size(); ++c)
        fb.insert(channels[c].second, Imf::Slice(Imf::FLOAT, base + sizeof(float) * c, xs, ys, 1, 1, 0.0));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return out;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n' || c == '\r') c = ' ';
    throw file_error(path, "cannot read EXR: " + msg);
  }
}

}  // namespace relief
