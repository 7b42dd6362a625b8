// The checks every request to `relief view`'s server passes before a route sees it (docs/view_api.md,
// "Safety"). The server answers from memory only, so no request can name a file; these checks
// keep the rest bounded: the target must be a plain path that could be a route (no percent-escapes,
// so no encoded "." or "/" can sneak past the exact route match; no "..", no "//"), the headers
// small, no compressed bodies (64 KiB of brotli can expand to gigabytes) and no byte ranges (a list
// of ranges multiplies a response), requests from the viewer's own origin only (Host, Origin), and
// a global rate cap (a token bucket).
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>

namespace relief {

constexpr size_t kViewMaxBodyBytes = 64 * 1024;
constexpr size_t kViewMaxHeaderBytes = 8 * 1024;  // names and values of all headers together
constexpr size_t kViewMaxHeaderCount = 64;

// Whether the path part of a raw request target (before any '?') is plain: starts with '/', and
// has only letters, digits, '_', '-', '.', '/', with no ".." and no "//".
bool is_plain_request_path(std::string_view raw_target);

// What the checks look at in a request.
struct RequestFacts {
  std::string_view target;       // the raw request target
  size_t header_bytes = 0, header_count = 0;
  bool content_encoding = false, range = false;  // those headers are present
  std::string_view host, origin;  // the Host and Origin headers ("" when absent)
  // The server listens on a loopback address: Host must then name a loopback host. A web page
  // elsewhere can point a name it owns at 127.0.0.1 (DNS rebinding) and read the answers as its
  // own origin; its requests still carry that name in Host.
  bool loopback = true;
};
// A request's verdict before routing: 0 to go on, or the HTTP status to refuse it with and why.
struct RequestRefusal {
  int status = 0;
  std::string reason;
};
// 431 for headers over the caps, 400 for a target that is not a plain path, 403 for a Host that is
// not loopback (when `loopback`) or an Origin that is not the Host's own (another site's page
// posting to the viewer), 415 for a Content-Encoding, 416 for a Range.
RequestRefusal check_request(const RequestFacts& request);

// Whether a Host header ("NAME[:PORT]") names this machine's loopback: localhost, 127.x.y.z, [::1].
bool is_loopback_host(std::string_view host);

// Admits at most `rate` requests per second on average, in bursts of up to `burst` (a token
// bucket refilled continuously). Thread-safe.
class RateLimiter {
 public:
  RateLimiter(double rate, double burst) : rate_(rate), burst_(burst), tokens_(burst) {}
  bool admit(std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());

 private:
  std::mutex mutex_;
  double rate_, burst_, tokens_;
  std::chrono::steady_clock::time_point last_{};
  bool started_ = false;
};

// A query value as a pixel coordinate: decimal digits only (an optional leading '-'), no more than 9
// of them. False for anything else (empty, "1.5", "0x10", "1e3", " 1").
bool parse_pixel_coordinate(std::string_view text, int* out);

}  // namespace relief
