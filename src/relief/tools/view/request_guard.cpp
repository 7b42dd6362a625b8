#include "relief/tools/view/request_guard.h"

#include <algorithm>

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

RequestRefusal check_request(std::string_view raw_target, size_t header_bytes, size_t header_count,
                             bool content_encoding, bool range) {
  if (header_bytes > kViewMaxHeaderBytes || header_count > kViewMaxHeaderCount)
    return {431, "request headers over 8 KiB or 64 fields"};
  if (!is_plain_request_path(raw_target)) return {400, "not a plain path (no escapes, '..' or '//')"};
  if (content_encoding) return {415, "compressed request bodies are not accepted"};
  if (range) return {416, "byte ranges are not served"};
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
