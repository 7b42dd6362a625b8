// Spherical triangle sampling (lights/spherical_triangle.*): the closed-form solid angle against
// Monte Carlo, sampled directions inside the triangle, and their uniformity over its solid angle.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <vector>

#include "relief/math/distribution.h"
#include "relief/math/rng.h"
#include "relief/lights/spherical_triangle.h"

using namespace relief;

namespace {

struct Tri {
  Vec3f a, b, c;
};

// Möller–Trumbore in double: does the ray from p along d hit the triangle? `slack` widens the
// barycentric bounds (relative), for directions that lie on an edge up to rounding.
bool hits(Vec3f p, Vec3f d, const Tri& t, double slack = 0) {
  auto sub = [](Vec3f x, Vec3f y) { return std::array<double, 3>{double(x.x) - y.x, double(x.y) - y.y, double(x.z) - y.z}; };
  auto crs = [](std::array<double, 3> x, std::array<double, 3> y) {
    return std::array<double, 3>{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
  };
  auto dt = [](std::array<double, 3> x, std::array<double, 3> y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const std::array<double, 3> dd{d.x, d.y, d.z};
  const auto e1 = sub(t.b, t.a), e2 = sub(t.c, t.a);
  const auto pv = crs(dd, e2);
  const double det = dt(e1, pv);
  if (det == 0) return false;
  const auto tv = sub(p, t.a);
  const double u = dt(tv, pv) / det;
  const auto qv = crs(tv, e1);
  const double v = dt(dd, qv) / det;
  const double dist = dt(e2, qv) / det;
  return u >= -slack && v >= -slack && u + v <= 1 + slack && dist > 0;
}

// A few triangles and viewpoints: small and far, large and near (solid angle close to 2π), thin,
// seen edge-on-ish, and the octant triangle whose solid angle is exactly 4π/8.
struct Case {
  const char* name;
  Vec3f p;
  Tri t;
};
std::vector<Case> cases() {
  return {
      {"octant", {0, 0, 0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
      {"medium", {0.1f, -0.2f, 0.3f}, {{-1, 2, -1}, {1.5f, 2, -0.5f}, {0, 2.5f, 1}}},
      {"near_large", {0.f, 0.05f, 0.f}, {{-10, 0, -10}, {10, 0, -10}, {0, 0, 15}}},
      {"thin", {0, 0, 0}, {{-1, 1, 0}, {1, 1, 0.02f}, {1, 1.01f, 0.f}}},
      {"grazing", {0, 0.1f, 0}, {{1, 0, -1}, {3, 0, -1}, {2, 0, 1}}},
      {"small", {0, 0, 0}, {{0, 5, 0}, {0.1f, 5, 0}, {0, 5, 0.1f}}},
  };
}


// SphericalTriangle::sample as first written, in plain double arithmetic (Arvo 1995, fig. 2, with
// the angle at A from cross products): the definition its lane code must match bit for bit.
struct D3r {
  double x, y, z;
};
D3r sub(D3r a, D3r b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3r add(D3r a, D3r b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3r mul(D3r a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dotd(D3r a, D3r b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3r crossd(D3r a, D3r b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
D3r unit(D3r a, double la) { return la > 0 ? mul(a, 1.0 / la) : D3r{0, 0, 0}; }
D3r normd(D3r a) { return unit(a, std::sqrt(dotd(a, a))); }
D3r orth(D3r x, D3r y) { return normd(sub(x, mul(y, dotd(x, y)))); }
bool reference_sample(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2, Vec2f u, Vec3f* dir) {
  const D3r pd{p.x, p.y, p.z};
  const D3r a = sub({v0.x, v0.y, v0.z}, pd), b = sub({v1.x, v1.y, v1.z}, pd), c = sub({v2.x, v2.y, v2.z}, pd);
  const double la = std::sqrt(dotd(a, a)), lb = std::sqrt(dotd(b, b)), lc = std::sqrt(dotd(c, c));
  // The solid angle in double (Van Oosterom & Strackee), as the constructor computes it.
  const double num = std::fabs(dotd(a, crossd(b, c)));
  const double den0 = la * lb * lc + dotd(a, b) * lc + dotd(a, c) * lb + dotd(b, c) * la;
  const double omega = 2.0 * std::atan2(num, den0);
  const double area = std::isfinite(omega) ? std::max(omega, 0.0) : 0.0;
  if (!(float(area) > 0)) return false;
  const D3r A = unit(a, la), B = unit(b, lb), C = unit(c, lc);
  const D3r ab = crossd(A, B), ac = crossd(A, C);
  const double norm = std::sqrt(dotd(ab, ab) * dotd(ac, ac));
  if (!(norm > 0)) return false;
  const double cos_alpha = dotd(ab, ac) / norm, sin_alpha = std::fabs(dotd(A, crossd(B, C))) / norm;
  const double area_hat = double(std::clamp(u.x, 0.f, 1.f)) * area;
  const double sin_hat = std::sin(area_hat), cos_hat = std::cos(area_hat);
  const double s = sin_hat * cos_alpha - cos_hat * sin_alpha, t = cos_hat * cos_alpha + sin_hat * sin_alpha;
  const double cos_c = dotd(A, B);
  const double uu = t - cos_alpha, vv = s + sin_alpha * cos_c;
  const double den = (vv * s + uu * t) * sin_alpha;
  double q = den != 0 ? ((vv * t - uu * s) * cos_alpha - vv) / den : 1.0;
  q = std::clamp(q, -1.0, 1.0);
  const D3r C_hat = add(mul(A, q), mul(orth(C, A), std::sqrt(std::max(0.0, 1 - q * q))));
  const double z = 1 - double(std::clamp(u.y, 0.f, 1.f)) * (1 - dotd(C_hat, B));
  const D3r P = add(mul(B, z), mul(orth(C_hat, B), std::sqrt(std::max(0.0, 1 - z * z))));
  const double lp = std::sqrt(dotd(P, P));
  if (!(lp > 0 && lp < INFINITY)) return false;
  const D3r Pn = mul(P, 1.0 / lp);
  *dir = normalize(Vec3f(float(Pn.x), float(Pn.y), float(Pn.z)));
  return true;
}
}  // namespace

TEST(SphericalTriangle, OctantIsAnEighthOfTheSphere) {
  EXPECT_NEAR(spherical_triangle_solid_angle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 0.5f * kPi, 1e-6f);
  // Orientation and winding do not matter; degenerate ones give 0.
  EXPECT_NEAR(spherical_triangle_solid_angle({0, 0, 0}, {0, 0, 2}, {0, 3, 0}, {1, 0, 0}), 0.5f * kPi, 1e-6f);
  EXPECT_EQ(spherical_triangle_solid_angle({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 1}), 0.f);
  Vec3f d;
  EXPECT_FALSE(sample_spherical_triangle({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {0.5f, 0.5f}, &d));
}

// The closed form against the fraction of uniform sphere directions that hit the triangle. That
// fraction is binomial: with N directions and hit probability f = Ω/4π, the estimate 4π·k/N has
// standard deviation 4π·sqrt(f(1−f)/N); the test allows 5 of those.
TEST(SphericalTriangle, SolidAngleAgreesWithMonteCarlo) {
  const int n = 400000;
  for (const Case& c : cases()) {
    Rng rng(7, 0, 0);
    int k = 0;
    for (int i = 0; i < n; ++i) {
      Vec3f d = sample_uniform_sphere({rng.uniform(), rng.uniform()});
      k += hits(c.p, d, c.t);
    }
    const double omega = spherical_triangle_solid_angle(c.p, c.t.a, c.t.b, c.t.c);
    const double f = omega / (4 * M_PI);
    const double sigma = 4 * M_PI * std::sqrt(f * (1 - f) / n);
    const double estimate = 4 * M_PI * k / n;
    EXPECT_NEAR(estimate, omega, 5 * sigma + 1e-6) << c.name;
    std::printf("%-10s solid angle %.6f sr, Monte Carlo %.6f ± %.6f\n", c.name, omega, estimate, sigma);
  }
}

// Samples land in the triangle, report the same solid angle, and are uniform over it: the triangle
// is split twice at its edge midpoints into 16 sub-triangles, each of which should receive the
// fraction Ω_k / Ω of the samples. Counts are binomial; each must be within 5 standard deviations
// (plus 3 for the discreteness of small counts), and Pearson's χ² over the 16 cells (15 degrees of
// freedom) must stay below 50 (p ≈ 1e-5).
TEST(SphericalTriangle, SamplesAreInsideAndUniform) {
  const int n = 200000;
  for (const Case& c : cases()) {
    std::vector<Tri> sub{c.t};
    for (int level = 0; level < 2; ++level) {
      std::vector<Tri> next;
      for (const Tri& t : sub) {
        Vec3f ab = (t.a + t.b) * 0.5f, bc = (t.b + t.c) * 0.5f, ca = (t.c + t.a) * 0.5f;
        next.push_back({t.a, ab, ca});
        next.push_back({ab, t.b, bc});
        next.push_back({ca, bc, t.c});
        next.push_back({ab, bc, ca});
      }
      sub = next;
    }
    const float omega = spherical_triangle_solid_angle(c.p, c.t.a, c.t.b, c.t.c);
    std::vector<double> expected(sub.size());
    double total = 0;
    for (size_t k = 0; k < sub.size(); ++k) total += expected[k] = spherical_triangle_solid_angle(c.p, sub[k].a, sub[k].b, sub[k].c);
    EXPECT_NEAR(total, omega, 1e-5 * omega) << c.name;
    std::vector<int> count(sub.size(), 0);
    Rng rng(11, 0, 0);
    int outside = 0, unassigned = 0;
    for (int i = 0; i < n; ++i) {
      Vec3f d;
      float om = -1;
      ASSERT_TRUE(sample_spherical_triangle(c.p, c.t.a, c.t.b, c.t.c, {rng.uniform(), rng.uniform()}, &d, &om)) << c.name;
      ASSERT_EQ(om, omega) << c.name;  // bit for bit: the pdf is 1/Ω in sampling and evaluation alike
      ASSERT_NEAR(length(d), 1.f, 1e-5f);
      if (!hits(c.p, d, c.t, 1e-4)) ++outside;
      size_t k = 0;
      while (k < sub.size() && !hits(c.p, d, sub[k])) ++k;
      if (k == sub.size()) {
        ++unassigned;  // on a shared edge up to rounding
        continue;
      }
      ++count[k];
    }
    EXPECT_EQ(outside, 0) << c.name;
    EXPECT_LE(unassigned, n / 10000) << c.name;
    double chi2 = 0;
    for (size_t k = 0; k < sub.size(); ++k) {
      const double f = expected[k] / total, mean = n * f, sd = std::sqrt(n * f * (1 - f));
      EXPECT_NEAR(count[k], mean, 5 * sd + 3) << c.name << " sub-triangle " << k;
      chi2 += (count[k] - mean) * (count[k] - mean) / mean;
    }
    EXPECT_LT(chi2, 50) << c.name;
    EXPECT_FLOAT_EQ(spherical_triangle_pdf(omega), 1 / omega);
    std::printf("%-10s chi2 %.1f (15 dof), %d on edges\n", c.name, chi2, unassigned);
  }
}

// The lane code of SphericalTriangle::sample against its definition (reference_sample above), bit
// for bit: the cases above and random triangles around random points at scales from 1e-3 to 1e3,
// with u at the ends of [0, 1) too.
TEST(SphericalTriangle, SampleIsItsDefinitionBitForBit) {
  auto bits = [](float f) { return std::bit_cast<uint32_t>(f); };
  Rng rng(23, 0, 0);
  int sampled = 0, checked = 0;
  auto check = [&](Vec3f p, const Tri& t, Vec2f u) {
    Vec3f d(7.f), r(7.f);
    const bool ok = SphericalTriangle(p, t.a, t.b, t.c).sample(u, &d);
    ASSERT_EQ(ok, reference_sample(p, t.a, t.b, t.c, u, &r));
    if (ok) {
      ASSERT_EQ(bits(d.x), bits(r.x));
      ASSERT_EQ(bits(d.y), bits(r.y));
      ASSERT_EQ(bits(d.z), bits(r.z));
      ++sampled;
    }
    ++checked;
  };
  for (const Case& c : cases())
    for (Vec2f u : {Vec2f(0.f, 0.f), Vec2f(0x1.fffffep-1f, 0x1.fffffep-1f), Vec2f(0.5f, 0.25f)}) check(c.p, c.t, u);
  auto random_point = [&](float scale) {
    return Vec3f(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f) * (2.f * scale);
  };
  for (int i = 0; i < 20000; ++i) {
    const float scale = std::exp2(rng.uniform() * 20.f - 10.f);
    const Vec3f p = random_point(scale);
    const Tri t{random_point(scale), random_point(scale), random_point(scale)};
    check(p, t, Vec2f(rng.uniform(), rng.uniform()));
  }
  EXPECT_EQ(checked, 18 + 20000);
  EXPECT_GT(sampled, 19000);  // nearly all random triangles are sampled (not degenerate)
}
