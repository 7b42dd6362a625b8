#include "relief/tools/view/request_guard.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace relief {

bool is_plain_request_path(std::string_view target) {
  const std::string_view path = target.substr(0, target.find('?'));
  if (path.empty() || path.front() != '/') return false;
  for (char c : path) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.' || c == '/';
    if (!ok) return false;
  }
  return path.find("..") == std::string_view::npos && path.find("//") == std::string_view::npos;
}

bool is_loopback_host(std::string_view host) {
  std::string_view name = host;
  if (!name.empty() && name.front() == '[') {  // [IPv6]:port
    const size_t close = name.find(']');
    if (close == std::string_view::npos) return false;
    name = name.substr(1, close - 1);
    return name == "::1";
  }
  name = name.substr(0, name.find(':'));
  std::string lower(name);
  for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "localhost") return true;
  // 127.0.0.0/8, written as four decimal numbers.
  if (lower.rfind("127.", 0) != 0) return false;
  int parts = 0;
  size_t start = 0;
  while (start <= lower.size()) {
    const size_t dot = std::min(lower.find('.', start), lower.size());
    const std::string_view part = std::string_view(lower).substr(start, dot - start);
    if (part.empty() || part.size() > 3 || part.find_first_not_of("0123456789") != std::string_view::npos ||
        std::stoi(std::string(part)) > 255)
      return false;
    ++parts;
    start = dot + 1;
  }
  return parts == 4;
}

RequestRefusal check_request(const RequestFacts& r) {
  if (r.header_bytes > kViewMaxHeaderBytes || r.header_count > kViewMaxHeaderCount)
    return {431, "request headers over 8 KiB or 64 fields"};
  if (!is_plain_request_path(r.target)) return {400, "not a plain path (no escapes, '..' or '//')"};
  if (r.loopback && !r.host.empty() && !is_loopback_host(r.host))
    return {403, "Host is not this machine's loopback address"};
  if (!r.origin.empty() && r.origin != "http://" + std::string(r.host))
    return {403, "requests from another origin are not served"};
  if (r.content_encoding) return {415, "compressed request bodies are not accepted"};
  if (r.range) return {416, "byte ranges are not served"};
  return {};
}

bool RateLimiter::admit(std::chrono::steady_clock::time_point now) {
  std::lock_guard lock(mutex_);
  if (started_) {
    const double seconds = std::chrono::duration<double>(now - last_).count();
    if (seconds > 0) tokens_ = std::min(burst_, tokens_ + seconds * rate_);
  }
  started_ = true;
  last_ = std::max(last_, now);
  if (tokens_ < 1) return false;
  tokens_ -= 1;
  return true;
}

bool parse_pixel_coordinate(std::string_view text, int* out) {
  bool negative = false;
  if (!text.empty() && text.front() == '-') {
    negative = true;
    text.remove_prefix(1);
  }
  if (text.empty() || text.size() > 9) return false;
  int value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + (c - '0');
  }
  *out = negative ? -value : value;
  return true;
}

}  // namespace relief
