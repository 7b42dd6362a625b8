// Wavefront OBJ + MTL loader (tinyobjloader parses, relief welds, groups and validates).
//
// - Faces are read untriangulated so quads stay quads: Mesh::face_sizes records 3 or 4 per face,
//   a quad (a,b,c,d) being stored as (a,b,c), (a,c,d). Larger polygons are fan-triangulated and
//   recorded as triangles (with a warning).
// - Each distinct (v, vt, vn) index triple becomes one vertex; one relief Mesh per (shape, material).
// - OBJ texture coordinates have v pointing up; glTF's (and relief's) have v pointing down from the
//   top row of the image, so uv = (u, 1 - v).
// - Texture paths are relative to the folder of the MTL file that names them.
// - Material libraries and textures must lie inside the OBJ's folder unless
//   LoadOptions::allow_external_paths; every file is read under LoadOptions::max_buffer_bytes.

#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/scene/gltf_textures.h"
#include "relief/scene/input_limits.h"
#include "relief/scene/load_scene.h"

namespace relief {

namespace {

namespace fs = std::filesystem;
using scene_detail::one_line;
using scene_detail::warn;

// tinyobjloader reads a number field it cannot parse ("zzz", "nan", "inf") as 0 without a word, so
// every `v`, `vn` and `vt` line is checked first: each field must be a finite decimal number and a
// position or normal needs three. Returns an empty string, or the problem with its line number.
std::string check_vertex_lines(std::string_view text) {
  size_t line_number = 0, pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
    auto next_word = [&](std::string_view& rest) {
      size_t b = 0;
      while (b < rest.size() && is_space(rest[b])) ++b;
      size_t e = b;
      while (e < rest.size() && !is_space(rest[e])) ++e;
      std::string_view word = rest.substr(b, e - b);
      rest.remove_prefix(e);
      return word;
    };
    std::string_view rest = line;
    const std::string_view keyword = next_word(rest);
    if (keyword != "v" && keyword != "vn" && keyword != "vt") continue;
    const char* what = keyword == "v" ? "vertex" : keyword == "vn" ? "normal" : "texture coordinate";
    int fields = 0;
    for (std::string_view word = next_word(rest); !word.empty(); word = next_word(rest)) {
      if (word[0] == '#') break;  // a trailing comment
      std::string_view digits = word[0] == '+' ? word.substr(1) : word;
      float value = 0;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
      if (ec != std::errc() || ptr != digits.data() + digits.size() || !std::isfinite(value))
        return "line " + std::to_string(line_number) + ": " + what + " field '" + std::string(word) +
               "' is not a finite number";
      ++fields;
    }
    const int needed = keyword == "vt" ? 1 : 3;
    if (fields < needed)
      return "line " + std::to_string(line_number) + ": " + what + " has " + std::to_string(fields) +
             " numbers, needs " + std::to_string(needed);
  }
  return {};
}

// What relief needs to know about each loaded MTL material beyond tinyobjloader's material_t.
struct MtlInfo {
  fs::path folder;          // textures are relative to this
  bool pbr_roughness = false;  // "Pr" given (tinyobjloader cannot tell an explicit 0 from absent)
  bool pbr_metallic = false;   // "Pm" given
  // `-convention opengl|directx` on the norm / bump line (relief's MTL option; absent = OpenGL).
  int norm_convention = -1, bump_convention = -1;  // -1 absent, 0 OpenGL, 1 DirectX
};

bool starts_with_keyword(const std::string& line, const char* keyword) {
  size_t n = std::strlen(keyword);
  return line.compare(0, n, keyword) == 0 && (line.size() == n || line[n] == ' ' || line[n] == '\t');
}

// relief's MTL texture option for normal maps: `norm -convention directx file.png` (also on
// bump / map_Bump lines) says the map's green channel points down (DirectX); `opengl` (the default)
// says up. Returns the MTL text without the option, and per material the convention of its norm
// and bump lines (-1 where not given); a bad value sets *problem ("line N: ...").
std::string strip_convention_options(const std::string& content, std::map<std::string, std::pair<int, int>>* out,
                                     std::string* problem) {
  std::string result;
  result.reserve(content.size());
  std::istringstream lines(content);
  std::string line, current;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const size_t start = line.find_first_not_of(" \t");
    std::string rest = start == std::string::npos ? std::string() : line.substr(start);
    if (starts_with_keyword(rest, "newmtl")) {
      size_t p = rest.find_first_not_of(" \t", 6);
      current = p == std::string::npos ? std::string() : rest.substr(p);
      while (!current.empty() && (current.back() == '\r' || current.back() == ' ' || current.back() == '\t')) current.pop_back();
    }
    const bool norm = starts_with_keyword(rest, "norm");
    const bool bump = starts_with_keyword(rest, "bump") || starts_with_keyword(rest, "map_Bump") ||
                      starts_with_keyword(rest, "map_bump");
    // "-convention" as a whole token, followed by its value.
    size_t opt = std::string::npos;
    if (norm || bump) {
      for (size_t at = rest.find("-convention"); at != std::string::npos; at = rest.find("-convention", at + 1)) {
        const bool before = at > 0 && (rest[at - 1] == ' ' || rest[at - 1] == '\t');
        const size_t after = at + 11;
        if (before && (after == rest.size() || rest[after] == ' ' || rest[after] == '\t' || rest[after] == '\r')) {
          opt = at;
          break;
        }
      }
    }
    if (opt != std::string::npos) {
      const size_t v0 = rest.find_first_not_of(" \t\r", opt + 11);
      const size_t v1 = v0 == std::string::npos ? rest.size() : std::min(rest.size(), rest.find_first_of(" \t\r", v0));
      const std::string value = v0 == std::string::npos ? std::string() : rest.substr(v0, v1 - v0);
      const int convention = value == "opengl" ? 0 : value == "directx" ? 1 : -1;
      if (convention < 0) {
        *problem = "line " + std::to_string(number) + ": -convention must be opengl or directx, got '" + value + "'";
        return content;
      }
      auto [slot, inserted] = out->try_emplace(current, -1, -1);
      (norm ? slot->second.first : slot->second.second) = convention;
      rest.erase(opt, v1 - opt);
      line = rest;
    }
    result += line;
    result += '\n';
  }
  return result;
}

// The MTL keywords whose line is a texture with options (tinyobjloader's LoadMtl reads each through
// ParseTextureNameAndOption).
bool is_texture_keyword(std::string_view word) {
  static const char* const keywords[] = {"map_Ka",   "map_Kd",   "map_Ks", "map_Ns", "map_bump", "map_Bump",
                                         "bump",     "map_d",    "map_disp", "map_Disp", "disp", "refl",
                                         "map_Pr",   "map_Pm",   "map_Ps", "map_Ke", "norm"};
  return std::any_of(std::begin(keywords), std::end(keywords), [&](const char* k) { return word == k; });
}

// tinyobjloader reads a texture option's value that it cannot parse as the option's default
// ("-bm abc" is 1, "-clamp maybe" on), a number's leading digits as the number ("-bm 2x" is 2), and
// takes the first word that is no option for the start of the file name (so "-o 1 tex.png", short
// of the three numbers it reads for -o, loses its texture). Every option must therefore have each
// value tinyobjloader reads for it, the whole word of the kind the option takes (the options and
// their counts are ParseTextureNameAndOption's). `rest` is the line after its keyword, as
// tinyobjloader sees it (trailing blanks trimmed). Options with no file after them are wrong too
// (tinyobjloader drops the texture; a keyword with nothing at all names no texture anywhere).
// Returns "", "option -X: expected ..., got '...'" or "names no texture file".
std::string texture_option_problem(std::string_view rest) {
  enum Kind { Number, OnOff, Integer, Channel, Type, Word };
  struct Option {
    const char* name;
    int values;
    Kind kind;
  };
  static const Option options[] = {{"-blendu", 1, OnOff},  {"-blendv", 1, OnOff},   {"-clamp", 1, OnOff},
                                   {"-boost", 1, Number},  {"-bm", 1, Number},      {"-o", 3, Number},
                                   {"-s", 3, Number},      {"-t", 3, Number},       {"-mm", 2, Number},
                                   {"-texres", 1, Integer}, {"-imfchan", 1, Channel}, {"-type", 1, Type},
                                   {"-colorspace", 1, Word}};
  auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
  size_t at = 0;
  auto next_word = [&]() {
    while (at < rest.size() && is_blank(rest[at])) ++at;
    const size_t begin = at;
    while (at < rest.size() && !is_blank(rest[at])) ++at;
    return rest.substr(begin, at - begin);
  };
  auto whole = [](std::string_view word, auto& value) {
    if (!word.empty() && word[0] == '+') word.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    return ec == std::errc() && ptr == word.data() + word.size();
  };
  for (bool any_option = false;; any_option = true) {
    const std::string_view word = next_word();
    if (word.empty()) return any_option ? "names no texture file" : "";
    // An option is its name followed by a blank; anything else starts the file name.
    const Option* option = nullptr;
    for (const Option& o : options)
      if (word == o.name && at < rest.size()) option = &o;
    if (!option) return {};
    for (int v = 0; v < option->values; ++v) {
      const std::string_view value = next_word();
      float number = 0;
      int integer = 0;
      const char* expected = nullptr;
      switch (option->kind) {
        case Number:
          if (!whole(value, number) || !std::isfinite(number)) expected = "a number";
          break;
        case OnOff:
          if (value != "on" && value != "off") expected = "on or off";
          break;
        case Integer:
          if (!whole(value, integer)) expected = "an integer";
          break;
        case Channel:  // the MTL specification's channels
          if (value.size() != 1 || std::string_view("rgbmlz").find(value[0]) == std::string_view::npos)
            expected = "one of r, g, b, m, l, z";
          break;
        case Type:
          if (value != "sphere" && value != "cube_top" && value != "cube_bottom" && value != "cube_front" &&
              value != "cube_back" && value != "cube_left" && value != "cube_right")
            expected = "sphere or cube_top, cube_bottom, cube_front, cube_back, cube_left, cube_right";
          break;
        case Word:
          if (value.empty()) expected = "a word";
          break;
      }
      if (expected)
        return "option " + std::string(option->name) + ": expected " + expected + ", got " +
               (value.empty() ? std::string("the end of the line") : "'" + std::string(value) + "'");
    }
  }
}

// Reads MTL files relative to the OBJ's folder, lets tinyobjloader parse them, and records which
// file (folder) each material came from plus which PBR keywords it set explicitly.
class MtlReader : public tinyobj::MaterialReader {
 public:
  MtlReader(std::string obj_file, fs::path obj_folder, const LoadOptions& options, const MtlSource& source)
      : obj_file_(std::move(obj_file)), obj_folder_(std::move(obj_folder)), options_(options), source_(source) {
    asset_folder_ = scene_detail::asset_folder(obj_file_);
  }

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* names, std::string* warning, std::string* err) override {
    std::string content;
    fs::path path = obj_folder_ / name;
    if (source_) {
      if (!source_(name, &content)) {
        if (warning) *warning += "material library " + name + " not found; using a default material\n";
        return false;
      }
      if (content.size() > options_.max_buffer_bytes) {
        record(obj_file_ + ": material library '" + name + "' is larger than the limit of " +
               std::to_string(options_.max_buffer_bytes) + " bytes");
        return false;
      }
    } else {
      std::error_code ec;
      if (!fs::is_regular_file(path, ec)) {
        std::string alt = name;
        std::replace(alt.begin(), alt.end(), '\\', '/');  // files written on Windows
        path = obj_folder_ / alt;
      }
      if (!options_.allow_external_paths && !scene_detail::path_inside(asset_folder_, path)) {
        record(obj_file_ + ": material library '" + name + "'" + scene_detail::outside_folder_text());
        return false;
      }
      if (!fs::is_regular_file(path, ec)) {
        if (warning) *warning += "material library " + path.string() + " not found; using a default material\n";
        return false;
      }
      try {
        std::vector<unsigned char> bytes = scene_detail::read_file_capped(path.string(), options_.max_buffer_bytes, path.string());
        content.assign(bytes.begin(), bytes.end());
      } catch (const Error& e) {
        record(obj_file_ + ": material library: " + e.what());
        return false;
      }
    }


    // Which materials set Pr / Pm explicitly; relief's `-convention` option on norm/bump lines
    // (removed from the text tinyobjloader sees, which would take it for part of the file name).
    std::set<std::string> with_pr, with_pm;
    std::map<std::string, std::pair<int, int>> conventions;  // material -> (norm, bump)
    {
      std::string problem;
      content = strip_convention_options(content, &conventions, &problem);
      if (!problem.empty()) {
        record(obj_file_ + ": material library '" + name + "': " + problem);
        return false;
      }
    }
    // One pass over the lines, split as tinyobjloader splits them (\n, \r\n or \r) so that line
    // numbers agree: Pr / Pm, and the values of every texture option.
    {
      std::string current;
      int number = 0;
      for (size_t pos = 0; pos < content.size();) {
        size_t end = content.find_first_of("\r\n", pos);
        if (end == std::string::npos) end = content.size();
        std::string line = content.substr(pos, end - pos);
        pos = end + (content.compare(end, 2, "\r\n") == 0 ? 2 : 1);
        ++number;
        size_t start = line.find_first_not_of(" \t");
        if (start == std::string::npos) continue;
        line.erase(0, start);
        while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
        const size_t keyword_end = std::min(line.size(), line.find_first_of(" \t"));
        const std::string keyword = line.substr(0, keyword_end);
        if (keyword == "newmtl") {
          size_t p = line.find_first_not_of(" \t", 6);
          current = p == std::string::npos ? std::string() : line.substr(p);
        } else if (keyword == "Pr") {
          with_pr.insert(current);
        } else if (keyword == "Pm") {
          with_pm.insert(current);
        } else if (is_texture_keyword(keyword)) {
          if (std::string problem = texture_option_problem(std::string_view(line).substr(keyword_end)); !problem.empty()) {
            record(path.string() + ": line " + std::to_string(number) + ": " + keyword + " " + problem);
            return false;
          }
        }
      }
    }

    const size_t before = materials->size();
    std::istringstream stream(content);
    tinyobj::LoadMtl(names, materials, &stream, warning, err);
    for (size_t i = before; i < materials->size(); ++i) {
      MtlInfo info;
      info.folder = path.parent_path();
      info.pbr_roughness = with_pr.count((*materials)[i].name) > 0;
      info.pbr_metallic = with_pm.count((*materials)[i].name) > 0;
      if (auto c = conventions.find((*materials)[i].name); c != conventions.end())
        std::tie(info.norm_convention, info.bump_convention) = c->second;
      info_.push_back(info);
    }
    return true;
  }

  // Per material index (same order as tinyobjloader's materials vector).
  const std::vector<MtlInfo>& info() const { return info_; }
  // The first refused material library, a complete "FILE: problem" line (empty if none).
  const std::string& error() const { return error_; }

 private:
  std::string obj_file_;
  fs::path obj_folder_, asset_folder_;
  const LoadOptions& options_;
  const MtlSource& source_;
  std::vector<MtlInfo> info_;
  std::string error_;

  void record(const std::string& message) {
    if (error_.empty()) error_ = message;
  }
};

struct CornerKey {
  int v, vt, vn;
  bool operator==(const CornerKey& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
};
struct CornerHash {
  size_t operator()(const CornerKey& k) const {
    uint64_t h = uint64_t(uint32_t(k.v)) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(uint32_t(k.vt)) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= uint64_t(uint32_t(k.vn)) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    return size_t(h);
  }
};

// One (shape, material) group being built.
struct MeshBuilder {
  Mesh mesh;
  std::unordered_map<CornerKey, uint32_t, CornerHash> weld;
  size_t corners_with_normal = 0, corners_without_normal = 0;
  size_t corners_with_uv = 0;
};

class ObjLoader {
 public:
  ObjLoader(std::string path, const LoadOptions& options, const MtlSource& read_mtl = {})
      : path_(std::move(path)), options_(options), read_mtl_(read_mtl) {
    asset_folder_ = scene_detail::asset_folder(path_);
  }

  Scene load_file() {
    const std::vector<unsigned char> bytes = scene_detail::read_file_capped(path_, options_.max_buffer_bytes, path_);
    return load(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  }

  Scene load(std::string_view text) {
    if (text.size() > options_.max_buffer_bytes)
      fail("file is " + std::to_string(text.size()) + " bytes, larger than the limit of " +
           std::to_string(options_.max_buffer_bytes) + " bytes");
    if (std::string problem = check_vertex_lines(text); !problem.empty()) fail(problem);
    std::istringstream in{std::string(text)};
    MtlReader mtl(path_, fs::path(path_).parent_path(), options_, read_mtl_);
    std::string warnings, err;
    // triangulate = false keeps quads; no vertex-colour fallback.
    bool ok = tinyobj::LoadObj(&attrib_, &shapes_, &materials_, &warnings, &err, &in, &mtl, false, false);
    if (!mtl.error().empty()) throw Error(mtl.error());
    if (!ok) fail(one_line(err.empty() ? "cannot parse OBJ" : err));
    mtl_info_ = mtl.info();

    scene_.source = path_;
    convert_materials();
    build_meshes();
    std::erase_if(scene_.meshes, [](const Mesh& m) { return m.triangle_count() == 0; });
    if (scene_.meshes.empty()) fail("no triangle meshes");
    // tinyobjloader's own remarks, only for files that loaded (its index warnings repeat what
    // relief's errors say).
    if (!warnings.empty()) warn(path_ + ": " + one_line(warnings));
    if (!err.empty()) warn(path_ + ": " + one_line(err));
    return std::move(scene_);
  }

 private:
  const std::string path_;
  const LoadOptions options_;
  const MtlSource& read_mtl_;
  fs::path asset_folder_;
  uint64_t triangles_ = 0;
  tinyobj::attrib_t attrib_;
  std::vector<tinyobj::shape_t> shapes_;
  std::vector<tinyobj::material_t> materials_;
  std::vector<MtlInfo> mtl_info_;
  Scene scene_;
  std::map<std::pair<std::string, TextureRole>, int> texture_cache_;  // (path, role) -> Scene::textures index
  int default_material_ = -1;

  [[noreturn]] void fail(const std::string& problem) const { throw file_error(path_, problem); }

  // --- Materials ------------------------------------------------------------------------------

  int texture(const std::string& texname, const tinyobj::texture_option_t& opt, TextureRole role, size_t material,
              const char* keyword) {
    if (texname.empty()) return -1;
    fs::path folder = material < mtl_info_.size() ? mtl_info_[material].folder : fs::path(path_).parent_path();
    fs::path file = folder / texname;
    std::error_code ec;
    if (!fs::exists(file, ec) && texname.find('\\') != std::string::npos) {
      std::string alt = texname;
      std::replace(alt.begin(), alt.end(), '\\', '/');
      file = folder / alt;
    }
    if (!options_.allow_external_paths && !scene_detail::path_inside(asset_folder_, file))
      fail("material '" + materials_[material].name + "' " + keyword + " '" + texname + "'" +
           scene_detail::outside_folder_text());
    auto key = std::make_pair(file.lexically_normal().string(), role);
    auto it = texture_cache_.find(key);
    if (it != texture_cache_.end()) return it->second;
    Texture t;
    try {
      t = make_texture(read_image_raw(file.string(), options_.image_limits()), role, texname);
    } catch (const Error& e) {
      fail("material '" + materials_[material].name + "' " + keyword + ": " + e.what());
    }
    // MTL -clamp on: texture coordinates outside [0,1] are clamped; otherwise the texture repeats.
    // The -o/-s/-t options (offset, scale, turbulence) are not supported.
    if (opt.clamp) t.wrap_s = t.wrap_t = Wrap::ClampToEdge;
    int index = int(scene_.textures.size());
    scene_.textures.push_back(std::move(t));
    texture_cache_.emplace(key, index);
    return index;
  }

  void convert_materials() {
    for (size_t i = 0; i < materials_.size(); ++i) {
      const tinyobj::material_t& o = materials_[i];
      const MtlInfo info = i < mtl_info_.size() ? mtl_info_[i] : MtlInfo{};
      Material m;
      m.name = o.name.empty() ? "material " + std::to_string(i) : o.name;
      m.base_color = {float(o.diffuse[0]), float(o.diffuse[1]), float(o.diffuse[2])};
      m.alpha = std::clamp(float(o.dissolve), 0.f, 1.f);
      // MTL `d` (dissolve) or `Tr` (1 - d) below 1: a partly transparent surface, BLEND's stochastic
      // coverage (render/alpha_coverage.h). map_d is not read.
      if (m.alpha < 1) m.alpha_mode = AlphaMode::Blend;
      // OBJ is not a metal/roughness format: metallic is 0 unless the PBR extension's Pm says
      // otherwise. Roughness comes from Pr when given, else from the Phong exponent Ns by the
      // usual Beckmann/Blinn-Phong correspondence alpha^2 = 2 / (Ns + 2), taken directly as
      // relief's (perceptual) roughness and clamped to [0.05, 1].
      m.metallic = info.pbr_metallic ? std::clamp(float(o.metallic), 0.f, 1.f) : 0.f;
      if (info.pbr_roughness) {
        m.roughness = std::clamp(float(o.roughness), 0.f, 1.f);
      } else {
        float ns = std::max(float(o.shininess), 0.f);
        m.roughness = std::clamp(std::sqrt(2.f / (ns + 2.f)), 0.05f, 1.f);
      }
      // Specular: a PBR-extended material (Pr/Pm present) is a normal glTF-style dielectric with
      // specular 1. Otherwise the classic Phong reading applies: Ks = 0 means no highlight at all
      // (specular 0, pure Lambertian), any non-zero Ks gives specular 1. The Ks colour itself is
      // not used (specular_color stays white).
      const bool ks_nonzero = o.specular[0] > 0 || o.specular[1] > 0 || o.specular[2] > 0;
      m.specular = (info.pbr_roughness || info.pbr_metallic || ks_nonzero) ? 1.f : 0.f;
      m.emissive = {float(o.emission[0]), float(o.emission[1]), float(o.emission[2])};
      m.base_color_texture.texture = texture(o.diffuse_texname, o.diffuse_texopt, TextureRole::Color, i, "map_Kd");
      m.emissive_texture.texture = texture(o.emissive_texname, o.emissive_texopt, TextureRole::Color, i, "map_Ke");
      // An emission map with Ke absent (0) would be multiplied away: let the map speak for itself.
      if (m.emissive_texture.valid() && is_black(m.emissive)) m.emissive = {1, 1, 1};
      // Normal map: `norm` (tinyobjloader's normal_texname). Tangent space, linear; `-convention
      // directx` on that line (relief's option) marks a DirectX (green down) map. `bump` /
      // `map_Bump` is a height map (convert_height), not a normal map.
      int convention = -1;
      if (!o.normal_texname.empty()) {
        m.normal_texture.texture = texture(o.normal_texname, o.normal_texopt, TextureRole::Normal, i, "norm");
        convention = info.norm_convention;
      }
      m.normal_map_y_down = convention == 1;
      m.normal_map_convention_source = convention >= 0 ? Material::ConventionSource::File : Material::ConventionSource::Default;
      convert_height(o, i, m);
      // OBJ has no notion of face culling: render both sides like most OBJ viewers do.
      m.double_sided = true;
      scene_.materials.push_back(std::move(m));
    }
  }

  // Height map (MTL spec: `bump`/`map_Bump` is a scalar bump texture, `disp` a displacement map;
  // -bm multiplies the values): channel 0, linear. `bump -bm s` is a bump of scale s, `disp -bm s` a
  // displacement of scale s with midlevel 0 (the map's value is the outward distance, as in the
  // MTL spec); both naming the same file is mode Both. relief has one height texture per material,
  // so a bump and a disp naming different files are an error.
  void convert_height(const tinyobj::material_t& o, size_t i, Material& m) {
    const bool bump = !o.bump_texname.empty(), disp = !o.displacement_texname.empty();
    if (!bump && !disp) return;
    const int bump_tex = bump ? texture(o.bump_texname, o.bump_texopt, TextureRole::Data, i, "bump") : -1;
    const int disp_tex = disp ? texture(o.displacement_texname, o.displacement_texopt, TextureRole::Data, i, "disp") : -1;
    if (bump && disp && bump_tex != disp_tex)
      fail("material '" + m.name + "' has bump '" + o.bump_texname + "' and disp '" + o.displacement_texname +
           "': relief uses one height map per material (name the same file for bump + displacement)");
    m.height_texture.texture = disp ? disp_tex : bump_tex;
    m.height_mode = bump && disp ? HeightMode::Both : disp ? HeightMode::Displacement : HeightMode::Bump;
    m.height_midlevel = disp ? 0.f : 0.5f;
    if (bump) m.bump_scale = float(o.bump_texopt.bump_multiplier);
    if (disp) m.displacement_scale = float(o.displacement_texopt.bump_multiplier);
    if (!std::isfinite(m.bump_scale) || !std::isfinite(m.displacement_scale))
      fail("material '" + m.name + "' has a -bm multiplier that is not a finite number");
  }

  int default_material() {
    if (default_material_ < 0) {
      // For faces without a usable material: a neutral grey dielectric.
      Material m;
      m.name = "default";
      m.base_color = {0.8f, 0.8f, 0.8f};
      m.metallic = 0;
      m.roughness = 0.5f;
      m.double_sided = true;
      default_material_ = int(scene_.materials.size());
      scene_.materials.push_back(std::move(m));
    }
    return default_material_;
  }

  // --- Geometry -------------------------------------------------------------------------------

  uint32_t corner(MeshBuilder& b, const tinyobj::index_t& idx, size_t shape, size_t face) {
    const size_t nv = attrib_.vertices.size() / 3, nvt = attrib_.texcoords.size() / 2, nvn = attrib_.normals.size() / 3;
    auto where = [&]() {
      return "face " + std::to_string(face + 1) + " of " +
             (shapes_[shape].name.empty() ? "shape " + std::to_string(shape) : "'" + shapes_[shape].name + "'");
    };
    // tinyobjloader has already resolved relative (negative) indices to 0-based ones.
    if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv)
      fail(where() + " uses vertex index " + std::to_string(long(idx.vertex_index) + 1) + " but the file has " +
           std::to_string(nv) + " vertices (index out of range)");
    if (idx.texcoord_index >= 0 && size_t(idx.texcoord_index) >= nvt)
      fail(where() + " uses texture coordinate index " + std::to_string(long(idx.texcoord_index) + 1) +
           " but the file has " + std::to_string(nvt) + " (index out of range)");
    if (idx.normal_index >= 0 && size_t(idx.normal_index) >= nvn)
      fail(where() + " uses normal index " + std::to_string(long(idx.normal_index) + 1) + " but the file has " +
           std::to_string(nvn) + " (index out of range)");
    if (idx.texcoord_index < -1 || idx.normal_index < -1)
      fail(where() + " has a texture coordinate or normal index out of range");

    (idx.normal_index >= 0 ? b.corners_with_normal : b.corners_without_normal)++;
    if (idx.texcoord_index >= 0) b.corners_with_uv++;

    CornerKey key{idx.vertex_index, idx.texcoord_index, idx.normal_index};
    auto [it, inserted] = b.weld.emplace(key, uint32_t(b.mesh.positions.size()));
    if (!inserted) return it->second;
    const auto& v = attrib_.vertices;
    const size_t vi = size_t(idx.vertex_index);
    Vec3f p{float(v[3 * vi]), float(v[3 * vi + 1]), float(v[3 * vi + 2])};
    if (!is_finite(p))
      fail("vertex " + std::to_string(idx.vertex_index + 1) + " has a non-finite position (used by " + where() + ")");
    b.mesh.positions.push_back(p);
    Vec3f n{0, 0, 0};
    if (idx.normal_index >= 0) {
      const auto& vn = attrib_.normals;
      const size_t ni = size_t(idx.normal_index);
      n = {float(vn[3 * ni]), float(vn[3 * ni + 1]), float(vn[3 * ni + 2])};
      if (!is_finite(n)) fail("normal " + std::to_string(idx.normal_index + 1) + " is not finite (used by " + where() + ")");
      n = normalize(n);
    }
    b.mesh.normals.push_back(n);
    Vec2f uv{0, 0};
    if (idx.texcoord_index >= 0) {
      const auto& vt = attrib_.texcoords;
      const size_t ti = size_t(idx.texcoord_index);
      float u = float(vt[2 * ti]), w = float(vt[2 * ti + 1]);
      if (!std::isfinite(u) || !std::isfinite(w))
        fail("texture coordinate " + std::to_string(idx.texcoord_index + 1) + " is not finite (used by " + where() + ")");
      uv = {u, 1.f - w};  // OBJ v up -> glTF v down
    }
    b.mesh.uv0.push_back(uv);
    return it->second;
  }

  void build_meshes() {
    size_t polygons = 0, degenerate = 0;
    for (size_t s = 0; s < shapes_.size(); ++s) {
      const tinyobj::mesh_t& sm = shapes_[s].mesh;
      std::vector<int> order;  // material ids in order of first use
      std::map<int, MeshBuilder> groups;
      size_t offset = 0;
      for (size_t f = 0; f < sm.num_face_vertices.size(); ++f) {
        const size_t n = sm.num_face_vertices[f];
        if (n > sm.indices.size() || offset > sm.indices.size() - n) fail("face " + std::to_string(f + 1) + " is truncated");
        if (n >= 3) {
          if (n - 2 > options_.max_triangles || triangles_ > options_.max_triangles - (n - 2))
            fail("the scene has more than " + std::to_string(options_.max_triangles) + " triangles, the limit");
          triangles_ += n - 2;
        }
        int mat = f < sm.material_ids.size() ? sm.material_ids[f] : -1;
        if (mat >= int(materials_.size())) mat = -1;
        auto [git, created] = groups.try_emplace(mat);
        if (created) order.push_back(mat);
        MeshBuilder& b = git->second;
        if (n < 3) {
          ++degenerate;
          offset += n;
          continue;
        }
        std::vector<uint32_t> c(n);
        for (size_t k = 0; k < n; ++k) c[k] = corner(b, sm.indices[offset + k], s, f);
        if (n == 3) {
          b.mesh.indices.insert(b.mesh.indices.end(), {c[0], c[1], c[2]});
          b.mesh.face_sizes.push_back(3);
        } else if (n == 4) {
          b.mesh.indices.insert(b.mesh.indices.end(), {c[0], c[1], c[2], c[0], c[2], c[3]});
          b.mesh.face_sizes.push_back(4);
        } else {
          ++polygons;
          for (size_t k = 1; k + 1 < n; ++k) {
            b.mesh.indices.insert(b.mesh.indices.end(), {c[0], c[k], c[k + 1]});
            b.mesh.face_sizes.push_back(3);
          }
        }
        offset += n;
      }
      const std::string shape_name = shapes_[s].name.empty() ? "shape " + std::to_string(s) : shapes_[s].name;
      for (int mat : order) {
        MeshBuilder& b = groups[mat];
        Mesh& m = b.mesh;
        m.name = order.size() > 1 ? shape_name + "/" + (mat >= 0 ? materials_[mat].name : "default") : shape_name;
        m.material = mat >= 0 ? mat : default_material();
        if (b.corners_with_normal == 0) {
          m.normals.clear();
        } else if (b.corners_without_normal > 0) {
          warn(path_ + ": " + m.name + " gives normals for some face corners only; using flat shading");
          m.normals.clear();
        }
        if (b.corners_with_uv == 0) m.uv0.clear();
        scene_.meshes.push_back(std::move(m));
      }
    }
    if (polygons > 0)
      warn(path_ + ": " + std::to_string(polygons) + " face(s) with more than 4 corners fan-triangulated");
    if (degenerate > 0) warn(path_ + ": " + std::to_string(degenerate) + " face(s) with fewer than 3 corners skipped");
  }
};

}  // namespace

Scene load_obj(const std::string& path, const LoadOptions& options) { return ObjLoader(path, options).load_file(); }

Scene load_obj_from_memory(std::string_view obj_text, const std::string& name, const LoadOptions& options,
                           const MtlSource& read_mtl) {
  return ObjLoader(name, options, read_mtl).load(obj_text);
}

}  // namespace relief
