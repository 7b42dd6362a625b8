#include "relief/mesh/mesh_tangents.h"

#include <bit>
#include <unordered_map>

#include "relief/error.h"

namespace relief {

TangentSource parse_tangent_source(const std::string& text) {
  if (text == "file") return TangentSource::File;
  if (text == "mikktspace") return TangentSource::MikkTSpace;
  if (text == "uv-derivative") return TangentSource::UvDerivative;
  throw Error("--tangents: expected file, mikktspace or uv-derivative, got '" + text + "'");
}

namespace {

// Corner index ranges of each face in mesh.indices order: a quad covers two stored triangles.
template <class Fn>
void for_each_face(const Mesh& mesh, Fn&& fn) {
  size_t tri = 0;
  auto corner = [&](size_t t, int c) { return mesh.indices[3 * t + c]; };
  if (mesh.face_sizes.empty()) {
    for (; tri < mesh.triangle_count(); ++tri) fn(3, std::array<uint32_t, 4>{corner(tri, 0), corner(tri, 1), corner(tri, 2), 0});
    return;
  }
  for (uint8_t size : mesh.face_sizes) {
    if (size == 4 && tri + 1 < mesh.triangle_count()) {
      fn(4, std::array<uint32_t, 4>{corner(tri, 0), corner(tri, 1), corner(tri, 2), corner(tri + 1, 2)});
      tri += 2;
    } else {
      fn(3, std::array<uint32_t, 4>{corner(tri, 0), corner(tri, 1), corner(tri, 2), 0});
      tri += 1;
    }
  }
}

}  // namespace

MikkTSpaceInput mikktspace_input(const Mesh& mesh, int uv_set) {
  const std::vector<Vec2f>& uv = uv_set == 1 ? mesh.uv1 : mesh.uv0;
  MikkTSpaceInput in;
  for_each_face(mesh, [&](int size, const std::array<uint32_t, 4>& v) {
    in.face_sizes.push_back(uint8_t(size));
    // Flat normal of the face for meshes without normals (glTF: "MUST calculate flat normals").
    Vec3f face_n = normalize(cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]));
    for (int c = 0; c < size; ++c) {
      in.positions.push_back(mesh.positions[v[c]]);
      in.normals.push_back(mesh.normals.empty() ? face_n : mesh.normals[v[c]]);
      in.texcoords.push_back(uv.empty() ? Vec2f{0, 0} : Vec2f{uv[v[c]].x, 1.f - uv[v[c]].y});
    }
  });
  return in;
}

TangentVertexSplit split_vertices_by_tangent(const std::vector<uint32_t>& corner_vertex,
                                             const std::vector<CornerTangent>& corners) {
  struct Key {
    uint32_t vertex, tx, ty, tz;
    bool negative;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = k.vertex;
      for (uint32_t v : {k.tx, k.ty, k.tz}) h = (h ^ v) * 0x100000001b3ull;
      return size_t(h ^ (k.negative ? 0x9e3779b97f4a7c15ull : 0));
    }
  };
  TangentVertexSplit out;
  std::unordered_map<Key, uint32_t, KeyHash> remap;
  remap.reserve(corner_vertex.size());
  out.corner_output.reserve(corner_vertex.size());
  for (size_t c = 0; c < corner_vertex.size(); ++c) {
    const CornerTangent& ct = corners[c];
    const Key k{corner_vertex[c], std::bit_cast<uint32_t>(ct.tangent.x), std::bit_cast<uint32_t>(ct.tangent.y),
                std::bit_cast<uint32_t>(ct.tangent.z), ct.sign < 0};
    auto [it, inserted] = remap.try_emplace(k, uint32_t(out.source.size()));
    if (inserted) {
      out.source.push_back(corner_vertex[c]);
      out.tangents.push_back({ct.tangent, ct.sign < 0 ? -1.f : 1.f});
    }
    out.corner_output.push_back(it->second);
  }
  return out;
}

bool add_mikktspace_tangents(Mesh& mesh, int uv_set) {
  const std::vector<Vec2f>& uv = uv_set == 1 ? mesh.uv1 : mesh.uv0;
  if (uv.empty() || mesh.indices.empty()) return false;
  const std::vector<CornerTangent> corners = compute_mikktspace(mikktspace_input(mesh, uv_set));

  std::vector<uint32_t> corner_vertex;
  corner_vertex.reserve(corners.size());
  for_each_face(mesh, [&](int size, const std::array<uint32_t, 4>& v) { corner_vertex.insert(corner_vertex.end(), v.begin(), v.begin() + size); });
  TangentVertexSplit split = split_vertices_by_tangent(corner_vertex, corners);
  const std::vector<uint32_t>& source = split.source;
  std::vector<uint32_t> indices;
  indices.reserve(mesh.indices.size());
  size_t corner = 0;
  for_each_face(mesh, [&](int size, const std::array<uint32_t, 4>&) {
    const uint32_t* out = &split.corner_output[corner];
    corner += size_t(size);
    indices.insert(indices.end(), {out[0], out[1], out[2]});
    if (size == 4) indices.insert(indices.end(), {out[0], out[2], out[3]});
  });

  auto gather = [&](auto& array) {
    if (array.empty()) return;
    std::remove_reference_t<decltype(array)> split(source.size());
    for (size_t i = 0; i < source.size(); ++i) split[i] = array[source[i]];
    array = std::move(split);
  };
  gather(mesh.positions);
  gather(mesh.normals);
  gather(mesh.uv0);
  gather(mesh.uv1);
  gather(mesh.colors);
  mesh.tangents = std::move(split.tangents);
  mesh.indices = std::move(indices);
  return true;
}

std::vector<std::string> prepare_tangents(Scene& scene, TangentSource source) {
  std::vector<std::string> notes;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    Mesh& mesh = scene.meshes[i];
    const Material& mat = scene.materials[mesh.material];
    if (!mat.normal_texture.valid()) continue;
    if (source == TangentSource::UvDerivative) {
      mesh.tangents.clear();
      mesh.tangents_generated = false;
      continue;
    }
    if (source == TangentSource::File && !mesh.tangents.empty()) continue;
    const int uv_set = mat.normal_texture.texcoord == 1 ? 1 : 0;
    const std::string what = scene.source + ": mesh " + std::to_string(i) + " '" + mesh.name + "'";
    if (mesh.normals.empty()) notes.push_back(what + " has no normals: MikkTSpace uses flat face normals");
    if (add_mikktspace_tangents(mesh, uv_set)) {
      mesh.tangents_generated = true;
    } else {
      mesh.tangents.clear();
      notes.push_back(what + " has a normal map but no TEXCOORD_" + std::to_string(uv_set) +
                      ": no tangent space, the normal map reads one texel");
    }
  }
  return notes;
}

}  // namespace relief
