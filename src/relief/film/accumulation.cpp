#include "relief/film/accumulation.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "relief/error.h"

namespace relief {

namespace {
constexpr char kMagic[8] = {'R', 'E', 'L', 'I', 'E', 'F', 'C', 'K'};
// 2: the sampler budget after the hash; 3: a flags word after the AOV kinds (bit 0: adaptive), and
// for an adaptive render the per-pixel counts and the odd-sample half buffer after the AOV sums.
constexpr uint32_t kVersion = 3;
constexpr uint32_t kFlagAdaptive = 1;
constexpr int kMaxSide = 65536;

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
bool get(std::istream& i, T& v) {
  return bool(i.read(reinterpret_cast<char*>(&v), sizeof(T)));
}
template <class T>
void write_array(std::ostream& o, const std::vector<T>& v) {
  o.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}
}  // namespace

Accumulation::Accumulation(int w, int h, const std::vector<Aov>& kinds, uint64_t hash)
    : width(w), height(h), aov_kinds(kinds), settings_hash(hash), radiance(size_t(w) * h * 3, 0.f) {
  for (Aov a : kinds) aovs.emplace_back(size_t(w) * h * aov_channels(a), 0.f);
}

void Accumulation::start_adaptive() {
  if (samples_done != 0) throw Error("adaptive sampling must start with the render (the sums so far have no half buffer)");
  pixel_samples.assign(size_t(width) * height, samples_done);
  odd_radiance.assign(size_t(width) * height * 3, 0.f);
}

Film Accumulation::to_film() const {
  Film film(width, height, aov_kinds);
  const size_t pixels = size_t(width) * height;
  // Each pixel's sums times the float reciprocal of its own count: without adaptive sampling every
  // pixel has sample_count(), the one factor this always was (bit-identical to before).
  const float inv_all = sample_count() ? 1.f / float(sample_count()) : 0.f;
  for (size_t p = 0; p < pixels; ++p) {
    const uint32_t n = pixel_sample_count(p);
    const float inv = !adaptive() ? inv_all : n ? 1.f / float(n) : 0.f;
    for (int c = 0; c < 3; ++c) film.radiance.pixels[p * 3 + c] = radiance[p * 3 + c] * inv;
    for (size_t a = 0; a < aovs.size(); ++a) {
      const int channels = aov_channels(aov_kinds[a]);
      for (int c = 0; c < channels; ++c)
        film.aovs[a].pixels[p * channels + c] = aov_kinds[a] == Aov::Spp ? float(n) : aovs[a][p * channels + c] * inv;
    }
  }
  return film;
}

void save_checkpoint(const std::string& path, const Accumulation& acc) {
  if (acc.first_sample != 0) throw file_error(path, "a render part cannot be checkpointed");
  const std::string tmp = path + ".partial";
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) throw file_error(path, "cannot write checkpoint");
    o.write(kMagic, sizeof(kMagic));
    put(o, kVersion);
    put(o, int32_t(acc.width));
    put(o, int32_t(acc.height));
    put(o, acc.samples_done);
    put(o, acc.settings_hash);
    put(o, acc.sample_budget_log2);
    put(o, uint32_t(acc.aov_kinds.size()));
    for (Aov a : acc.aov_kinds) put(o, uint32_t(a));
    put(o, acc.adaptive() ? kFlagAdaptive : 0u);
    write_array(o, acc.radiance);
    for (const auto& a : acc.aovs) write_array(o, a);
    if (acc.adaptive()) write_array(o, acc.pixel_samples), write_array(o, acc.odd_radiance);
    o.flush();
    if (!o) throw file_error(path, "cannot write checkpoint (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw file_error(path, "cannot write checkpoint: " + ec.message());
}

Accumulation load_checkpoint(const std::string& path) {
  std::ifstream i(path, std::ios::binary);
  if (!i) throw file_error(path, "no such checkpoint file");
  char magic[8];
  uint32_t version = 0, aov_count = 0;
  int32_t w = 0, h = 0;
  Accumulation acc;
  if (!i.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) throw file_error(path, "not a relief checkpoint");
  if (!get(i, version) || (version != kVersion && version != 2)) throw file_error(path, "unsupported checkpoint version");
  uint32_t budget = 0;
  if (!get(i, w) || !get(i, h) || !get(i, acc.samples_done) || !get(i, acc.settings_hash) || !get(i, budget) ||
      !get(i, aov_count))
    throw file_error(path, "checkpoint header is truncated");
  if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide || aov_count > 16 || budget > 32)
    throw file_error(path, "checkpoint header is corrupt");
  std::vector<Aov> kinds;
  for (uint32_t k = 0; k < aov_count; ++k) {
    uint32_t a = 0;
    if (!get(i, a) || a > uint32_t(Aov::Spp)) throw file_error(path, "checkpoint header is corrupt");
    kinds.push_back(Aov(a));
  }
  uint32_t flags = 0;
  if (version >= 3 && !get(i, flags)) throw file_error(path, "checkpoint header is truncated");
  if (flags & ~kFlagAdaptive) throw file_error(path, "checkpoint header is corrupt");
  uint32_t done = acc.samples_done;
  uint64_t hash = acc.settings_hash;
  acc = Accumulation(w, h, kinds, hash);
  acc.samples_done = done;
  acc.sample_budget_log2 = budget;
  auto read_array = [&](auto& v) {
    if (!i.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(v[0]))))
      throw file_error(path, "checkpoint data is truncated");
  };
  read_array(acc.radiance);
  for (auto& a : acc.aovs) read_array(a);
  if (flags & kFlagAdaptive) {
    acc.pixel_samples.resize(size_t(w) * h);
    acc.odd_radiance.resize(size_t(w) * h * 3);
    read_array(acc.pixel_samples);
    read_array(acc.odd_radiance);
    for (uint32_t n : acc.pixel_samples)
      if (n > acc.samples_done) throw file_error(path, "checkpoint data is corrupt (a pixel has more samples than the render)");
  }
  char extra;
  if (i.read(&extra, 1)) throw file_error(path, "checkpoint has trailing data");
  return acc;
}

}  // namespace relief
