// Texture lookups and texture memory: lookups/s (one thread, random uvs: the incoherent access of a
// path tracer) and bytes per texel for normal maps stored as float RGB (relief before issue 10),
// 8-bit RGB, 16-bit RGB, two-channel 8-bit and BC5, bilinear and trilinear; then a normal-mapped
// mesh with several 2048² textures, rendered with float storage (before: no mips, bilinear), with
// compact storage and level-0 bilinear lookups, and compact with mips, trilinear and normal-map AA
// (after), each in its own process so that the peak resident set (getrusage ru_maxrss) is its own.
#include "texture_bench.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "relief/image/image.h"
#include "relief/math/rng.h"
#include "relief/render/renderer.h"
#include "relief/scene/mesh_shapes.h"
#include "relief/image/bc5_encode.h"
#include "relief/texture/texture.h"

namespace {

using namespace relief;
using Clock = std::chrono::steady_clock;

struct TexOptions {
  int size = 2048, reps = 3, spp = 4;
  long lookups = 4000000;
  std::string write_gltf;
};

TexOptions parse(int argc, char** argv) {
  TexOptions o;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--tex-size") o.size = std::max(8, std::atoi(argv[i + 1]));
    if (a == "--tex-lookups") o.lookups = std::max(1000L, std::atol(argv[i + 1]));
    if (a == "--tex-reps") o.reps = std::max(1, std::atoi(argv[i + 1]));
    if (a == "--tex-scene-spp") o.spp = std::max(1, std::atoi(argv[i + 1]));
    if (a == "--tex-write-gltf") o.write_gltf = argv[i + 1];
  }
  return o;
}

// A procedural normal map (bumps at several scales), 8-bit RGB, size x size.
RawImage normal_map_u8(int size, uint64_t seed) {
  RawImage r;
  r.width = r.height = size;
  r.channels = 3;
  r.format = PixelFormat::U8;
  r.data.resize(size_t(size) * size * 3);
  const float f = 6.2831853f / float(size);
  const float s = float(seed % 7 + 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float dx = 0.4f * std::cos(f * 8 * s * x) + 0.2f * std::cos(f * 61 * (x + y));
      const float dy = 0.4f * std::sin(f * 5 * s * y) + 0.2f * std::cos(f * 43 * (x - 2 * y));
      const Vec3f n = normalize(Vec3f(-dx, dy, 1));
      uint8_t* p = &r.data[(size_t(y) * size + x) * 3];
      for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::lround((0.5f * n[c] + 0.5f) * 255));
    }
  return r;
}

RawImage colour_u8(int size, uint64_t seed) {
  RawImage r;
  r.width = r.height = size;
  r.channels = 3;
  r.format = PixelFormat::U8;
  r.data.resize(size_t(size) * size * 3);
  for (size_t i = 0; i < r.data.size(); ++i) r.data[i] = uint8_t((i * (37 + seed)) ^ (i >> 11));
  return r;
}

RawImage widen_u16(const RawImage& r) {
  RawImage w = r;
  w.format = PixelFormat::U16;
  w.source_bits = 16;
  w.data.resize(r.data.size() * 2);
  for (size_t i = 0; i < r.data.size(); ++i) {
    const uint16_t v = uint16_t(r.data[i] * 257 + (i & 0xff));
    std::memcpy(&w.data[2 * i], &v, 2);
  }
  return w;
}

RawImage to_bc5(const RawImage& r) {
  std::vector<uint8_t> rg(size_t(r.width) * r.height * 2);
  for (size_t i = 0; i < rg.size() / 2; ++i) rg[2 * i] = r.data[3 * i], rg[2 * i + 1] = r.data[3 * i + 1];
  RawImage b;
  b.width = r.width;
  b.height = r.height;
  b.channels = 2;
  b.format = PixelFormat::BC5;
  b.data = bc::encode_bc_image(rg.data(), r.width, r.height, 2);
  return b;
}

// The storage relief had before: linear float RGB(A), no mips.
Texture float_texture(const RawImage& r, TextureRole role, const char* name) {
  Image f = to_float_image(r);
  if (role == TextureRole::Color)
    for (float& v : f.pixels) v = srgb_to_linear(v);
  Texture t = make_texture(f, TextureRole::Data, name);
  t.levels.resize(1);
  return t;
}

double best_seconds(int reps, const std::function<void()>& fn) {
  double best = 1e30;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    fn();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

void lookup_table(const TexOptions& o) {
  std::printf("texture lookups: %dx%d normal maps, %ld random-uv lookups per case, 1 thread, best of %d\n", o.size, o.size,
              o.lookups, o.reps);
  const RawImage rgb8 = normal_map_u8(o.size, 1);
  struct Case {
    const char* name;
    Texture tex;
  };
  std::vector<Case> cases;
  cases.push_back({"float RGB (before)", float_texture(rgb8, TextureRole::Data, "f")});
  cases.push_back({"8-bit RGB", make_texture(rgb8, TextureRole::Data, "rgb8")});
  cases.push_back({"16-bit RGB", make_texture(widen_u16(rgb8), TextureRole::Data, "rgb16")});
  cases.push_back({"two-channel 8-bit", make_texture(rgb8, TextureRole::Normal, "rg8")});
  cases.push_back({"BC5", make_texture(to_bc5(rgb8), TextureRole::Normal, "bc5")});
  // The same random points for every case.
  std::vector<Vec2f> uv(size_t(o.lookups));
  std::vector<float> lod(uv.size());
  Rng rng(7, 0, 0);
  for (size_t i = 0; i < uv.size(); ++i) uv[i] = {rng.uniform(), rng.uniform()}, lod[i] = 6 * rng.uniform();
  std::printf("%-22s %12s %12s %14s %14s\n", "storage", "B/texel L0", "B/texel all", "M bilinear/s", "M trilinear/s");
  for (const Case& c : cases) {
    volatile float sink = 0;
    const double bil = best_seconds(o.reps, [&] {
      float s = 0;
      for (size_t i = 0; i < uv.size(); ++i) s += sample_texture(c.tex, uv[i]).x;
      sink = sink + s;
    });
    const double tri = best_seconds(o.reps, [&] {
      float s = 0;
      for (size_t i = 0; i < uv.size(); ++i) s += sample_texture(c.tex, uv[i], lod[i]).x;
      sink = sink + s;
    });
    const double texels = double(o.size) * o.size;
    const bool has_mips = c.tex.levels.size() > 1;
    std::printf("%-22s %12.3f %12.3f %14.2f %14s\n", c.name, double(c.tex.levels[0].bytes()) / texels, double(c.tex.bytes()) / texels,
                double(o.lookups) / bil * 1e-6,
                has_mips ? std::to_string(double(o.lookups) / tri * 1e-6).substr(0, 6).c_str() : "(no mips)");
  }
}

// A normal-mapped sphere with five size² textures (base colour, metallic-roughness, normal,
// emissive, and a second normal map on a torus), as DamagedHelmet has five 2048² textures.
Scene textured_scene(int size, bool compact) {
  Scene s;
  s.source = "texture bench";
  auto add = [&](RawImage r, TextureRole role, const char* name) {
    s.textures.push_back(compact ? make_texture(std::move(r), role, name) : float_texture(r, role, name));
    return int(s.textures.size()) - 1;
  };
  Material m;
  m.base_color_texture.texture = add(colour_u8(size, 1), TextureRole::Color, "base");
  m.metallic_roughness_texture.texture = add(colour_u8(size, 2), TextureRole::Data, "mr");
  m.normal_texture.texture = add(normal_map_u8(size, 3), TextureRole::Normal, "normal");
  m.emissive_texture.texture = add(colour_u8(size, 4), TextureRole::Color, "emissive");
  m.emissive = {0.2f, 0.2f, 0.2f};
  s.materials.push_back(m);
  Material m2;
  m2.metallic = 1;
  m2.roughness = 0.3f;
  m2.normal_texture.texture = add(normal_map_u8(size, 5), TextureRole::Normal, "normal2");
  s.materials.push_back(m2);
  Mesh sphere = make_uv_sphere({0, 0, 0}, 1.f, 256, 128);
  sphere.material = 0;
  s.meshes.push_back(std::move(sphere));
  Mesh torus = make_torus({0, 0, 0}, 1.6f, 0.25f, 128, 32);
  torus.material = 1;
  s.meshes.push_back(std::move(torus));
  s.environment.kind = Environment::Kind::Constant;
  s.environment.color = Vec3f(0.8f);
  return s;
}

void scene_case(const TexOptions& o, bool compact, bool mips) {
  const auto t0 = Clock::now();
  const Scene s = textured_scene(o.size, compact);
  const double build = std::chrono::duration<double>(Clock::now() - t0).count();
  Camera cam;
  cam.yfov = 0.7f;
  cam.camera_to_world = Mat4::look_at({0, 1.5f, 5}, {0, 0, 0}, {0, 1, 0});
  RenderSettings rs;
  rs.width = rs.height = 256;
  rs.spp = o.spp;
  rs.progress = false;
  rs.path.max_depth = 3;
  rs.path.shading.mipmaps = mips;
  rs.path.shading.normal_map_aa = mips;
  rs.threads = 1;  // one thread: steadier on a shared machine
  double best = 0;
  for (int r = 0; r < o.reps; ++r) {
    RenderStats stats;
    render(s, cam, rs, &stats);
    best = std::max(best, double(stats.samples) / stats.seconds);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("%-34s %14zu %12.1f %10.2f %12.3f\n",
              !compact ? "float, bilinear (before)" : mips ? "compact, trilinear + AA (after)" : "compact, bilinear level 0",
              texture_memory_bytes(s.textures), double(ru.ru_maxrss) / 1024.0, build, best * 1e-6);
  std::fflush(stdout);
}

void write_png_u8(const std::string& path, const RawImage& r) { write_png(path, to_float_image(r)); }

// A DamagedHelmet-like glTF asset: five size² textures, a 65k-triangle sphere, no lights.
void write_gltf_asset(const std::string& dir, int size) {
  write_png_u8(dir + "/base.png", colour_u8(size, 1));
  write_png_u8(dir + "/mr.png", colour_u8(size, 2));
  write_png_u8(dir + "/normal.png", normal_map_u8(size, 3));
  write_png_u8(dir + "/emit.png", colour_u8(size, 4));
  write_png_u8(dir + "/ao.png", colour_u8(size, 5));
  const Mesh m = make_uv_sphere({0, 0, 0}, 1.f, 256, 128);
  const size_t nv = m.positions.size(), ni = m.indices.size();
  FILE* bin = std::fopen((dir + "/h.bin").c_str(), "wb");
  if (!bin) {
    std::fprintf(stderr, "cannot write %s/h.bin\n", dir.c_str());
    return;
  }
  std::fwrite(m.positions.data(), 12, nv, bin);
  std::fwrite(m.normals.data(), 12, nv, bin);
  std::fwrite(m.uv0.data(), 8, nv, bin);
  std::fwrite(m.indices.data(), 4, ni, bin);
  std::fclose(bin);
  FILE* g = std::fopen((dir + "/h.gltf").c_str(), "w");
  if (!g) return;
  std::fprintf(g, R"({"asset":{"version":"2.0"},"buffers":[{"uri":"h.bin","byteLength":%zu}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":%zu},{"buffer":0,"byteOffset":%zu,"byteLength":%zu},{"buffer":0,"byteOffset":%zu,"byteLength":%zu},{"buffer":0,"byteOffset":%zu,"byteLength":%zu}],
"accessors":[{"bufferView":0,"componentType":5126,"count":%zu,"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]},{"bufferView":1,"componentType":5126,"count":%zu,"type":"VEC3"},{"bufferView":2,"componentType":5126,"count":%zu,"type":"VEC2"},{"bufferView":3,"componentType":5125,"count":%zu,"type":"SCALAR"}],
"images":[{"uri":"base.png"},{"uri":"mr.png"},{"uri":"normal.png"},{"uri":"emit.png"},{"uri":"ao.png"}],
"textures":[{"source":0},{"source":1},{"source":2},{"source":3},{"source":4}],
"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0},"metallicRoughnessTexture":{"index":1}},"normalTexture":{"index":2},"emissiveTexture":{"index":3},"emissiveFactor":[0.2,0.2,0.2],"occlusionTexture":{"index":4}}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},"indices":3,"material":0}]}],
"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}
)",
               nv * 32 + ni * 4, nv * 12, nv * 12, nv * 12, nv * 24, nv * 8, nv * 32, ni * 4, nv, nv, nv, ni);
  std::fclose(g);
  std::printf("wrote %s/h.gltf (%zu triangles, five %dx%d PNG textures)\n", dir.c_str(), ni / 3, size, size);
}

}  // namespace

relief::Scene make_texture_bench_scene(int size) { return textured_scene(size, true); }

void run_texture_bench(int argc, char** argv) {
  const TexOptions o = parse(argc, argv);
  if (!o.write_gltf.empty()) {
    write_gltf_asset(o.write_gltf, o.size);
    return;
  }
  std::fflush(stdout);
  // The scene cases first, each in a child process (fresh peak resident set).
  std::printf("textured scene: sphere + torus, five %dx%d textures, 256x256, %d spp, depth 3, 1 thread, best of %d\n", o.size,
              o.size, o.spp, o.reps);
  std::printf("%-34s %14s %12s %10s %12s\n", "storage", "texture bytes", "peak RSS MB", "build s", "M samples/s");
  std::fflush(stdout);
  const std::pair<bool, bool> cases[] = {{false, false}, {true, false}, {true, true}};  // (compact, mips)
  for (const auto& [compact, mips] : cases) {
    const pid_t pid = fork();
    if (pid == 0) {
      scene_case(o, compact, mips);
      std::_Exit(0);
    }
    int status = 0;
    waitpid(pid, &status, 0);
  }
  std::printf("\n");
  lookup_table(o);
}
