#include "relief/tools/material_furnace.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "relief/shading/dielectric_btdf.h"
#include "relief/shading/surface_bsdf.h"

namespace relief {

namespace {

// A white Lambertian (specular 0): albedo 1 at every wo.
BsdfParams white_lambert() {
  BsdfParams p;
  p.base_color = Vec3f(1.f);
  p.metallic = 0;
  p.roughness = 1;
  p.specular = 0;
  return p;
}

// A deterministic uniform generator (SplitMix64; 24-bit floats in [0, 1)).
struct SplitMix {
  uint64_t s;
  float next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return float(z >> 40) * 0x1p-24f;
  }
};

Vec3f wo_at(float cos_o) { return Vec3f(std::sqrt(std::max(0.f, 1.f - cos_o * cos_o)), 0.f, cos_o); }

double mean3(Vec3f v) { return (double(v.x) + v.y + v.z) / 3.0; }

}  // namespace

std::vector<MaterialFurnaceConfig> material_furnace_configs() {
  std::vector<MaterialFurnaceConfig> rows;
  rows.push_back({"base: white Lambert", white_lambert(), true});
  for (float r : {0.3f, 0.6f}) {
    BsdfParams p = white_lambert();
    p.layers.clearcoat.weight = 1.f;
    p.layers.clearcoat.roughness = r;
    char name[96];
    std::snprintf(name, sizeof name, "clearcoat 1 r%.1f / white Lambert", r);
    rows.push_back({name, p, false});
  }
  for (float r : {0.3f, 0.8f}) {
    BsdfParams p = white_lambert();
    p.layers.sheen.color = Vec3f(1.f);
    p.layers.sheen.roughness = r;
    char name[96];
    std::snprintf(name, sizeof name, "sheen white r%.1f / white Lambert", r);
    rows.push_back({name, p, false});
  }
  {
    BsdfParams p = white_lambert();
    p.layers.clearcoat.weight = 1.f;
    p.layers.clearcoat.roughness = 0.4f;
    p.layers.sheen.color = Vec3f(1.f);
    p.layers.sheen.roughness = 0.5f;
    rows.push_back({"clearcoat r0.4 / sheen r0.5 / white Lambert", p, false});
  }
  {
    // KHR_materials_transmission with IOR 1 and no absorption, thin-walled: nothing is lost.
    BsdfParams p = white_lambert();
    p.specular = 1;
    p.roughness = 0.f;
    p.ior = 1.f;
    p.layers.transmission.weight = 1.f;
    p.layers.transmission.thin_walled = true;
    p.diffuse_weight = transmission_diffuse_weight(p.layers);
    rows.push_back({"transmission 1 IOR 1 thin (Dirac; quadrature: reflection only)", p, true});
  }
  {
    BsdfParams p = white_lambert();
    p.layers.diffuse_transmission.weight = 1.f;
    p.layers.diffuse_transmission.color = Vec3f(1.f);
    p.diffuse_weight = transmission_diffuse_weight(p.layers);
    rows.push_back({"diffuse transmission 1 white", p, true});
  }
  {
    BsdfParams p;
    p.base_color = Vec3f(1.f);
    p.metallic = 1;  // F = 1 conductor: only GGX's single-scattering loss
    p.roughness = 0.5f;
    p.layers.anisotropy.strength = 0.8f;
    rows.push_back({"anisotropy 0.8 / F=1 metal r0.5", p, false});
  }
  {
    BsdfParams p;
    p.base_color = Vec3f(1.f);
    p.metallic = 1;  // the thin film on an F = 1 conductor can only take energy away
    p.roughness = 0.5f;
    p.layers.iridescence.weight = 1.f;
    rows.push_back({"iridescence 1 / F=1 metal r0.5", p, false});
  }
  return rows;
}

MaterialFurnaceRow run_material_furnace_row(const MaterialFurnaceConfig& c, const MaterialFurnaceOptions& o) {
  MaterialFurnaceRow row;
  row.name = c.name;
  row.exact = c.exact;
  ShadingNormalModel model;  // the default mode, flat microsurface
  BsdfParams plain = c.params;
  plain.layers = BsdfLayers{};
  const bool has_layers = c.params.layers.any();
  bool differs = !has_layers;
  SplitMix rng{o.seed};
  // φ finer than θ: a smooth lobe seen at a grazing angle is narrow in φ (256 × 256 cells were 2%
  // low for a roughness-0.3 coat at cos θo = 0.1; 256 × 1024 agree with 2048² to 1e-4).
  const int n = o.quadrature, n_phi = 4 * o.quadrature;
  for (float cos_o : kMaterialFurnaceCosines) {
    const Vec3f wo = wo_at(cos_o);
    const SurfaceBsdfView view = surface_bsdf_view(c.params, model, wo);
    const SurfaceBsdfView plain_view = surface_bsdf_view(plain, model, wo);
    // Expected: midpoint rule over (θi, φ) on the sphere, dω = sin θ dθ dφ.
    double expected = 0;
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < n; ++i) {
        const double theta = 0.5 * kPi * (i + 0.5) / n, st = std::sin(theta);
        const float z = float((side == 0 ? 1.0 : -1.0) * std::cos(theta)), s = float(st);
        for (int j = 0; j < n_phi; ++j) {
          const float phi = 2.f * kPi * (j + 0.5f) / n_phi;
          const Vec3f wi(s * std::cos(phi), s * std::sin(phi), z);
          float pdf = 0.f;
          const Vec3f f = surface_bsdf_eval_pdf(view, wi, &pdf);
          expected += mean3(f) * std::fabs(z) * st;
          if (!differs) {
            float pdf_plain = 0.f;
            const Vec3f g = surface_bsdf_eval_pdf(plain_view, wi, &pdf_plain);
            differs = !(f == g);
          }
        }
      }
    expected *= (0.5 * kPi / n) * (2.0 * kPi / n_phi);
    // Sampled: the mean weight of the sampler (failed samples count 0).
    double sum = 0, sum2 = 0;
    for (int k = 0; k < o.samples; ++k) {
      const Vec3f u(rng.next(), rng.next(), rng.next());
      const Vec2f u_walk(rng.next(), rng.next());
      const float u_layer = rng.next();
      const std::optional<BsdfSample> smp = surface_bsdf_sample(view, u, u_walk, u_layer);
      const double w = smp && std::isfinite(mean3(smp->value)) ? mean3(smp->value) : 0.0;
      sum += w;
      sum2 += w * w;
    }
    const double mean = sum / o.samples;
    row.sampled.push_back(mean);
    row.std_error.push_back(std::sqrt(std::max(0.0, sum2 / o.samples - mean * mean) / o.samples));
    row.expected.push_back(expected);
  }
  row.layer_active = differs;
  const size_t k = row.sampled.size();
  row.min = row.expected_min = 1e30;
  for (size_t i = 0; i < k; ++i) {
    row.mean += row.sampled[i] / k;
    row.expected_mean += row.expected[i] / k;
    row.min = std::min(row.min, row.sampled[i]);
    row.expected_min = std::min(row.expected_min, row.expected[i]);
    row.max = std::max(row.max, row.sampled[i]);
  }
  bool pass = true;
  for (size_t i = 0; i < k; ++i) {
    const double tol = 4.0 * row.std_error[i];
    if (c.exact) pass = pass && std::fabs(row.sampled[i] - 1.0) <= 0.01 + tol;
    else pass = pass && row.sampled[i] <= 1.0 + tol && std::fabs(row.sampled[i] - row.expected[i]) <= 0.01 * row.expected[i] + tol;
  }
  row.pass = pass;
  return row;
}

void print_material_furnace(const MaterialFurnaceOptions& o, std::ostream& out) {
  char line[320];
  std::snprintf(line, sizeof line,
                "material furnace: directional albedo under a white environment, %d samples per wo, cos(wo) in "
                "{1, .8, .6, .4, .2, .1}\n%-46s %5s %7s %7s %7s %7s %7s  %s\n",
                o.samples, "layer", "exact", "mean", "min", "E mean", "E min", "max", "status");
  out << line;
  for (const MaterialFurnaceConfig& c : material_furnace_configs()) {
    const MaterialFurnaceRow r = run_material_furnace_row(c, o);
    const char* status = !r.layer_active ? "lobe not in this build (plain base)" : r.pass ? "ok" : "FAIL";
    std::snprintf(line, sizeof line, "%-46s %5s %7.4f %7.4f %7.4f %7.4f %7.4f  %s\n", r.name.c_str(), r.exact ? "yes" : "no",
                  r.mean, r.min, r.expected_mean, r.expected_min, r.max, status);
    out << line;
  }
}

}  // namespace relief
