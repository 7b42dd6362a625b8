// The furnace per material extension (issue 20's "Measure"): under a uniform white environment of
// radiance 1, a surface shows at each view direction wo its BSDF's directional albedo
//   a(wo) = ∫ f(wo, wi) |cos θi| dwi        (over the whole sphere: transmission counts)
// (one scattering event: every reflected ray of a convex object, every transmitted ray of a
// thin-walled one, escapes to the sky). This measures it at the BSDF, not in a rendered image, so
// that a row exists per layer kind built from BsdfLayers directly, whichever part of the pipeline
// (loader, shading point) a layer's own branch brings: each row is a BsdfParams with one layer
// configuration on a white base, through the layered BSDF (surface_bsdf.h, default shading-normal
// mode, flat microsurface).
//
// Per row and per wo (cos θo in kMaterialFurnaceCosines): the sampled albedo (the mean of
// surface_bsdf_sample's weights over n samples: what a path tracer's first bounce sees) and the
// expected albedo by midpoint quadrature of f |cos θi| over the sphere (independent of the
// sampler). Rows marked exact are lossless in glTF's model and must be 1 within 1%; the others must
// be ≤ 1 and at their expected albedo (sampled within 1% + 4 standard errors of it).
// A row whose layer changes nothing against the plain base (f equal at every quadrature point: its
// lobe is not in this build yet) is reported as such, not checked.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "relief/shading/bsdf.h"

namespace relief {

inline constexpr float kMaterialFurnaceCosines[] = {1.0f, 0.8f, 0.6f, 0.4f, 0.2f, 0.1f};

struct MaterialFurnaceConfig {
  std::string name;  // the layer kind and configuration
  BsdfParams params;
  bool exact = false;  // lossless in glTF's model: albedo 1
};
// The rows: the white Lambert base alone (exact), clearcoat over it, sheen over it, both, and a
// row each for transmission (IOR 1, thin, no absorption: exact), diffuse transmission (white:
// exact), anisotropy and iridescence (on an F = 1 conductor), whose lobes other
// parts of issue 20 add.
std::vector<MaterialFurnaceConfig> material_furnace_configs();

struct MaterialFurnaceRow {
  std::string name;
  bool exact = false;
  bool layer_active = true;        // false: f is the plain base's everywhere (lobe not in this build)
  std::vector<double> sampled;     // per wo
  std::vector<double> std_error;   // of sampled
  std::vector<double> expected;    // per wo, by quadrature
  double mean = 0, min = 0;        // of sampled
  double expected_mean = 0, expected_min = 0;
  double max = 0;                  // largest sampled albedo
  bool pass = false;               // the row's criterion (exact: within 1% of 1; else ≤ 1 and at expected)
};

struct MaterialFurnaceOptions {
  int samples = 200000;   // per wo
  int quadrature = 256;   // θi cells per hemisphere (and 4× as many φ cells)
  uint64_t seed = 1;
};

MaterialFurnaceRow run_material_furnace_row(const MaterialFurnaceConfig& c, const MaterialFurnaceOptions& o);
// Every row, as a table: "layer  mean  min  expected-mean  expected-min  max  status".
void print_material_furnace(const MaterialFurnaceOptions& o, std::ostream& out);

}  // namespace relief
