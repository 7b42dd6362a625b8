#include "relief/film/adaptive_sampling.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {
constexpr float kBrightnessEpsilon = 1e-4f;  // ε of the header
}  // namespace

uint32_t adaptive_min_samples(const AdaptiveSettings& a) {
  uint32_t n = a.min_spp > 0 ? uint32_t(a.min_spp)
                             : uint32_t(std::ceil(16.0 / std::pow(double(std::max(a.noise_threshold, 1e-6f)), 0.3)));
  n = std::max(n, kAdaptiveCheckStep);
  return (n + kAdaptiveCheckStep - 1) / kAdaptiveCheckStep * kAdaptiveCheckStep;
}

float adaptive_pixel_error(const Accumulation& acc, size_t pixel) {
  const uint32_t n = acc.pixel_sample_count(pixel);
  const uint32_t odd = n / 2;  // samples 1, 3, ..., n-1
  if (odd == 0) return NAN;
  const float* s = &acc.radiance[pixel * 3];
  const float* o = &acc.odd_radiance[pixel * 3];
  float difference = 0, brightness = 0;
  for (int c = 0; c < 3; ++c) {
    const float m = s[c] / float(n), b = o[c] / float(odd);
    difference += std::fabs(m - b);
    brightness += m;
  }
  return difference / (kBrightnessEpsilon + std::sqrt(std::max(brightness, 0.f)));
}

uint64_t select_active_pixels(const Accumulation& acc, const AdaptiveSettings& a, uint32_t pass,
                              std::vector<uint8_t>& active) {
  const int w = acc.width, h = acc.height;
  const size_t pixels = size_t(w) * h;
  active.assign(pixels, 0);
  for (size_t i = 0; i < pixels; ++i) active[i] = acc.pixel_samples[i] == pass;
  const bool check = pass > 0 && pass % kAdaptiveCheckStep == 0 && pass >= adaptive_min_samples(a);
  if (check) {
    std::vector<float> error(pixels);
    for (size_t i = 0; i < pixels; ++i) error[i] = adaptive_pixel_error(acc, i);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * w + x;
        if (!active[i]) continue;
        bool converged = true;
        for (int dy = -1; dy <= 1 && converged; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            // !(e < E): a NaN error (sums not finite) never converges.
            if (!(error[size_t(ny) * w + nx] < a.noise_threshold)) {
              converged = false;
              break;
            }
          }
        if (converged) active[i] = 0;
      }
  }
  uint64_t count = 0;
  for (uint8_t v : active) count += v;
  return count;
}

uint64_t adaptive_total_samples(const Accumulation& acc) {
  if (!acc.adaptive()) return uint64_t(acc.width) * acc.height * acc.sample_count();
  uint64_t total = 0;
  for (size_t i = 0; i < acc.pixel_samples.size(); ++i) total += acc.pixel_sample_count(i);
  return total;
}

}  // namespace relief
