// MikkTSpace applied to relief meshes: vertex splitting, the v-up convention, quads, and agreement
// with analytic tangents and with the UV-derivative fallback.
#include "relief/mesh/mesh_tangents.h"

#include <gtest/gtest.h>

#include "relief/error.h"
#include "relief/mesh/uv_derivative_tangent.h"
#include "relief/scene/mesh_shapes.h"

using namespace relief;

TEST(MeshTangents, SphereMatchesAnalyticTangents) {
  Mesh m = make_uv_sphere({0, 0, 0}, 1, 32, 16);
  Mesh analytic = m;
  m.tangents.clear();
  ASSERT_TRUE(add_mikktspace_tangents(m, 0));
  ASSERT_EQ(m.tangents.size(), m.positions.size());
  EXPECT_GE(m.positions.size(), analytic.positions.size());
  // Away from the poles the averaged tangent is the analytic ∂P/∂u direction, sign +1.
  int checked = 0;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    if (std::fabs(m.positions[i].y) > 0.8f) continue;
    Vec3f p = m.positions[i];
    Vec3f expected = normalize(Vec3f(-p.z, 0, p.x)) * -1.f;  // ∂P/∂u for P = (sinθ cosφ, cosθ, -sinθ sinφ)
    EXPECT_GT(dot(normalize(m.tangents[i].xyz()), expected), 0.99f) << i;
    EXPECT_EQ(m.tangents[i].w, 1.f);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(MeshTangents, SignAgreesWithUvDerivativeFallback) {
  // Both paths must use the same v-up convention: per triangle the signs agree, plain and mirrored.
  for (bool mirrored : {false, true}) {
    Mesh m = make_floor(1, 0, 1);
    if (mirrored)
      for (Vec2f& uv : m.uv0) uv.x = 1 - uv.x;
    m.tangents.clear();
    ASSERT_TRUE(add_mikktspace_tangents(m, 0));
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      Vec4f fallback = uv_derivative_tangent(m, t, 0, {0, 1, 0});
      EXPECT_EQ(m.tangents[m.indices[3 * t]].w, fallback.w);
      EXPECT_GT(dot(m.tangents[m.indices[3 * t]].xyz(), fallback.xyz()), 0.999f);
    }
    EXPECT_EQ(m.tangents[0].w, mirrored ? -1.f : 1.f);
  }
}

TEST(MeshTangents, MirroredIslandsSplitSharedVertices) {
  // Two quads sharing an edge; the right one has mirrored u, so the shared vertices split.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  m.normals.assign(6, {0, 0, 1});
  m.uv0 = {{0, 1}, {1, 1}, {0, 1}, {0, 0}, {1, 0}, {0, 0}};  // glTF uv: v down
  m.indices = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
  m.face_sizes = {4, 4};
  ASSERT_TRUE(add_mikktspace_tangents(m, 0));
  EXPECT_EQ(m.positions.size(), 8u);  // vertices 1 and 4 are split
  EXPECT_EQ(m.indices.size(), 12u);
  for (uint32_t t = 0; t < 4; ++t) {
    float expect_sign = t < 2 ? 1.f : -1.f;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(m.tangents[m.indices[3 * t + c]].w, expect_sign) << t;
  }
}

TEST(MeshTangents, MissingUvSetIsRefusedWithoutChange) {
  Mesh m = make_floor(1, 0, 1);
  m.uv1.clear();
  const size_t n = m.positions.size();
  EXPECT_FALSE(add_mikktspace_tangents(m, 1));
  EXPECT_EQ(m.positions.size(), n);
}

TEST(MeshTangents, FlatNormalsWhenMeshHasNone) {
  Mesh m = make_floor(1, 0, 1);
  m.normals.clear();
  m.tangents.clear();
  MikkTSpaceInput in = mikktspace_input(m, 0);
  for (Vec3f n : in.normals) EXPECT_NEAR(n.y, 1.f, 1e-6f);
  ASSERT_TRUE(add_mikktspace_tangents(m, 0));
  EXPECT_TRUE(m.normals.empty());
  for (const Vec4f& t : m.tangents) EXPECT_NEAR(std::fabs(t.x), 1.f, 1e-6f);
}

TEST(MeshTangents, ParseSource) {
  EXPECT_EQ(parse_tangent_source("file"), TangentSource::File);
  EXPECT_EQ(parse_tangent_source("mikktspace"), TangentSource::MikkTSpace);
  EXPECT_EQ(parse_tangent_source("uv-derivative"), TangentSource::UvDerivative);
  EXPECT_THROW(parse_tangent_source("magic"), Error);
}
