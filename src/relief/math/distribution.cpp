// Sampling distributions; see distribution.h.
#include "relief/math/distribution.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "relief/math/fast_inverse_trig.h"

namespace relief {

namespace {

// clamp(floor(x · n), 0, n − 1), NaN to 0, without a call to floor: truncation is the floor for
// the positive products, which are the only ones that reach the conversion.
int cell_index(float x, int n) {
  const float t = x * static_cast<float>(n);
  if (!(t > 0)) return 0;
  if (t >= static_cast<float>(n)) return n - 1;
  return static_cast<int>(t);
}

}  // namespace

// --- Distribution1D ---

Distribution1D::Distribution1D(std::vector<float> weights) : weights_(std::move(weights)) {
  const size_t n = weights_.size();
  cdf_.assign(n + 1, 0.f);
  if (n == 0) return;
  // Prefix sums in double, so that long tables keep their small entries and a zero weight gives two
  // bit-identical neighbouring CDF values (which is what keeps zero-weight entries unsampled).
  std::vector<double> prefix(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) {
    float w = weights_[i];
    if (!(w > 0) || !std::isfinite(w)) w = 0;  // negative, NaN and inf count as 0
    weights_[i] = w;
    prefix[i + 1] = prefix[i] + w;
    if (w > 0) last_nonzero_ = static_cast<int>(i);
  }
  const double total = prefix[n];
  if (total > 0) {
    total_ = static_cast<float>(total);
    for (size_t i = 1; i < n; ++i) cdf_[i] = static_cast<float>(prefix[i] / total);
  } else {
    total_ = 0;
    last_nonzero_ = static_cast<int>(n) - 1;
    for (size_t i = 1; i < n; ++i) cdf_[i] = static_cast<float>(double(i) / double(n));
  }
  cdf_[n] = 1.f;
  guide_.resize(n + 1);
  for (size_t j = 0; j <= n; ++j) {
    const float u = static_cast<float>(double(j) / double(n));
    const size_t i = static_cast<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin());
    guide_[j] = static_cast<uint32_t>(std::min(i == 0 ? 0 : i - 1, n - 1));
  }
}

namespace {

// Distribution1D::sample_index, inlined into the samplers (a 2D sample makes two lookups).
[[gnu::always_inline]] inline int inverse_cdf(const float* cdf, const uint32_t* guide, int n, int last_nonzero, float u,
                                              float* u_remapped) {
  u = sample_number(u);
  // First CDF entry strictly greater than u; the interval before it, [cdf[i], cdf[i+1]), contains u
  // and is non-empty, so its weight is positive. The guide cell of u bounds the search to entries
  // (guide[cell], min(guide[cell + 1] + 2, n + 1)); there a forward scan finds the first entry > u
  // (the CDF is sorted, so it is what a binary search over the range finds), in about one step on
  // average (Devroye 1986, §III.2.4: with as many cells as entries, the expected number of
  // comparisons is below 2). A cell that spans many entries (tiny weights) goes on by binary search
  // after a few steps, so no lookup is slower than one over the whole CDF. Should rounding put u
  // outside the cell's range, the check below falls back to the whole CDF.
  // (u < 1 and n < 2^31, so the product converts to int64_t exactly as the floor.)
  const int64_t cell = std::min(static_cast<int64_t>(u * static_cast<float>(n)), static_cast<int64_t>(n) - 1);
  int64_t j = static_cast<int64_t>(guide[cell]) + 1;
  const int64_t end = std::min(static_cast<int64_t>(guide[cell + 1]) + 2, static_cast<int64_t>(n) + 1);
  constexpr int kScanSteps = 4;
  for (int step = 0; step < kScanSteps && j < end && !(u < cdf[j]); ++step) ++j;
  if (j < end && !(u < cdf[j])) j = std::upper_bound(cdf + j, cdf + end, u) - cdf;
  int i = static_cast<int>(j) - 1;
  if (!(cdf[i] <= u && u < cdf[i + 1])) i = static_cast<int>(std::upper_bound(cdf, cdf + n + 1, u) - cdf) - 1;
  // u >= cdf[n] = 1 cannot happen after clamping, but a float CDF can reach 1 early (tiny tail
  // weights); then fall back to the last entry that has a weight.
  if (i >= n || i > last_nonzero) i = last_nonzero;
  if (i < 0) i = 0;
  if (u_remapped) {
    const float lo = cdf[i], hi = cdf[i + 1];
    *u_remapped = hi > lo ? clamp_below_one((u - lo) / (hi - lo)) : 0.f;
  }
  return i;
}

}  // namespace

int Distribution1D::sample_index(const float* cdf, const uint32_t* guide, int n, int last_nonzero, float u,
                                 float* u_remapped) {
  return inverse_cdf(cdf, guide, n, last_nonzero, u, u_remapped);
}

int Distribution1D::sample(float u, float* pdf_mass, float* u_remapped) const {
  const int n = size();
  if (n == 0) {
    if (pdf_mass) *pdf_mass = 0;
    if (u_remapped) *u_remapped = 0;
    return -1;
  }
  const int i = inverse_cdf(cdf_.data(), guide_.data(), n, last_nonzero_, u, u_remapped);
  if (pdf_mass) *pdf_mass = pdf(i);
  return i;
}

float Distribution1D::pdf(int i) const {
  const int n = size();
  if (i < 0 || i >= n) return 0;
  if (total_ > 0) return weights_[static_cast<size_t>(i)] / total_;
  return 1.f / static_cast<float>(n);
}

// --- Distribution2D ---

Distribution2D::Distribution2D(int width, int height, const std::vector<float>& weights)
    : width_(std::max(width, 0)), height_(std::max(height, 0)) {
  if (width_ == 0 || height_ == 0) return;
  const size_t w = static_cast<size_t>(width_), h = static_cast<size_t>(height_);
  std::vector<Distribution1D> conditional;
  conditional.reserve(h);
  std::vector<float> row_sums(h, 0.f);
  for (size_t y = 0; y < h; ++y) {
    std::vector<float> row(w, 0.f);
    for (size_t x = 0; x < w; ++x) {
      const size_t idx = y * w + x;
      row[x] = idx < weights.size() ? weights[idx] : 0.f;
    }
    conditional.emplace_back(std::move(row));
    row_sums[y] = conditional.back().total();
  }
  marginal_ = Distribution1D(std::move(row_sums));
  row_cdf_.resize(h * (w + 1));
  row_guide_.resize(h * (w + 1));
  row_last_nonzero_.resize(h);
  density_.resize(h * w);
  for (size_t y = 0; y < h; ++y) {
    const Distribution1D& c = conditional[y];
    std::copy(c.cdf_.begin(), c.cdf_.end(), row_cdf_.begin() + static_cast<std::ptrdiff_t>(y * (w + 1)));
    std::copy(c.guide_.begin(), c.guide_.end(), row_guide_.begin() + static_cast<std::ptrdiff_t>(y * (w + 1)));
    row_last_nonzero_[y] = c.last_nonzero_;
    const float pm = marginal_.pdf(static_cast<int>(y));
    for (size_t x = 0; x < w; ++x)
      density_[y * w + x] = pm * c.pdf(static_cast<int>(x)) * static_cast<float>(width_) * static_cast<float>(height_);
  }
}

Vec2f Distribution2D::sample(Vec2f u, float* pdf) const {
  if (width_ == 0 || height_ == 0) {
    if (pdf) *pdf = 0;
    return {0, 0};
  }
  float uy = 0, ux = 0;
  const int row = inverse_cdf(marginal_.cdf_.data(), marginal_.guide_.data(), height_, marginal_.last_nonzero_, u.y, &uy);
  const size_t r = static_cast<size_t>(row), w = static_cast<size_t>(width_);
  const int col = inverse_cdf(&row_cdf_[r * (w + 1)], &row_guide_[r * (w + 1)], width_, row_last_nonzero_[r], u.x, &ux);
  if (pdf) *pdf = density_[r * w + static_cast<size_t>(col)];
  return {clamp_below_one((static_cast<float>(col) + ux) / static_cast<float>(width_)),
          clamp_below_one((static_cast<float>(row) + uy) / static_cast<float>(height_))};
}

float Distribution2D::pdf(Vec2f p) const {
  if (width_ == 0 || height_ == 0) return 0;
  const int col = cell_index(p.x, width_), row = cell_index(p.y, height_);
  // Same value as sample() reports: marginal mass * conditional mass * cell count.
  return density_[static_cast<size_t>(row) * static_cast<size_t>(width_) + static_cast<size_t>(col)];
}

// --- equirectangular mapping ---

Vec3f equirect_direction(Vec2f uv) {
  const float phi = 2.f * kPi * (uv.x - 0.5f);  // atan2(x, -z)
  const float theta = kPi * uv.y;                // acos(y)
  const float s = std::sin(theta);
  return {s * std::sin(phi), std::cos(theta), -s * std::cos(phi)};
}

Vec2f equirect_uv(Vec3f dir, float* sin_theta) {
  // The polynomial inverse trigonometry is within 4e-7 rad (math/fast_inverse_trig.h): a
  // thousandth of a texel of the largest maps. atan2 does not care for the length, so only y (for
  // acos) and sin θ are scaled by it.
  const float len2 = dot(dir, dir);
  const float inv_len = len2 > 0 ? 1.f / std::sqrt(len2) : 0.f;
  const float u = 0.5f + fast_atan2(dir.x, -dir.z) * (0.5f * kInvPi);
  const float v = fast_acos(std::clamp(dir.y * inv_len, -1.f, 1.f)) * kInvPi;
  if (sin_theta) *sin_theta = std::sqrt(dir.x * dir.x + dir.z * dir.z) * inv_len;
  return {std::clamp(u, 0.f, 1.f), std::clamp(v, 0.f, 1.f)};
}

// --- EnvironmentSampler ---

EnvironmentSampler::EnvironmentSampler(int width, int height, const std::vector<float>& luminance) {
  width = std::max(width, 0);
  height = std::max(height, 0);
  std::vector<float> w(static_cast<size_t>(width) * static_cast<size_t>(height), 0.f);
  for (int y = 0; y < height; ++y) {
    const float sin_theta = std::sin(kPi * (static_cast<float>(y) + 0.5f) / static_cast<float>(height));
    for (int x = 0; x < width; ++x) {
      size_t idx = static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
      float l = idx < luminance.size() ? luminance[idx] : 0.f;
      w[idx] = (l > 0 && std::isfinite(l)) ? l * sin_theta : 0.f;
    }
  }
  dist_ = Distribution2D(width, height, w);
}

Vec3f EnvironmentSampler::sample(Vec2f u, float* pdf_solid_angle, Vec2f* uv_out) const {
  float pdf_uv = 0;
  const Vec2f uv = dist_.sample(u, &pdf_uv);
  if (uv_out) *uv_out = uv;
  // equirect_direction(uv), sharing sin θ with the density.
  const float phi = 2.f * kPi * (uv.x - 0.5f), theta = kPi * uv.y;
  const float sin_theta = std::sin(theta);
  if (pdf_solid_angle) {
    // dω = sin θ dθ dφ = 2π² sin θ du dv.
    *pdf_solid_angle = sin_theta > 0 ? pdf_uv / (2.f * kPi * kPi * sin_theta) : 0.f;
  }
  return {sin_theta * std::sin(phi), std::cos(theta), -sin_theta * std::cos(phi)};
}

float EnvironmentSampler::pdf(Vec3f dir) const {
  float sin_theta = 0;
  const Vec2f uv = equirect_uv(dir, &sin_theta);
  return pdf_at_uv(uv, sin_theta);
}

float EnvironmentSampler::pdf_at_uv(Vec2f uv) const { return pdf_at_uv(uv, std::sin(kPi * uv.y)); }

float EnvironmentSampler::pdf_at_uv(Vec2f uv, float sin_theta) const {
  if (!(sin_theta > 0)) return 0;
  return dist_.pdf(uv) / (2.f * kPi * kPi * sin_theta);
}

// --- closed-form warps ---

Vec3f sample_uniform_sphere(Vec2f u) {
  const float z = 1.f - 2.f * u.x;
  const float r = std::sqrt(std::max(0.f, 1.f - z * z));
  const float phi = 2.f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3f sample_cosine_hemisphere(float u1, float u2) {
  // Shirley & Chiu 1997, "A Low Distortion Map Between Disk and Square": square [-1,1]^2 -> unit disk
  // by concentric squares -> circles; then Malley's method lifts the uniform disk point to the
  // hemisphere, which makes the density cos θ / π.
  const float a = 2.f * u1 - 1.f, b = 2.f * u2 - 1.f;
  float dx = 0, dy = 0;
  if (a != 0 || b != 0) {
    float r, phi;
    if (std::fabs(a) > std::fabs(b)) {
      r = a;
      phi = (0.25f * kPi) * (b / a);
    } else {
      r = b;
      phi = 0.5f * kPi - (0.25f * kPi) * (a / b);
    }
    dx = r * std::cos(phi);
    dy = r * std::sin(phi);
  }
  const float z = std::sqrt(std::max(0.f, 1.f - dx * dx - dy * dy));
  return {dx, dy, z};
}

Vec2f sample_uniform_triangle(Vec2f u) {
  // Heitz 2019: split the unit square along its diagonal; each half is sheared onto half of the
  // triangle with a constant Jacobian, so the result is uniform and adjacent u stay adjacent.
  float b0, b1;
  if (u.y > u.x) {
    b0 = 0.5f * u.x;
    b1 = u.y - b0;
  } else {
    b1 = 0.5f * u.y;
    b0 = u.x - b1;
  }
  return {b0, b1};
}

}  // namespace relief
