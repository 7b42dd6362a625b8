#include "relief/tools/view/pixel_inspector.h"

#include <algorithm>
#include <cmath>

#include "relief/render/camera_rays.h"
#include "relief/render/surface_hit.h"
#include "relief/texture/ray_footprint.h"
#include "relief/tools/view/json_writer.h"

namespace relief {

namespace {

// The glTF loader names the k-th of several primitives "MESH #k" (scene/gltf_loader.cpp); other
// meshes are one primitive, 0.
void split_mesh_name(const std::string& name, std::string* mesh, std::string* primitive) {
  const size_t hash = name.rfind(" #");
  if (hash != std::string::npos && hash + 2 < name.size() &&
      std::all_of(name.begin() + long(hash) + 2, name.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    *mesh = name.substr(0, hash);
    *primitive = name.substr(hash + 2);
  } else {
    *mesh = name;
    // (push_back, not `= "0"`: GCC 12 sees a false -Wrestrict overlap in the literal's assignment.)
    primitive->clear();
    primitive->push_back('0');
  }
}

}  // namespace

void trace_pixel_centre(const Scene& scene, const Accel& accel, const Camera& camera, int width, int height,
                        const ShadingOptions& options, PixelInspection& out) {
  const CameraRays rays(camera, width, height);
  const Ray ray = rays.generate(float(out.x) + 0.5f, float(out.y) + 0.5f);
  const RayHit rh = accel.intersect(ray);
  out.hit = rh.hit;
  if (!rh.hit) return;
  const SurfaceHit hit = make_surface_hit(scene, ray, rh);
  // The footprint as the renderer gives a camera ray (render/renderer.cpp: the pixel cone, scaled).
  float cone_width = 0, cone_spread = 0;
  rays.pixel_cone(&cone_width, &cone_spread);
  const RayCone cone{cone_width * kFootprintScale, cone_spread * kFootprintScale};
  ShadingTrace trace;
  const ShadingPoint sp = make_shading_point(scene, hit, -ray.dir, options, cone.width_at(rh.t), true, &trace);
  (void)sp;

  const Mesh& mesh = *hit.mesh;
  const Material& mat = scene.materials[size_t(mesh.material)];
  split_mesh_name(mesh.name, &out.mesh, &out.primitive);
  out.material = mat.name;
  out.triangle = rh.triangle;
  out.barycentrics = {1 - rh.b1 - rh.b2, rh.b1, rh.b2};
  out.position = hit.p;
  out.front_face = hit.front_face;
  out.uv = hit.uv[trace.uv_set];
  const UvFootprint& fp = trace.footprint;
  auto len2 = [](Vec2f v) { return std::sqrt(v.x * v.x + v.y * v.y); };
  out.uv_footprint = fp.valid ? std::max(len2(fp.duvdx), len2(fp.duvdy)) : 0.f;
  const TextureRef& lod_ref = mat.normal_texture.valid() ? mat.normal_texture : mat.base_color_texture;
  out.mip_level = fp.valid && lod_ref.valid() ? std::max(0.f, texture_lod(scene.textures[size_t(lod_ref.texture)], fp, lod_ref.transform)) : 0.f;
  out.normal = trace.tbn.n;
  out.tangent = trace.tbn.t;
  out.bitangent = trace.tbn.b;
  out.sign = trace.sign < 0 ? -1.f : 1.f;
  out.normal_map = trace.normal_map;
  out.normal_texel = trace.normal_texel;
  out.normal_decoded = trace.normal_decoded;
  out.normal_y_down = trace.normal_y_down;
  out.normal_scale = trace.normal_scale;
  out.shading_normal = trace.shading_normal;
  out.repaired = trace.repaired;
  out.geometric_normal = hit.ng;
}

void read_accumulated_pixel(const Accumulation& acc, int full_width, int full_height, PixelInspection& out) {
  out.samples = acc.sample_count();
  if (acc.width <= 0 || acc.height <= 0) return;
  // The pixel of a smaller (preview) image that covers the full-resolution pixel.
  const int x = std::min(acc.width - 1, int(int64_t(out.x) * acc.width / std::max(1, full_width)));
  const int y = std::min(acc.height - 1, int(int64_t(out.y) * acc.height / std::max(1, full_height)));
  const size_t pixel = size_t(y) * size_t(acc.width) + size_t(x);
  // As Accumulation::to_film: each sum times the float reciprocal of the count (0 with no samples).
  const float inv = acc.sample_count() ? 1.f / float(acc.sample_count()) : 0.f;
  const float* r = &acc.radiance[pixel * 3];
  out.radiance = {r[0] * inv, r[1] * inv, r[2] * inv};
  for (size_t a = 0; a < acc.aov_kinds.size(); ++a) {
    const int channels = aov_channels(acc.aov_kinds[a]);
    const float* s = &acc.aovs[a][pixel * size_t(channels)];
    const Vec3f v{s[0] * inv, channels > 1 ? s[1] * inv : 0.f, channels > 2 ? s[2] * inv : 0.f};
    switch (acc.aov_kinds[a]) {
      case Aov::Normal: out.aov_normal = v; break;
      case Aov::GeometricNormal: out.aov_geometric_normal = v; break;
      case Aov::Tangent: out.aov_tangent = v; break;
      case Aov::Bitangent: out.aov_bitangent = v; break;
      case Aov::Albedo: out.aov_albedo = v; break;
      case Aov::Uv: out.aov_uv = {v.x, v.y}; break;
      case Aov::Depth: out.aov_depth = v.x; break;
      case Aov::Spp: break;  // (not among the view's AOVs)
    }
  }
}

std::string pixel_inspection_json(const PixelInspection& p) {
  JsonWriter w;
  w.begin_object().field("x", p.x).field("y", p.y).field("hit", p.hit);
  if (p.hit) {
    w.field("mesh", p.mesh)
        .field("primitive", p.primitive)
        .field("material", p.material)
        .field("triangle", p.triangle)
        .field("barycentrics", p.barycentrics)
        .field("position", p.position)
        .field("front_face", p.front_face)
        .field("uv", p.uv)
        .field("uv_footprint", p.uv_footprint)
        .field("mip_level", p.mip_level)
        .field("normal", p.normal)
        .field("tangent", p.tangent)
        .field("sign", p.sign)
        .field("bitangent", p.bitangent);
    if (p.normal_map) {
      w.key("normal_map")
          .begin_object()
          .field("texel", p.normal_texel)
          .field("decoded", p.normal_decoded)
          .field("convention", p.normal_y_down ? "directx" : "opengl")
          .field("scale", p.normal_scale)
          .end_object();
    } else {
      w.null_field("normal_map");
    }
    w.field("shading_normal", p.shading_normal).field("repaired", p.repaired).field("geometric_normal", p.geometric_normal);
  } else {
    for (const char* k : {"mesh", "primitive", "material", "triangle", "barycentrics", "position", "front_face", "uv",
                          "uv_footprint", "mip_level", "normal", "tangent", "sign", "bitangent", "normal_map",
                          "shading_normal", "repaired", "geometric_normal"})
      w.null_field(k);
  }
  w.field("radiance", p.radiance).field("samples", p.samples);
  w.key("aovs")
      .begin_object()
      .field("normal", p.aov_normal)
      .field("geometric_normal", p.aov_geometric_normal)
      .field("tangent", p.aov_tangent)
      .field("bitangent", p.aov_bitangent)
      .field("uv", p.aov_uv)
      .field("albedo", p.aov_albedo)
      .field("depth", p.aov_depth)
      .end_object();
  w.end_object();
  return w.str();
}

}  // namespace relief
