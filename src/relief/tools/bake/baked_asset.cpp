#include "relief/tools/bake/baked_asset.h"

#include <fstream>
#include <iterator>

#include "relief/error.h"
#include "relief/tools/gltf_writer.h"

namespace relief::bake {

namespace {

std::vector<float> flatten(const std::vector<Vec3f>& v) {
  std::vector<float> out;
  out.reserve(v.size() * 3);
  for (const Vec3f& x : v) out.insert(out.end(), {x.x, x.y, x.z});
  return out;
}
std::vector<float> flatten(const std::vector<Vec4f>& v) {
  std::vector<float> out;
  out.reserve(v.size() * 4);
  for (const Vec4f& x : v) out.insert(out.end(), {x.x, x.y, x.z, x.w});
  return out;
}
std::vector<float> flatten(const std::vector<Vec2f>& v) {
  std::vector<float> out;
  out.reserve(v.size() * 2);
  for (const Vec2f& x : v) out.insert(out.end(), {x.x, x.y});
  return out;
}

// An image embedded through a buffer view (glTF 2.0 §3.8.2), and a texture of it with a
// repeating, trilinear sampler (sampler 0).
int embed_png(tinygltf::Model& m, const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw file_error(file, "cannot read the baked map back for the asset");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  tinygltf::Buffer& buf = m.buffers[0];
  while (buf.data.size() % 4) buf.data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.data.size();
  view.byteLength = bytes.size();
  buf.data.insert(buf.data.end(), bytes.begin(), bytes.end());
  m.bufferViews.push_back(view);
  tinygltf::Image image;
  image.bufferView = int(m.bufferViews.size()) - 1;
  image.mimeType = "image/png";
  m.images.push_back(image);
  tinygltf::Texture tex;
  tex.source = int(m.images.size()) - 1;
  tex.sampler = 0;
  m.textures.push_back(tex);
  return int(m.textures.size()) - 1;
}

}  // namespace

void write_baked_asset(const Scene& low, const BakedAssetMaps& maps, AssetDetail detail, const std::string& path) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "relief bake";
  m.buffers.emplace_back();
  tinygltf::Sampler sampler;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  m.samplers.push_back(sampler);

  int normal_texture = -1, height_texture = -1;
  if (detail == AssetDetail::NormalMap) {
    if (maps.normal_png.empty()) throw file_error(path, "--asset-detail normal needs the normal map (--maps normal)");
    normal_texture = embed_png(m, maps.normal_png);
  } else {
    if (maps.height_png.empty()) throw file_error(path, "--asset-detail displacement needs the height map (--maps height)");
    height_texture = embed_png(m, maps.height_png);
    m.extensionsUsed.push_back("RELIEF_materials_height");
  }

  for (const Material& lm : low.materials) {
    tinygltf::Material g;
    g.name = lm.name;
    g.pbrMetallicRoughness.baseColorFactor = {lm.base_color.x, lm.base_color.y, lm.base_color.z, lm.alpha};
    g.pbrMetallicRoughness.metallicFactor = lm.metallic;
    g.pbrMetallicRoughness.roughnessFactor = lm.roughness;
    g.emissiveFactor = {lm.emissive.x, lm.emissive.y, lm.emissive.z};
    g.doubleSided = lm.double_sided;
    if (normal_texture >= 0) {
      g.normalTexture.index = normal_texture;
      g.normalTexture.texCoord = maps.uv_set;
    }
    if (height_texture >= 0) {
      tinygltf::Value::Object info{{"index", tinygltf::Value(height_texture)}, {"texCoord", tinygltf::Value(maps.uv_set)}};
      tinygltf::Value::Object ext{{"heightTexture", tinygltf::Value(info)},
                                  {"scale", tinygltf::Value(double(maps.height.scale))},
                                  {"midlevel", tinygltf::Value(double(maps.height.midlevel))},
                                  {"mode", tinygltf::Value(std::string("displacement"))}};
      g.extensions["RELIEF_materials_height"] = tinygltf::Value(ext);
    }
    m.materials.push_back(g);
  }

  tinygltf::Scene scene;
  for (size_t i = 0; i < low.meshes.size(); ++i) {
    const Mesh& lm = low.meshes[i];
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = lm.material;
    prim.attributes["POSITION"] = append_accessor(m, flatten(lm.positions), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                  TINYGLTF_TYPE_VEC3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!lm.normals.empty())
      prim.attributes["NORMAL"] = append_accessor(m, flatten(lm.normals), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                  TINYGLTF_TYPE_VEC3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!lm.tangents.empty())
      prim.attributes["TANGENT"] = append_accessor(m, flatten(lm.tangents), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                   TINYGLTF_TYPE_VEC4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!lm.uv0.empty())
      prim.attributes["TEXCOORD_0"] = append_accessor(m, flatten(lm.uv0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                      TINYGLTF_TYPE_VEC2, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!lm.uv1.empty())
      prim.attributes["TEXCOORD_1"] = append_accessor(m, flatten(lm.uv1), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                      TINYGLTF_TYPE_VEC2, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices = append_accessor(m, lm.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, false,
                                   TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Mesh mesh;
    mesh.name = lm.name;
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node node;  // world space already: no transform
    node.mesh = int(i);
    node.name = lm.name;
    m.nodes.push_back(node);
    scene.nodes.push_back(int(i));
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  write_glb(m, path);
}

}  // namespace relief::bake
