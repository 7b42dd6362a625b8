#include "relief/tools/texture_tool.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "relief/error.h"
#include "relief/math/vec.h"
#include "relief/image/bc5_encode.h"
#include "relief/image/dds.h"
#include "relief/image/file_io.h"
#include "relief/options/numeric_flags.h"
#include "relief/texture/texture.h"

namespace relief {

namespace {

// Decoded normal of a float image texel (1 channel: flat; 2: X, Y with Z reconstructed).
Vec3f texel_normal(const Image& m, int x, int y) {
  const float* p = &m.pixels[(size_t(y) * m.width + x) * m.channels];
  if (m.channels < 2) return {0, 0, 1};
  const float nx = 2 * p[0] - 1, ny = 2 * p[1] - 1;
  const float nz = m.channels >= 3 ? 2 * p[2] - 1 : std::sqrt(std::max(0.f, 1 - nx * nx - ny * ny));
  return {nx, ny, nz};
}

}  // namespace

Image normal_map_from_height_image(const Image& h, float strength, bool directx) {
  Image out(h.width, h.height, 3);
  auto at = [&](int x, int y) {
    x = (x % h.width + h.width) % h.width;
    y = (y % h.height + h.height) % h.height;
    return h.pixels[(size_t(y) * h.width + x) * h.channels];
  };
  for (int y = 0; y < h.height; ++y)
    for (int x = 0; x < h.width; ++x) {
      const float dhdx = 0.5f * (at(x + 1, y) - at(x - 1, y)), dhdy = 0.5f * (at(x, y + 1) - at(x, y - 1));
      // Tangent-space +Y runs up the image (OpenGL): ∂h/∂Y = -∂h/∂y; n = (-∂h/∂x, -∂h/∂Y, 1).
      Vec3f n = normalize(Vec3f(-strength * dhdx, strength * dhdy, 1));
      if (directx) n.y = -n.y;
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = 0.5f * n[c] + 0.5f;
    }
  return out;
}

ConventionGuess guess_normal_map_convention(const Image& m) {
  ConventionGuess g;
  if (m.width < 3 || m.height < 3 || m.channels < 2) return g;
  // Slopes in image coordinates (x right, y down): OpenGL reading ∂h/∂x = -nx/nz, ∂h/∂y = +ny/nz.
  std::vector<float> p(size_t(m.width) * m.height), q(p.size());
  std::vector<char> ok(p.size());
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const Vec3f n = texel_normal(m, x, y);
      const size_t i = size_t(y) * m.width + x;
      ok[i] = n.z > 0.1f;
      p[i] = ok[i] ? -n.x / n.z : 0;
      q[i] = ok[i] ? n.y / n.z : 0;
    }
  double e_gl = 0, e_dx = 0;
  size_t count = 0;
  for (int y = 1; y + 1 < m.height; ++y)
    for (int x = 1; x + 1 < m.width; ++x) {
      const size_t i = size_t(y) * m.width + x, l = i - 1, r = i + 1, u = i - m.width, d = i + m.width;
      if (!ok[l] || !ok[r] || !ok[u] || !ok[d]) continue;
      const double dqdx = 0.5 * (q[r] - q[l]), dpdy = 0.5 * (p[d] - p[u]);
      const double c_gl = dqdx - dpdy, c_dx = -dqdx - dpdy;  // DirectX: q has the other sign
      e_gl += c_gl * c_gl;
      e_dx += c_dx * c_dx;
      ++count;
    }
  if (count == 0) return g;
  g.curl_opengl = e_gl / double(count);
  g.curl_directx = e_dx / double(count);
  const double lo = std::min(g.curl_opengl, g.curl_directx), hi = std::max(g.curl_opengl, g.curl_directx);
  g.directx = g.curl_directx < g.curl_opengl;
  g.confidence = hi > 1e-12 ? 1 - lo / hi : 0;
  return g;
}

namespace {
NormalMapStats stats_of(const Image& m, bool two_channel) {
  NormalMapStats s;
  double sum = 0;
  size_t blue_low = 0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      sum += length(texel_normal(m, x, y));
      if (m.channels >= 3 && m.pixels[(size_t(y) * m.width + x) * m.channels + 2] <= 0.5f) ++blue_low;
    }
  const double n = double(m.width) * m.height;
  s.mean_length = sum / n;
  s.blue_at_most_half = double(blue_low) / n;
  s.two_channel = two_channel;
  s.convention = guess_normal_map_convention(m);
  return s;
}
}  // namespace

NormalMapStats normal_map_stats(const RawImage& raw) {
  return stats_of(to_float_image(raw), make_texture(raw, TextureRole::Normal, "stats").reconstruct_z);
}

NormalMapStats normal_map_stats(const Texture& texture) {
  Image m(texture.width(), texture.height(), std::max(1, std::min(3, texture.channels())));
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const Vec4f t = texture.texel(x, y, 0);
      const float v[3] = {t.x, t.y, t.z};
      for (int c = 0; c < m.channels; ++c) m.at(x, y, c) = v[c];
    }
  return stats_of(m, texture.reconstruct_z);
}

void run_texture_tool(const TextureToolOptions& o, std::ostream& out) {
  if (o.output.empty() && !o.stats && !o.guess_convention)
    throw Error("relief texture: nothing to do (give -o OUT, --stats or --guess-convention)");
  if (o.convention != "opengl" && o.convention != "directx")
    throw Error("--convention: expected opengl or directx, got '" + o.convention + "'");
  check_numeric_flag("--strength", o.strength);
  RawImage raw = read_image_raw(o.input, o.limits);
  Image img = to_float_image(raw);
  if (o.from_height) {
    img = normal_map_from_height_image(img, o.strength, o.convention == "directx");
  } else if (img.channels < 2) {
    throw file_error(o.input, "a normal map needs at least two channels (use --from-height for a height map)");
  }
  if (o.flip_green) {
    if (img.channels < 2) throw file_error(o.input, "--flip-green needs a green channel");
    for (size_t i = 1; i < img.pixels.size(); i += size_t(img.channels)) img.pixels[i] = 1.f - img.pixels[i];
  }
  if (o.stats || o.guess_convention) {
    RawImage processed;
    processed.width = img.width;
    processed.height = img.height;
    processed.channels = img.channels;
    processed.format = PixelFormat::F32;
    processed.source_bits = 32;
    if (!o.from_height && !o.flip_green) processed = raw;  // the file as it is (its storage decides two-channel)
    else {
      processed.data.resize(img.pixels.size() * 4);
      std::memcpy(processed.data.data(), img.pixels.data(), processed.data.size());
    }
    const NormalMapStats s = normal_map_stats(processed);
    char line[256];
    const ConventionGuess& g = s.convention;
    const char* guess = !g.decided() ? "cannot tell" : g.directx ? "DirectX (-Y)" : "OpenGL (+Y up)";
    if (o.stats) {
      std::snprintf(line, sizeof line, "mean length: %.4f\nblue <= 0.5: %.4f of texels\ntwo-channel: %s\n", s.mean_length,
                    s.blue_at_most_half, s.two_channel ? "yes (stored as X, Y; Z reconstructed)" : "no");
      out << line;
    }
    std::snprintf(line, sizeof line, "likely convention: %s (confidence %.2f; curl energy OpenGL %.3g, DirectX %.3g)\n", guess,
                  g.confidence, g.curl_opengl, g.curl_directx);
    out << line;
  }
  if (o.output.empty()) return;
  const std::string ext = lower_extension(o.output);
  // Quantise to 8 bits.
  auto q8 = [](float v) { return uint8_t(std::lround(std::clamp(std::isfinite(v) ? v : 0.f, 0.f, 1.f) * 255)); };
  if (ext == ".dds") {
    std::vector<uint8_t> rg(size_t(img.width) * img.height * 2);
    for (size_t i = 0; i < size_t(img.width) * img.height; ++i) {
      rg[2 * i] = q8(img.pixels[i * img.channels]);
      rg[2 * i + 1] = q8(img.pixels[i * img.channels + 1]);
    }
    const std::vector<uint8_t> blocks = bc::encode_bc_image(rg.data(), img.width, img.height, 2);
    write_file_atomically(o.output, encode_dds(img.width, img.height, 2, blocks.data(), blocks.size()));
  } else if (ext == ".png") {
    Image rgb(img.width, img.height, 3);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const Vec3f n = texel_normal(img, x, y);
        rgb.at(x, y, 0) = img.at(x, y, 0);
        rgb.at(x, y, 1) = img.at(x, y, 1);
        rgb.at(x, y, 2) = img.channels >= 3 ? img.at(x, y, 2) : 0.5f * n.z + 0.5f;
      }
    write_png(o.output, rgb);
  } else {
    throw file_error(o.output, "output must be .png (8-bit RGB) or .dds (BC5)");
  }
  out << "wrote " << o.output << "\n";
}

}  // namespace relief
