#include "relief/tools/bake/bake.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>

#include "relief/error.h"
#include "relief/mesh/mesh_tangents.h"
#include "relief/mesh/uv_derivative_tangent.h"
#include "relief/render/accel.h"
#include "relief/render/progress.h"
#include "relief/render/shading_point.h"
#include "relief/render/surface_hit.h"
#include "relief/shading/shading_frame.h"
#include "relief/tools/bake/texel_dilation.h"
#include "relief/tools/bake/uv_raster.h"

namespace relief::bake {

namespace {

constexpr int kBandRows = 8;  // rows per parallel task: small enough to balance, large enough to bin

// What one sample found.
struct SampleResult {
  bool hit = false;
  Vec3f tangent_normal, object_normal;
  float height = 0;
};

// The rays of one sample: from LOW's point p along its smooth normal both ways (nearer hit wins),
// or from the cage's point through p (first hit wins).
class SampleTracer {
 public:
  SampleTracer(const Scene& high, const Accel& accel, const Scene& low, const Scene* cage, int uv_set, float front,
               float back)
      : high_(high), accel_(accel), low_(low), cage_(cage), uv_set_(uv_set), front_(front), back_(back) {}

  SampleResult trace(const UvSample& s, uint64_t* rays) const {
    SampleResult r;
    const LowPoint low_hit = low_point_at(low_, s, uv_set_);
    const TangentFrame tbn{low_hit.t, low_hit.b, low_hit.n};
    RayHit best;
    Ray best_ray;
    float height = 0;
    if (cage_) {
      const Mesh& c = cage_->meshes[size_t(s.mesh)];
      const uint32_t* idx = &c.indices[3 * size_t(s.triangle)];
      const Vec3f from = c.positions[idx[0]] * (1 - s.b1 - s.b2) + c.positions[idx[1]] * s.b1 + c.positions[idx[2]] * s.b2;
      const Vec3f to_low = low_hit.p - from;
      const float reach = length(to_low);
      // A cage point on LOW itself has no direction of its own: the smooth normal's rays then.
      if (reach > 0 && std::isfinite(reach)) {
        best_ray = {from, to_low / reach, reach + back_};
        best = accel_.intersect(best_ray);
        ++*rays;
        height = reach - best.t;
      } else {
        return trace_both_ways(low_hit, tbn, rays);
      }
    } else {
      return trace_both_ways(low_hit, tbn, rays);
    }
    if (!best.hit) return r;
    return shade(best_ray, best, tbn, height);
  }

 private:
  SampleResult trace_both_ways(const LowPoint& low_hit, const TangentFrame& tbn, uint64_t* rays) const {
    // Each ray starts a little behind LOW's point, so that where HIGH coincides with LOW (flat parts
    // modelled on both) the surface at distance 0 is found by both rays instead of being lost to
    // rounding at the origin. The lead-in is far above float rounding of the point and far below
    // any detail worth baking.
    const float lead = std::max(1e-4f * std::max(front_, back_),
                                4e-7f * std::max({std::fabs(low_hit.p.x), std::fabs(low_hit.p.y), std::fabs(low_hit.p.z)}));
    const Ray out{low_hit.p - low_hit.n * lead, low_hit.n, front_ + lead};
    const Ray in{low_hit.p + low_hit.n * lead, -low_hit.n, back_ + lead};
    RayHit a, b;
    if (front_ > 0) a = accel_.intersect(out), ++*rays;
    if (back_ > 0) b = accel_.intersect(in), ++*rays;
    if (!a.hit && !b.hit) return {};
    // The nearer surface of HIGH (ties go outward).
    const float da = a.t - lead, db = b.t - lead;
    if (a.hit && (!b.hit || std::fabs(da) <= std::fabs(db))) return shade(out, a, tbn, da);
    return shade(in, b, tbn, -db);
  }

  SampleResult shade(const Ray& ray, const RayHit& hit, const TangentFrame& tbn, float height) const {
    const SurfaceHit h = make_surface_hit(high_, ray, hit);
    ShadingOptions options;  // HIGH's own normal maps and bumps count, at level 0 (no footprint)
    const ShadingPoint sp = make_shading_point(high_, h, -ray.dir, options, 0.f, false);
    // The normal AOV is turned to the side the ray came from; HIGH's outward normal is its front's.
    const Vec3f n = h.front_face ? sp.normal_aov : -sp.normal_aov;
    SampleResult r;
    r.hit = true;
    r.object_normal = n;
    r.tangent_normal = normalize(Vec3f(dot(n, tbn.t), dot(n, tbn.b), dot(n, tbn.n)));
    r.height = height;
    return r;
  }

  const Scene& high_;
  const Accel& accel_;
  const Scene& low_;
  const Scene* cage_;
  int uv_set_;
  float front_, back_;
};

void check_cage(const Scene& low, const Scene& cage, const std::string& cage_name) {
  if (cage.meshes.size() != low.meshes.size())
    throw file_error(cage_name, "has " + std::to_string(cage.meshes.size()) + " meshes, LOW has " +
                                    std::to_string(low.meshes.size()) + " (a cage needs LOW's topology)");
  for (size_t i = 0; i < low.meshes.size(); ++i)
    if (cage.meshes[i].triangle_count() != low.meshes[i].triangle_count())
      throw file_error(cage_name, "mesh " + std::to_string(i) + " has " + std::to_string(cage.meshes[i].triangle_count()) +
                                      " triangles, LOW's has " + std::to_string(low.meshes[i].triangle_count()) +
                                      " (a cage needs LOW's topology)");
}

}  // namespace

LowPoint low_point_at(const Scene& low, const UvSample& s, int uv_set) {
  const Mesh& m = low.meshes[size_t(s.mesh)];
  RayHit rh;
  rh.hit = true;
  rh.mesh = uint32_t(s.mesh);
  rh.triangle = s.triangle;
  rh.b1 = s.b1;
  rh.b2 = s.b2;
  const Ray view{Vec3f(0.f), -m.geometric_normal(s.triangle), INFINITY};  // arriving at the front
  const SurfaceHit hit = make_surface_hit(low, view, rh);
  // The tangent, and its fallback, exactly as render/shading_point takes them.
  Vec4f tangent = hit.tangent;
  if (is_black(tangent.xyz())) tangent = uv_derivative_tangent(m, s.triangle, uv_set, hit.n);
  const TangentFrame tbn = make_tangent_frame(hit.n, tangent.xyz(), tangent.w);
  return {hit.p, hit.n, tbn.t, tbn.b};
}

void check_high_for_bake(const Scene& high, const std::string& high_name) {
  size_t high_triangles = 0;
  for (const Mesh& m : high.meshes) high_triangles += m.triangle_count();
  if (high_triangles == 0) throw file_error(high_name, "has no triangles to bake from");
}

void check_low_for_bake(const Scene& low, int uv_set, const std::string& low_name) {
  if (low.meshes.empty()) throw file_error(low_name, "has no triangles to bake onto");
  for (const Mesh& m : low.meshes)
    if ((uv_set == 1 ? m.uv1 : m.uv0).empty())
      throw file_error(low_name, "mesh '" + m.name + "' has no TEXCOORD_" + std::to_string(uv_set) +
                                     ": the bake needs LOW's UV layout");
}

std::vector<std::string> prepare_low_for_bake(Scene& low, int uv_set, const std::string& low_name) {
  std::vector<std::string> notes;
  check_low_for_bake(low, uv_set, low_name);
  for (Mesh& m : low.meshes) {
    if (m.tangents.empty()) {
      if (!add_mikktspace_tangents(m, uv_set))
        throw file_error(low_name, "mesh '" + m.name + "': cannot compute MikkTSpace tangents");
    }
  }
  return notes;
}

BakeMaps bake_maps(const Scene& high, const Scene& low, const Scene* cage, const BakeSettings& s,
                   const std::string& low_name, const std::string& cage_name) {
  check_high_for_bake(high, "HIGH");
  check_low_for_bake(low, s.uv_set, low_name);
  if (cage) check_cage(low, *cage, cage_name);

  BakeMaps out;
  out.size = s.size;
  const float diagonal = length(low.bounds().diagonal());
  out.max_front = std::isnan(s.max_front) ? kAutoReach * diagonal : s.max_front;
  out.max_back = std::isnan(s.max_back) ? kAutoReach * diagonal : s.max_back;
  if (!(out.max_front > 0 || out.max_back > 0) && !cage)
    throw Error("--max-front/--max-back: the rays need a reach above 0 on at least one side");

  std::unique_ptr<tbb::global_control> limit;
  if (s.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, s.threads);
  const Accel accel(high);
  const auto t0 = std::chrono::steady_clock::now();

  const size_t texels = size_t(s.size) * size_t(s.size);
  out.tangent_normal.assign(texels, Vec3f(0, 0, 1));
  if (s.want_object_normal) out.object_normal.assign(texels, Vec3f(0.f));
  out.height.assign(texels, 0.f);
  out.miss.assign(texels, 0);
  out.covered.assign(texels, 0);

  const std::vector<Vec2f> offsets = texel_sample_offsets(s.samples);
  const UvBands bands = bin_uv_triangles(low, s.uv_set, s.size, kBandRows);
  const SampleTracer tracer(high, accel, low, cage, s.uv_set, out.max_front, out.max_back);
  std::atomic<uint64_t> overlapped{0}, rays{0};
  Progress progress(texels, s.progress);
  // Each band writes only its own rows, and each texel's value depends on its own samples alone:
  // the maps are the same for any thread count.
  tbb::parallel_for(tbb::blocked_range<int>(0, int(bands.triangles.size()), 1), [&](const tbb::blocked_range<int>& r) {
    std::vector<UvSample> samples;
    for (int band = r.begin(); band < r.end(); ++band) {
      uint64_t band_overlaps = 0, band_rays = 0;
      rasterize_band(low, s.uv_set, bands, band, offsets, &samples, &band_overlaps);
      const int y0 = band * kBandRows, y1 = std::min(s.size, y0 + kBandRows);
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < s.size; ++x) {
          const size_t texel = size_t(y) * size_t(s.size) + size_t(x);
          const UvSample* ts = &samples[(size_t(y - y0) * size_t(s.size) + size_t(x)) * offsets.size()];
          Vec3f tn(0.f), on(0.f);
          float h = 0;
          int inside = 0, hits = 0;
          for (size_t k = 0; k < offsets.size(); ++k) {
            if (ts[k].mesh < 0) continue;
            ++inside;
            const SampleResult sr = tracer.trace(ts[k], &band_rays);
            if (!sr.hit) continue;
            ++hits;
            tn += sr.tangent_normal;
            on += sr.object_normal;
            h += sr.height;
          }
          if (inside == 0) continue;
          out.covered[texel] = 1;
          if (hits == 0) {
            out.miss[texel] = 1;
            continue;
          }
          // The mean of the samples' unit normals, renormalised (a box filter over the texel).
          const Vec3f n = normalize(tn);
          out.tangent_normal[texel] = is_black(n) ? Vec3f(0, 0, 1) : n;
          if (s.want_object_normal) out.object_normal[texel] = normalize(on);
          out.height[texel] = h / float(hits);
        }
      overlapped += band_overlaps;
      rays += band_rays;
      progress.add(uint64_t(y1 - y0) * uint64_t(s.size));
    }
  });
  progress.finish();
  out.rays = rays;

  // Statistics over the islands, then the dilation into the gutters.
  bool any_hit = false;
  for (size_t i = 0; i < texels; ++i) {
    if (!out.covered[i]) continue;
    ++out.texels_covered;
    if (out.miss[i]) {
      ++out.texels_missed;
      continue;
    }
    out.height_min = any_hit ? std::min(out.height_min, out.height[i]) : out.height[i];
    out.height_max = any_hit ? std::max(out.height_max, out.height[i]) : out.height[i];
    any_hit = true;
  }
  out.samples_overlapped = overlapped.load();  // once per extra triangle over a sample
  std::vector<uint8_t> filled(texels);
  for (size_t i = 0; i < texels; ++i) filled[i] = out.covered[i] && !out.miss[i];
  dilate_texels(s.size, s.padding, &filled, &out.tangent_normal, s.want_object_normal ? &out.object_normal : nullptr,
                &out.height);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace relief::bake
