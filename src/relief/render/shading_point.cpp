#include "relief/render/shading_point.h"

#include <cmath>

#include "relief/mesh/uv_derivative_tangent.h"
#include "relief/scene/material_lookup.h"
#include "relief/shading/bump_map.h"
#include "relief/shading/dielectric_btdf.h"
#include "relief/shading/shading_frame.h"
#include "relief/texture/ray_footprint.h"

namespace relief {

namespace {

// The bump of the material's height texture on top of shading normal ns (shading/bump_map.h).
Vec3f bumped_normal(const Scene& scene, const Material& mat, const SurfaceHit& hit, const TangentFrame& tbn, Vec3f ns,
                    float sign) {
  const TextureRef& ref = mat.height_texture;
  const Mesh& m = *hit.mesh;
  const auto& uvs = ref.texcoord == 1 ? m.uv1 : m.uv0;
  if (uvs.empty()) return ns;
  const uint32_t* idx = &m.indices[3 * hit.triangle];
  Vec3f p[3];
  hit_corners(hit, p);
  const Vec2f uv[3] = {uvs[idx[0]], uvs[idx[1]], uvs[idx[2]]};
  const Texture& tex = scene.textures[ref.texture];
  const Vec2f grad = height_gradient(tex, ref, hit.uv[ref.texcoord == 1 ? 1 : 0]);
  return apply_bump(tbn, ns, bump_tangent_space_normal(grad, uv_lengths(p, uv, hit.n), mat.bump_scale), sign);
}
// COLOR_0 multiplies the base colour (glTF 2.0 §3.9.2); a mesh without colours keeps it as it is.
Vec3f with_vertex_color(Vec3f base, const SurfaceHit& hit) {
  return hit.mesh->colors.empty() ? base : base * hit.color.xyz();
}

// Texture lookups at one hit with its footprint: UV differentials per UV set, computed once.
struct FootprintLookup {
  const Scene& scene;
  const SurfaceHit& hit;
  float width;
  bool primary;
  UvFootprint fp[2];
  bool done[2] = {false, false};
  Vec3f dir;  // unit ray direction

  const UvFootprint& footprint(int set) {
    if (!done[set]) {
      done[set] = true;
      const Mesh& m = *hit.mesh;
      const std::vector<Vec2f>& uv = set == 1 ? m.uv1 : m.uv0;
      Vec3f dpdu, dpdv;
      const uint32_t* idx = &m.indices[3 * size_t(hit.triangle)];
      Vec3f p[3];
      if (width > 0 && !uv.empty()) hit_corners(hit, p);
      if (width > 0 && !uv.empty() &&
          triangle_uv_derivatives(p[0], p[1], p[2], uv[idx[0]], uv[idx[1]], uv[idx[2]], &dpdu, &dpdv))
        fp[set] = uv_footprint(dir, hit.ng, width, dpdu, dpdv);
    }
    return fp[set];
  }
  Vec4f operator()(const TextureRef& ref) {
    if (!(width > 0)) return lookup_texture_ref(scene, ref, hit.uv);
    const Texture& tex = scene.textures[ref.texture];
    const int set = ref.texcoord == 1 ? 1 : 0;
    const bool identity = ref.transform.identity();
    Vec2f st = hit.uv[set];
    if (!identity) st = ref.transform.apply(st);
    const UvFootprint& fp = footprint(set);
    if (!fp.valid) return sample_texture(tex, st);
    if (!primary) return sample_texture_nearest_level(tex, st, texture_lod(tex, fp, ref.transform));
    if (identity) return sample_texture(tex, st, fp.duvdx, fp.duvdy);
    return sample_texture(tex, st, ref.transform.apply_vector(fp.duvdx), ref.transform.apply_vector(fp.duvdy));
  }
};

// KHR_materials_sheen into the BSDF's sheen layer: sheenColorFactor × sheenColorTexture.rgb (an sRGB
// colour texture, decoded by its role), sheenRoughnessFactor × sheenRoughnessTexture.a.
SheenParams sheen_params(const Material& mat, FootprintLookup& tex_at) {
  const SheenMaterial& m = mat.sheen;
  SheenParams s;
  if (!m.present()) return s;
  s.color = m.color;
  if (m.color_texture.valid()) s.color *= tex_at(m.color_texture).xyz();
  s.roughness = m.roughness;
  if (m.roughness_texture.valid()) s.roughness *= tex_at(m.roughness_texture).w;
  s.color = vmin(vmax(s.color, Vec3f(0.f)), Vec3f(1.f));
  s.roughness = std::clamp(s.roughness, 0.f, 1.f);
  return s;
}

// KHR_materials_clearcoat into the BSDF's coat: clearcoatFactor × clearcoatTexture.r,
// clearcoatRoughnessFactor × clearcoatRoughnessTexture.g, and the coat normal in `frame`'s local
// coordinates: clearcoatNormalTexture decoded (with its own scale) in the SAME tangent frame as the
// base normal map (tbn, after sidedness), or, without that texture, the interpolated normal tbn.n
// ("If clearcoatNormalTexture is not given, no normal mapping is applied to the clear coat layer").
// A coat normal at or below the local horizon is lifted to kMinPerturbedZ, as the microsurface's facet.
ClearcoatParams clearcoat_params(const Scene& scene, const Material& mat, FootprintLookup& tex_at, const TangentFrame& tbn,
                                 const Frame& frame, const ShadingOptions& options) {
  const ClearcoatMaterial& m = mat.clearcoat;
  ClearcoatParams c;
  if (!m.present()) return c;
  c.weight = m.factor;
  if (m.texture.valid()) c.weight *= tex_at(m.texture).x;
  c.roughness = m.roughness;
  if (m.roughness_texture.valid()) c.roughness *= tex_at(m.roughness_texture).y;
  c.weight = std::clamp(c.weight, 0.f, 1.f);
  c.roughness = std::clamp(c.roughness, 0.f, 1.f);
  Vec3f n = tbn.n;
  if (options.normal_maps && m.normal_texture.valid()) {
    const Texture& tex = scene.textures[m.normal_texture.texture];
    const Vec3f decoded = decode_normal_texel(tex_at(m.normal_texture), tex.channels(), m.normal_scale, mat.normal_map_y_down);
    n = apply_tangent_space_normal(transform_tangent_frame(tbn, m.normal_texture.transform), decoded);
  }
  Vec3f local = frame.to_local(n);
  if (!(local.z >= kMinPerturbedZ)) local = Vec3f(local.x, local.y, kMinPerturbedZ);
  c.normal = normalize(local);
  if (!(c.normal.z > 0) || !std::isfinite(c.normal.x + c.normal.y + c.normal.z)) c.normal = Vec3f(0.f, 0.f, 1.f);
  return c;
}

// KHR_materials_specular: specular = specularFactor × specularTexture.a, specular colour =
// specularColorFactor × specularColorTexture.rgb (sRGB, decoded on fetch).
template <typename Lookup>
void specular_from_textures(const Material& mat, Lookup& tex_at, BsdfParams& bsdf) {
  bsdf.specular = mat.specular;
  bsdf.specular_color = mat.specular_color;
  if (mat.specular_texture.valid()) bsdf.specular *= tex_at(mat.specular_texture).w;
  if (mat.specular_color_texture.valid()) bsdf.specular_color *= tex_at(mat.specular_color_texture).xyz();
}

// KHR_materials_transmission (factor × texture R) and KHR_materials_volume (thickness 0 or absent:
// thin-walled; otherwise the mesh bounds a volume, entered through its front faces, so a back-face
// hit sees the surface from inside). Filled before the frame: the lobes act on whatever shading
// normal the mode settles on (dielectric_btdf.h), and the path tracer applies the geometric
// crossing rule to what they sample.
TransmissionParams transmission_params(const Material& mat, FootprintLookup& tex_at, bool front_face) {
  TransmissionParams t;
  if (!mat.transmission.present()) return t;
  float w = mat.transmission.factor;
  if (mat.transmission.texture.valid()) w *= tex_at(mat.transmission.texture).x;
  t.weight = std::clamp(w, 0.f, 1.f);
  t.thin_walled = !mat.volume.present();
  t.from_inside = !t.thin_walled && !front_face;
  return t;
}

// KHR_materials_diffuse_transmission: factor × texture A, colour × texture RGB (an sRGB texture,
// decoded on fetch by its role).
DiffuseTransmissionParams diffuse_transmission_params(const Material& mat, FootprintLookup& tex_at) {
  DiffuseTransmissionParams d;
  const DiffuseTransmissionMaterial& m = mat.diffuse_transmission;
  if (!m.present()) return d;
  float w = m.factor;
  if (m.texture.valid()) w *= tex_at(m.texture).w;
  d.weight = std::clamp(w, 0.f, 1.f);
  d.color = m.color;
  if (m.color_texture.valid()) d.color *= tex_at(m.color_texture).xyz();
  return d;
}

// KHR_materials_iridescence: factor × texture R, thickness = mix(min, max, thickness texture G)
// (the maximum without a texture), the film's IOR (shading/thin_film_iridescence.h).
void set_iridescence(ShadingPoint& sp, const Material& mat, FootprintLookup& tex_at) {
  const IridescenceMaterial& m = mat.iridescence;
  if (!m.present()) return;  // (sp's defaults: no film)
  IridescenceParams& out = sp.bsdf.layers.iridescence;
  out.weight = std::clamp(m.factor, 0.f, 1.f);
  if (m.texture.valid()) out.weight *= std::clamp(tex_at(m.texture).x, 0.f, 1.f);
  out.ior = m.ior;
  out.thickness_nm = m.thickness_max;
  if (m.thickness_texture.valid()) {
    const float g = std::clamp(tex_at(m.thickness_texture).y, 0.f, 1.f);
    out.thickness_nm = m.thickness_min + (m.thickness_max - m.thickness_min) * g;
  }
}

// KHR_materials_anisotropy: strength × texture B; the direction (1, 0) or the texture's RG mapped
// from [0, 1] to [-1, 1], rotated counter-clockwise by anisotropyRotation, in the tangent frame
// (T, B), then re-orthogonalised against the shading frame's normal and written in that frame's
// xy plane (shading/bsdf_layers.h). In the microsurface modes the frame's normal is the unperturbed
// one and the microfacet walk projects the direction onto the mapped normal's facet
// (anisotropy_direction_on_facet); in the others it is the mapped normal itself. `tbn` is the frame
// after the sidedness flip (a reversed frame reverses the direction, which a lobe symmetric under
// d → -d does not see).
void set_anisotropy(ShadingPoint& sp, const Material& mat, FootprintLookup& tex_at, const TangentFrame& tbn) {
  const AnisotropyMaterial& m = mat.anisotropy;
  if (!m.present()) return;
  float strength = std::clamp(m.strength, 0.f, 1.f);
  Vec2f d(1.f, 0.f);
  if (m.texture.valid()) {
    const Vec4f t = tex_at(m.texture);
    strength *= std::clamp(t.z, 0.f, 1.f);
    const Vec2f rg(2.f * t.x - 1.f, 2.f * t.y - 1.f);
    const float len = std::sqrt(rg.x * rg.x + rg.y * rg.y);
    if (len > 1e-6f) d = Vec2f(rg.x / len, rg.y / len);
  }
  const float c = std::cos(m.rotation), s = std::sin(m.rotation);
  const Vec2f r(c * d.x - s * d.y, s * d.x + c * d.y);
  const Vec3f local = sp.frame.to_local(tbn.t * r.x + tbn.b * r.y);  // its z: the part along the normal, dropped
  const float len = std::sqrt(local.x * local.x + local.y * local.y);
  sp.bsdf.layers.anisotropy.strength = strength;
  sp.bsdf.layers.anisotropy.direction = len > 1e-6f ? Vec2f(local.x / len, local.y / len) : Vec2f(1.f, 0.f);
}

}  // namespace

ShadingPoint make_shading_point(const Scene& scene, const SurfaceHit& hit, Vec3f wo, const ShadingOptions& options,
                                float footprint, bool primary, ShadingTrace* trace) {
  const Material& mat = scene.materials[hit.mesh->material];
  FootprintLookup tex_at{scene, hit, options.mipmaps ? footprint : 0.f, primary, {}, {false, false}, -wo};
  ShadingPoint sp;
  sp.p = hit.p;
  sp.p_error = hit.p_error;
  sp.uv0 = hit.uv[0];

  // --- Material parameters (glTF 2.0 §3.9.2 metallic-roughness: factors times textures) ---
  Vec3f base = mat.base_color;
  if (mat.base_color_texture.valid()) base *= tex_at(mat.base_color_texture).xyz();
  float metallic = mat.metallic, roughness = mat.roughness;
  if (mat.metallic_roughness_texture.valid()) {
    Vec4f mr = tex_at(mat.metallic_roughness_texture);
    roughness *= mr.y;  // green: roughness
    metallic *= mr.z;   // blue: metalness
  }
  sp.bsdf.base_color = with_vertex_color(base, hit);
  sp.bsdf.metallic = std::clamp(metallic, 0.f, 1.f);
  sp.bsdf.roughness = std::clamp(roughness, 0.f, 1.f);
  specular_from_textures(mat, tex_at, sp.bsdf);
  sp.bsdf.ior = mat.ior;
  // --- KHR_materials_* layers into sp.bsdf.layers (bsdf_layers.h); the ones that need the shading
  // frame (the clearcoat normal, the anisotropy direction) are set once it is built, below ---
  const bool layered = mat.has_layers();  // (most materials: none, and no calls below)
  if (layered) {
    sp.bsdf.layers.sheen = sheen_params(mat, tex_at);
    if (mat.transmission.present() || mat.diffuse_transmission.present()) {  // D: transmission lobes
      sp.bsdf.layers.transmission = transmission_params(mat, tex_at, hit.front_face);
      sp.bsdf.layers.diffuse_transmission = diffuse_transmission_params(mat, tex_at);
      // glTF's mix(mix(diffuse, diffuse_transmission, dt), btdf, t): what is left to the diffuse.
      sp.bsdf.diffuse_weight = transmission_diffuse_weight(sp.bsdf.layers);
    }
    set_iridescence(sp, mat, tex_at);
  }

  // glTF emission leaves the front face; double-sided materials emit from both faces.
  // (material_emission of a black factor is black: most materials skip the call.)
  sp.emission = (hit.front_face || mat.double_sided) && !is_black(mat.emissive) ? material_emission(scene, mat, hit.uv)
                                                                                : Vec3f(0.f);

  // --- Tangent frame at the hit, on the front side of the surface ---
  const bool has_normal_map = options.normal_maps && mat.normal_texture.valid();
  const int uv_set = mat.normal_texture.valid()   ? mat.normal_texture.texcoord
                     : mat.height_texture.valid() ? mat.height_texture.texcoord
                                                  : 0;
  Vec4f tangent = hit.tangent;
  if (is_black(tangent.xyz())) tangent = hit.instance ? instanced_uv_derivative_tangent(hit, uv_set)
                                                     : uv_derivative_tangent(*hit.mesh, hit.triangle, uv_set, hit.n);
  TangentFrame tbn = make_tangent_frame(hit.n, tangent.xyz(), tangent.w);
  if (trace) {
    trace->tbn = tbn;
    trace->sign = tangent.w;
    trace->tangent_from_uv = is_black(hit.tangent.xyz());
    trace->uv_set = uv_set == 1 ? 1 : 0;
    trace->footprint = tex_at.width > 0 ? tex_at.footprint(trace->uv_set) : UvFootprint{};
  }

  // --- Normal map: world normal = normalize(TBN · decode(texel)) ---
  Vec3f ns = hit.n;
  if (has_normal_map) {
    const Texture& tex = scene.textures[mat.normal_texture.texture];
    TangentFrame tex_tbn = transform_tangent_frame(tbn, mat.normal_texture.transform);
    Vec4f texel = tex_at(mat.normal_texture);
    // Normal-map antialiasing: the filtered (unnormalised) normal's shortening widens the lobe.
    if (options.normal_map_aa) {
      const float len = length(Vec3f(2 * texel.x - 1, 2 * texel.y - 1, 2 * texel.z - 1));
      sp.bsdf.roughness = toksvig_roughness(sp.bsdf.roughness, len, mat.normal_scale);
    }
    const Vec3f decoded = decode_normal_texel(texel, tex.channels(), mat.normal_scale, mat.normal_map_y_down);
    ns = apply_tangent_space_normal(tex_tbn, decoded);
    if (trace) {
      trace->normal_map = true;
      trace->normal_texel = texel;
      trace->normal_decoded = decoded;
      trace->normal_y_down = mat.normal_map_y_down;
      trace->normal_scale = mat.normal_scale;
    }
  }
  // --- Bump: after the normal map, in the normal-mapped frame (mode Displacement has none) ---
  const bool has_bump = mat.height_texture.valid() && mat.height_mode != HeightMode::Displacement;
  if (has_bump) ns = bumped_normal(scene, mat, hit, tbn, ns, tangent.w);

  // --- Sidedness: the back face gets the whole frame reversed (glTF 2.0 §3.9.6 doubleSided:
  // "the back-face MUST have its normals reversed"); reversing T, B and N together makes the
  // perturbed normal of the back exactly the negated front one, as real geometry would be.
  // Single-sided materials seen from behind are shaded the same way rather than culled, so
  // closed meshes viewed from inside stay opaque. ---
  Vec3f ng = hit.ng;
  if (!hit.front_face) {
    ng = -ng;
    ns = -ns;
    tbn = {-tbn.t, -tbn.b, -tbn.n};
  }
  sp.ng = ng;
  sp.normal_aov = ns;
  sp.tangent_aov = tbn.t;
  sp.bitangent_aov = tbn.b;

  // --- Repair shading normals that face away from the viewer, then keep the mirror direction
  // above the geometric surface (see repair_shading_normal, ensure_valid_reflection) ---
  sp.normals.mode = options.shading_normals;
  if (uses_microsurface(options.shading_normals)) {
    // The rules act on the unperturbed normal, which becomes the frame; the perturbed normal is
    // the microsurface's facet (microfacet_normal_mapping.h), with the same perturbation relative
    // to the repaired normal as the map gives relative to the interpolated one.
    const Vec3f nb = ensure_valid_reflection(repair_shading_normal(tbn.n, ng, wo), ng, wo);
    sp.frame = shading_frame_from(nb, tbn.t);
    // (A bump perturbs the normal just as a normal map does: both become the facet.)
    // (The repair rules usually leave the normal as it is, and then sp.frame is that frame already.)
    if (has_normal_map || has_bump) {
      const bool unrepaired = nb.x == tbn.n.x && nb.y == tbn.n.y && nb.z == tbn.n.z;
      sp.normals.micro = make_microfacet_surface((unrepaired ? sp.frame : shading_frame_from(tbn.n, tbn.t)).to_local(ns));
    }
    if (layered) sp.bsdf.layers.clearcoat = clearcoat_params(scene, mat, tex_at, tbn, sp.frame, options);
    if (trace) {
      trace->shading_normal = ns;
      trace->repaired = !(nb.x == tbn.n.x && nb.y == tbn.n.y && nb.z == tbn.n.z);
    }
    if (layered) set_anisotropy(sp, mat, tex_at, tbn);
    return sp;
  }
  const Vec3f ns_unrepaired = ns;
  ns = ensure_valid_reflection(repair_shading_normal(ns, ng, wo), ng, wo);
  sp.frame = shading_frame_from(ns, tbn.t);
  if (trace) {
    trace->shading_normal = sp.frame.n;
    trace->repaired = !(ns.x == ns_unrepaired.x && ns.y == ns_unrepaired.y && ns.z == ns_unrepaired.z);
  }
  sp.normals.ng = sp.frame.to_local(ng);
  if (layered) {
    sp.bsdf.layers.clearcoat = clearcoat_params(scene, mat, tex_at, tbn, sp.frame, options);
    set_anisotropy(sp, mat, tex_at, tbn);
  }
  return sp;
}

}  // namespace relief
