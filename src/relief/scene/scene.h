// Scene: relief's own plain data, what every loader produces and the renderer consumes.
// The node hierarchy is flattened at load time: a mesh placed once is stored in world space; a
// mesh placed several times (glTF nodes sharing a mesh, EXT_mesh_gpu_instancing) may instead be
// stored once in object space (Mesh::instanced) with one MeshInstance per placement, so the
// per-sample code never sees a file format or a scene graph, only a flat list of placements.
#pragma once

#include <string>
#include <vector>

#include "relief/math/transform.h"
#include "relief/math/vec.h"
#include "relief/scene/material_extensions.h"
#include "relief/texture/texture.h"

namespace relief {

// A triangle mesh in world space. Per-vertex arrays are either empty or have positions.size() entries.
struct Mesh {
  std::string name;
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;    // unit; empty = flat shading from the geometric normal
  std::vector<Vec4f> tangents;   // xyz unit, w = bitangent sign ±1 (glTF TANGENT); empty = derive from UVs
  bool tangents_generated = false;  // tangents came from MikkTSpace, not from the file
  std::vector<Vec2f> uv0, uv1;   // TEXCOORD_0 / TEXCOORD_1
  std::vector<Vec4f> colors;     // COLOR_0 as linear RGBA (RGB files get alpha 1); empty = white
  std::vector<uint32_t> indices; // 3 per triangle, counter-clockwise = front (after any mirroring fix)
  // Face sizes as the file gave them (OBJ quads stay quads for tangent generation): a face of 4
  // corners (a,b,c,d) is stored in `indices` as the two triangles (a,b,c), (a,c,d). Empty = all triangles.
  std::vector<uint8_t> face_sizes;
  int material = 0;              // index into Scene::materials
  // Object space, drawn only where Scene::instances places it (never directly). Every attribute
  // and the winding are as the file gave them: a mirroring instance's winding and tangent sign
  // are fixed at the hit (render/surface_hit.*), exactly as the flattened copy would have them.
  bool instanced = false;
  size_t triangle_count() const { return indices.size() / 3; }
  Vec3f vertex(uint32_t triangle, int corner) const { return positions[indices[3 * triangle + corner]]; }
  // Unit geometric normal of a triangle as wound: cross(p1 - p0, p2 - p0), counter-clockwise = front.
  Vec3f geometric_normal(uint32_t triangle) const {
    const Vec3f p0 = vertex(triangle, 0);
    return normalize(cross(vertex(triangle, 1) - p0, vertex(triangle, 2) - p0));
  }
};

// How a material's height texture adds detail (RELIEF_materials_height "mode", MTL bump/disp):
// Bump perturbs the shading normal only (shading/bump_map.*); Displacement moves the geometry
// (render/displacement.*); Both displaces and keeps the detail finer than the tessellation as bump.
enum class HeightMode { Bump, Displacement, Both };

// A height map that moves a material's meshes at ray time (--displacement-method direct,
// displacement/direct_displacement.h), set by the displacement step on the copy of the material it
// gives those meshes; the copy's own height_texture is then only the bump that mode Both keeps, as
// for a tessellated mesh. texture.valid() false: the mesh is not displaced at ray time.
struct DirectDisplacement {
  TextureRef texture;
  float scale = 0, midlevel = 0.5f;
  bool displaced_normals = true;  // mode Displacement: shading normal of the displaced surface
  bool valid() const { return texture.valid(); }
};

// glTF pbrMetallicRoughness plus the extensions relief supports. Factors multiply textures.
struct Material {
  std::string name;
  Vec3f base_color{1, 1, 1};
  float alpha = 1;
  TextureRef base_color_texture;          // sRGB
  float metallic = 1;                     // glTF defaults: metallic 1, roughness 1
  float roughness = 1;
  TextureRef metallic_roughness_texture;  // linear: G = roughness, B = metallic
  TextureRef normal_texture;              // linear, tangent space, OpenGL convention (+Y up)
  float normal_scale = 1;
  bool normal_map_y_down = false;         // DirectX convention (green channel points -V)
  // Height map (channel 0, linear, values usually in [0,1]): the surface moves along the normal by
  // (h - height_midlevel) · scale world units, scale = bump_scale for the bump, displacement_scale
  // for displacement and for the bump that mode Both keeps on the displaced surface.
  TextureRef height_texture;
  float bump_scale = 1;
  float displacement_scale = 1;
  float height_midlevel = 0.5f;
  HeightMode height_mode = HeightMode::Bump;
  // Where the convention came from (for `relief info`): the format's default (glTF: OpenGL),
  // the file (MTL `-convention`), or --normal-map-convention.
  enum class ConventionSource : uint8_t { Default, File, Override } normal_map_convention_source = ConventionSource::Default;
  Vec3f emissive{0, 0, 0};                // already multiplied by KHR_materials_emissive_strength
  TextureRef emissive_texture;            // sRGB
  float specular = 1;                     // KHR_materials_specular specularFactor
  Vec3f specular_color{1, 1, 1};          // KHR_materials_specular specularColorFactor
  bool double_sided = false;
  // glTF 2.0 §3.9.4 alpha coverage (alpha above is baseColorFactor.a).
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;
  // KHR_materials_* (material_extensions.h); each absent by default.
  float ior = 1.5f;                        // KHR_materials_ior
  TextureRef specular_texture;             // KHR_materials_specular specularTexture (A)
  TextureRef specular_color_texture;       // specularColorTexture (RGB, sRGB)
  ClearcoatMaterial clearcoat;
  SheenMaterial sheen;
  TransmissionMaterial transmission;
  VolumeMaterial volume;
  AnisotropyMaterial anisotropy;
  IridescenceMaterial iridescence;
  DiffuseTransmissionMaterial diffuse_transmission;
  std::vector<MaterialExtensionUse> extensions_used;  // for `relief info`, in the file's order
  DirectDisplacement direct_displacement;
  bool emits() const { return max_component(emissive) > 0; }
  // Any KHR_materials_* layer beyond metallic-roughness (the shading point then fills BsdfLayers).
  bool has_layers() const {
    return clearcoat.present() || sheen.present() || transmission.present() || diffuse_transmission.present() ||
           anisotropy.present() || iridescence.present();
  }
};

// KHR_lights_punctual. Position/direction in world space; direction is where the light travels.
struct PunctualLight {
  enum class Type { Point, Spot, Directional } type = Type::Point;
  std::string name;
  Vec3f position{0, 0, 0};
  Vec3f direction{0, 0, -1};
  Vec3f color{1, 1, 1};
  float intensity = 1;        // candela (point/spot) or lux (directional), as the extension defines
  float range = 0;            // 0 = infinite
  float inner_cone = 0;       // radians
  float outer_cone = kPi / 4; // radians
};

struct Camera {
  enum class Type { Perspective, Orthographic } type = Type::Perspective;
  std::string name;
  Mat4 camera_to_world;  // camera looks down its -Z, +Y up (glTF 2.0 §3.10 "Cameras")
  float yfov = 0.8f;     // radians, perspective
  float aspect = 0;      // 0 = use the image's
  float xmag = 1, ymag = 1;  // orthographic half extents
};

// The environment seen by rays that leave the scene. An equirectangular map in linear radiance:
// direction (x, y, z) with +Y up maps to u = 0.5 + atan2(x, -z) / 2π, v = acos(y) / π.
struct Environment {
  enum class Kind { None, Constant, DefaultSky, Map } kind = Kind::None;
  Vec3f color{0, 0, 0};  // Constant
  Image map;             // Map (also filled for DefaultSky by the renderer), 3 channels
  std::string source;    // file name or description for `relief info`
};

// One placement of an instanced (object-space) mesh.
struct MeshInstance {
  uint32_t mesh = 0;       // index into Scene::meshes; that mesh has instanced = true
  Mat4 object_to_world;
  Mat4 world_to_object;    // object_to_world.inverse()
  bool mirrored = false;   // object_to_world.determinant3() < 0
};

struct Scene {
  std::string source;  // the file it came from, or "built-in demo"
  std::vector<Mesh> meshes;
  std::vector<MeshInstance> instances;  // placements of the meshes with instanced = true
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<PunctualLight> lights;
  std::vector<Camera> cameras;
  Environment environment;
  // KHR_materials_variants: the file's variant names (`relief info`), and the one chosen with
  // --variant (-1 = the default materials), which the loader has already applied to the meshes.
  std::vector<std::string> variants;
  int active_variant = -1;

  Bounds3f bounds() const;
  bool has_emitters() const;
};

}  // namespace relief
