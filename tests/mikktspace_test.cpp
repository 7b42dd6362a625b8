// MikkTSpace: bit identity with the reference vectors in tests/data/mikktspace, properties on generated
// meshes, bad input.
#include "relief/mesh/mikktspace.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "relief/error.h"
#include "test_support.h"

namespace {

using relief::CornerTangent;
using relief::MikkTSpaceInput;
using relief::Vec2f;
using relief::Vec3f;

// --- OBJ exactly as FORMAT.md describes it: v / vt / vn / f v/vt/vn (1-based), # comments anywhere.
MikkTSpaceInput parse_obj(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  std::vector<Vec3f> v, vn;
  std::vector<Vec2f> vt;
  MikkTSpaceInput mesh;
  std::string line;
  auto next_float = [](const char*& p) {
    char* end = nullptr;
    const float x = std::strtof(p, &end);
    if (end == p) throw std::runtime_error("bad number in OBJ");
    p = end;
    return x;
  };
  while (std::getline(file, line)) {
    const char* p = line.c_str();
    while (*p == ' ' || *p == '\t') ++p;
    if (*p == '#' || *p == 0 || *p == '\r') continue;
    if (p[0] == 'v' && p[1] == ' ') {
      p += 2;
      const float x = next_float(p), y = next_float(p), z = next_float(p);
      v.emplace_back(x, y, z);
    } else if (p[0] == 'v' && p[1] == 't' && p[2] == ' ') {
      p += 3;
      const float x = next_float(p), y = next_float(p);
      vt.emplace_back(x, y);
    } else if (p[0] == 'v' && p[1] == 'n' && p[2] == ' ') {
      p += 3;
      const float x = next_float(p), y = next_float(p), z = next_float(p);
      vn.emplace_back(x, y, z);
    } else if (p[0] == 'f' && p[1] == ' ') {
      p += 2;
      int corners = 0;
      for (;;) {
        while (*p == ' ' || *p == '\t') ++p;
        if (*p == 0 || *p == '\r' || *p == '#') break;
        char* end = nullptr;
        const long a = std::strtol(p, &end, 10);
        if (*end != '/') throw std::runtime_error("bad face corner");
        const long b = std::strtol(end + 1, &end, 10);
        if (*end != '/') throw std::runtime_error("bad face corner");
        const long c = std::strtol(end + 1, &end, 10);
        p = end;
        mesh.positions.push_back(v.at(a - 1));
        mesh.texcoords.push_back(vt.at(b - 1));
        mesh.normals.push_back(vn.at(c - 1));
        ++corners;
      }
      mesh.face_sizes.push_back(static_cast<uint8_t>(corners));
    } else {
      throw std::runtime_error("unexpected OBJ line: " + line);
    }
  }
  return mesh;
}

struct RefCorner {
  int face, corner;
  float t[3];
  float sign;
};

std::vector<RefCorner> parse_reference(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  std::vector<RefCorner> r;
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty()) continue;
    RefCorner c{};
    const char* p = line.c_str();
    char* end = nullptr;
    c.face = static_cast<int>(std::strtol(p, &end, 10));
    c.corner = static_cast<int>(std::strtol(end, &end, 10));
    for (float& x : c.t) x = std::strtof(end, &end);
    c.sign = std::strtof(end, &end);
    r.push_back(c);
  }
  return r;
}

bool bits_equal(float a, float b) { return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b); }

TEST(MikkTSpace, MatchesReferenceVectorsBitForBit) {
  const std::filesystem::path dir = relief::test::test_data("mikktspace");
  ASSERT_TEST_DATA(dir);
  std::vector<std::filesystem::path> objs;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".obj") objs.push_back(entry.path());
  std::sort(objs.begin(), objs.end());
  ASSERT_FALSE(objs.empty());
  for (const auto& obj : objs) {
    const std::string name = obj.stem().string();
    SCOPED_TRACE(name);
    const MikkTSpaceInput mesh = parse_obj(obj.string());
    std::filesystem::path ref_path = obj;
    ref_path.replace_extension(".tangents.txt");
    const std::vector<RefCorner> ref = parse_reference(ref_path.string());
    const std::vector<CornerTangent> got = relief::compute_mikktspace(mesh);
    ASSERT_EQ(got.size(), ref.size());
    // Corner order of the reference file: faces in order, corners in order.
    std::vector<size_t> face_first(mesh.face_sizes.size());
    size_t c = 0;
    for (size_t f = 0; f < mesh.face_sizes.size(); ++f) face_first[f] = c, c += mesh.face_sizes[f];
    size_t identical = 0;
    double max_diff = 0;
    for (const RefCorner& r : ref) {
      const size_t i = face_first.at(r.face) + r.corner;
      const CornerTangent& g = got[i];
      EXPECT_EQ(g.sign, r.sign) << "face " << r.face << " corner " << r.corner;
      const float gt[3] = {g.tangent.x, g.tangent.y, g.tangent.z};
      bool same = bits_equal(g.sign, r.sign);
      for (int k = 0; k < 3; ++k) {
        const double d = std::fabs(double(gt[k]) - double(r.t[k]));
        max_diff = std::max(max_diff, d);
        EXPECT_LE(d, 1e-6) << "face " << r.face << " corner " << r.corner << " component " << k;
        same = same && bits_equal(gt[k], r.t[k]);
      }
      identical += same;
    }
    std::printf("%s: %zu corners, %zu bit-identical, max diff %.3g\n", name.c_str(), ref.size(), identical, max_diff);
    EXPECT_EQ(identical, ref.size()) << name << " is not bit-identical everywhere";
  }
}

// --- generated meshes

// A wavy height field over [0,1]^2 with analytic normals, as triangles (split 0-2) or as quads.
MikkTSpaceInput wavy_grid(int n, bool quads, bool mirror_u = false) {
  MikkTSpaceInput m;
  auto height = [](float x, float y) { return 0.15f * std::sin(6.0f * x) * std::cos(5.0f * y); };
  auto normal = [](float x, float y) {
    const float hx = 0.15f * 6.0f * std::cos(6.0f * x) * std::cos(5.0f * y);
    const float hy = -0.15f * 5.0f * std::sin(6.0f * x) * std::sin(5.0f * y);
    const float l = std::sqrt(hx * hx + hy * hy + 1.0f);
    return Vec3f(-hx / l, -hy / l, 1.0f / l);
  };
  auto corner = [&](int i, int j) {
    const float x = float(i) / n, y = float(j) / n;
    m.positions.emplace_back(x, y, height(x, y));
    m.normals.push_back(normal(x, y));
    m.texcoords.emplace_back(mirror_u ? 1.0f - x : x, y);
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (quads) {
        corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1);
        m.face_sizes.push_back(4);
      } else {
        corner(i, j), corner(i + 1, j), corner(i + 1, j + 1);
        corner(i, j), corner(i + 1, j + 1), corner(i, j + 1);
        m.face_sizes.push_back(3);
        m.face_sizes.push_back(3);
      }
    }
  return m;
}

float len(Vec3f v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }
float dotf(Vec3f a, Vec3f b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

void expect_valid(const MikkTSpaceInput& m, const std::vector<CornerTangent>& r) {
  ASSERT_EQ(r.size(), m.positions.size());
  for (size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(len(r[i].tangent), 1.0f, 1e-5f) << "corner " << i;
    EXPECT_NEAR(dotf(r[i].tangent, m.normals[i]), 0.0f, 1e-5f) << "corner " << i;
    EXPECT_TRUE(r[i].sign == 1.0f || r[i].sign == -1.0f);
  }
}

TEST(MikkTSpace, UnitOrthogonalAndSignFromUvWinding) {
  const MikkTSpaceInput m = wavy_grid(12, false);
  const auto r = relief::compute_mikktspace(m);
  expect_valid(m, r);
  for (const auto& c : r) {
    EXPECT_EQ(c.sign, 1.0f);
    EXPECT_GT(c.tangent.x, 0.7f);  // u runs along +x
  }
  const MikkTSpaceInput mm = wavy_grid(12, false, true);
  const auto rm = relief::compute_mikktspace(mm);
  expect_valid(mm, rm);
  for (const auto& c : rm) {
    EXPECT_EQ(c.sign, -1.0f);
    EXPECT_LT(c.tangent.x, -0.7f);
  }
}

TEST(MikkTSpace, RotatesWithTheMesh) {
  const MikkTSpaceInput m = wavy_grid(10, false);
  // Rotation about a skew axis (Rodrigues), applied to positions and normals.
  const Vec3f axis = [] {
    Vec3f a(0.3f, -0.5f, 0.8f);
    const float l = len(a);
    return Vec3f(a.x / l, a.y / l, a.z / l);
  }();
  const float ang = 0.9f, c = std::cos(ang), s = std::sin(ang);
  auto rot = [&](Vec3f v) {
    const Vec3f k = axis;
    const Vec3f kxv(k.y * v.z - k.z * v.y, k.z * v.x - k.x * v.z, k.x * v.y - k.y * v.x);
    const float kd = dotf(k, v) * (1 - c);
    return Vec3f(v.x * c + kxv.x * s + k.x * kd, v.y * c + kxv.y * s + k.y * kd, v.z * c + kxv.z * s + k.z * kd);
  };
  MikkTSpaceInput mr = m;
  for (auto& p : mr.positions) p = rot(p);
  for (auto& n : mr.normals) n = rot(n);
  const auto a = relief::compute_mikktspace(m);
  const auto b = relief::compute_mikktspace(mr);
  expect_valid(mr, b);
  for (size_t i = 0; i < a.size(); ++i) {
    const Vec3f ra = rot(a[i].tangent);
    EXPECT_NEAR(ra.x, b[i].tangent.x, 1e-5f);
    EXPECT_NEAR(ra.y, b[i].tangent.y, 1e-5f);
    EXPECT_NEAR(ra.z, b[i].tangent.z, 1e-5f);
    EXPECT_EQ(a[i].sign, b[i].sign);
  }
}

TEST(MikkTSpace, Deterministic) {
  const MikkTSpaceInput m = wavy_grid(60, false);
  const auto a = relief::compute_mikktspace(m);
  const auto b = relief::compute_mikktspace(m);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(CornerTangent)), 0);
}

TEST(MikkTSpace, SameResultOnOneThread) {
  // A mesh with seams, mirrored charts and quads, so that every phase has work.
  MikkTSpaceInput m = wavy_grid(70, true);
  for (size_t i = 0; i < m.texcoords.size(); ++i)
    if ((i / 4) % 7 == 3) m.texcoords[i].x = 2.0f - m.texcoords[i].x;
  const auto a = relief::compute_mikktspace(m);
  std::vector<CornerTangent> b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = relief::compute_mikktspace(m);
  }
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(CornerTangent)), 0);
}

TEST(MikkTSpace, QuadsAreProcessedAsQuads) {
  // One non-planar quad, and the same quad given as the two triangles of the reference's split (0-2 here,
  // the uv diagonals are equal and so are the position diagonals).
  MikkTSpaceInput q;
  q.face_sizes = {4};
  q.positions = {{0, 0, 0}, {1, 0, 0.3f}, {1, 1, 0}, {0, 1, 0.3f}};
  const Vec3f n = [] {
    Vec3f v(0.1f, -0.2f, 1.0f);
    const float l = len(v);
    return Vec3f(v.x / l, v.y / l, v.z / l);
  }();
  q.normals = {n, n, n, n};
  q.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  MikkTSpaceInput t;
  t.face_sizes = {3, 3};
  for (int c : {0, 1, 2, 0, 2, 3}) {
    t.positions.push_back(q.positions[c]);
    t.normals.push_back(q.normals[c]);
    t.texcoords.push_back(q.texcoords[c]);
  }
  const auto rq = relief::compute_mikktspace(q);
  const auto rt = relief::compute_mikktspace(t);
  expect_valid(q, rq);
  expect_valid(t, rt);
  const int map[6] = {0, 1, 2, 0, 2, 3};
  bool differs = false;
  for (int i = 0; i < 6; ++i)
    differs = differs || !bits_equal(rq[map[i]].tangent.x, rt[i].tangent.x) ||
              !bits_equal(rq[map[i]].tangent.y, rt[i].tangent.y) || !bits_equal(rq[map[i]].tangent.z, rt[i].tangent.z);
  std::printf("non-planar quad vs its pre-split triangles: %s\n", differs ? "results differ" : "results equal");
  // A quad corner shared by both triangles gets one space: both split triangles' corner 0 agree by design.
  EXPECT_EQ(rt[0].tangent.x, rt[3].tangent.x);

  // A quad whose two triangles have opposite uv winding (0-2 is the shorter uv diagonal): as a quad it gets
  // one sign (the larger uv area, the second triangle, wins), pre-split it keeps both.
  MikkTSpaceInput bq = q;
  bq.texcoords = {{0, 0}, {1, 0}, {1, 1}, {3, 1}};
  MikkTSpaceInput bt = t;
  for (int i = 0; i < 6; ++i) bt.texcoords[i] = bq.texcoords[map[i]];
  const auto rbq = relief::compute_mikktspace(bq);
  const auto rbt = relief::compute_mikktspace(bt);
  expect_valid(bq, rbq);
  expect_valid(bt, rbt);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(rbq[c].sign, -1.0f) << "corner " << c;
  EXPECT_EQ(rbt[1].sign, 1.0f);
  EXPECT_EQ(rbt[5].sign, -1.0f);
  bool bdiffers = false;
  for (int i = 0; i < 6; ++i) bdiffers = bdiffers || rbq[map[i]].sign != rbt[i].sign;
  std::printf("quad with mixed uv winding vs its pre-split triangles: %s\n", bdiffers ? "results differ" : "results equal");
  EXPECT_TRUE(bdiffers);

  // A quad grid as quads is valid everywhere too.
  const MikkTSpaceInput g = wavy_grid(8, true);
  expect_valid(g, relief::compute_mikktspace(g));
}

TEST(MikkTSpace, SurvivesNastyInput) {
  // Random small meshes from a tiny pool of values: many welds, degenerate triangles and quads, zero uv
  // areas, opposite windings, and a few NaNs. Only sanity is checked (the reference has no answer for NaN).
  uint32_t state = 12345;
  auto rnd = [&](int n) {
    state = state * 1664525u + 1013904223u;
    return static_cast<int>((state >> 8) % static_cast<uint32_t>(n));
  };
  const float pool[] = {0.0f, -0.0f, 1.0f, 0.5f, -1.0f, 2.0f};
  for (int iter = 0; iter < 300; ++iter) {
    MikkTSpaceInput m;
    const int faces = 1 + rnd(40);
    for (int f = 0; f < faces; ++f) {
      const int k = 3 + rnd(2);
      m.face_sizes.push_back(static_cast<uint8_t>(k));
      for (int c = 0; c < k; ++c) {
        auto pick = [&] { return pool[rnd(6)]; };
        m.positions.emplace_back(pick(), pick(), pick());
        m.normals.emplace_back(pick(), pick(), 1.0f);
        m.texcoords.emplace_back(pick(), pick());
      }
    }
    if (iter % 10 == 0) m.positions[rnd(static_cast<int>(m.positions.size()))].y = std::nanf("");
    const auto r = relief::compute_mikktspace(m);
    ASSERT_EQ(r.size(), m.positions.size());
    for (const auto& c : r) ASSERT_TRUE(c.sign == 1.0f || c.sign == -1.0f);
    const auto r2 = relief::compute_mikktspace(m);
    ASSERT_EQ(std::memcmp(r.data(), r2.data(), r.size() * sizeof(CornerTangent)), 0);
  }
}

TEST(MikkTSpace, RejectsBadInput) {
  MikkTSpaceInput five;
  five.face_sizes = {5};
  five.positions.assign(5, Vec3f(0, 0, 0));
  five.normals.assign(5, Vec3f(0, 0, 1));
  five.texcoords.assign(5, Vec2f(0, 0));
  EXPECT_THROW(relief::compute_mikktspace(five), relief::Error);

  MikkTSpaceInput mismatch = wavy_grid(2, false);
  mismatch.normals.pop_back();
  EXPECT_THROW(relief::compute_mikktspace(mismatch), relief::Error);
  MikkTSpaceInput mismatch2 = wavy_grid(2, false);
  mismatch2.texcoords.push_back(Vec2f(0, 0));
  EXPECT_THROW(relief::compute_mikktspace(mismatch2), relief::Error);

  EXPECT_TRUE(relief::compute_mikktspace(MikkTSpaceInput{}).empty());
}

}  // namespace
