#include "relief/scene/mesh_shapes.h"

#include <array>
#include <cmath>

#include "relief/math/frame.h"

namespace relief {

Mesh make_parametric_mesh(const std::function<Vec3f(float, float)>& P, int nu, int nv, Vec2f uv_scale) {
  Mesh m;
  const float h = 1e-4f;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      float u = float(i) / nu, v = float(j) / nv;
      // Derivatives by central differences, evaluated slightly inside [0,1] so poles have a direction.
      float ud = std::clamp(u, 2 * h, 1 - 2 * h), vd = std::clamp(v, 2 * h, 1 - 2 * h);
      Vec3f pu = P(ud + h, vd) - P(ud - h, vd);
      Vec3f pv_up = P(ud, vd - h) - P(ud, vd + h);
      Vec3f n = normalize(cross(pu, pv_up));
      m.positions.push_back(P(u, v));
      m.normals.push_back(n);
      m.tangents.push_back({normalize(pu - n * dot(n, pu)), 1.f});
      m.uv0.push_back({u * uv_scale.x, v * uv_scale.y});
    }
  auto id = [&](int i, int j) { return uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      uint32_t a = id(i, j), b = id(i + 1, j), c = id(i, j + 1), d = id(i + 1, j + 1);
      for (auto tri : {std::array<uint32_t, 3>{a, c, b}, std::array<uint32_t, 3>{b, c, d}}) {
        Vec3f e = cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]);
        if (!(dot(e, e) > 0)) continue;  // collapsed at a pole
        Vec3f navg = m.normals[tri[0]] + m.normals[tri[1]] + m.normals[tri[2]];
        if (dot(e, navg) < 0) std::swap(tri[1], tri[2]);
        m.indices.insert(m.indices.end(), tri.begin(), tri.end());
      }
    }
  return m;
}

Mesh make_uv_sphere(Vec3f c, float r, int nu, int nv) {
  Mesh m = make_parametric_mesh(
      [&](float u, float v) {
        float phi = 2 * kPi * u, theta = kPi * v;
        return c + Vec3f(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)) * r;
      },
      nu, nv);
  m.name = "sphere";
  return m;
}

Mesh make_torus(Vec3f c, float major, float minor, int nu, int nv) {
  Mesh m = make_parametric_mesh(
      [&](float u, float v) {
        float phi = 2 * kPi * u, psi = 2 * kPi * v;
        float ring = major + minor * std::cos(psi);
        return c + Vec3f(ring * std::cos(phi), -minor * std::sin(psi), -ring * std::sin(phi));
      },
      nu, nv, {4, 1});
  m.name = "torus";
  return m;
}

Mesh make_floor(float half, float height, float tiles) {
  Mesh m = make_parametric_mesh([&](float u, float v) { return Vec3f(-half + 2 * half * u, height, -half + 2 * half * v); },
                                1, 1, {tiles, tiles});
  m.name = "floor";
  return m;
}

Mesh make_quad(Vec3f center, Vec3f normal, float size) {
  Frame f = Frame::from_normal(normal);
  Mesh m = make_parametric_mesh(
      [&](float u, float v) { return center + f.t * ((u - 0.5f) * size) - f.b * ((v - 0.5f) * size); }, 1, 1);
  // make_parametric_mesh orients by cross(∂P/∂u, -∂P/∂v) = cross(t, b) = n.
  m.name = "quad";
  return m;
}

}  // namespace relief
