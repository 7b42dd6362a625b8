#include "relief/scene/scene_info.h"

#include <sstream>

#include "relief/scene/scene_instances.h"

namespace relief {

namespace {

std::string vec_str(Vec3f v) {
  std::ostringstream o;
  o << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return o.str();
}

}  // namespace

std::string describe_scene(const Scene& s) {
  std::ostringstream o;
  o << "scene: " << s.source << "\n";
  o << "meshes: " << s.meshes.size() << ", triangles: " << unique_triangle_count(s) << "\n";
  if (!s.instances.empty()) {
    size_t instanced_meshes = 0;
    for (const Mesh& m : s.meshes) instanced_meshes += m.instanced;
    o << "instances: " << s.instances.size() << " of " << instanced_meshes
      << " instanced mesh(es); triangles: " << unique_triangle_count(s) << " unique, " << drawn_triangle_count(s)
      << " drawn\n";
  }
  for (size_t i = 0; i < s.meshes.size(); ++i) {
    const Mesh& m = s.meshes[i];
    o << "  mesh " << i << " '" << m.name << "': " << m.triangle_count() << " triangles, " << m.positions.size()
      << " vertices, material " << m.material << ", normals " << (m.normals.empty() ? "flat" : "supplied")
      << ", tangents "
      << (m.tangents.empty() ? "none (UV-derivative tangents)" : m.tangents_generated ? "MikkTSpace (generated)" : "supplied")
      << ", uv sets "
      << (m.uv0.empty() ? 0 : 1) + (m.uv1.empty() ? 0 : 1) << (m.colors.empty() ? "" : ", COLOR_0")
      << (m.instanced ? ", instanced" : "") << "\n";
  }
  o << "materials: " << s.materials.size() << "\n";
  for (size_t i = 0; i < s.materials.size(); ++i) {
    const Material& m = s.materials[i];
    o << "  material " << i << " '" << m.name << "': base " << vec_str(m.base_color) << ", metallic " << m.metallic
      << ", roughness " << m.roughness;
    if (m.specular != 1) o << ", specular " << m.specular;
    if (m.emits()) o << ", emissive " << vec_str(m.emissive);
    if (m.double_sided) o << ", double-sided";
    if (m.alpha_mode == AlphaMode::Mask) o << ", alpha MASK (cut out where alpha < " << m.alpha_cutoff << ")";
    if (m.alpha_mode == AlphaMode::Blend) o << ", alpha BLEND (stochastic: rays pass with probability 1 - alpha)";
    if (m.normal_texture.valid()) {
      const Texture& t = s.textures[m.normal_texture.texture];
      o << "\n    normal map '" << t.name << "': " << t.width() << "x" << t.height() << ", " << t.source_channels
        << " channels, " << (t.source_format == PixelFormat::BC5 ? "BC5" : std::to_string(t.source_bits) + "-bit")
        << (t.reconstruct_z ? " (stored as X, Y; Z reconstructed)" : "") << ", "
        << (m.normal_map_y_down ? "DirectX (-Y)" : "OpenGL (+Y up, glTF)") << " convention ("
        << (m.normal_map_convention_source == Material::ConventionSource::Override ? "--normal-map-convention"
            : m.normal_map_convention_source == Material::ConventionSource::File ? "set by the file"
                                                                                    : "format default")
        << "), scale "
        << m.normal_scale << ", uv set " << m.normal_texture.texcoord;
    }
    if (m.height_texture.valid()) {
      const Texture& t = s.textures[m.height_texture.texture];
      const char* mode = m.height_mode == HeightMode::Bump ? "bump" : m.height_mode == HeightMode::Displacement ? "displacement" : "both";
      o << "\n    height map '" << t.name << "': " << t.width() << "x" << t.height() << ", mode " << mode
        << ", bump scale " << m.bump_scale << ", displacement scale " << m.displacement_scale << ", midlevel "
        << m.height_midlevel << ", uv set " << m.height_texture.texcoord;
    }
    // Every extension of the material, and what relief does with it (scene/material_extensions.h).
    for (const MaterialExtensionUse& e : m.extensions_used) o << "\n    " << e.extension << ": " << e.what;
    o << "\n";
  }
  // KHR_materials_variants: the file's variants, the one --variant chose marked.
  if (!s.variants.empty()) {
    o << "variants: " << s.variants.size() << "\n";
    for (size_t i = 0; i < s.variants.size(); ++i)
      o << "  variant " << i << " '" << s.variants[i] << "'" << (int(i) == s.active_variant ? " (active)" : "") << "\n";
  }
  o << "textures: " << s.textures.size() << ", " << texture_memory_bytes(s.textures) << " bytes in memory\n";
  for (size_t i = 0; i < s.textures.size(); ++i) {
    const Texture& t = s.textures[i];
    if (t.levels.empty()) continue;
    const TexelLevel& L = t.levels[0];
    static const char* formats[] = {"8-bit", "16-bit", "float", "BC4", "BC5"};
    o << "  texture " << i << " '" << t.name << "': " << t.width() << "x" << t.height() << ", stored as "
      << formats[int(L.format)] << " x" << L.channels << (t.srgb_source ? " sRGB" : "")
      << (t.reconstruct_z ? " (normal map, Z reconstructed)" : "")
      << (t.green_blue ? " (G, B of metallic-roughness)" : "") << ", " << t.levels.size() << " mip levels, "
      << t.bytes() << " bytes\n";
  }
  o << "lights: " << s.lights.size() << " punctual";
  for (const PunctualLight& l : s.lights)
    o << "\n  " << (l.type == PunctualLight::Type::Point ? "point" : l.type == PunctualLight::Type::Spot ? "spot" : "directional")
      << " '" << l.name << "' intensity " << l.intensity;
  size_t emitters = 0;
  for (const Mesh& m : s.meshes)
    if (s.materials[m.material].emits()) emitters += m.triangle_count();
  o << "\n  emissive triangles: " << emitters << "\n";
  o << "environment: ";
  switch (s.environment.kind) {
    case Environment::Kind::None: o << "none"; break;
    case Environment::Kind::Constant: o << "constant " << vec_str(s.environment.color); break;
    case Environment::Kind::DefaultSky: o << "default sky"; break;
    case Environment::Kind::Map: o << "map " << s.environment.source; break;
  }
  o << "\ncameras: " << s.cameras.size() << "\n";
  for (size_t i = 0; i < s.cameras.size(); ++i) {
    const Camera& c = s.cameras[i];
    o << "  camera " << i << " '" << c.name << "': "
      << (c.type == Camera::Type::Perspective ? "perspective yfov " + std::to_string(c.yfov) : std::string("orthographic"))
      << " at " << vec_str(c.camera_to_world.point(Vec3f(0.f))) << "\n";
  }
  Bounds3f b = s.bounds();
  o << "bounds: " << vec_str(b.lo) << " - " << vec_str(b.hi) << "\n";
  return o.str();
}

}  // namespace relief
