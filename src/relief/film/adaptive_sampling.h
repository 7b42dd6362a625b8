// Adaptive sampling: which pixels take the next sample, decided between passes from the running
// sums only (never from timing or thread order), so the image is the same for any thread count and
// a resumed render decides exactly as an uninterrupted one. `--spp` is the cap; a pixel stops once
// its estimated error is below `--noise-threshold` E, after at least `--min-spp` samples.
//
// The error estimate: two interleaved half buffers (Dammertz et al. 2010, "A hierarchical
// automatic stopping condition for Monte Carlo global illumination", §2.1, the per-pixel error that
// Cycles' adaptive sampling also uses; Rousselle et al. 2012, "Adaptive rendering with non-local
// means filtering", §4, estimate variance from two such buffers the same way). Sample k of a pixel
// goes into its full sum S and, when k is odd, also into the half sum O, so the even samples' sum
// is S - O. With n samples (n even at every check, see below):
//
//   m = S / n                    the pixel's estimate (the mean of all its samples)
//   b = O / (n / 2)              the mean of its odd samples alone
//   e = Σ_c |m_c - b_c| / (ε + sqrt(Σ_c m_c)),   c over R, G, B,  ε = 1e-4
//
// m - b is half the difference of the two half means a (even) and b: the halves are independent
// estimates of variance 2σ²/n each, so E[(m - b)²] = σ²/n, the variance of m itself: |m - b| is
// one draw of m's standard error, found without keeping squares. Dividing by sqrt of the pixel's
// brightness (Dammertz's normalisation, after the eye's roughly square-root response) makes e an
// error relative to √brightness: bright pixels may carry more absolute noise, dark ones less, and a
// threshold means what it means in Cycles (0.01 is its default). ε keeps a black pixel's e finite
// (0: it has converged). A pixel whose sums are not finite has e = NaN and never stops.
//
// Filtering: one draw of |m - b| can be small by luck, so a pixel stops only when e is below E at
// every pixel of its 3×3 neighbourhood (a stopped neighbour counts with its final sums). This
// dilates the still-noisy region by one pixel (as Cycles dilates its unconverged mask), and keeps
// isolated lucky pixels on an edge sampling.
//
// When: only at checks, passes whose index p (samples done so far) is a multiple of
// kAdaptiveCheckStep and at least the minimum samples. Every pixel has an even count at a check
// (pixels stop only at checks), so the two halves hold n/2 samples each. A pixel that stops at
// check p has p samples, and takes no more; one that goes on takes samples p, p+1, ... in order, so
// its sums are those of a non-adaptive render's first samples: threshold 0 (off) is exactly the
// non-adaptive render.
#pragma once

#include <cstdint>
#include <vector>

#include "relief/film/accumulation.h"

namespace relief {

struct AdaptiveSettings {
  float noise_threshold = 0;  // E; 0: off, every pixel takes every sample
  int min_spp = 0;            // samples before a pixel may stop; 0: automatic (adaptive_min_samples)
  bool enabled() const { return noise_threshold > 0; }
};

// Passes between checks (a multiple of 2, so both half buffers hold equally many samples).
constexpr uint32_t kAdaptiveCheckStep = 4;

// The minimum samples in effect: min_spp, or when 0 ceil(16 / E^0.3) (64 at E = 0.01, 32 at 0.1:
// a lower threshold trusts fewer samples less, since the estimate e is itself noisy), either
// rounded up to a multiple of kAdaptiveCheckStep.
uint32_t adaptive_min_samples(const AdaptiveSettings& a);

// e of the header for pixel `pixel` of an adaptive accumulation (one with at least 2 samples there).
float adaptive_pixel_error(const Accumulation& acc, size_t pixel);

// Which pixels take sample `pass` (= acc.samples_done) of an adaptive accumulation: active[i] = 1
// for a pixel that has every sample so far and, at a check, has not converged. Returns how many.
uint64_t select_active_pixels(const Accumulation& acc, const AdaptiveSettings& a, uint32_t pass,
                              std::vector<uint8_t>& active);

// The samples in every pixel's sums together (pixels × sample_count() without adaptive sampling).
uint64_t adaptive_total_samples(const Accumulation& acc);

}  // namespace relief
