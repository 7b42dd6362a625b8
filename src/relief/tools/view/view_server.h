// ViewServer: the HTTP server of `relief view` (cpp-httplib), the routes of docs/view_api.md over a
// ViewSession. Bounded: a fixed pool of worker threads, read/write and keep-alive timeouts, bodies
// of at most 64 KiB (413), headers of at most 8 KiB (431; a single longer line is httplib's 400),
// a global rate cap (429), and request_guard's checks before any route; every error is a 4xx/5xx
// with a one-line JSON {"error": ...}, never a crash (a handler's exception becomes a 500). Writes
// to a client that went away fail quietly (SIGPIPE is ignored once a server is made).
#pragma once

#include <memory>
#include <string>
#include <thread>

#include "relief/tools/view/request_guard.h"
#include "relief/tools/view/view_session.h"

namespace httplib {
class Server;
}

namespace relief {

struct ViewServerOptions {
  std::string bind = "127.0.0.1";  // a numeric IPv4 or IPv6 address
  int port = 8080;                 // 0: any free port
  // Worker threads: connections served at once (a browser keeps up to six alive, each holding a
  // worker for the keep-alive timeout).
  int threads = 16;
  double max_requests_per_second = 200;
};

// Refuses (relief::Error "--bind: ...") an address that is not a numeric IPv4 or IPv6 one, so that
// nothing is ever looked up by name.
void check_bind_address(const std::string& address);

class ViewServer {
 public:
  // Binds the socket (relief::Error "relief view: cannot listen on ADDR:PORT" when it cannot);
  // requests wait in the listen queue until start().
  ViewServer(ViewSession& session, const ViewServerOptions& options);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  int port() const { return port_; }
  // "http://ADDR:PORT/" (IPv6 in brackets).
  std::string url() const;

  // Serves on a thread of its own until stop().
  void start();
  // Stops accepting and waits for the server thread (requests in flight finish); idempotent.
  void stop();

 private:
  void add_routes();

  ViewSession& session_;
  ViewServerOptions options_;
  std::unique_ptr<httplib::Server> server_;
  RateLimiter limiter_;
  bool loopback_ = true;  // bound to a loopback address: Host must name one
  int port_ = 0;
  std::thread thread_;
};

}  // namespace relief
