#include "relief/tools/bake_tool.h"

#include <cstdio>
#include <filesystem>

#include "relief/error.h"
#include "relief/image/bc5_encode.h"
#include "relief/image/dds.h"
#include "relief/image/file_io.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/options/numeric_flags.h"
#include "relief/scene/load_scene.h"

namespace relief {

namespace {

struct MapChoice {
  bool normal = false, height = false, object_normal = false;
};

MapChoice parse_maps(const std::string& text) {
  MapChoice c;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string name = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (name == "normal") c.normal = true;
    else if (name == "height") c.height = true;
    else if (name == "object-normal") c.object_normal = true;
    else throw Error("--maps: expected a list of normal, height, object-normal, got '" + text + "'");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return c;
}

void write_bc5(const std::string& path, const Image& rgb) {
  std::vector<uint8_t> rg(size_t(rgb.width) * size_t(rgb.height) * 2);
  for (size_t i = 0; i < size_t(rgb.width) * size_t(rgb.height); ++i)
    for (int c = 0; c < 2; ++c)
      rg[2 * i + size_t(c)] = uint8_t(std::lround(std::clamp(rgb.pixels[3 * i + size_t(c)], 0.f, 1.f) * 255.f));
  const std::vector<uint8_t> blocks = bc::encode_bc_image(rg.data(), rgb.width, rgb.height, 2);
  write_file_atomically(path, encode_dds(rgb.width, rgb.height, 2, blocks.data(), blocks.size()));
}

struct Loaded {
  Scene high, low, cage;
  bool has_cage = false;
};

Loaded load_inputs(const BakeToolOptions& o, std::ostream& log) {
  if (o.high.empty() || o.low.empty()) throw Error("relief bake: give HIGH and LOW scene files");
  Loaded in;
  in.high = load_scene(o.high, o.load);
  bake::check_high_for_bake(in.high, o.high);
  prepare_tangents(in.high, TangentSource::File);  // HIGH's own normal maps need their frames
  for (const Material& m : in.high.materials)
    if (m.height_texture.valid() && m.height_mode != HeightMode::Bump) {
      // The bake traces HIGH's triangles as they are; its bump (mode both) still shades them.
      log << "relief: warning: " << o.high << ": material '" << m.name
          << "' displaces its surface, which the bake does not: bake a displaced HIGH as a mesh\n";
      break;
    }
  in.low = load_scene(o.low, o.load);
  for (const std::string& note : bake::prepare_low_for_bake(in.low, o.settings.uv_set, o.low))
    if (!o.quiet) log << "relief: note: " << note << "\n";
  if (!o.cage.empty()) {
    in.cage = load_scene(o.cage, o.load);
    in.has_cage = true;
  }
  return in;
}

void check_options(const BakeToolOptions& o) {
  // The numbers through options/numeric_flags (the CLI parsed them there already; Python's
  // keywords arrive here unchecked).
  const bake::BakeSettings& s = o.settings;
  check_numeric_flag("--size", s.size);
  check_numeric_flag("--uv-set", s.uv_set);
  check_numeric_flag("--samples", s.samples);
  check_numeric_flag("--padding", s.padding);
  check_numeric_flag("--threads", s.threads);
  check_numeric_flag("--bits", o.bits);
  if (o.bits != 8 && o.bits != 16) throw Error("--bits: expected 8 or 16, got '" + std::to_string(o.bits) + "'");
  if (o.max_front) check_numeric_flag("--max-front", *o.max_front);
  if (o.max_back) check_numeric_flag("--max-back", *o.max_back);
  if (o.convention != "opengl" && o.convention != "directx")
    throw Error("--convention: expected opengl or directx, got '" + o.convention + "'");
  if (!o.asset_detail.empty() && o.asset_detail != "normal" && o.asset_detail != "displacement")
    throw Error("--asset-detail: expected normal or displacement, got '" + o.asset_detail + "'");
}

BakeToolResult bake_loaded(const BakeToolOptions& o, const Loaded& in, const MapChoice& maps, std::ostream& log) {
  bake::BakeSettings s = o.settings;
  s.max_front = o.max_front ? float(*o.max_front) : NAN;
  s.max_back = o.max_back ? float(*o.max_back) : NAN;
  s.want_object_normal = maps.object_normal;
  s.progress = !o.quiet;
  BakeToolResult r;
  r.maps = bake::bake_maps(in.high, in.low, in.has_cage ? &in.cage : nullptr, s, o.low, o.cage);
  r.height = bake::height_encoding(r.maps);
  const bake::BakeMaps& m = r.maps;
  if (m.texels_covered == 0)
    throw file_error(o.low, "its UV layout (TEXCOORD_" + std::to_string(s.uv_set) +
                                ") covers no texel of the map: are the UVs inside [0,1]?");
  if (m.texels_missed > 0) {
    char line[320];
    std::snprintf(line, sizeof line,
                  "relief: warning: %llu of %llu texels of LOW's layout (%.2f%%) found no HIGH surface within "
                  "%s%g in front / %g behind; they are filled from their neighbours and marked in the miss mask\n",
                  (unsigned long long)m.texels_missed, (unsigned long long)m.texels_covered,
                  100.0 * double(m.texels_missed) / double(m.texels_covered), in.has_cage ? "the cage and " : "",
                  m.max_front, m.max_back);
    log << line;
  }
  if (m.samples_overlapped > 0) {
    log << "relief: warning: " << m.samples_overlapped
        << " texel sample(s) of LOW's UV layout are covered by more than one triangle (overlapping UVs, e.g. mirrored "
           "halves stacked on each other): the first triangle's bake is kept there, so the other copy gets its detail\n";
  }
  return r;
}

}  // namespace

BakeToolResult bake_in_memory(const BakeToolOptions& o, std::ostream& log) {
  check_options(o);
  const MapChoice maps = parse_maps(o.maps);
  const Loaded in = load_inputs(o, log);
  return bake_loaded(o, in, maps, log);
}

BakeToolResult run_bake_tool(const BakeToolOptions& o, std::ostream& log) {
  check_options(o);
  const MapChoice maps = parse_maps(o.maps);
  if (o.output.empty()) throw Error("relief bake: -o OUT.png (or OUT.dds) is required");
  const std::filesystem::path out(o.output);
  const std::string ext = lower_extension(out.string());
  if (ext != ".png" && ext != ".dds") throw file_error(o.output, "the output must end in .png or .dds");
  if (!o.output_asset.empty() && lower_extension(o.output_asset) != ".glb")
    throw file_error(o.output_asset, "--output-asset writes a .glb");
  const std::string detail = !o.asset_detail.empty() ? o.asset_detail : maps.normal ? "normal" : "displacement";
  if (!o.output_asset.empty() && ((detail == "normal" && !maps.normal) || (detail == "displacement" && !maps.height)))
    throw Error("--asset-detail " + detail + ": bake that map too (--maps " + (detail == "normal" ? "normal" : "height") + ")");

  const Loaded in = load_inputs(o, log);
  BakeToolResult r = bake_loaded(o, in, maps, log);
  const bake::BakeMaps& m = r.maps;
  const std::string stem = (out.parent_path() / out.stem()).string();
  auto png = [&](const std::string& name, const Image& img, int bits) {
    const std::string path = stem + "." + name + ".png";
    if (bits == 16) write_png16(path, img);
    else write_png(path, img);
    r.files.push_back(path);
    return path;
  };
  bake::BakedAssetMaps asset_maps;
  asset_maps.uv_set = o.settings.uv_set;
  asset_maps.height = r.height;
  if (maps.normal) {
    const Image img = bake::tangent_normal_image(m, o.convention == "directx");
    if (ext == ".dds") {
      const std::string path = stem + ".normal.dds";
      write_bc5(path, img);
      r.files.push_back(path);
    } else {
      asset_maps.normal_png = png("normal", img, o.bits);
    }
    // The asset is always OpenGL (glTF's convention) and PNG.
    if (!o.output_asset.empty() && (ext == ".dds" || o.convention == "directx")) {
      asset_maps.normal_png = stem + ".asset_normal.png";
      png("asset_normal", bake::tangent_normal_image(m, false), o.bits);
    }
  }
  if (maps.height) asset_maps.height_png = png("height", bake::height_image(m, r.height), 16);
  if (maps.object_normal) png("object_normal", bake::object_normal_image(m), ext == ".dds" ? 16 : o.bits);
  if (m.texels_missed > 0) png("miss", bake::miss_image(m), 8);
  if (!o.output_asset.empty()) {
    bake::write_baked_asset(in.low, asset_maps,
                            detail == "normal" ? bake::AssetDetail::NormalMap : bake::AssetDetail::Displacement,
                            o.output_asset);
    r.files.push_back(o.output_asset);
  }
  if (!o.quiet) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "relief: baked %dx%d, %d sample(s) per texel, %llu rays in %.2f s; %llu texels inside LOW's layout, "
                  "%llu missed; reach %g front / %g back\n",
                  m.size, m.size, o.settings.samples, (unsigned long long)m.rays, m.seconds,
                  (unsigned long long)m.texels_covered, (unsigned long long)m.texels_missed, m.max_front, m.max_back);
    log << line;
    if (maps.height) {
      std::snprintf(line, sizeof line,
                    "relief: height map: scale %.9g, midlevel %.9g (distance = (texel - midlevel) * scale; range %g to %g)\n",
                    r.height.scale, r.height.midlevel, m.height_min, m.height_max);
      log << line;
    }
    for (const std::string& f : r.files) log << "wrote " << f << "\n";
  }
  return r;
}

}  // namespace relief
