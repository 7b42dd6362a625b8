#include "relief/film/accumulation.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "relief/error.h"

namespace relief {

namespace {
constexpr char kMagic[8] = {'R', 'E', 'L', 'I', 'E', 'F', 'C', 'K'};
constexpr uint32_t kVersion = 2;  // 2: the sampler budget after the hash
constexpr int kMaxSide = 65536;

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
bool get(std::istream& i, T& v) {
  return bool(i.read(reinterpret_cast<char*>(&v), sizeof(T)));
}
}  // namespace

Accumulation::Accumulation(int w, int h, const std::vector<Aov>& kinds, uint64_t hash)
    : width(w), height(h), aov_kinds(kinds), settings_hash(hash), radiance(size_t(w) * h * 3, 0.f) {
  for (Aov a : kinds) aovs.emplace_back(size_t(w) * h * aov_channels(a), 0.f);
}

Film Accumulation::to_film() const {
  Film film(width, height, aov_kinds);
  const float inv = sample_count() ? 1.f / float(sample_count()) : 0.f;
  for (size_t i = 0; i < radiance.size(); ++i) film.radiance.pixels[i] = radiance[i] * inv;
  for (size_t a = 0; a < aovs.size(); ++a)
    for (size_t i = 0; i < aovs[a].size(); ++i) film.aovs[a].pixels[i] = aovs[a][i] * inv;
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
    o.write(reinterpret_cast<const char*>(acc.radiance.data()), std::streamsize(acc.radiance.size() * sizeof(float)));
    for (const auto& a : acc.aovs) o.write(reinterpret_cast<const char*>(a.data()), std::streamsize(a.size() * sizeof(float)));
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
  if (!get(i, version) || version != kVersion) throw file_error(path, "unsupported checkpoint version");
  uint32_t budget = 0;
  if (!get(i, w) || !get(i, h) || !get(i, acc.samples_done) || !get(i, acc.settings_hash) || !get(i, budget) ||
      !get(i, aov_count))
    throw file_error(path, "checkpoint header is truncated");
  if (w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide || aov_count > 16 || budget > 32)
    throw file_error(path, "checkpoint header is corrupt");
  std::vector<Aov> kinds;
  for (uint32_t k = 0; k < aov_count; ++k) {
    uint32_t a = 0;
    if (!get(i, a) || a > uint32_t(Aov::Depth)) throw file_error(path, "checkpoint header is corrupt");
    kinds.push_back(Aov(a));
  }
  uint32_t done = acc.samples_done;
  uint64_t hash = acc.settings_hash;
  acc = Accumulation(w, h, kinds, hash);
  acc.samples_done = done;
  acc.sample_budget_log2 = budget;
  auto read_floats = [&](std::vector<float>& v) {
    if (!i.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(float))))
      throw file_error(path, "checkpoint data is truncated");
  };
  read_floats(acc.radiance);
  for (auto& a : acc.aovs) read_floats(a);
  char extra;
  if (i.read(&extra, 1)) throw file_error(path, "checkpoint has trailing data");
  return acc;
}

}  // namespace relief
