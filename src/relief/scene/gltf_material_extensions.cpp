#include "relief/scene/gltf_material_extensions.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "relief/error.h"
#include "relief/scene/gltf_json_members.h"
#include "relief/scene/gltf_textures.h"

namespace relief::scene_detail {

namespace {

// --- The members of each extension (the Khronos texts' "Properties" tables) ---------------------

enum class Kind : uint8_t { Number, Color, Texture };
struct Member {
  const char* key;
  Kind kind;
};

std::string members_problem(const json& x, std::initializer_list<Member> members) {
  for (const Member& m : members) {
    std::string p = m.kind == Kind::Number  ? wrong_number(x, m.key)
                    : m.kind == Kind::Color ? wrong_numbers(x, m.key, 3)
                                            : wrong_object(x, m.key);
    if (!p.empty()) return p;
  }
  return {};
}

// A number the extension's text bounds from below: "KEY is VALUE, not WHAT" when it is present and
// `ok` refuses it (the member's type was checked first).
template <typename Ok>
std::string refused(const json& x, const char* key, const char* what, Ok ok) {
  auto it = x.find(key);
  if (it == x.end() || ok(it->get<double>())) return {};
  return std::string(key) + " is " + json_shown(*it) + ", not " + what;
}

constexpr Kind N = Kind::Number, C = Kind::Color, T = Kind::Texture;

std::string number_text(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string vec_text(Vec3f v) { return "(" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + ")"; }

// Reads one extension's checked members, clamping values outside their ranges with a warning.
class ExtensionValues {
 public:
  ExtensionValues(const MaterialExtensionReader& r, const char* name, const tinygltf::Value& x)
      : r_(r), name_(name), x_(x) {}

  // KEY (default `fallback`) clamped to [lo, hi], as the text's range says.
  float number(const char* key, float fallback, float lo, float hi = INFINITY) const {
    if (!x_.Has(key) || !x_.Get(key).IsNumber()) return fallback;
    return clamped(key, "", x_.Get(key).GetNumberAsDouble(), lo, hi);
  }
  Vec3f color(const char* key, Vec3f fallback, float lo, float hi = INFINITY) const {
    if (!x_.Has(key)) return fallback;
    const tinygltf::Value& v = x_.Get(key);
    if (!v.IsArray() || v.ArrayLen() != 3) return fallback;
    float c[3];
    for (int i = 0; i < 3; ++i) c[i] = clamped(key, "[" + std::to_string(i) + "]", v.Get(i).GetNumberAsDouble(), lo, hi);
    return {c[0], c[1], c[2]};
  }
  // A textureInfo: no index is an error here, an index that names no texture one in the loader.
  TextureRef texture(const char* key, TextureRole role, float* normal_scale = nullptr) const {
    if (!x_.Has(key)) return {};
    const tinygltf::Value& t = x_.Get(key);
    const std::string where = r_.where + " " + name_ + " " + key;
    if (!t.Has("index") || !t.Get("index").IsInt()) throw file_error(r_.file, where + " has no texture index");
    ExtensionTextureInfo info;
    info.index = t.Get("index").GetNumberAsInt();
    if (t.Has("texCoord") && t.Get("texCoord").IsInt()) info.texCoord = t.Get("texCoord").GetNumberAsInt();
    if (t.Has("scale") && t.Get("scale").IsNumber()) info.scale = float(t.Get("scale").GetNumberAsDouble());
    if (t.Has("extensions") && t.Get("extensions").IsObject())
      for (const std::string& k : t.Get("extensions").Keys()) info.extensions[k] = t.Get("extensions").Get(k);
    if (normal_scale) *normal_scale = info.scale;
    return r_.texture(info, role, where, r_.pointer + "/extensions/" + name_ + "/" + key);
  }

 private:
  float clamped(const char* key, const std::string& part, double v, float lo, float hi) const {
    const double c = std::clamp(v, double(lo), double(hi));
    if (c != v)
      warn(r_.file + ": " + r_.where + " " + name_ + " " + key + part + " " + number_text(v) + " is outside [" +
           number_text(lo) + ", " + (std::isinf(hi) ? "inf" : number_text(hi)) + "]; clamped to " + number_text(c));
    return float(c);
  }

  const MaterialExtensionReader& r_;
  const std::string name_;
  const tinygltf::Value& x_;
};

// "rendered: ..." lines for `relief info`; " with texture" when the factor has one.
std::string with(const TextureRef& t, const char* what) { return t.valid() ? std::string(" × ") + what : ""; }

}  // namespace

const std::vector<MaterialExtensionMembers>& material_extension_members() {
  static const std::vector<MaterialExtensionMembers> list = {
      // KHR_materials_clearcoat: clearcoatNormalTexture is a normalTextureInfo (its scale a number).
      {"KHR_materials_clearcoat",
       [](const json& x) {
         std::string p = members_problem(x, {{"clearcoatFactor", N}, {"clearcoatTexture", T}, {"clearcoatRoughnessFactor", N},
                                             {"clearcoatRoughnessTexture", T}, {"clearcoatNormalTexture", T}});
         if (auto t = x.find("clearcoatNormalTexture"); p.empty() && t != x.end())
           if (p = wrong_number(*t, "scale"); !p.empty()) p = "clearcoatNormalTexture " + p;
         return p;
       },
       {"clearcoatTexture", "clearcoatRoughnessTexture", "clearcoatNormalTexture"}},
      {"KHR_materials_sheen",
       [](const json& x) {
         return members_problem(x, {{"sheenColorFactor", C}, {"sheenColorTexture", T}, {"sheenRoughnessFactor", N},
                                    {"sheenRoughnessTexture", T}});
       },
       {"sheenColorTexture", "sheenRoughnessTexture"}},
      {"KHR_materials_transmission",
       [](const json& x) { return members_problem(x, {{"transmissionFactor", N}, {"transmissionTexture", T}}); },
       {"transmissionTexture"}},
      // KHR_materials_volume: attenuationDistance must be above 0 (its default, +infinity, is the
      // member left out).
      {"KHR_materials_volume",
       [](const json& x) {
         std::string p = members_problem(
             x, {{"thicknessFactor", N}, {"thicknessTexture", T}, {"attenuationDistance", N}, {"attenuationColor", C}});
         return p.empty() ? refused(x, "attenuationDistance", "a number > 0", [](double d) { return d > 0; }) : p;
       },
       {"thicknessTexture"}},
      // KHR_materials_ior: ior is 1 or more, or exactly 0 (an infinite IOR: Fresnel
      // F0 = ((ior - 1) / (ior + 1))² = 1).
      {"KHR_materials_ior",
       [](const json& x) {
         std::string p = members_problem(x, {{"ior", N}});
         return p.empty() ? refused(x, "ior", "0 or a number >= 1", [](double v) { return v == 0 || v >= 1; }) : p;
       },
       {}},
      {"KHR_materials_specular",
       [](const json& x) {
         return members_problem(x, {{"specularFactor", N}, {"specularTexture", T}, {"specularColorFactor", C},
                                    {"specularColorTexture", T}});
       },
       {"specularTexture", "specularColorTexture"}},
      {"KHR_materials_anisotropy",
       [](const json& x) {
         return members_problem(x, {{"anisotropyStrength", N}, {"anisotropyRotation", N}, {"anisotropyTexture", T}});
       },
       {"anisotropyTexture"}},
      // KHR_materials_iridescence: the film's IOR has minimum 1 in the schema.
      {"KHR_materials_iridescence",
       [](const json& x) {
         std::string p = members_problem(x, {{"iridescenceFactor", N}, {"iridescenceTexture", T}, {"iridescenceIor", N},
                                             {"iridescenceThicknessMinimum", N}, {"iridescenceThicknessMaximum", N},
                                             {"iridescenceThicknessTexture", T}});
         return p.empty() ? refused(x, "iridescenceIor", "a number >= 1", [](double v) { return v >= 1; }) : p;
       },
       {"iridescenceTexture", "iridescenceThicknessTexture"}},
      {"KHR_materials_diffuse_transmission",
       [](const json& x) {
         return members_problem(x, {{"diffuseTransmissionFactor", N}, {"diffuseTransmissionTexture", T},
                                    {"diffuseTransmissionColorFactor", C}, {"diffuseTransmissionColorTexture", T}});
       },
       {"diffuseTransmissionTexture", "diffuseTransmissionColorTexture"}},
  };
  return list;
}

std::string variants_root_problem(const json& x) {
  auto v = x.find("variants");
  if (v == x.end() || !v->is_array()) return "variants is " + (v == x.end() ? std::string("missing") : json_shown(*v)) + ", not an array";
  for (size_t i = 0; i < v->size(); ++i) {
    const json& e = (*v)[i];
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string())
      return "variants[" + std::to_string(i) + "] is " + json_shown(e) + ", not an object with a string name";
  }
  return {};
}

std::string variants_mapping_problem(const json& x) {
  auto m = x.find("mappings");
  if (m == x.end() || !m->is_array()) return "mappings is " + (m == x.end() ? std::string("missing") : json_shown(*m)) + ", not an array";
  for (size_t i = 0; i < m->size(); ++i) {
    const json& e = (*m)[i];
    const std::string at = "mappings[" + std::to_string(i) + "] ";
    if (!e.is_object()) return at + "is " + json_shown(e) + ", not an object";
    auto vs = e.find("variants");
    if (vs == e.end() || !vs->is_array() || vs->empty() || !std::all_of(vs->begin(), vs->end(), unsigned_integer))
      return at + "variants is " + (vs == e.end() ? std::string("missing") : json_shown(*vs)) +
             ", not an array of non-negative integers";
    if (!e.contains("material")) return at + "has no material";
    if (std::string p = first_problem({wrong_index(e, "material"), wrong_string(e, "name")}); !p.empty()) return at + p;
  }
  return {};
}

void read_material_extensions(const tinygltf::Material& g, const MaterialExtensionReader& r, Material& m) {
  auto values = [&](const char* name) -> std::optional<ExtensionValues> {
    if (const tinygltf::Value* x = r.extension(name)) return ExtensionValues(r, name, *x);
    return std::nullopt;
  };
  using R = TextureRole;
  // KHR_materials_ior: ior (default 1.5), 0 or >= 1 (checked).
  if (auto x = values("KHR_materials_ior")) m.ior = x->number("ior", 1.5f, 0.f);
  // KHR_materials_specular: specularFactor in [0, 1] × specularTexture.a; specularColorFactor >= 0
  // × specularColorTexture.rgb (sRGB).
  if (auto x = values("KHR_materials_specular")) {
    m.specular = x->number("specularFactor", 1.f, 0.f, 1.f);
    m.specular_texture = x->texture("specularTexture", R::Data);
    m.specular_color = x->color("specularColorFactor", Vec3f(1.f), 0.f);
    m.specular_color_texture = x->texture("specularColorTexture", R::Color);
  }
  if (auto x = values("KHR_materials_clearcoat")) {
    ClearcoatMaterial& c = m.clearcoat;
    c.factor = x->number("clearcoatFactor", 0.f, 0.f, 1.f);
    c.texture = x->texture("clearcoatTexture", R::Data);
    c.roughness = x->number("clearcoatRoughnessFactor", 0.f, 0.f, 1.f);
    c.roughness_texture = x->texture("clearcoatRoughnessTexture", R::Data);
    c.normal_texture = x->texture("clearcoatNormalTexture", R::Normal, &c.normal_scale);
  }
  if (auto x = values("KHR_materials_sheen")) {
    SheenMaterial& s = m.sheen;
    s.color = x->color("sheenColorFactor", Vec3f(0.f), 0.f, 1.f);
    s.color_texture = x->texture("sheenColorTexture", R::Color);
    s.roughness = x->number("sheenRoughnessFactor", 0.f, 0.f, 1.f);
    s.roughness_texture = x->texture("sheenRoughnessTexture", R::Data);
  }
  if (auto x = values("KHR_materials_transmission")) {
    m.transmission.factor = x->number("transmissionFactor", 0.f, 0.f, 1.f);
    m.transmission.texture = x->texture("transmissionTexture", R::Data);
  }
  if (auto x = values("KHR_materials_volume")) {
    VolumeMaterial& v = m.volume;
    v.thickness = x->number("thicknessFactor", 0.f, 0.f);
    v.thickness_texture = x->texture("thicknessTexture", R::Data);
    v.attenuation_distance = x->number("attenuationDistance", 0.f, 0.f);  // absent: 0, infinite
    v.attenuation_color = x->color("attenuationColor", Vec3f(1.f), 0.f, 1.f);
  }
  if (auto x = values("KHR_materials_anisotropy")) {
    AnisotropyMaterial& a = m.anisotropy;
    a.strength = x->number("anisotropyStrength", 0.f, 0.f, 1.f);
    a.rotation = x->number("anisotropyRotation", 0.f, -INFINITY);
    a.texture = x->texture("anisotropyTexture", R::Data);
  }
  if (auto x = values("KHR_materials_iridescence")) {
    IridescenceMaterial& i = m.iridescence;
    i.factor = x->number("iridescenceFactor", 0.f, 0.f, 1.f);
    i.texture = x->texture("iridescenceTexture", R::Data);
    i.ior = x->number("iridescenceIor", 1.3f, 1.f);
    i.thickness_min = x->number("iridescenceThicknessMinimum", 100.f, 0.f);
    i.thickness_max = x->number("iridescenceThicknessMaximum", 400.f, 0.f);
    i.thickness_texture = x->texture("iridescenceThicknessTexture", R::Data);
  }
  if (auto x = values("KHR_materials_diffuse_transmission")) {
    DiffuseTransmissionMaterial& d = m.diffuse_transmission;
    d.factor = x->number("diffuseTransmissionFactor", 0.f, 0.f, 1.f);
    d.texture = x->texture("diffuseTransmissionTexture", R::Data);
    d.color = x->color("diffuseTransmissionColorFactor", Vec3f(1.f), 0.f, 1.f);
    d.color_texture = x->texture("diffuseTransmissionColorTexture", R::Color);
  }

  // One line per extension of the material, for `relief info` (tinygltf keeps them sorted by name).
  for (const auto& entry : g.extensions) {
    // (A reference, not a structured binding: clang, which builds the fuzz targets, refuses to
    // capture a binding in the lambda below.)
    const std::string& name = entry.first;
    std::string what;
    const bool read = r.extension(name.c_str()) != nullptr;
    const bool known = name == "KHR_materials_emissive_strength" || name == "RELIEF_materials_height" ||
                       std::any_of(material_extension_members().begin(), material_extension_members().end(),
                                   [&](const MaterialExtensionMembers& e) { return name == e.name; });
    if (name == "KHR_materials_dispersion") {
      what = "ignored: " + gltf_extension_ignored_reason(name);
    } else if (!known) {
      what = "ignored: relief does not implement it";
    } else if (!read) {
      what = "ignored: a member is invalid (see the warning)";
    } else if (name == "KHR_materials_emissive_strength") {
      what = "rendered: emissiveFactor scaled by emissiveStrength";
    } else if (name == "RELIEF_materials_height") {
      what = std::string("rendered: height map as ") +
             (m.height_mode == HeightMode::Bump ? "bump" : m.height_mode == HeightMode::Displacement ? "displacement" : "displacement and bump");
    } else if (name == "KHR_materials_ior") {
      what = "rendered: IOR " + number_text(m.ior) + (m.ior == 0 ? " (infinite: Fresnel 1)" : "") +
             " in the dielectric Fresnel and refraction";
    } else if (name == "KHR_materials_specular") {
      what = "rendered: dielectric specular " + number_text(m.specular) + with(m.specular_texture, "texture A") +
             ", colour " + vec_text(m.specular_color) + with(m.specular_color_texture, "texture RGB");
    } else if (name == "KHR_materials_clearcoat") {
      const ClearcoatMaterial& c = m.clearcoat;
      what = "rendered: GGX dielectric coat (IOR 1.5) over the base, factor " + number_text(c.factor) +
             with(c.texture, "texture R") + ", roughness " + number_text(c.roughness) + with(c.roughness_texture, "texture G") +
             (c.normal_texture.valid() ? ", its own normal map" : ", the base's shading normal");
    } else if (name == "KHR_materials_sheen") {
      const SheenMaterial& s = m.sheen;
      what = "rendered: Charlie sheen (Estevez & Kulla 2017) over the base, colour " + vec_text(s.color) +
             with(s.color_texture, "texture") + ", roughness " + number_text(s.roughness) +
             with(s.roughness_texture, "texture A") + ", the base scaled by the sheen's albedo";
    } else if (name == "KHR_materials_transmission") {
      what = "rendered: rough dielectric BTDF (Walter et al. 2007), factor " + number_text(m.transmission.factor) +
             with(m.transmission.texture, "texture R");
    } else if (name == "KHR_materials_volume") {
      const VolumeMaterial& v = m.volume;
      what = v.thickness > 0 ? "rendered: Beer-Lambert absorption inside the mesh, attenuation colour " +
                                   vec_text(v.attenuation_color) + " at distance " +
                                   (v.attenuation_distance > 0 ? number_text(v.attenuation_distance) : std::string("infinite (none)"))
                             : std::string("rendered: thickness 0, thin-walled (no volume)");
    } else if (name == "KHR_materials_anisotropy") {
      const AnisotropyMaterial& a = m.anisotropy;
      what = "rendered: anisotropic GGX, strength " + number_text(a.strength) + ", rotation " + number_text(a.rotation) +
             " rad" + with(a.texture, "texture (RG direction, B strength)");
    } else if (name == "KHR_materials_iridescence") {
      const IridescenceMaterial& i = m.iridescence;
      what = "rendered: thin-film Fresnel (Belcour & Barla 2017), factor " + number_text(i.factor) +
             with(i.texture, "texture R") + ", film IOR " + number_text(i.ior) + ", thickness " +
             number_text(i.thickness_min) + "-" + number_text(i.thickness_max) + " nm" + with(i.thickness_texture, "texture G");
    } else if (name == "KHR_materials_diffuse_transmission") {
      const DiffuseTransmissionMaterial& d = m.diffuse_transmission;
      what = "rendered: Lambertian transmission, factor " + number_text(d.factor) + with(d.texture, "texture A") +
             ", colour " + vec_text(d.color) + with(d.color_texture, "texture RGB");
    }
    m.extensions_used.push_back({name, what});
  }
}

std::string gltf_extension_ignored_reason(const std::string& name) {
  if (name == "KHR_materials_dispersion")
    return "dispersion needs spectral transport (a wavelength per path), which relief does not have";
  return "";
}

std::vector<std::string> read_variant_names(const tinygltf::Value* root) {
  std::vector<std::string> names;
  if (!root || !root->Has("variants")) return names;
  const tinygltf::Value& v = root->Get("variants");
  for (size_t i = 0; i < v.ArrayLen(); ++i) names.push_back(v.Get(int(i)).Get("name").Get<std::string>());
  return names;
}

int choose_variant(const std::vector<std::string>& names, const std::string& requested, const std::string& file) {
  if (requested.empty()) return -1;
  if (names.empty()) throw file_error(file, "variant '" + requested + "' asked for, but the file has no KHR_materials_variants");
  auto it = std::find(names.begin(), names.end(), requested);
  if (it != names.end()) return int(it - names.begin());
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
  throw file_error(file, "variant '" + requested + "' is not one of the file's variants: " + list);
}

int variant_material(const tinygltf::Value* ext, int variant, int material, size_t variant_count, size_t material_count,
                     const std::string& where, const std::string& file) {
  // Without the root's list (absent, or ignored for a wrong member) no variant can be chosen.
  if (!ext || !ext->Has("mappings") || variant_count == 0) return material;
  const tinygltf::Value& mappings = ext->Get("mappings");
  int chosen = material;
  for (size_t i = 0; i < mappings.ArrayLen(); ++i) {
    const tinygltf::Value& e = mappings.Get(int(i));
    const std::string at = where + " KHR_materials_variants mappings[" + std::to_string(i) + "]";
    const int mat = e.Get("material").GetNumberAsInt();
    if (mat < 0 || size_t(mat) >= material_count)
      throw file_error(file, at + " uses material " + std::to_string(mat) + " but the file has only " + std::to_string(material_count));
    const tinygltf::Value& vs = e.Get("variants");
    for (size_t k = 0; k < vs.ArrayLen(); ++k) {
      const int v = vs.Get(int(k)).GetNumberAsInt();
      if (v < 0 || size_t(v) >= variant_count)
        throw file_error(file, at + " names variant " + std::to_string(v) + " but the file has " + std::to_string(variant_count));
      if (v == variant) chosen = mat;
    }
  }
  return chosen;
}

}  // namespace relief::scene_detail
