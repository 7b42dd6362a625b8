#include "relief/tools/view/view_server.h"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <httplib.h>

#include <csignal>
#include <exception>

#include "relief/error.h"
#include "relief/tools/view/json_writer.h"
#include "relief/tools/view/web_assets.h"

namespace relief {

namespace {

constexpr time_t kReadTimeoutSeconds = 5, kWriteTimeoutSeconds = 5, kKeepAliveSeconds = 2;
constexpr size_t kKeepAliveRequests = 100;

std::string error_json(const std::string& message) {
  std::string m = message;
  for (char& c : m)
    if (c == '\n' || c == '\r') c = ' ';
  JsonWriter w;
  w.begin_object().field("error", m).end_object();
  return w.str();
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(error_json(message), "application/json");
}

void send_json(httplib::Response& res, const std::string& json) { res.set_content(json, "application/json"); }

const char* reason_of(int status) {
  switch (status) {
    case 400: return "bad request";
    case 404: return "no such route";
    case 405: return "method not allowed";
    case 408: return "request timed out";
    case 413: return "request body over 64 KiB";
    case 414: return "request target too long";
    case 431: return "request headers too large";
    case 500: return "internal error";
    case 503: return "not ready";
    default: return status >= 500 ? "server error" : "bad request";
  }
}

// A route's path as httplib's pattern (a std::regex matched against the whole path): '.' literal.
std::string route(std::string_view path) {
  std::string r;
  for (char c : path) r += c == '.' ? std::string("\\.") : std::string(1, c);
  return r;
}

// httplib listens with a backlog of 5 (compiled into the library): a burst of connections while
// the accepting thread waits for a core overflows it, and the kernel drops SYNs that the client
// resends only after a second. The listening socket is a protected member; listen() again on it
// sets a larger backlog.
constexpr int kListenBacklog = 128;
class WideBacklogServer : public httplib::Server {
 public:
  void widen_backlog() { ::listen(svr_sock_, kListenBacklog); }
};

bool is_ipv6(const std::string& a) { return a.find(':') != std::string::npos; }

}  // namespace

void check_bind_address(const std::string& address) {
  unsigned char buf[16];
  if (inet_pton(AF_INET, address.c_str(), buf) == 1 || inet_pton(AF_INET6, address.c_str(), buf) == 1) return;
  throw Error("--bind: expected a numeric IPv4 or IPv6 address (e.g. 127.0.0.1), got '" + address + "'");
}

ViewServer::ViewServer(ViewSession& session, const ViewServerOptions& options)
    : session_(session), options_(options), server_(std::make_unique<WideBacklogServer>()),
      limiter_(options.max_requests_per_second, options.max_requests_per_second) {
  check_bind_address(options_.bind);
  loopback_ = is_loopback_host(is_ipv6(options_.bind) ? "[" + options_.bind + "]" : options_.bind);
  // A client that closes its socket mid-response makes the next write raise SIGPIPE, whose default
  // action ends the process; ignored, the write fails and httplib drops the connection.
  std::signal(SIGPIPE, SIG_IGN);
  const int threads = std::max(1, options_.threads);
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
  server_->set_read_timeout(kReadTimeoutSeconds, 0);
  server_->set_write_timeout(kWriteTimeoutSeconds, 0);
  server_->set_keep_alive_timeout(kKeepAliveSeconds);
  server_->set_keep_alive_max_count(kKeepAliveRequests);
  server_->set_payload_max_length(kViewMaxBodyBytes);
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle's algorithm holds the
  // body of a kept-alive response until the client's delayed ACK (40 ms a request).
  server_->set_tcp_nodelay(true);
  if (is_ipv6(options_.bind)) server_->set_address_family(AF_INET6);
  // SO_REUSEADDR only: httplib's default also sets SO_REUSEPORT, which lets a second process bind
  // the same port and take a share of the connections; a port in use must be an error instead.
  server_->set_socket_options([](int sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  add_routes();
  if (options_.port == 0) {
    port_ = server_->bind_to_any_port(options_.bind);
    if (port_ <= 0) port_ = -1;
  } else {
    port_ = server_->bind_to_port(options_.bind, options_.port) ? options_.port : -1;
  }
  if (port_ > 0) static_cast<WideBacklogServer&>(*server_).widen_backlog();
  if (port_ < 0)
    throw Error("relief view: cannot listen on " + options_.bind + ":" + std::to_string(options_.port) +
                " (in use, or not an address of this machine)");
}

ViewServer::~ViewServer() { stop(); }

std::string ViewServer::url() const {
  const std::string host = is_ipv6(options_.bind) ? "[" + options_.bind + "]" : options_.bind;
  return "http://" + host + ":" + std::to_string(port_) + "/";
}

void ViewServer::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

void ViewServer::stop() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

void ViewServer::add_routes() {
  httplib::Server& s = *server_;
  s.set_default_headers({{"Cache-Control", "no-store"}, {"X-Content-Type-Options", "nosniff"}});

  // Before any route: the rate cap and request_guard's checks.
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!limiter_.admit()) {
      res.set_header("Retry-After", "1");
      send_error(res, 429, "more than " + std::to_string(int(options_.max_requests_per_second)) + " requests per second");
      return httplib::Server::HandlerResponse::Handled;
    }
    size_t header_bytes = 0;
    for (const auto& [name, value] : req.headers) header_bytes += name.size() + value.size() + 4;
    RequestFacts facts;
    facts.target = req.target;
    facts.header_bytes = header_bytes;
    facts.header_count = req.headers.size();
    facts.content_encoding = req.has_header("Content-Encoding");
    facts.range = req.has_header("Range");
    const std::string host = req.get_header_value("Host"), origin = req.get_header_value("Origin");
    facts.host = host;
    facts.origin = origin;
    facts.loopback = loopback_;
    const RequestRefusal r = check_request(facts);
    if (r.status) {
      send_error(res, r.status, r.reason);
      return httplib::Server::HandlerResponse::Handled;
    }
    // A declared body over the cap is refused before it is read (httplib would read and drop it
    // first, waiting for bytes that may never come).
    if (req.has_header("Content-Length")) {
      const std::string length = req.get_header_value("Content-Length");
      if (length.size() > 9 || length.find_first_not_of("0123456789") != std::string::npos ||
          std::stoull("0" + length) > kViewMaxBodyBytes) {
        res.set_header("Connection", "close");
        send_error(res, 413, "request body over 64 KiB");
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  // Statuses set by httplib itself (404, 400, 413, 414, ...) get the JSON body too; a body a route
  // or the pre-routing check wrote stays.
  s.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    send_error(res, res.status, reason_of(res.status));
    return httplib::Server::HandlerResponse::Handled;
  }));
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    send_error(res, 500, what);
  });

  // --- The page ---
  for (const WebAsset& a : web_assets()) {
    auto serve = [&a](const httplib::Request&, httplib::Response& res) {
      res.set_content(a.bytes.data(), a.bytes.size(), std::string(a.content_type));
    };
    s.Get(route(a.path), serve);
    if (a.path == "/index.html") s.Get("/", serve);
  }

  // --- The API ---
  // (A relief::Error from the session is the client's mistake: 400 with its one line.)
  auto guarded = [](auto&& body) {
    return [body](const httplib::Request& req, httplib::Response& res) {
      try {
        body(req, res);
      } catch (const Error& e) {
        send_error(res, 400, e.what());
      }
    };
  };
  s.Get(route("/api/status"), guarded([this](const httplib::Request&, httplib::Response& res) {
          send_json(res, session_.status_json());
        }));
  s.Post(route("/api/state"), guarded([this](const httplib::Request& req, httplib::Response& res) {
           session_.update_state(req.body);
           send_json(res, session_.status_json());
         }));
  s.Post(route("/api/stop"), guarded([this](const httplib::Request&, httplib::Response& res) {
           session_.stop();
           send_json(res, session_.status_json());
         }));
  s.Post(route("/api/continue"), guarded([this](const httplib::Request&, httplib::Response& res) {
           session_.resume();
           send_json(res, session_.status_json());
         }));
  s.Get(route("/api/frame.png"), guarded([this](const httplib::Request&, httplib::Response& res) {
          const ViewSession::Frame f = session_.frame();
          if (!f.png) {
            res.set_header("Retry-After", "1");
            return send_error(res, 503, "no frame yet (the first pass is rendering)");
          }
          res.set_header("X-Relief-Frame", std::to_string(f.frame));
          res.set_header("X-Relief-Spp", std::to_string(f.spp));
          res.set_content(reinterpret_cast<const char*>(f.png->data()), f.png->size(), "image/png");
        }));
  s.Get(route("/api/inspect"), guarded([this](const httplib::Request& req, httplib::Response& res) {
          int x = 0, y = 0;
          if (req.get_param_value_count("x") != 1 || req.get_param_value_count("y") != 1)
            return send_error(res, 400, "inspect: give x and y once each, e.g. /api/inspect?x=10&y=20");
          if (!parse_pixel_coordinate(req.get_param_value("x"), &x) || !parse_pixel_coordinate(req.get_param_value("y"), &y))
            return send_error(res, 400, "inspect: x and y must be whole numbers (pixels)");
          send_json(res, pixel_inspection_json(session_.inspect(x, y)));
        }));
  for (const char* format : {"exr", "png"}) {
    const std::string f = format;
    s.Get(route("/api/save." + f), guarded([this, f](const httplib::Request&, httplib::Response& res) {
            std::vector<unsigned char> bytes;
            try {
              bytes = session_.save(f);
            } catch (const Error& e) {
              return send_error(res, 503, e.what());
            }
            res.set_header("Content-Disposition", "attachment; filename=\"relief-view." + f + "\"");
            res.set_content(reinterpret_cast<const char*>(bytes.data()), bytes.size(), f == "exr" ? "image/x-exr" : "image/png");
          }));
  }
}

}  // namespace relief
