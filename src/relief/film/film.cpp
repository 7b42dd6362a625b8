#include "relief/film/film.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "relief/error.h"

namespace relief {

namespace {
constexpr Aov kAllAovs[] = {Aov::Normal, Aov::GeometricNormal, Aov::Tangent, Aov::Bitangent,
                            Aov::Uv,     Aov::Albedo,          Aov::Depth,     Aov::Spp};

bool ends_with_ci(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}
}  // namespace

const char* aov_name(Aov aov) {
  switch (aov) {
    case Aov::Normal: return "normal";
    case Aov::GeometricNormal: return "geometric_normal";
    case Aov::Tangent: return "tangent";
    case Aov::Bitangent: return "bitangent";
    case Aov::Uv: return "uv";
    case Aov::Albedo: return "albedo";
    case Aov::Depth: return "depth";
    case Aov::Spp: return "spp";
  }
  return "?";
}

int aov_channels(Aov aov) {
  switch (aov) {
    case Aov::Uv: return 2;
    case Aov::Depth:
    case Aov::Spp: return 1;
    default: return 3;
  }
}

std::vector<Aov> parse_aov_list(const std::string& list) {
  std::vector<Aov> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    bool found = false;
    for (Aov a : kAllAovs)
      if (item == aov_name(a)) {
        found = true;
        bool dup = false;
        for (Aov b : out) dup |= (a == b);
        if (!dup) out.push_back(a);
      }
    if (!found)
      throw Error("--aov: unknown AOV '" + item +
                  "' (known: normal, geometric_normal, tangent, bitangent, uv, albedo, depth, spp)");
  }
  return out;
}

ToneMap parse_tone_map(const std::string& name) {
  if (name == "clamp") return ToneMap::Clamp;
  if (name == "aces") return ToneMap::Aces;
  if (name == "reinhard") return ToneMap::Reinhard;
  throw Error("--tonemap: unknown tone map '" + name + "' (known: clamp, aces, reinhard)");
}

Film::Film(int w, int h, const std::vector<Aov>& kinds) : width(w), height(h), radiance(w, h, 3), aov_kinds(kinds) {
  for (Aov a : kinds) aovs.emplace_back(w, h, aov_channels(a));
}

Image to_display(const Image& radiance, const OutputOptions& options) {
  Image out(radiance.width, radiance.height, 3);
  const float scale = std::exp2(options.exposure);
  for (size_t i = 0; i < radiance.pixels.size(); ++i) {
    float v = radiance.pixels[i] * scale;
    if (!std::isfinite(v)) v = 0;
    switch (options.tone_map) {
      case ToneMap::Clamp: break;
      case ToneMap::Reinhard: v = v / (1 + v); break;
      case ToneMap::Aces:
        // Narkowicz 2015, "ACES Filmic Tone Mapping Curve" (a fit of the ACES RRT+ODT).
        v = (v * (2.51f * v + 0.03f)) / (v * (2.43f * v + 0.59f) + 0.14f);
        break;
    }
    out.pixels[i] = linear_to_srgb(v);
  }
  return out;
}

Image aov_to_png(const Image& aov, Aov kind) {
  Image out(aov.width, aov.height, 3);
  float max_depth = 0;  // depth's or spp's
  if (kind == Aov::Depth || kind == Aov::Spp)
    for (float d : aov.pixels) max_depth = std::max(max_depth, std::isfinite(d) ? d : 0.f);
  for (int y = 0; y < aov.height; ++y)
    for (int x = 0; x < aov.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float v = 0;
        switch (kind) {
          case Aov::Uv: v = c < 2 ? aov.at(x, y, c) : 0.f; break;
          case Aov::Albedo: v = aov.at(x, y, c); break;
          case Aov::Depth:
          case Aov::Spp: v = max_depth > 0 ? aov.at(x, y, 0) / max_depth : 0.f; break;
          default: v = aov.at(x, y, c) * 0.5f + 0.5f; break;
        }
        out.at(x, y, c) = v;
      }
  return out;
}

std::vector<std::string> write_film(const Film& film, const std::string& path, const OutputOptions& options) {
  std::vector<std::string> written;
  if (ends_with_ci(path, ".exr")) {
    std::vector<ExrLayer> layers{{"", &film.radiance}};
    for (size_t i = 0; i < film.aovs.size(); ++i) layers.push_back({aov_name(film.aov_kinds[i]), &film.aovs[i]});
    write_exr(path, layers, options.samples_per_pixel);
    written.push_back(path);
  } else if (ends_with_ci(path, ".png")) {
    write_png(path, to_display(film.radiance, options));
    written.push_back(path);
    std::string stem = path.substr(0, path.size() - 4);
    for (size_t i = 0; i < film.aovs.size(); ++i) {
      std::string p = stem + "." + aov_name(film.aov_kinds[i]) + ".png";
      write_png(p, aov_to_png(film.aovs[i], film.aov_kinds[i]));
      written.push_back(p);
    }
  } else {
    throw file_error(path, "unknown output format (use .png or .exr)");
  }
  return written;
}

}  // namespace relief
