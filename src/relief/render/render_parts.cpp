#include "relief/render/render_parts.h"

#include <algorithm>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "relief/error.h"

namespace relief {

namespace {

constexpr const char* kPartVersion = "1";

// A whole non-negative decimal number (no sign, no spaces, fits 32 bits), or false.
bool parse_u32(const std::string& text, uint32_t& out) {
  if (text.empty() || text.size() > 10) return false;
  uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + uint64_t(c - '0');
  }
  if (v > UINT32_MAX) return false;
  out = uint32_t(v);
  return true;
}

std::string hash_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016" PRIx64, h);
  return buf;
}

std::string aov_list_string(const std::vector<Aov>& aovs) {
  std::string s;
  for (Aov a : aovs) s += (s.empty() ? "" : ",") + std::string(aov_name(a));
  return s;
}

// The EXR channel names of an AOV layer, as write_exr names a layer of aov_channels(a) channels.
std::vector<std::string> aov_channel_names(Aov a) {
  const std::string n = aov_name(a);
  switch (aov_channels(a)) {
    case 1: return {n};
    case 2: return {n + ".U", n + ".V"};
    default: return {n + ".R", n + ".G", n + ".B"};
  }
}

// Interleaves planes (one per channel name) into `dst`; a missing channel is an error.
void gather(const ExrChannels& exr, const std::vector<std::string>& names, std::vector<float>& dst,
            const std::string& file) {
  const size_t pixels = size_t(exr.width) * exr.height, c = names.size();
  for (size_t k = 0; k < c; ++k) {
    auto it = exr.channels.find(names[k]);
    if (it == exr.channels.end()) throw file_error(file, "render part has no channel " + names[k]);
    for (size_t p = 0; p < pixels; ++p) dst[p * c + k] = it->second[p];
  }
}

}  // namespace

PassRange parse_pass_range(const std::string& flag, const std::string& text, int planned_spp) {
  const size_t colon = text.find(':');
  PassRange r;
  if (colon == std::string::npos || !parse_u32(text.substr(0, colon), r.first) ||
      !parse_u32(text.substr(colon + 1), r.count))
    throw Error(flag + ": expected FIRST:COUNT (whole numbers), got '" + text + "'");
  if (r.count == 0) throw Error(flag + ": COUNT must be at least 1");
  if (planned_spp <= 0 || uint64_t(r.first) + r.count > uint64_t(planned_spp))
    throw Error(flag + ": passes " + std::to_string(r.first) + ".." + std::to_string(uint64_t(r.first) + r.count - 1) +
                " are outside the render's " + std::to_string(planned_spp) + " samples per pixel (--spp is the whole render's)");
  return r;
}

Accumulation start_render_part(int width, int height, const std::vector<Aov>& aovs, uint64_t settings_hash, PassRange range) {
  Accumulation acc(width, height, aovs, settings_hash);
  acc.first_sample = acc.samples_done = range.first;
  return acc;
}

void write_render_part(const std::string& path, const Accumulation& acc, uint32_t planned_spp) {
  if (acc.sample_count() == 0) throw file_error(path, "render part has no passes to write");
  Film sums(acc.width, acc.height, acc.aov_kinds);  // the sums, laid out as write_exr takes them
  sums.radiance.pixels = acc.radiance;
  for (size_t a = 0; a < acc.aovs.size(); ++a) sums.aovs[a].pixels = acc.aovs[a];
  std::vector<ExrLayer> layers{{"", &sums.radiance}};
  for (size_t a = 0; a < sums.aovs.size(); ++a) layers.push_back({aov_name(acc.aov_kinds[a]), &sums.aovs[a]});
  write_exr(path, layers, 0,
            {{"relief:part", kPartVersion},
             {"relief:settings_hash", hash_hex(acc.settings_hash)},
             {"relief:pass_first", std::to_string(acc.first_sample)},
             {"relief:pass_count", std::to_string(acc.sample_count())},
             {"relief:planned_spp", std::to_string(planned_spp)},
             {"relief:sample_budget_log2", std::to_string(acc.sample_budget_log2)},
             {"relief:aovs", aov_list_string(acc.aov_kinds)}});
}

namespace {

RenderPart part_from_exr(const ExrChannels& exr, const std::string& name) {
  auto attr = [&](const char* key) -> const std::string& {
    auto it = exr.attributes.find(key);
    if (it == exr.attributes.end()) throw file_error(name, std::string("not a relief render part (no ") + key + " attribute)");
    return it->second;
  };
  if (attr("relief:part") != kPartVersion) throw file_error(name, "unsupported render part version '" + attr("relief:part") + "'");
  auto number = [&](const char* key) {
    uint32_t v = 0;
    if (!parse_u32(attr(key), v)) throw file_error(name, std::string("render part attribute ") + key + " is not a number");
    return v;
  };
  const std::string& hash_text = attr("relief:settings_hash");
  uint64_t hash = 0;
  const auto [end, ec] = std::from_chars(hash_text.data(), hash_text.data() + hash_text.size(), hash, 16);
  if (hash_text.size() != 16 || ec != std::errc() || end != hash_text.data() + hash_text.size())
    throw file_error(name, "render part settings hash is not 16 hex digits");
  const PassRange range{number("relief:pass_first"), number("relief:pass_count")};
  RenderPart part;
  part.planned_spp = number("relief:planned_spp");
  const uint32_t budget = number("relief:sample_budget_log2");
  if (range.count == 0 || uint64_t(range.first) + range.count > part.planned_spp)
    throw file_error(name, "render part passes lie outside its planned spp");
  if (budget > 32) throw file_error(name, "render part sample budget is corrupt");
  std::vector<Aov> aovs;
  try {
    aovs = parse_aov_list(attr("relief:aovs"));
  } catch (const Error&) {
    throw file_error(name, "render part AOV list is corrupt");
  }
  part.acc = Accumulation(exr.width, exr.height, aovs, hash);
  part.acc.first_sample = range.first;
  part.acc.samples_done = range.end();
  part.acc.sample_budget_log2 = budget;
  gather(exr, {"R", "G", "B"}, part.acc.radiance, name);
  for (size_t a = 0; a < aovs.size(); ++a) gather(exr, aov_channel_names(aovs[a]), part.acc.aovs[a], name);
  return part;
}

}  // namespace

RenderPart decode_render_part(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  return part_from_exr(decode_exr_channels(data, size, name, limits), name);
}

RenderPart read_render_part(const std::string& path, const ImageLimits& limits) {
  return part_from_exr(read_exr_channels(path, limits), path);
}

MergedRender merge_render_parts(const std::vector<RenderPart>& parts, const std::vector<std::string>& names) {
  if (parts.empty()) throw Error("merge: no render parts given");
  if (names.size() != parts.size()) throw Error("merge: one name per part expected");
  const RenderPart& ref = parts[0];
  for (size_t i = 1; i < parts.size(); ++i) {
    const Accumulation& a = parts[i].acc;
    auto differs = [&](const std::string& what) {
      return file_error(names[i], "render part has another " + what + " than " + names[0]);
    };
    if (a.settings_hash != ref.acc.settings_hash) throw differs("scene or settings (settings hash)");
    if (a.width != ref.acc.width || a.height != ref.acc.height) throw differs("image size");
    if (a.aov_kinds != ref.acc.aov_kinds) throw differs("AOV list");
    if (parts[i].planned_spp != ref.planned_spp) throw differs("planned spp (--spp)");
    if (a.sample_budget_log2 != ref.acc.sample_budget_log2) throw differs("sample budget");
  }
  // Pass order: the merge is the same whatever order the files were named in.
  std::vector<size_t> order(parts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return parts[a].acc.first_sample < parts[b].acc.first_sample; });
  MergedRender out;
  out.planned_spp = ref.planned_spp;
  uint32_t covered_to = 0, present = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    const PassRange r = parts[order[k]].range();
    if (k > 0 && r.first < covered_to) {
      const PassRange prev = parts[order[k - 1]].range();
      throw file_error(names[order[k]], "render part passes " + describe_ranges({r}) + " overlap passes " +
                                            describe_ranges({prev}) + " of " + names[order[k - 1]]);
    }
    if (r.first > covered_to) out.missing.push_back({covered_to, r.first - covered_to});
    covered_to = r.end();
    present += r.count;
  }
  if (covered_to < out.planned_spp) out.missing.push_back({covered_to, out.planned_spp - covered_to});

  out.acc = Accumulation(ref.acc.width, ref.acc.height, ref.acc.aov_kinds, ref.acc.settings_hash);
  out.acc.samples_done = present;
  out.acc.sample_budget_log2 = ref.acc.sample_budget_log2;
  auto add = [&](auto plane_of) {
    std::vector<float>& dst = plane_of(out.acc);
    for (size_t i = 0; i < dst.size(); ++i) {
      double sum = 0;
      for (size_t k : order) sum += double(plane_of(parts[k].acc)[i]);
      dst[i] = float(sum);
    }
  };
  add([](auto& acc) -> auto& { return acc.radiance; });
  for (size_t a = 0; a < out.acc.aovs.size(); ++a) add([a](auto& acc) -> auto& { return acc.aovs[a]; });
  return out;
}

std::string describe_ranges(const std::vector<PassRange>& ranges) {
  std::string s;
  for (const PassRange& r : ranges) s += (s.empty() ? "" : ", ") + std::to_string(r.first) + ":" + std::to_string(r.count);
  return s;
}

double merge_error_bound(double mean_abs, uint32_t n, double merged, double single) {
  const double u = std::ldexp(1.0, -24);
  const double gamma_n = double(n) * u / (1 - double(n) * u);
  return 2 * gamma_n * (1 + u) * mean_abs + u * (std::abs(merged) + std::abs(single));
}

}  // namespace relief
