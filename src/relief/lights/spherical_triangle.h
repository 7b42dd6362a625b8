// Spherical triangles: the solid angle a triangle subtends from a point, and directions sampled
// uniformly within that solid angle (Arvo 1995, "Stratified Sampling of Spherical Triangles",
// SIGGRAPH '95; pbrt-v4 §6.5.4 gives the same construction). Used by LightSet to sample emissive
// triangles that cover enough of the sphere around the shading point; see light_set.cpp for when.
#pragma once

#include "relief/math/vec.h"

namespace relief {

// Solid angle (steradians, in [0, 2π]) of triangle (v0, v1, v2) seen from p, by Van Oosterom &
// Strackee 1983, "The Solid Angle of a Plane Triangle" (IEEE Trans. Biomed. Eng. 30(2)):
//   tan(Ω/2) = |a·(b×c)| / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|),  a = v0 - p, ...
// evaluated in double precision with atan2, so that it stays accurate for tiny and for nearly
// hemispherical triangles. Deterministic in its arguments: sampling and pdf code call it alike.
float spherical_triangle_solid_angle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2);

// A unit direction from p, uniformly distributed over the solid angle of the triangle (density
// 1 / solid_angle), from two uniform numbers in [0,1). Returns false for a degenerate triangle
// (zero solid angle, p on its plane, non-finite input). *solid_angle (optional) gets
// spherical_triangle_solid_angle(p, v0, v1, v2) — the same value, bit for bit.
bool sample_spherical_triangle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2, Vec2f u, Vec3f* dir,
                               float* solid_angle = nullptr);

// One triangle seen from one point, for the solid angle and then (if wanted) samples, computing
// the solid angle once. The same numbers as the free functions below, bit for bit.
class SphericalTriangle {
 public:
  struct D3 {
    double x, y, z;
  };
  SphericalTriangle(Vec3f p, Vec3f v0, Vec3f v1, Vec3f v2);
  float solid_angle() const { return static_cast<float>(area_); }
  // As sample_spherical_triangle.
  bool sample(Vec2f u, Vec3f* dir) const;

 private:
  D3 a_, b_, c_;  // the vertices relative to p
  double la_, lb_, lc_;  // their lengths
  double area_;   // the solid angle, in double
};

// Solid-angle density of sample_spherical_triangle for a direction inside the triangle.
inline float spherical_triangle_pdf(float solid_angle) { return solid_angle > 0 ? 1.f / solid_angle : 0.f; }

}  // namespace relief
