// Many-light selection (lights/light_tree.*, lights/light_set.*): selection pmfs that sum to one,
// sampling frequencies that match them, sample() pdfs that equal pdf_emitter(), irradiance
// estimates that converge to the brute-force sum over all emitters, and a render of a floor under
// 1200 emitters against that sum.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "relief/math/frame.h"
#include "relief/math/rng.h"
#include "relief/lights/light_set.h"
#include "relief/lights/light_tree.h"
#include "relief/render/renderer.h"
#include "relief/lights/spherical_triangle.h"
#include "relief/scene/mesh_shapes.h"
#include "test_support.h"

using namespace relief;

namespace {

float rnd(Rng& r, float lo, float hi) { return lo + (hi - lo) * r.uniform(); }
Vec3f rnd_dir(Rng& r) { return sample_uniform_sphere({r.uniform(), r.uniform()}); }

// `meshes` emissive meshes of `per_mesh` triangles each, scattered in [-5,5]×[ylo,yhi]×[-5,5] with
// sizes from 0.01 to 0.4 and emission from 0.1 to 100 (log-uniform), some double-sided. With
// `facing_down` every triangle faces -y (a ceiling of lights over y = 0), otherwise at random.
// Plus `punctual` point and spot lights.
Scene many_lights(int meshes, int per_mesh, int punctual, bool facing_down, float ylo = 1, float yhi = 4, uint64_t seed = 1) {
  Scene s;
  Rng r(seed, 0, 0);
  s.materials.push_back(test::diffuse_material(Vec3f(0.5f)));  // the floor
  for (int mi = 0; mi < meshes; ++mi) {
    Mesh m;
    m.material = int(s.materials.size());
    Material e;
    e.base_color = Vec3f(0);
    e.emissive = Vec3f(std::exp(rnd(r, std::log(0.1f), std::log(100.f)))) * Vec3f(1, rnd(r, 0.5f, 1), rnd(r, 0.2f, 1));
    e.double_sided = !facing_down && mi % 4 == 0;
    s.materials.push_back(e);
    for (int t = 0; t < per_mesh; ++t) {
      Vec3f c(rnd(r, -5, 5), rnd(r, ylo, yhi), rnd(r, -5, 5));
      float size = std::exp(rnd(r, std::log(0.01f), std::log(0.4f)));
      Vec3f n = facing_down ? normalize(Vec3f(rnd(r, -0.5f, 0.5f), -1, rnd(r, -0.5f, 0.5f))) : rnd_dir(r);
      Frame f = Frame::from_normal(n);
      uint32_t base = uint32_t(m.positions.size());
      // Counter-clockwise around n (front = n).
      for (int k = 0; k < 3; ++k) {
        float a = 2 * kPi * k / 3 + rnd(r, -0.3f, 0.3f);
        m.positions.push_back(c + (f.t * std::cos(a) + f.b * std::sin(a)) * (size * rnd(r, 0.5f, 1.f)));
      }
      m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
    }
    s.meshes.push_back(std::move(m));
  }
  for (int i = 0; i < punctual; ++i) {
    PunctualLight l;
    l.type = i % 3 == 0 ? PunctualLight::Type::Spot : PunctualLight::Type::Point;
    l.position = Vec3f(rnd(r, -5, 5), rnd(r, ylo, yhi), rnd(r, -5, 5));
    l.direction = facing_down ? normalize(Vec3f(rnd(r, -0.5f, 0.5f), -1, rnd(r, -0.5f, 0.5f))) : rnd_dir(r);
    l.intensity = std::exp(rnd(r, std::log(0.01f), std::log(10.f)));
    l.inner_cone = rnd(r, 0, 0.5f);
    l.outer_cone = l.inner_cone + rnd(r, 0.05f, 0.8f);
    s.lights.push_back(l);
  }
  return s;
}

// A ceiling at y = 2 of `side`² emissive triangles facing down, one inside each cell of a grid
// over [-5,5]² (so that none overlaps or shades another), of random size and shape, on 16
// materials of emission 0.1 to 100; plus `punctual` point and spot lights below it (y in
// [0.5, 1.8]), spots aiming down-ish.
Scene ceiling_grid(int side, int punctual, uint64_t seed) {
  Scene s;
  Rng r(seed, 0, 0);
  s.materials.push_back(test::diffuse_material(Vec3f(0.5f)));  // the floor
  std::vector<Mesh> meshes(16);
  for (int k = 0; k < 16; ++k) {
    Material e;
    e.base_color = Vec3f(0);
    e.emissive = Vec3f(std::exp(rnd(r, std::log(0.1f), std::log(100.f))));
    meshes[size_t(k)].material = int(s.materials.size());
    s.materials.push_back(e);
  }
  const float cell = 10.f / side;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      Mesh& m = meshes[size_t(r.next_u32() % 16)];
      const float x0 = -5 + i * cell, z0 = -5 + j * cell;
      auto corner = [&] { return Vec3f(x0 + cell * rnd(r, 0.02f, 0.98f), 2.f, z0 + cell * rnd(r, 0.02f, 0.98f)); };
      Vec3f a = corner(), b = corner(), c = corner();
      if (cross(b - a, c - a).y > 0) std::swap(b, c);  // front (counter-clockwise) faces -y
      uint32_t base = uint32_t(m.positions.size());
      m.positions.insert(m.positions.end(), {a, b, c});
      m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
    }
  for (Mesh& m : meshes) s.meshes.push_back(std::move(m));
  for (int i = 0; i < punctual; ++i) {
    PunctualLight l;
    l.type = i % 2 ? PunctualLight::Type::Spot : PunctualLight::Type::Point;
    l.position = Vec3f(rnd(r, -5, 5), rnd(r, 0.5f, 1.8f), rnd(r, -5, 5));
    l.direction = normalize(Vec3f(rnd(r, -0.5f, 0.5f), -1, rnd(r, -0.5f, 0.5f)));
    l.intensity = std::exp(rnd(r, std::log(0.01f), std::log(3.f)));
    l.inner_cone = rnd(r, 0, 0.5f);
    l.outer_cone = l.inner_cone + rnd(r, 0.05f, 0.8f);
    s.lights.push_back(l);
  }
  return s;
}

// Projected solid angle ∫ cos θ dω of a triangle wholly above the plane through p with normal n:
// Lambert's polygon formula, ½ |Σ_edges θ_k (n · unit(u_k × u_k+1))| with u the unit directions
// to the corners and θ_k the angle each edge spans.
double projected_solid_angle(Vec3f p, Vec3f n, Vec3f a, Vec3f b, Vec3f c) {
  Vec3f u[3] = {normalize(a - p), normalize(b - p), normalize(c - p)};
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    Vec3f x = u[k], y = u[(k + 1) % 3];
    Vec3f cr = cross(x, y);
    double theta = std::atan2(double(length(cr)), double(dot(x, y)));
    sum += theta * double(dot(n, normalize(cr)));
  }
  return 0.5 * std::fabs(sum);
}

// Irradiance at p (normal n) from every emitter of the scene, no occlusion: the exact value.
double brute_force_irradiance(const Scene& s, Vec3f p, Vec3f n) {
  double e = 0;
  for (const Mesh& m : s.meshes) {
    const Material& mat = s.materials[m.material];
    if (!mat.emits()) continue;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      Vec3f a = m.vertex(t, 0), b = m.vertex(t, 1), c = m.vertex(t, 2);
      bool front = dot(m.geometric_normal(t), p - a) > 0;
      if (!front && !mat.double_sided) continue;
      e += luminance(mat.emissive) * projected_solid_angle(p, n, a, b, c);
    }
  }
  for (const PunctualLight& l : s.lights) {
    LightSample ls;
    // One punctual light alone: its LightSample is exact (delta), with pdf 1.
    Scene one;
    one.lights.push_back(l);
    LightSet single(one);
    if (single.sample(p, Vec3f(0), {0.5f, 0.5f}, &ls))
      e += luminance(ls.radiance) * std::max(0.f, dot(n, ls.wi)) / ls.pdf;
  }
  return e;
}

struct Estimate {
  double mean, variance;  // of one sample
};
// One-sample NEE estimates of irradiance (luminance) at p with normal n through LightSet::sample.
Estimate estimate_irradiance(const LightSet& lights, Vec3f p, Vec3f n, int count, uint64_t seed) {
  Rng r(seed, 1, 2);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < count; ++i) {
    LightSample ls;
    double v = 0;
    if (lights.sample(p, n, {r.uniform(), r.uniform()}, &ls) && ls.pdf > 0)
      v = luminance(ls.radiance) * std::max(0.f, dot(n, ls.wi)) / ls.pdf;
    sum += v;
    sum2 += v * v;
  }
  double mean = sum / count;
  return {mean, std::max(0.0, sum2 / count - mean * mean)};
}

// The importance of LightTree::importance written as plain scalar code with branches (Conty &
// Kulla 2018, §5.1, in the form light_tree.h states): the oracle for the tree's four-lane version.
float scalar_importance(const LightBounds& b, Vec3f p, Vec3f n) {
  const Vec3f center = b.box.center(), diag = b.box.diagonal(), half = diag * 0.5f;
  const float r2 = 0.25f * dot(diag, diag);
  const float cos_o = std::cos(b.theta_o), sin_o = std::max(0.f, std::sin(b.theta_o)), cos_e = std::cos(b.theta_e);
  const Vec3f d = p - center;
  const float dist2 = dot(d, d);
  const float along_axis = dot(d, b.axis), along_n = dot(d, n);  // |d| cos θ, −|d| cos θ_i
  const bool has_n = !(n.x == 0 && n.y == 0 && n.z == 0);
  if (has_n && dot(half, vabs(n)) - along_n <= 0) return 0;
  if (cos_o == 1 && along_axis + dot(half, vabs(b.axis)) <= 0) return 0;
  float importance;
  if (dist2 > r2 && dist2 > 1e-20f) {
    // Sines and cosines as lengths along d over |d| (see lanes_importance).
    const float inv_dist = 1.f / std::sqrt(dist2);
    const float inv_dist2 = inv_dist * inv_dist;
    importance = b.phi * inv_dist2;
    const float sin_u = std::min(std::sqrt(r2) * inv_dist, 1.f);
    const float cos_u = std::sqrt(std::max(0.f, dist2 - r2)) * inv_dist;
    const float cos_t = std::clamp(along_axis * inv_dist, -1.f, 1.f);
    float cos_p = 1;
    if (cos_t < cos_o) {
      const float sin_t = std::min(std::sqrt(std::max(0.f, dist2 - along_axis * along_axis)) * inv_dist, 1.f);
      const float c1 = cos_t * cos_o + sin_t * sin_o;
      const float s1 = sin_t * cos_o - cos_t * sin_o;
      if (c1 < cos_u) cos_p = c1 * cos_u + std::max(s1, 0.f) * sin_u;
    }
    if (cos_p <= cos_e) return 0;
    float cos_r = 1;
    if (has_n) {
      const float cos_i = std::clamp(-along_n * inv_dist, -1.f, 1.f);
      if (cos_i < cos_u) {
        const float sin_i = std::min(std::sqrt(std::max(0.f, dist2 - along_n * along_n)) * inv_dist, 1.f);
        cos_r = cos_i * cos_u + sin_i * sin_u;
        if (cos_r <= 0) return 0;
      }
    }
    importance *= cos_p * cos_r;
  } else {
    importance = b.phi / std::max(r2, 1e-20f);
  }
  if (!(importance > 0)) return 0;
  return std::min(importance, 1e30f);
}

}  // namespace

// Σ_i pmf(i) = 1 over all 1200 triangles and 90 punctual lights, at random points, without and with
// a receiver normal (where the normal culls every light, sample() finds nothing and Σ = 0).
TEST(LightTree, PmfsSumToOne) {
  Scene s = many_lights(20, 60, 90, false);
  LightSet lights(s);
  ASSERT_EQ(lights.finite_light_count(), 1290u);
  Rng r(5, 0, 0);
  for (int k = 0; k < 60; ++k) {
    Vec3f p(rnd(r, -7, 7), rnd(r, -2, 6), rnd(r, -7, 7));
    Vec3f n = k % 2 ? rnd_dir(r) : Vec3f(0);
    double sum = 0;
    for (size_t i = 0; i < lights.finite_light_count(); ++i) sum += lights.finite_selection_pmf(int(i), p, n);
    float pmf;
    if (lights.tree().sample(p, n, 0.5f, &pmf) < 0) {
      EXPECT_EQ(sum, 0) << k;
    } else {
      EXPECT_NEAR(sum, 1.0, 1e-4) << k;
    }
  }
}

// The importance bounds are conservative: a light that can reach p (a point light; a spot light
// inside its outer cone; a front-facing point of a triangle), above the receiver's horizon, always
// has a positive pmf. (A culled punctual light would be bias; a culled triangle would be left to
// BSDF sampling alone.)
TEST(LightTree, ContributingLightsAreNeverCulled) {
  Scene s = many_lights(20, 60, 300, false);
  LightSet lights(s);
  Rng r(23, 0, 0);
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    Vec3f p(rnd(r, -6, 6), rnd(r, -1, 5), rnd(r, -6, 6));
    Vec3f n = rnd_dir(r);
    for (size_t i = 0; i < lights.finite_light_count(); ++i) {
      bool reaches = false;
      if (i >= lights.emissive_triangle_count()) {
        Scene one;
        one.lights.push_back(s.lights[i - lights.emissive_triangle_count()]);
        LightSet single(one);
        LightSample ls;
        reaches = single.sample(p, Vec3f(0), {0.5f, 0.5f}, &ls) && !is_black(ls.radiance) && dot(ls.wi, n) > 1e-4f;
      } else {
        // Any of a few points of the triangle facing p from above the horizon.
        int mesh = 0;
        uint32_t t = uint32_t(i);
        while (t >= s.meshes[size_t(mesh)].triangle_count()) t -= uint32_t(s.meshes[size_t(mesh++)].triangle_count());
        const Mesh& m = s.meshes[size_t(mesh)];
        const bool two = s.materials[size_t(m.material)].double_sided;
        for (Vec2f b : {Vec2f(0.33f, 0.33f), Vec2f(0.9f, 0.05f), Vec2f(0.05f, 0.9f), Vec2f(0.05f, 0.05f)}) {
          Vec3f q = m.vertex(t, 0) * b.x + m.vertex(t, 1) * b.y + m.vertex(t, 2) * (1 - b.x - b.y);
          Vec3f w = normalize(q - p);
          float facing = -dot(m.geometric_normal(t), w);
          if ((facing > 1e-4f || (two && facing < -1e-4f)) && dot(w, n) > 1e-4f) reaches = true;
        }
      }
      if (!reaches) continue;
      ++checked;
      EXPECT_GT(lights.finite_selection_pmf(int(i), p, n), 0.f) << "light " << i << " at point " << k;
    }
  }
  EXPECT_GT(checked, 10000);
}

// The tree evaluates the importance four nodes at a time with lane selects for the branches
// (math/float4.h); every lane must equal the scalar formula bit for bit, over bounds of every kind
// (single facing θ_o = 0, wide and full cones, points, flat and thick boxes, huge φ) and points
// near, inside and far from them, with and without a receiver normal, on and off every branch.
TEST(LightTree, LaneImportanceEqualsScalarFormula) {
  Rng r(41, 0, 0);
  int positive = 0, zero = 0, inside = 0;
  for (int k = 0; k < 400000; ++k) {
    LightBounds b;
    const Vec3f c(rnd(r, -2, 2), rnd(r, -2, 2), rnd(r, -2, 2));
    const int shape = k % 4;
    const Vec3f ext = shape == 0 ? Vec3f(0) : shape == 1 ? Vec3f(rnd(r, 0, 1), 0, rnd(r, 0, 1))
                                                         : Vec3f(rnd(r, 0, 2), rnd(r, 0, 2), rnd(r, 0, 2));
    b.box.extend(c - ext * 0.5f);
    b.box.extend(c + ext * 0.5f);
    b.axis = rnd_dir(r);
    const int cone = (k / 4) % 4;
    b.theta_o = cone == 0 ? 0.f : cone == 1 ? rnd(r, 0, 1.5f) : cone == 2 ? kPi : rnd(r, 0, kPi);
    b.theta_e = (k / 16) % 2 ? 0.5f * kPi : rnd(r, 0, 0.5f * kPi);
    b.phi = (k / 32) % 8 == 0 ? 1e36f : std::exp(rnd(r, -10, 10));
    const float reach = rnd(r, 0, 1) < 0.2f ? 0.3f : 6.f;
    const Vec3f p = (k / 64) % 16 == 0 ? c : c + Vec3f(rnd(r, -reach, reach), rnd(r, -reach, reach), rnd(r, -reach, reach));
    const Vec3f n = k % 3 == 0 ? Vec3f(0) : k % 3 == 1 ? rnd_dir(r) : -b.axis;
    const float want = scalar_importance(b, p, n);
    const float got = LightTree::importance(b, p, n);
    ASSERT_EQ(std::memcmp(&want, &got, sizeof want), 0) << "case " << k << ": " << want << " vs " << got;
    (want > 0 ? positive : zero) += 1;
    const Vec3f d = p - b.box.center();
    if (dot(d, d) <= 0.25f * dot(b.box.diagonal(), b.box.diagonal())) ++inside;
  }
  // The cases reach both outcomes and the inside-the-sphere branch.
  EXPECT_GT(positive, 50000);
  EXPECT_GT(zero, 50000);
  EXPECT_GT(inside, 5000);
}

// An emissive floor of 800 triangles that is also lit (a glowing diffuse panel): from points on
// it, with its normal as the receiver normal, none of its own triangles is chosen; a light above
// it takes all the probability.
TEST(LightTree, EmissiveSurfaceIsNotChosenFromItself) {
  Scene s;
  Mesh floor = make_floor(5.f, 0.f, 1.f);
  // Subdivide into 20×20 cells of two triangles each.
  floor.positions.clear();
  floor.indices.clear();
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) floor.positions.push_back({-5 + 0.5f * i, 0, -5 + 0.5f * j});
  for (uint32_t i = 0; i < 20; ++i)
    for (uint32_t j = 0; j < 20; ++j) {
      uint32_t a = i * 21 + j, b = a + 21, c = a + 22, d = a + 1;
      floor.indices.insert(floor.indices.end(), {a, d, c, a, c, b});  // counter-clockwise from +y
    }
  floor.normals.clear();
  floor.uv0.clear();
  floor.tangents.clear();
  floor.material = 0;
  ASSERT_GT(floor.geometric_normal(0).y, 0.5f);
  s.meshes.push_back(floor);
  Material m;
  m.emissive = Vec3f(1);
  s.materials.push_back(m);
  PunctualLight l;
  l.position = {0, 3, 0};
  s.lights.push_back(l);
  LightSet lights(s);
  Rng r(29, 0, 0);
  for (int k = 0; k < 50; ++k) {
    Vec3f p(rnd(r, -4.9f, 4.9f), 0, rnd(r, -4.9f, 4.9f));
    for (uint32_t t = 0; t < 800; ++t) ASSERT_EQ(lights.finite_selection_pmf(int(t), p, {0, 1, 0}), 0.f) << t;
    EXPECT_EQ(lights.finite_selection_pmf(800, p, {0, 1, 0}), 1.f);
  }
}

// Frequencies of tree.sample() against its pmf, for 400k draws at a few points. Counts are
// binomial(N, q): each must lie within 5 standard deviations of N·q, plus 3 for the discreteness of
// small counts; lights with q = 0 must never come up. The pmf sample() reports must equal pmf() bit
// for bit.
TEST(LightTree, SamplingFrequencyMatchesPmf) {
  Scene s = many_lights(20, 60, 90, false);
  LightSet lights(s);
  const LightTree& tree = lights.tree();
  const int n_lights = int(lights.finite_light_count());
  const int draws = 400000;
  Rng r(9, 0, 0);
  for (int k = 0; k < 4; ++k) {
    Vec3f p(rnd(r, -3, 3), rnd(r, 0, 2), rnd(r, -3, 3));
    Vec3f n = k % 2 ? Vec3f(0, 1, 0) : Vec3f(0);
    std::vector<int> count(size_t(n_lights), 0);
    std::vector<float> q(static_cast<size_t>(n_lights));
    for (int i = 0; i < n_lights; ++i) q[size_t(i)] = tree.pmf(i, p, n);
    int mismatches = 0;
    for (int d = 0; d < draws; ++d) {
      float pmf = 0;
      int i = tree.sample(p, n, r.uniform(), &pmf);
      ASSERT_GE(i, 0);
      ++count[size_t(i)];
      if (pmf != q[size_t(i)]) ++mismatches;
    }
    EXPECT_EQ(mismatches, 0);
    double chi2 = 0;
    int dof = -1;
    for (int i = 0; i < n_lights; ++i) {
      const double mean = draws * double(q[size_t(i)]);
      const double sd = std::sqrt(mean * (1 - q[size_t(i)]));
      EXPECT_NEAR(count[size_t(i)], mean, 5 * sd + 3) << "light " << i << " at point " << k;
      if (mean >= 20) {
        chi2 += (count[size_t(i)] - mean) * (count[size_t(i)] - mean) / mean;
        ++dof;
      }
    }
    // Pearson χ² over the cells with ≥ 20 expected draws: below dof + 6·sqrt(2·dof) (≈ 4.2σ).
    EXPECT_LT(chi2, dof + 6 * std::sqrt(2.0 * dof)) << k;
    std::printf("point %d: chi2 %.1f over %d dof, max depth %d\n", k, chi2, dof, tree.max_depth());
  }
}

// sample()'s pdf is the one pdf_emitter() gives for the same direction: the selection probability
// is identical and the sampling technique (solid angle or area) is chosen identically. With
// solid-angle sampling the pdf does not depend on the hit point, so it must match bit for bit; with
// area sampling pdf_emitter() recomputes d²/cos from p + wi·distance, equal up to rounding.
TEST(LightTree, SamplePdfEqualsPdfEmitter) {
  Scene s = many_lights(20, 60, 30, false, 0.5f, 2.5f);
  s.environment.kind = Environment::Kind::Constant;
  s.environment.color = Vec3f(0.3f);
  PunctualLight sun;
  sun.type = PunctualLight::Type::Directional;
  sun.direction = normalize(Vec3f(0.3f, -1, 0.2f));
  s.lights.push_back(sun);
  for (LightSelection sel : {LightSelection::Tree, LightSelection::Power}) {
    LightSet lights(s, sel);
    Rng r(13, 0, 0);
    int solid = 0, area = 0, env = 0;
    for (int k = 0; k < 20000; ++k) {
      Vec3f p(rnd(r, -5, 5), rnd(r, 0, 3), rnd(r, -5, 5));
      Vec3f n = k % 3 ? rnd_dir(r) : Vec3f(0);
      LightSample ls;
      const bool bsdf_exact = k % 2 == 0;  // both ways of sampling a constant environment
      if (!lights.sample(p, n, {r.uniform(), r.uniform()}, &ls, bsdf_exact)) continue;
      if (ls.mesh >= 0) {
        float pdf = lights.pdf_emitter(uint32_t(ls.mesh), ls.triangle, p, n, p + ls.wi * ls.distance);
        if (lights.samples_by_solid_angle(uint32_t(ls.mesh), ls.triangle, p)) {
          ++solid;
          ASSERT_EQ(pdf, ls.pdf) << k;
        } else {
          ++area;
          ASSERT_NEAR(pdf, ls.pdf, 1e-4f * ls.pdf) << k;
        }
      } else if (!ls.delta) {
        ++env;
        ASSERT_EQ(lights.pdf_environment(ls.wi, n, bsdf_exact), ls.pdf);
      }
    }
    EXPECT_GT(solid, 1000);
    EXPECT_GT(area, 500);
    EXPECT_GT(env, 1000);
    std::printf("%s: %d solid-angle, %d area, %d environment samples checked\n",
                sel == LightSelection::Tree ? "tree" : "power", solid, area, env);
  }
}

// Far triangles are sampled by area without their solid angle (kAreaSamplingMaxSin2): one
// emissive triangle (equilateral, a quad's half, a sliver) seen from points just inside that rule's
// reach, the light's normal at θ_l = 0°, 30° and 60° to the point, the receiver facing the
// triangle. There the one-sample irradiance estimate is unbiased (its mean within 5 standard
// errors, from its own variance, plus 1e-4 relative for rounding of the closed form) and its
// relative variance, var / mean², stays below the 1 % light_set.h derives as the bound for the
// area estimator's extra factor up to θ_l = 60° (the receiver cosine adds little here; measured:
// at most 0.3 %). Just outside the rule's reach the same triangle is sampled by solid angle, unless
// its solid angle is below kMinSphericalSolidAngle (the sliver seen at 60°).
TEST(LightTree, FarTrianglesAreSampledByAreaWithLittleVariance) {
  const Vec3f shapes[3][3] = {{{1, 0, 0}, {-0.5f, 0, 0.866f}, {-0.5f, 0, -0.866f}},
                              {{-0.5f, 0, -0.5f}, {0.5f, 0, 0.5f}, {0.5f, 0, -0.5f}},
                              {{-1, 0, -0.1f}, {1, 0, 0}, {0, 0, 0.1f}}};
  for (const auto& shape : shapes) {
    Scene s;
    Mesh m;
    m.positions = {shape[0], shape[1], shape[2]};  // normal: -y (counter-clockwise from below)
    m.indices = {0, 1, 2};
    if (cross(shape[1] - shape[0], shape[2] - shape[0]).y > 0) std::swap(m.indices[1], m.indices[2]);
    m.material = 0;
    s.meshes.push_back(m);
    Material e;
    e.base_color = Vec3f(0);
    e.emissive = Vec3f(1);
    s.materials.push_back(e);
    const LightSet lights(s);
    const Vec3f c = (shape[0] + shape[1] + shape[2]) * (1.f / 3.f);
    float r2 = 0;
    for (const Vec3f& v : shape) r2 = std::max(r2, dot(v - c, v - c));
    const Vec3f a = s.meshes[0].vertex(0, 0), b = s.meshes[0].vertex(0, 1), cc = s.meshes[0].vertex(0, 2);
    for (float theta_deg : {0.f, 30.f, 60.f}) {
      const float theta = theta_deg * kPi / 180;
      const Vec3f dir(std::sin(theta), -std::cos(theta), 0);  // from the centroid toward p
      const float d_near = std::sqrt(r2 / 0.0026f), d_far = std::sqrt(r2 / 0.0024f);
      const Vec3f p_near = c + dir * d_near;
      EXPECT_EQ(lights.samples_by_solid_angle(0, 0, p_near),
                spherical_triangle_solid_angle(p_near, a, b, cc) >= kMinSphericalSolidAngle)
          << theta_deg;
      const Vec3f p = c + dir * d_far;
      ASSERT_FALSE(lights.samples_by_solid_angle(0, 0, p)) << theta_deg;
      const Vec3f n = -dir;
      const double exact = projected_solid_angle(p, n, a, b, cc);
      const int count = 200000;
      const Estimate est = estimate_irradiance(lights, p, n, count, 31);
      EXPECT_NEAR(est.mean, exact, 5 * std::sqrt(est.variance / count) + 1e-4 * exact) << theta_deg;
      const double rel_var = est.variance / (est.mean * est.mean);
      EXPECT_LT(rel_var, 0.01) << theta_deg;
      std::printf("θ_l %2.0f°: E %.6g (exact %.6g), relative variance %.4f\n", theta_deg, est.mean, exact, rel_var);
    }
  }
}

// One-sample irradiance estimates through LightSet converge to the brute-force sum over all 1200
// emitters and 60 punctual lights (Lambert's closed form per triangle), with the light tree and with
// power-proportional selection alike: within 5 standard errors of the mean (from the sample
// variance) plus 1e-3 relative for float rounding. Prints the variance of each.
TEST(LightTree, IrradianceMatchesBruteForceSum) {
  Scene s = many_lights(20, 60, 60, true);
  LightSet tree(s, LightSelection::Tree), power(s, LightSelection::Power);
  const Vec3f n(0, 1, 0);
  const int count = 200000;
  Rng r(17, 0, 0);
  double log_ratio = 0;
  const int points = 6;
  for (int k = 0; k < points; ++k) {
    Vec3f p(rnd(r, -4, 4), 0, rnd(r, -4, 4));
    const double exact = brute_force_irradiance(s, p, n);
    Estimate et = estimate_irradiance(tree, p, n, count, 100 + k);
    Estimate ep = estimate_irradiance(power, p, n, count, 200 + k);
    EXPECT_NEAR(et.mean, exact, 5 * std::sqrt(et.variance / count) + 1e-3 * exact) << "tree, point " << k;
    EXPECT_NEAR(ep.mean, exact, 5 * std::sqrt(ep.variance / count) + 1e-3 * exact) << "power, point " << k;
    EXPECT_LT(et.variance, ep.variance) << k;
    log_ratio += std::log(ep.variance / et.variance);
    std::printf("point (%.2f, 0, %.2f): E = %.4f; tree %.4f (var %.4g), power %.4f (var %.4g): %.1f× lower variance\n",
                p.x, p.z, exact, et.mean, et.variance, ep.mean, ep.variance, ep.variance / et.variance);
  }
  std::printf("geometric mean variance reduction over power selection: %.1f×\n", std::exp(log_ratio / points));
}

// A diffuse floor under a ceiling of 1600 small emitters and 40 punctual lights, rendered through the whole path tracer
// (light tree + spherical triangles + MIS with BSDF hits), against albedo/π × the brute-force
// irradiance. The camera is 0.1 above the origin with a narrow view, so its pixels all see the
// floor within 2e-3 of the origin (where E changes by well under 0.1 %). Tolerance: 5 standard
// errors of the 16-pixel mean (from the pixels' spread) plus 0.3 % for that footprint.
TEST(LightTree, RenderedFloorMatchesBruteForceSum) {
  Scene s = ceiling_grid(40, 40, 3);
  s.meshes.push_back(make_floor(20.f, 0.f, 1.f));
  s.meshes.back().material = 0;
  const double exact = 0.5 / kPi * brute_force_irradiance(s, {0, 0, 0}, {0, 1, 0});
  RenderSettings rs;
  rs.width = rs.height = 16;
  rs.spp = 256;
  rs.seed = 5;
  rs.progress = false;
  rs.path.max_depth = 1;
  Camera cam;
  cam.yfov = 0.02f;
  cam.camera_to_world = Mat4::look_at({0, 0.1f, 0}, {0, 0, 0}, {0, 0, -1});
  Film f = render(s, cam, rs);
  double sum = 0, sum2 = 0;
  for (int y = 6; y < 10; ++y)
    for (int x = 6; x < 10; ++x) {
      double v = luminance({f.radiance.at(x, y, 0), f.radiance.at(x, y, 1), f.radiance.at(x, y, 2)});
      sum += v;
      sum2 += v * v;
    }
  const double mean = sum / 16, spread = std::sqrt(std::max(0.0, sum2 / 16 - mean * mean));
  EXPECT_NEAR(mean, exact, 5 * spread / 4 + 3e-3 * exact);
  std::printf("floor radiance %.5f (pixel spread %.5f), brute force %.5f\n", mean, spread, exact);
}

// Build time and shape for 100k emitters (printed; the verdict is only about structure).
TEST(LightTree, BuildsOneHundredThousandEmitters) {
  Scene s = many_lights(100, 1000, 0, false, -20, 20);
  auto t0 = std::chrono::steady_clock::now();
  LightSet lights(s);
  auto t1 = std::chrono::steady_clock::now();
  ASSERT_EQ(lights.finite_light_count(), 100000u);
  // Four-child nodes over 100k leaves: at least (n − 1) / 3 of them (each adds at most three
  // leaves), at most n − 1 (one per binary interior node); at most 32 steps (two binary levels each).
  EXPECT_GE(lights.tree().node_count(), (100000u - 1) / 3);
  EXPECT_LE(lights.tree().node_count(), 100000u - 1);
  EXPECT_LE(lights.tree().max_depth(), 32);
  Rng r(21, 0, 0);
  auto t2 = std::chrono::steady_clock::now();
  const int draws = 100000;
  int found = 0;
  for (int i = 0; i < draws; ++i) {
    LightSample ls;
    Vec3f p(rnd(r, -10, 10), rnd(r, -10, 10), rnd(r, -10, 10));
    found += lights.sample(p, rnd_dir(r), {r.uniform(), r.uniform()}, &ls);
  }
  auto t3 = std::chrono::steady_clock::now();
  EXPECT_GT(found, draws / 2);
  std::printf("100k emitters: LightSet built in %.1f ms, tree depth %d; %.2f µs per sample()\n",
              std::chrono::duration<double, std::milli>(t1 - t0).count(), lights.tree().max_depth(),
              std::chrono::duration<double, std::micro>(t3 - t2).count() / draws);
}
