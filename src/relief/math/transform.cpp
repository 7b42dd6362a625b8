#include "relief/math/transform.h"

#include <cmath>

namespace relief {

Mat4 Mat4::from_column_major(const double* v) {
  Mat4 r;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) r.m[row][c] = static_cast<float>(v[c * 4 + row]);
  return r;
}

Mat4 Mat4::translate(Vec3f t) {
  Mat4 r;
  r.m[0][3] = t.x;
  r.m[1][3] = t.y;
  r.m[2][3] = t.z;
  return r;
}

Mat4 Mat4::scale(Vec3f s) {
  Mat4 r;
  r.m[0][0] = s.x;
  r.m[1][1] = s.y;
  r.m[2][2] = s.z;
  return r;
}

Mat4 Mat4::rotate_quaternion(float x, float y, float z, float w) {
  // Standard unit-quaternion to rotation-matrix conversion.
  Mat4 r;
  r.m[0] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), 0};
  r.m[1] = {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 0};
  r.m[2] = {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y), 0};
  return r;
}

Mat4 Mat4::look_at(Vec3f from, Vec3f at, Vec3f up) {
  Vec3f back = normalize(from - at);  // camera +Z points away from the target
  Vec3f right = cross(up, back);
  if (length(right) < 1e-6f) right = cross(std::fabs(back.y) < 0.9f ? Vec3f(0, 1, 0) : Vec3f(1, 0, 0), back);
  right = normalize(right);
  Vec3f true_up = cross(back, right);
  Mat4 r;
  for (int i = 0; i < 3; ++i) {
    r.m[i][0] = right[i];
    r.m[i][1] = true_up[i];
    r.m[i][2] = back[i];
    r.m[i][3] = from[i];
  }
  return r;
}

Vec3f Mat4::point(Vec3f p) const {
  return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
          m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
          m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
}

Vec3f Mat4::vector(Vec3f v) const {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Vec3f Mat4::normal(Vec3f n) const {
  // Cofactor matrix = det * inverse-transpose; the scale is irrelevant after normalisation, and
  // using cofactors keeps the orientation right for mirroring transforms (det < 0): the normal of a
  // mirrored surface must follow the mirrored geometry, which the inverse transpose does.
  const auto& a = m;
  Vec3f c0{a[1][1] * a[2][2] - a[1][2] * a[2][1], a[1][2] * a[2][0] - a[1][0] * a[2][2],
           a[1][0] * a[2][1] - a[1][1] * a[2][0]};
  Vec3f c1{a[0][2] * a[2][1] - a[0][1] * a[2][2], a[0][0] * a[2][2] - a[0][2] * a[2][0],
           a[0][1] * a[2][0] - a[0][0] * a[2][1]};
  Vec3f c2{a[0][1] * a[1][2] - a[0][2] * a[1][1], a[0][2] * a[1][0] - a[0][0] * a[1][2],
           a[0][0] * a[1][1] - a[0][1] * a[1][0]};
  // inverse-transpose * n = (cofactor / det) * n; cofactor rows are c0, c1, c2.
  Vec3f r{dot(c0, n), dot(c1, n), dot(c2, n)};
  return determinant3() < 0 ? -r : r;
}

float Mat4::determinant3() const {
  const auto& a = m;
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

Mat4 Mat4::inverse() const {
  // Gauss-Jordan elimination with partial pivoting, in double for accuracy.
  double a[4][8];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 8; ++c) a[r][c] = c < 4 ? m[r][c] : (c - 4 == r ? 1.0 : 0.0);
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 4; ++r)
      if (std::fabs(a[r][col]) > std::fabs(a[pivot][col])) pivot = r;
    if (std::fabs(a[pivot][col]) < 1e-30) return Mat4::identity();
    if (pivot != col)
      for (int c = 0; c < 8; ++c) std::swap(a[pivot][c], a[col][c]);
    double inv = 1.0 / a[col][col];
    for (int c = 0; c < 8; ++c) a[col][c] *= inv;
    for (int r = 0; r < 4; ++r) {
      if (r == col) continue;
      double f = a[r][col];
      for (int c = 0; c < 8; ++c) a[r][c] -= f * a[col][c];
    }
  }
  Mat4 out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.m[r][c] = static_cast<float>(a[r][c + 4]);
  return out;
}

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a.m[i][k] * b.m[k][j];
      r.m[i][j] = s;
    }
  return r;
}

}  // namespace relief
