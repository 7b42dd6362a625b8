#include "relief/tools/tangent_tool.h"

#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "relief/error.h"
#include "relief/image/file_io.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/mesh/mikktspace.h"
#include "relief/scene/gltf_model.h"
#include "relief/scene/input_limits.h"
#include "relief/tools/gltf_writer.h"

namespace relief {

namespace {

namespace fs = std::filesystem;

bool has_suffix(const std::string& path, const std::string& extension) { return lower_extension(path) == extension; }

Vec3f face_normal(const Vec3f* p, int n) {
  // Quads: the cross product of the diagonals (exact for planar quads, a fair average otherwise).
  Vec3f c = n == 4 ? cross(p[2] - p[0], p[3] - p[1]) : cross(p[1] - p[0], p[2] - p[0]);
  Vec3f u = normalize(c);
  return is_black(u) ? Vec3f(0, 0, 1) : u;
}

// The faces of one glTF primitive (or of a whole OBJ file), with what the file says per corner.
struct ToolPrimitive {
  int mesh = -1, primitive = -1;            // glTF only
  std::vector<uint32_t> corner_vertex;      // glTF: vertex index of each corner
  MikkTSpaceInput faces;
  std::vector<Vec4f> file_tangents;         // per corner, empty when the file has none
};

// --- OBJ: faces in file order, values exactly as stored (the reference vectors' convention) ---
ToolPrimitive read_obj_faces(const std::string& path, const LoadOptions& options, std::ostream& notes) {
  std::vector<unsigned char> bytes = scene_detail::read_file_capped(path, options.max_buffer_bytes, path);
  std::string text(bytes.begin(), bytes.end());
  std::istringstream stream(text);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // No material reader: materials do not matter for tangents.
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream, nullptr, false, false))
    throw file_error(path, "cannot parse OBJ: " + err);
  ToolPrimitive out;
  size_t face_index = 0, computed_normals = 0;
  for (const tinyobj::shape_t& shape : shapes) {
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++face_index) {
      const int n = shape.mesh.num_face_vertices[f];
      if (n < 3 || n > 4)
        throw file_error(path, "face " + std::to_string(face_index) + " has " + std::to_string(n) +
                                   " corners; MikkTSpace takes triangles and quads");
      Vec3f p[4], nrm[4];
      Vec2f uv[4];
      bool missing_normal = false;
      for (int c = 0; c < n; ++c) {
        const tinyobj::index_t idx = shape.mesh.indices[offset + c];
        auto bad = [&](const char* what) {
          return file_error(path, "face " + std::to_string(face_index) + " corner " + std::to_string(c) + ": " + what);
        };
        if (idx.vertex_index < 0 || size_t(3 * idx.vertex_index + 2) >= attrib.vertices.size()) throw bad("position index out of range");
        if (idx.texcoord_index < 0) throw bad("no texture coordinate (MikkTSpace needs UVs)");
        if (size_t(2 * idx.texcoord_index + 1) >= attrib.texcoords.size()) throw bad("texture coordinate index out of range");
        p[c] = {attrib.vertices[3 * idx.vertex_index], attrib.vertices[3 * idx.vertex_index + 1], attrib.vertices[3 * idx.vertex_index + 2]};
        uv[c] = {attrib.texcoords[2 * idx.texcoord_index], attrib.texcoords[2 * idx.texcoord_index + 1]};
        if (idx.normal_index < 0) {
          missing_normal = true;
        } else {
          if (size_t(3 * idx.normal_index + 2) >= attrib.normals.size()) throw bad("normal index out of range");
          nrm[c] = {attrib.normals[3 * idx.normal_index], attrib.normals[3 * idx.normal_index + 1], attrib.normals[3 * idx.normal_index + 2]};
        }
        if (!is_finite(p[c]) || !std::isfinite(uv[c].x) || !std::isfinite(uv[c].y) || (!missing_normal && !is_finite(nrm[c])))
          throw bad("value is not a finite number");
      }
      if (missing_normal) {
        ++computed_normals;
        Vec3f fn = face_normal(p, n);
        for (int c = 0; c < n; ++c) nrm[c] = fn;
      }
      out.faces.face_sizes.push_back(uint8_t(n));
      for (int c = 0; c < n; ++c) {
        out.faces.positions.push_back(p[c]);
        out.faces.normals.push_back(nrm[c]);
        out.faces.texcoords.push_back(uv[c]);
      }
      offset += size_t(n);
    }
  }
  if (computed_normals)
    notes << path << ": " << computed_normals << " faces have no normals: computed flat face normals for them\n";
  if (out.faces.face_sizes.empty()) throw file_error(path, "no faces");
  return out;
}

// --- glTF: triangles primitive by primitive, v flipped to v up ---
std::vector<ToolPrimitive> read_gltf_faces(const scene_detail::GltfFile& file, const std::string& path, std::ostream& notes) {
  const tinygltf::Model& model = file.model();
  std::vector<ToolPrimitive> prims;
  for (size_t mi = 0; mi < model.meshes.size(); ++mi)
    for (size_t pi = 0; pi < model.meshes[mi].primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = model.meshes[mi].primitives[pi];
      const std::string where = "mesh " + std::to_string(mi) + " primitive " + std::to_string(pi);
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
        notes << path << ": " << where << " is not a triangle list: skipped\n";
        continue;
      }
      auto attr = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
      };
      int uv_set = 0;
      if (prim.material >= 0 && size_t(prim.material) < model.materials.size())
        uv_set = std::clamp(model.materials[prim.material].normalTexture.texCoord, 0, 1);
      const std::string uv_name = "TEXCOORD_" + std::to_string(uv_set);
      if (attr("POSITION") < 0) throw file_error(path, where + " has no POSITION");
      if (attr(uv_name.c_str()) < 0) {
        notes << path << ": " << where << " has no " << uv_name << ": no tangent space, skipped\n";
        continue;
      }
      std::vector<float> pos = file.floats(attr("POSITION"), where + " POSITION");
      std::vector<float> uv = file.floats(attr(uv_name.c_str()), where + " " + uv_name);
      std::vector<float> nrm, tan;
      const bool has_normals = attr("NORMAL") >= 0;
      if (has_normals) nrm = file.floats(attr("NORMAL"), where + " NORMAL");
      else notes << path << ": " << where << " has no NORMAL: computed flat face normals (and ignored any TANGENT)\n";
      if (has_normals && attr("TANGENT") >= 0) tan = file.floats(attr("TANGENT"), where + " TANGENT");
      const size_t vertex_count = pos.size() / 3;
      if (uv.size() / 2 != vertex_count || (has_normals && nrm.size() / 3 != vertex_count) || (!tan.empty() && tan.size() / 4 != vertex_count))
        throw file_error(path, where + ": attribute accessors differ in count");
      std::vector<uint32_t> indices;
      if (prim.indices >= 0) {
        for (uint32_t v : file.indices(prim.indices, where + " indices")) {
          if (v >= vertex_count) throw file_error(path, where + ": index " + std::to_string(v) + " out of range");
          indices.push_back(v);
        }
      } else {
        for (uint32_t i = 0; i < vertex_count; ++i) indices.push_back(i);
      }
      ToolPrimitive tp;
      tp.mesh = int(mi);
      tp.primitive = int(pi);
      auto P = [&](uint32_t v) { return Vec3f(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]); };
      for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const uint32_t v[3] = {indices[t], indices[t + 1], indices[t + 2]};
        const Vec3f p[3] = {P(v[0]), P(v[1]), P(v[2])};
        const Vec3f fn = face_normal(p, 3);
        tp.faces.face_sizes.push_back(3);
        for (int c = 0; c < 3; ++c) {
          tp.corner_vertex.push_back(v[c]);
          tp.faces.positions.push_back(p[c]);
          tp.faces.normals.push_back(has_normals ? Vec3f(nrm[3 * v[c]], nrm[3 * v[c] + 1], nrm[3 * v[c] + 2]) : fn);
          tp.faces.texcoords.push_back({uv[2 * v[c]], 1.f - uv[2 * v[c] + 1]});
          if (!tan.empty()) tp.file_tangents.push_back({tan[4 * v[c]], tan[4 * v[c] + 1], tan[4 * v[c] + 2], tan[4 * v[c] + 3]});
        }
      }
      prims.push_back(std::move(tp));
    }
  if (prims.empty()) throw file_error(path, "no triangle primitive with texture coordinates");
  return prims;
}

FileTangents flatten(const std::vector<ToolPrimitive>& prims, const std::vector<std::vector<CornerTangent>>& result) {
  FileTangents out;
  uint32_t face = 0;
  for (size_t p = 0; p < prims.size(); ++p) {
    size_t corner = 0;
    for (uint8_t size : prims[p].faces.face_sizes) {
      for (int c = 0; c < size; ++c, ++corner) {
        const CornerTangent& t = result[p][corner];
        out.face.push_back(face);
        out.corner.push_back(uint32_t(c));
        out.mesh.push_back(prims[p].mesh);
        out.primitive.push_back(prims[p].primitive);
        out.tangents.push_back({t.tangent.x, t.tangent.y, t.tangent.z, t.sign < 0 ? -1.f : 1.f});
      }
      ++face;
    }
  }
  return out;
}

void dump(const FileTangents& t, std::ostream& out) {
  char line[160];
  for (size_t i = 0; i < t.face.size(); ++i) {
    const Vec4f& v = t.tangents[i];
    std::snprintf(line, sizeof line, "%u %u %.9g %.9g %.9g %d\n", t.face[i], t.corner[i], v.x, v.y, v.z, int(v.w));
    out << line;
  }
}

// The file's TANGENT against MikkTSpace, corner by corner; `corners` 0 when no primitive has one.
TangentCheck compare_tangents(const std::vector<ToolPrimitive>& prims, const std::vector<std::vector<CornerTangent>>& result) {
  TangentCheck c;
  std::vector<double> angles;
  for (size_t p = 0; p < prims.size(); ++p) {
    if (prims[p].file_tangents.empty()) {
      c.without += prims[p].faces.positions.size();
      continue;
    }
    for (size_t k = 0; k < result[p].size(); ++k) {
      const Vec4f f = prims[p].file_tangents[k];
      const Vec3f a = normalize(f.xyz()), b = normalize(result[p][k].tangent);
      if (is_black(a) || is_black(b)) {
        ++c.degenerate;
        continue;
      }
      // atan2(|a×b|, a·b): accurate for nearly equal vectors, where acos(a·b) has a float floor of ~0.02°.
      angles.push_back(std::atan2(double(length(cross(a, b))), double(dot(a, b))) * 180.0 / kPi);
      if ((f.w < 0) != (result[p][k].sign < 0)) ++c.sign_disagreements;
    }
  }
  c.corners = angles.size();
  if (angles.empty()) return c;
  std::sort(angles.begin(), angles.end());
  auto pct = [&](double q) { return angles[std::min(angles.size() - 1, size_t(q * (angles.size() - 1) + 0.5))]; };
  c.median_deg = pct(0.5);
  c.p90_deg = pct(0.9);
  c.p99_deg = pct(0.99);
  c.max_deg = angles.back();
  for (double a : angles) c.over_1_deg += a > 1, c.over_5_deg += a > 5;
  return c;
}

void check(const std::string& path, const TangentCheck& c, std::ostream& out) {
  if (c.corners == 0) throw file_error(path, "has no TANGENT to check (use --dump or -o to generate them)");
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s: %zu corners compared with MikkTSpace (%zu without a file tangent, %zu degenerate)\n"
                "  sign disagreements: %zu\n"
                "  angle between tangents (deg): median %.4f, 90%% %.4f, 99%% %.4f, max %.4f\n"
                "  corners over 1 deg: %zu, over 5 deg: %zu\n",
                path.c_str(), c.corners, c.without, c.degenerate, c.sign_disagreements, c.median_deg, c.p90_deg,
                c.p99_deg, c.max_deg, c.over_1_deg, c.over_5_deg);
  out << buf;
}

// --- Writing: every primitive without TANGENT gets one; vertices are split where corners differ ---

// Moves every buffer's bytes into buffer 0 and every file image into a buffer view, so the model
// can be written as one self-contained GLB.
void make_self_contained(tinygltf::Model& m, const scene_detail::GltfFile& file, const std::string& path,
                         const LoadOptions& options) {
  if (m.buffers.empty()) m.buffers.emplace_back();
  std::vector<size_t> base(m.buffers.size(), 0);
  for (size_t b = 1; b < m.buffers.size(); ++b) {
    while (m.buffers[0].data.size() % 4) m.buffers[0].data.push_back(0);
    base[b] = m.buffers[0].data.size();
    m.buffers[0].data.insert(m.buffers[0].data.end(), m.buffers[b].data.begin(), m.buffers[b].data.end());
  }
  for (tinygltf::BufferView& v : m.bufferViews) {
    v.byteOffset += base[size_t(v.buffer)];
    v.buffer = 0;
  }
  m.buffers.resize(1);
  m.buffers[0].uri.clear();
  const fs::path folder = fs::path(path).parent_path();
  for (size_t i = 0; i < m.images.size(); ++i) {
    tinygltf::Image& img = m.images[i];
    if (img.bufferView >= 0) continue;
    std::vector<unsigned char> bytes;
    std::string mime;
    if (img.uri.empty()) {
      // A data: URI image: tinygltf decoded it and kept no uri; GltfFile kept its bytes.
      const std::vector<unsigned char>* data = file.data_uri_image_bytes(int(i));
      if (!data) throw file_error(path, "image " + std::to_string(i) + " has no data");
      bytes = *data;
      mime = img.mimeType.empty() ? "image/png" : img.mimeType;
    } else {
      const fs::path file = folder / img.uri;
      if (!options.allow_external_paths && !scene_detail::path_inside(scene_detail::asset_folder(path), file))
        throw file_error(path, "image " + std::to_string(i) + " uri '" + img.uri + "'" + scene_detail::outside_folder_text());
      bytes = scene_detail::read_file_capped(file.string(), options.max_buffer_bytes, path);
      mime = has_suffix(img.uri, ".jpg") || has_suffix(img.uri, ".jpeg") ? "image/jpeg" : "image/png";
    }
    while (m.buffers[0].data.size() % 4) m.buffers[0].data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = m.buffers[0].data.size();
    view.byteLength = bytes.size();
    m.buffers[0].data.insert(m.buffers[0].data.end(), bytes.begin(), bytes.end());
    m.bufferViews.push_back(view);
    img.bufferView = int(m.bufferViews.size()) - 1;
    img.mimeType = mime;
    img.uri.clear();
  }
}

void write_with_tangents(const scene_detail::GltfFile& file, const std::string& in, const std::vector<ToolPrimitive>& prims,
                         const std::vector<std::vector<CornerTangent>>& result, const TangentToolOptions& options,
                         std::ostream& notes) {
  tinygltf::Model m = file.model();
  make_self_contained(m, file, in, options.load);
  size_t written = 0;
  for (size_t p = 0; p < prims.size(); ++p) {
    const ToolPrimitive& tp = prims[p];
    tinygltf::Primitive& prim = m.meshes[size_t(tp.mesh)].primitives[size_t(tp.primitive)];
    if (prim.attributes.count("TANGENT") && prim.attributes.count("NORMAL")) continue;  // the file has them
    const TangentVertexSplit split = split_vertices_by_tangent(tp.corner_vertex, result[p]);
    const std::vector<uint32_t>& source = split.source;
    const std::vector<uint32_t>& indices = split.corner_output;
    std::vector<float> tangents;
    tangents.reserve(split.tangents.size() * 4);
    for (const Vec4f& t : split.tangents) {
      // A zero tangent (the reference's result for degenerate corners) is not a valid TANGENT.
      const Vec3f xyz = is_black(t.xyz()) ? Vec3f(1, 0, 0) : t.xyz();
      tangents.insert(tangents.end(), {xyz.x, xyz.y, xyz.z, t.w});
    }
    // A per-vertex accessor rewritten for the split vertices: output vertex i takes source[i]'s value.
    auto split_accessor = [&](int accessor, const std::string& name) {
      const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
      // Values come from the file as loaded (accessor indices are unchanged in the copy).
      std::vector<float> values = file.values(accessor, name);
      const size_t comps = size_t(tinygltf::GetNumComponentsInType(a.type));
      std::vector<float> split;
      split.reserve(source.size() * comps);
      for (uint32_t v : source) split.insert(split.end(), values.begin() + long(v * comps), values.begin() + long((v + 1) * comps));
      return append_accessor(m, split, a.componentType, a.type, a.normalized, TINYGLTF_TARGET_ARRAY_BUFFER);
    };
    std::map<std::string, int> attributes;
    for (const auto& [name, accessor] : prim.attributes)
      if (name != "TANGENT") attributes[name] = split_accessor(accessor, name);
    // Morph targets (glTF 2.0 §3.7.2.2) are per-vertex deltas: each is split with the same vertex map
    // so it stays aligned with the rewritten vertices. A target without TANGENT deltas is valid and
    // leaves the new tangents as they are; TANGENT deltas would displace tangents that this tool
    // replaces, so such a file is refused rather than written with deltas that mean nothing.
    const std::string where = "mesh " + std::to_string(tp.mesh) + " primitive " + std::to_string(tp.primitive);
    std::vector<std::map<std::string, int>> targets;
    for (size_t t = 0; t < prim.targets.size(); ++t) {
      std::map<std::string, int> split_target;
      for (const auto& [name, accessor] : prim.targets[t]) {
        if (name == "TANGENT")
          throw file_error(in, where + ": morph target " + std::to_string(t) +
                                   " has TANGENT deltas for tangents this tool would replace: not written");
        split_target[name] = split_accessor(accessor, where + " morph target " + std::to_string(t) + " " + name);
      }
      targets.push_back(std::move(split_target));
    }
    if (!prim.attributes.count("NORMAL")) {
      // The tangents were made with flat face normals: store those normals too, or TANGENT is ignored.
      std::vector<float> normals;
      std::vector<bool> done(source.size(), false);
      normals.assign(source.size() * 3, 0.f);
      for (size_t c = 0; c < indices.size(); ++c)
        if (!done[indices[c]]) {
          done[indices[c]] = true;
          for (int k = 0; k < 3; ++k) normals[3 * indices[c] + k] = tp.faces.normals[c][k];
        }
      attributes["NORMAL"] = append_accessor(m, normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, false,
                                             TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    attributes["TANGENT"] = append_accessor(m, tangents, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, false,
                                            TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices = append_accessor(m, indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, false,
                                   TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.attributes = attributes;
    prim.targets = targets;
    ++written;
  }
  write_glb(m, options.output);
  notes << options.output << ": wrote TANGENT for " << written << " primitive(s)\n";
}

}  // namespace

namespace {

// The faces of `path` (OBJ or glTF; `file` keeps the glTF for writing) and their MikkTSpace tangents.
std::vector<ToolPrimitive> read_primitives(const std::string& path, const LoadOptions& load, std::ostream& notes,
                                           std::unique_ptr<scene_detail::GltfFile>& file) {
  if (has_suffix(path, ".obj")) return {read_obj_faces(path, load, notes)};
  if (!has_suffix(path, ".gltf") && !has_suffix(path, ".glb"))
    throw file_error(path, "unknown scene format (expected .gltf, .glb or .obj)");
  file = std::make_unique<scene_detail::GltfFile>(path, load);
  return read_gltf_faces(*file, path, notes);
}

std::vector<std::vector<CornerTangent>> compute(const std::vector<ToolPrimitive>& prims) {
  std::vector<std::vector<CornerTangent>> result;
  for (const ToolPrimitive& p : prims) result.push_back(compute_mikktspace(p.faces));
  return result;
}

}  // namespace

FileTangents compute_file_tangents(const std::string& path, const LoadOptions& load, std::ostream& notes) {
  std::unique_ptr<scene_detail::GltfFile> file;
  const std::vector<ToolPrimitive> prims = read_primitives(path, load, notes, file);
  return flatten(prims, compute(prims));
}

TangentCheck check_file_tangents(const std::string& path, const LoadOptions& load, std::ostream& notes) {
  std::unique_ptr<scene_detail::GltfFile> file;
  const std::vector<ToolPrimitive> prims = read_primitives(path, load, notes, file);
  return compare_tangents(prims, compute(prims));
}

void run_tangent_tool(const TangentToolOptions& options, std::ostream& out, std::ostream& notes) {
  const std::string& path = options.input;
  const bool obj = has_suffix(path, ".obj");
  if (!obj && !has_suffix(path, ".gltf") && !has_suffix(path, ".glb"))
    throw file_error(path, "unknown scene format (expected .gltf, .glb or .obj)");
  if (!options.dump && !options.check && options.output.empty())
    throw Error("relief tangents: say what to do: --dump, --check or -o OUT.glb");
  if (!options.output.empty() && (obj || !has_suffix(options.output, ".glb")))
    throw file_error(options.output, "-o writes a .glb, from a .gltf or .glb input");

  std::unique_ptr<scene_detail::GltfFile> file;
  const std::vector<ToolPrimitive> prims = read_primitives(path, options.load, notes, file);
  const std::vector<std::vector<CornerTangent>> result = compute(prims);
  if (options.dump) dump(flatten(prims, result), out);
  if (options.check) check(path, compare_tangents(prims, result), out);
  if (!options.output.empty()) write_with_tangents(*file, path, prims, result, options, notes);
}

}  // namespace relief
