#include "relief/film/render_parts.h"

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
  for (Aov a : aovs) {
    if (!s.empty()) s.push_back(',');
    s.append(aov_name(a));
  }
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

RenderPartHeader RenderPart::header() const {
  return {acc.settings_hash, acc.width, acc.height, acc.aov_kinds, range(), planned_spp, acc.sample_budget_log2};
}

namespace {

// The part's attributes, checked, and the channels they call for, present.
RenderPartHeader header_from_exr(const ExrChannels& exr, const std::string& name) {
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
  RenderPartHeader h;
  const std::string& hash_text = attr("relief:settings_hash");
  const auto [end, ec] = std::from_chars(hash_text.data(), hash_text.data() + hash_text.size(), h.settings_hash, 16);
  if (hash_text.size() != 16 || ec != std::errc() || end != hash_text.data() + hash_text.size())
    throw file_error(name, "render part settings hash is not 16 hex digits");
  h.width = exr.width;
  h.height = exr.height;
  h.range = {number("relief:pass_first"), number("relief:pass_count")};
  h.planned_spp = number("relief:planned_spp");
  h.sample_budget_log2 = number("relief:sample_budget_log2");
  if (h.range.count == 0 || uint64_t(h.range.first) + h.range.count > h.planned_spp)
    throw file_error(name, "render part passes lie outside its planned spp");
  if (h.sample_budget_log2 > 32) throw file_error(name, "render part sample budget is corrupt");
  try {
    h.aovs = parse_aov_list(attr("relief:aovs"));
  } catch (const Error&) {
    throw file_error(name, "render part AOV list is corrupt");
  }
  std::vector<std::string> needed{"R", "G", "B"};
  for (Aov a : h.aovs)
    for (const std::string& c : aov_channel_names(a)) needed.push_back(c);
  for (const std::string& c : needed)
    if (!exr.channels.count(c)) throw file_error(name, "render part has no channel " + c);
  return h;
}

RenderPart part_from_exr(const ExrChannels& exr, const std::string& name) {
  const RenderPartHeader h = header_from_exr(exr, name);
  RenderPart part;
  part.planned_spp = h.planned_spp;
  part.acc = Accumulation(h.width, h.height, h.aovs, h.settings_hash);
  part.acc.first_sample = h.range.first;
  part.acc.samples_done = h.range.end();
  part.acc.sample_budget_log2 = h.sample_budget_log2;
  gather(exr, {"R", "G", "B"}, part.acc.radiance, name);
  for (size_t a = 0; a < h.aovs.size(); ++a) gather(exr, aov_channel_names(h.aovs[a]), part.acc.aovs[a], name);
  return part;
}

}  // namespace

RenderPart decode_render_part(const unsigned char* data, size_t size, const std::string& name, const ImageLimits& limits) {
  return part_from_exr(decode_exr_channels(data, size, name, limits), name);
}

RenderPart read_render_part(const std::string& path, const ImageLimits& limits) {
  return part_from_exr(read_exr_channels(path, limits), path);
}

RenderPartHeader read_render_part_header(const std::string& path, const ImageLimits& limits) {
  return header_from_exr(read_exr_channels(path, limits, false), path);
}

MergePlan plan_merge(const std::vector<RenderPartHeader>& headers, const std::vector<std::string>& names) {
  if (headers.empty()) throw Error("merge: no render parts given");
  if (names.size() != headers.size()) throw Error("merge: one name per part expected");
  const RenderPartHeader& ref = headers[0];
  for (size_t i = 1; i < headers.size(); ++i) {
    const RenderPartHeader& h = headers[i];
    auto differs = [&](const std::string& what) {
      return file_error(names[i], "render part has another " + what + " than " + names[0]);
    };
    if (h.settings_hash != ref.settings_hash) throw differs("scene or settings (settings hash)");
    if (h.width != ref.width || h.height != ref.height) throw differs("image size");
    if (h.aovs != ref.aovs) throw differs("AOV list");
    if (h.planned_spp != ref.planned_spp) throw differs("planned spp (--spp)");
    if (h.sample_budget_log2 != ref.sample_budget_log2) throw differs("sample budget");
  }
  MergePlan plan;
  plan.planned_spp = ref.planned_spp;
  plan.order.resize(headers.size());
  std::iota(plan.order.begin(), plan.order.end(), size_t(0));
  std::sort(plan.order.begin(), plan.order.end(),
            [&](size_t a, size_t b) { return headers[a].range.first < headers[b].range.first; });
  uint32_t covered_to = 0;
  for (size_t k = 0; k < plan.order.size(); ++k) {
    const PassRange r = headers[plan.order[k]].range;
    if (k > 0 && r.first < covered_to) {
      const size_t prev = plan.order[k - 1];
      throw file_error(names[plan.order[k]], "render part passes " + describe_ranges({r}) + " overlap passes " +
                                                 describe_ranges({headers[prev].range}) + " of " + names[prev]);
    }
    if (r.first > covered_to) plan.missing.push_back({covered_to, r.first - covered_to});
    covered_to = r.end();
    plan.present += r.count;
  }
  if (covered_to < plan.planned_spp) plan.missing.push_back({covered_to, plan.planned_spp - covered_to});
  return plan;
}

PartSum::PartSum(const RenderPartHeader& first)
    : header_(first), radiance_(size_t(first.width) * first.height * 3, 0.0) {
  for (Aov a : first.aovs) aovs_.emplace_back(size_t(first.width) * first.height * aov_channels(a), 0.0);
}

void PartSum::add(const Accumulation& part) {
  if (part.width != header_.width || part.height != header_.height || part.aov_kinds != header_.aovs)
    throw Error("merge: a part does not match the merge plan");
  for (size_t i = 0; i < radiance_.size(); ++i) radiance_[i] += double(part.radiance[i]);
  for (size_t a = 0; a < aovs_.size(); ++a)
    for (size_t i = 0; i < aovs_[a].size(); ++i) aovs_[a][i] += double(part.aovs[a][i]);
}

Accumulation PartSum::result(const MergePlan& plan) const {
  Accumulation acc(header_.width, header_.height, header_.aovs, header_.settings_hash);
  acc.samples_done = plan.present;
  acc.sample_budget_log2 = header_.sample_budget_log2;
  for (size_t i = 0; i < radiance_.size(); ++i) acc.radiance[i] = float(radiance_[i]);
  for (size_t a = 0; a < aovs_.size(); ++a)
    for (size_t i = 0; i < aovs_[a].size(); ++i) acc.aovs[a][i] = float(aovs_[a][i]);
  return acc;
}

MergedRender merge_render_parts(const std::vector<RenderPart>& parts, const std::vector<std::string>& names) {
  std::vector<RenderPartHeader> headers;
  for (const RenderPart& p : parts) headers.push_back(p.header());
  const MergePlan plan = plan_merge(headers, names);
  PartSum sum(headers[0]);
  for (size_t k : plan.order) sum.add(parts[k].acc);
  return {sum.result(plan), plan.planned_spp, plan.missing};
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
