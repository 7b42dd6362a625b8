// 4x4 affine transforms (row-major storage), as glTF nodes and cameras need them.
#pragma once

#include <array>

#include "relief/math/vec.h"

namespace relief {

struct Mat4 {
  // m[row][col]; points are column vectors: p' = M * p.
  std::array<std::array<float, 4>, 4> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};

  static Mat4 identity() { return {}; }
  // glTF stores matrices column-major (glTF 2.0 §3.5.3 "Transformations").
  static Mat4 from_column_major(const double* v);
  static Mat4 translate(Vec3f t);
  static Mat4 scale(Vec3f s);
  // Unit quaternion (x, y, z, w), as glTF node.rotation stores it.
  static Mat4 rotate_quaternion(float x, float y, float z, float w);
  // A camera-to-world matrix that looks from `from` toward `at` (camera looks down -Z, glTF's convention).
  static Mat4 look_at(Vec3f from, Vec3f at, Vec3f up);

  Vec3f point(Vec3f p) const;
  Vec3f vector(Vec3f v) const;
  // Transforms a normal by the inverse transpose of the linear part (normals are covectors).
  Vec3f normal(Vec3f n) const;
  float determinant3() const;  // of the upper-left 3x3: negative means the transform mirrors
  Mat4 inverse() const;        // general 4x4 inverse (identity if singular)
};

Mat4 operator*(const Mat4& a, const Mat4& b);

}  // namespace relief
