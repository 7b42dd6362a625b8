// Tangent space, normal-map decoding, the glTF scale rule and the shading-normal repair rule.
#include "relief/shading/shading_frame.h"

#include <gtest/gtest.h>

#include <random>

#include "relief/math/transform.h"

using namespace relief;

namespace {

void expect_near(Vec3f a, Vec3f b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

Vec3f random_unit(std::mt19937& g) {
  std::normal_distribution<float> d;
  return normalize(Vec3f(d(g), d(g), d(g)));
}

}  // namespace

TEST(TangentFrame, SignPlusOneGivesRightHandedBasis) {
  TangentFrame f = make_tangent_frame({0, 0, 1}, {1, 0, 0}, +1);
  expect_near(f.t, {1, 0, 0}, 1e-7f);
  expect_near(f.b, {0, 1, 0}, 1e-7f);  // B = cross(N, T) = cross(z, x) = y
  expect_near(f.n, {0, 0, 1}, 1e-7f);
}

TEST(TangentFrame, SignMinusOneMirrorsBitangent) {
  TangentFrame f = make_tangent_frame({0, 0, 1}, {1, 0, 0}, -1);
  expect_near(f.b, {0, -1, 0}, 1e-7f);
  // A tangent-space normal tilted toward +Y follows the mirrored bitangent.
  Vec3f w = apply_tangent_space_normal(f, normalize(Vec3f(0, 0.5f, 1)));
  EXPECT_LT(w.y, 0);
}

TEST(TangentFrame, GramSchmidtRemovesNormalComponent) {
  std::mt19937 g(7);
  for (int i = 0; i < 1000; ++i) {
    Vec3f n = random_unit(g), t = random_unit(g) * 3.f;
    if (length(cross(n, t)) < 0.1f) continue;
    TangentFrame f = make_tangent_frame(n, t, i % 2 ? 1.f : -1.f);
    // One float Gram-Schmidt step leaves a residual of a few ulps times |t| / |t_perp| (<= 30 here).
    EXPECT_NEAR(dot(f.t, f.n), 0, 1e-5f);
    EXPECT_NEAR(length(f.t), 1, 1e-6f);
    EXPECT_NEAR(dot(f.b, f.t), 0, 1e-6f);
    EXPECT_NEAR(length(f.b), 1, 1e-6f);
    // T' is the normalised projection: it still points along the original tangent's in-plane part.
    EXPECT_GT(dot(f.t, t), 0);
    expect_near(f.b, cross(f.n, f.t) * (i % 2 ? 1.f : -1.f), 1e-6f);
  }
}

TEST(TangentFrame, DegenerateTangentStillOrthonormal) {
  TangentFrame f = make_tangent_frame({0, 1, 0}, {0, 2, 0}, 1);
  EXPECT_NEAR(length(f.t), 1, 1e-6f);
  EXPECT_NEAR(dot(f.t, f.n), 0, 1e-6f);
}

TEST(NormalDecode, FlatTexelIsPlusZ) {
  expect_near(decode_normal_texel({0.5f, 0.5f, 1, 1}, 3, 1, false), {0, 0, 1}, 1e-7f);
}

TEST(NormalDecode, RedTexelIsPlusX) {
  expect_near(decode_normal_texel({1, 0.5f, 0.5f, 1}, 3, 1, false), {1, 0, 0}, 1e-7f);
}

TEST(NormalDecode, DirectXConventionFlipsGreen) {
  Vec3f gl = decode_normal_texel({0.5f, 0.8f, 0.9f, 1}, 3, 1, false);
  Vec3f dx = decode_normal_texel({0.5f, 0.8f, 0.9f, 1}, 3, 1, true);
  EXPECT_GT(gl.y, 0);
  EXPECT_NEAR(dx.y, -gl.y, 1e-7f);
}

TEST(NormalDecode, TwoChannelReconstructsZ) {
  Vec3f n = decode_normal_texel({0.8f, 0.4f, 0, 1}, 2, 1, false);
  float x = 0.6f, y = -0.2f;
  expect_near(n, normalize(Vec3f(x, y, std::sqrt(1 - x * x - y * y))), 1e-6f);
}

TEST(NormalDecode, GltfScaleRule) {
  // glTF: scaledNormal = normalize((sampled * 2 - 1) * vec3(scale, scale, 1)).
  Vec4f texel{0.75f, 0.6f, 0.9f, 1};
  Vec3f raw{0.5f, 0.2f, 0.8f};
  for (float scale : {0.f, 0.5f, 1.f, 2.f}) {
    Vec3f n = decode_normal_texel(texel, 3, scale, false);
    expect_near(n, normalize(Vec3f(raw.x * scale, raw.y * scale, raw.z)), 1e-6f);
  }
  // Scale 0 flattens the map completely.
  expect_near(decode_normal_texel(texel, 3, 0, false), {0, 0, 1}, 1e-7f);
}

TEST(NormalMap, WorldNormalIsTbnTimesTangentSpaceNormal) {
  TangentFrame f = make_tangent_frame(normalize(Vec3f(0, 1, 1)), {1, 0, 0}, 1);
  Vec3f n_ts = normalize(Vec3f(0.3f, -0.2f, 0.9f));
  Vec3f w = apply_tangent_space_normal(f, n_ts);
  expect_near(w, normalize(f.t * n_ts.x + f.b * n_ts.y + f.n * n_ts.z), 1e-6f);
}

TEST(NormalMap, TextureRotationTurnsTheTangentFrame) {
  TangentFrame f = make_tangent_frame({0, 0, 1}, {1, 0, 0}, 1);
  TextureTransform xf;
  xf.rotation = kPi / 2;
  TangentFrame r = transform_tangent_frame(f, xf);
  // uv' = R uv with R = [c -s; s c]: the texture's u axis is mesh direction R^-1 (1,0) = (0,-1) in
  // UV, i.e. up the image, which is +B.
  expect_near(r.t, {0, 1, 0}, 1e-6f);
  EXPECT_NEAR(dot(r.t, r.b), 0, 1e-6f);
  expect_near(cross(r.n, r.t), r.b, 1e-6f);  // handedness kept
}

TEST(RepairRule, KeepsGoodNormal) {
  Vec3f ng{0, 0, 1}, ns = normalize(Vec3f(0.2f, 0, 1)), wo = normalize(Vec3f(0.1f, 0, 1));
  expect_near(repair_shading_normal(ns, ng, wo), ns, 0);
}

TEST(RepairRule, MirrorsAwayFacingNormalTowardViewer) {
  std::mt19937 g(11);
  int repaired = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3f ng{0, 0, 1};
    Vec3f ns = random_unit(g);
    if (ns.z < 0.05f) continue;  // shading normals above the surface
    Vec3f wo = random_unit(g);
    if (wo.z < 0.3f) continue;   // non-grazing views: the mirror alone must suffice
    if (dot(ns, wo) >= kShadingNormalMargin) continue;
    ++repaired;
    Vec3f r = repair_shading_normal(ns, ng, wo);
    EXPECT_GE(dot(r, wo), kShadingNormalMargin);                 // faces the viewer
    EXPECT_NEAR(dot(r, ng), dot(ns, ng), 1e-5f);                 // keeps its Ng component
    EXPECT_NEAR(dot(r, normalize(cross(ns, ng))), 0.f, 1e-5f);   // in the plane of ns and Ng
    EXPECT_NEAR(length(r), 1, 1e-5f);
  }
  EXPECT_GT(repaired, 100);
}

TEST(RepairRule, NotGlslReflect) {
  // GLSL reflect(ns, ng) = ns - 2(ns·ng)ng would point below the surface; the rule must not.
  Vec3f ng{0, 0, 1}, ns = normalize(Vec3f(0.9f, 0, 0.3f)), wo = normalize(Vec3f(-0.8f, 0, 0.6f));
  Vec3f r = repair_shading_normal(ns, ng, wo);
  EXPECT_GT(r.z, 0);
  EXPECT_NEAR(r.x, -ns.x, 1e-6f);
}

TEST(RepairRule, GrazingViewTiltsTowardNg) {
  std::mt19937 g(5);
  for (int i = 0; i < 5000; ++i) {
    Vec3f ng{0, 0, 1};
    Vec3f ns = random_unit(g);
    if (ns.z < 0.05f) continue;
    Vec3f wo = random_unit(g);
    if (wo.z < 0.01f || wo.z > 0.3f) continue;
    Vec3f r = repair_shading_normal(ns, ng, wo);
    EXPECT_GE(dot(r, wo), kShadingNormalMargin * 0.999f);
    EXPECT_GT(r.z, 0);
    EXPECT_NEAR(length(r), 1, 1e-5f);
  }
}

TEST(Transform, NormalsUseInverseTransposeAndMirroring) {
  Mat4 s = Mat4::scale({2, 1, 1});
  // The plane x = y has normal (1,-1,0)/√2; scaled by 2 in x it becomes x = 2y, normal (1,-2,0)/√5.
  Vec3f n = normalize(s.normal(normalize(Vec3f(1, -1, 0))));
  expect_near(n, normalize(Vec3f(1, -2, 0)), 1e-6f);
  Mat4 mirror = Mat4::scale({-1, 1, 1});
  EXPECT_LT(mirror.determinant3(), 0);
  expect_near(normalize(mirror.normal({1, 0, 0})), {-1, 0, 0}, 1e-6f);
}

TEST(Transform, InverseRoundTrips) {
  Mat4 m = Mat4::translate({1, 2, 3}) * Mat4::rotate_quaternion(0.2f, 0.3f, 0.1f, std::sqrt(1 - 0.14f)) *
           Mat4::scale({2, 3, 0.5f});
  Mat4 id = m * m.inverse();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(id.m[r][c], r == c ? 1.f : 0.f, 1e-5f);
}

TEST(ValidReflection, KeepsNormalsWhoseReflectionIsAbove) {
  Vec3f ng{0, 0, 1}, ns = normalize(Vec3f(0.2f, 0, 1)), wo{0, 0, 1};
  expect_near(ensure_valid_reflection(ns, ng, wo), ns, 0);
}

TEST(ValidReflection, LiftsReflectionAboveTheSurface) {
  std::mt19937 g(3);
  int changed = 0;
  for (int i = 0; i < 20000; ++i) {
    Vec3f ng{0, 0, 1};
    Vec3f ns = random_unit(g), wo = random_unit(g);
    if (ns.z < 0.05f || wo.z < 0.05f) continue;
    ns = repair_shading_normal(ns, ng, wo);
    Vec3f r = ensure_valid_reflection(ns, ng, wo);
    Vec3f refl = r * (2 * dot(r, wo)) - wo;
    EXPECT_GE(refl.z, std::min(kReflectionMargin, wo.z) - 1e-4f);
    EXPECT_NEAR(length(r), 1, 1e-5f);
    if (length(r - ns) > 1e-6f) {
      ++changed;
      EXPECT_NEAR(dot(r, normalize(cross(ns, ng))), 0.f, 1e-5f);  // stays in the plane of ns and Ng
      EXPECT_GT(r.z, ns.z);                                        // only ever tilts toward Ng
      // Minimal: the reflection sits at the margin, not far above it.
      EXPECT_LT(refl.z, std::min(kReflectionMargin, wo.z) + 2e-3f);
    }
  }
  EXPECT_GT(changed, 1000);
}
