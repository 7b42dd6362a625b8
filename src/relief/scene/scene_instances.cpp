#include "relief/scene/scene_instances.h"

#include <utility>

namespace relief {

size_t transform_mesh_to_world(Mesh& m, const Mat4& world) {
  const bool mirrored = world.determinant3() < 0;
  size_t bad = SIZE_MAX;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    m.positions[i] = world.point(m.positions[i]);
    if (bad == SIZE_MAX && !is_finite(m.positions[i])) bad = i;
  }
  for (Vec3f& n : m.normals) n = normalize(world.normal(n));
  // A mirroring transform reverses the handedness of the tangent frame: flip the bitangent sign.
  for (Vec4f& t : m.tangents) t = Vec4f(normalize(world.vector(t.xyz())), mirrored ? -t.w : t.w);
  // §3.7.4: "When a mesh primitive uses any triangle-based topology, the determinant of the node's
  // global transform defines the winding order of that primitive. If the determinant is a
  // positive value, the winding order triangle faces is counterclockwise; in the opposite case,
  // the winding order is clockwise." relief keeps counter-clockwise = front, so swap two corners.
  if (mirrored)
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
  m.instanced = false;
  return bad;
}

MeshInstance make_instance(uint32_t mesh, const Mat4& object_to_world) {
  MeshInstance inst;
  inst.mesh = mesh;
  inst.object_to_world = object_to_world;
  inst.world_to_object = object_to_world.inverse();
  inst.mirrored = object_to_world.determinant3() < 0;
  return inst;
}

void flatten_instances(Scene& scene, const std::function<bool(const Mesh&)>& which) {
  std::vector<char> selected(scene.meshes.size(), 0);
  bool any = false;
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    if (scene.meshes[i].instanced && (!which || which(scene.meshes[i]))) selected[i] = 1, any = true;
  if (!any) return;
  std::vector<char> placed(scene.meshes.size(), 0);
  std::vector<MeshInstance> kept;
  // The object-space originals, copied before their slot is overwritten by the first placement.
  std::vector<Mesh> originals(scene.meshes.size());
  for (size_t i = 0; i < scene.meshes.size(); ++i)
    if (selected[i]) originals[i] = scene.meshes[i];
  for (const MeshInstance& inst : scene.instances) {
    if (!selected[inst.mesh]) {
      kept.push_back(inst);
      continue;
    }
    Mesh copy = originals[inst.mesh];
    transform_mesh_to_world(copy, inst.object_to_world);
    if (!placed[inst.mesh]) {
      placed[inst.mesh] = 1;
      scene.meshes[inst.mesh] = std::move(copy);
    } else {
      scene.meshes.push_back(std::move(copy));
    }
  }
  // A selected mesh without any instance draws nothing: leave it empty rather than in object space.
  for (size_t i = 0; i < selected.size(); ++i)
    if (selected[i] && !placed[i]) {
      scene.meshes[i].indices.clear();
      scene.meshes[i].instanced = false;
    }
  scene.instances = std::move(kept);
}

void reserve_vertex_padding(Mesh& m) {
  if (m.positions.capacity() > m.positions.size()) return;
  m.positions.reserve(m.positions.size() + 1);
  m.positions.push_back({0, 0, 0});
  m.positions.pop_back();
}

void reserve_vertex_padding(Scene& scene) {
  for (Mesh& m : scene.meshes) reserve_vertex_padding(m);
}

uint64_t unique_triangle_count(const Scene& scene) {
  uint64_t n = 0;
  for (const Mesh& m : scene.meshes) n += m.triangle_count();
  return n;
}

uint64_t drawn_triangle_count(const Scene& scene) {
  uint64_t n = 0;
  for (const Mesh& m : scene.meshes)
    if (!m.instanced) n += m.triangle_count();
  for (const MeshInstance& inst : scene.instances) n += scene.meshes[inst.mesh].triangle_count();
  return n;
}

Bounds3f scene_bounds(const Scene& scene) {
  Bounds3f b;
  std::vector<Bounds3f> object(scene.meshes.size());
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    for (const Vec3f& p : m.positions) (m.instanced ? object[i] : b).extend(p);
  }
  for (const MeshInstance& inst : scene.instances) {
    const Bounds3f& o = object[inst.mesh];
    if (o.empty()) continue;
    for (int c = 0; c < 8; ++c)
      b.extend(inst.object_to_world.point({c & 1 ? o.hi.x : o.lo.x, c & 2 ? o.hi.y : o.lo.y, c & 4 ? o.hi.z : o.lo.z}));
  }
  return b;
}

}  // namespace relief
