// relief view's server (tools/view/view_server.h) on 127.0.0.1, port 0, in this process (and the
// CLI as a subprocess for the signal test): every route of docs/view_api.md answers; paths that
// try to leave the routes, oversized headers and bodies, unknown routes, bad JSON and bad query
// values get 4xx; a thousand requests, stalled and abruptly closed connections leave it answering;
// a state change restarts the render and its first frame follows within about a second; SIGINT
// ends `relief view` with status 0. Loopback only, bounded loops, every wait with a deadline.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <memory>
#include <regex>
#include <thread>

#include "relief/error.h"
#include "relief/image/image.h"
#include "relief/tools/view/request_guard.h"
#include "relief/tools/view/view_server.h"
#include "relief/tools/view/view_session.h"
#include "test_support.h"

extern char** environ;

using namespace relief;
using nlohmann::json;
using clock_type = std::chrono::steady_clock;

namespace {

// A TCP connection to 127.0.0.1:port with 5 s send/receive timeouts; -1 on failure.
int connect_loopback(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

void send_all(int fd, const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return;  // the server may close early (e.g. after a 413): what it sent still counts
    sent += size_t(n);
  }
}

// Sends raw bytes (a whole request, "Connection: close" or not) and returns the status code of the
// reply's first line (0 when none came).
int raw_status(int port, const std::string& request) {
  const int fd = connect_loopback(port);
  if (fd < 0) return -1;
  send_all(fd, request);
  std::string reply;
  char buf[4096];
  while (reply.find("\r\n") == std::string::npos) {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, size_t(n));
  }
  close(fd);
  std::smatch m;
  static const std::regex status_line(R"(^HTTP/1\.[01] (\d{3}))");
  return std::regex_search(reply, m, status_line) ? std::stoi(m[1]) : 0;
}

std::string get_request(const std::string& target, const std::string& extra_headers = "") {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra_headers + "Connection: close\r\n\r\n";
}

// A session on a small demo render and a server in front of it.
struct Served {
  std::unique_ptr<ViewSession> session;
  std::unique_ptr<ViewServer> server;
  std::unique_ptr<httplib::Client> client;
  explicit Served(int spp = 8, double rate = 200, int width = 64, int height = 48) {
    RenderOptions o;
    o.width = width;
    o.height = height;
    o.spp = spp;
    session = std::make_unique<ViewSession>(o, std::cerr);
    ViewServerOptions so;
    so.port = 0;
    so.max_requests_per_second = rate;
    server = std::make_unique<ViewServer>(*session, so);
    server->start();
    client = std::make_unique<httplib::Client>("127.0.0.1", server->port());
    client->set_read_timeout(10, 0);
    client->set_connection_timeout(5, 0);
  }
  int port() const { return server->port(); }
  json status() {
    auto r = client->Get("/api/status");
    EXPECT_TRUE(r && r->status == 200);
    return r ? json::parse(r->body) : json();
  }
  bool wait_complete() {
    return session->wait_until([](const ViewProgress& p) { return !p.running && p.frame > 0; }, std::chrono::seconds(60));
  }
};

}  // namespace

TEST(ViewRequestGuard, PlainPathsOnly) {
  for (const char* ok : {"/", "/app.js", "/api/status", "/api/frame.png?frame=3&x=%2e%2e", "/api/save.exr"})
    EXPECT_TRUE(is_plain_request_path(ok)) << ok;
  for (const char* bad : {"", "api/status", "/../etc/passwd", "/%2e%2e/", "/api/../../x", "/api%2Fstatus", "//etc/passwd",
                          "/a\\b", "/index.html/..", "/api/status%00", "http://127.0.0.1/api/status", "/api/ status"})
    EXPECT_FALSE(is_plain_request_path(bad)) << bad;
  auto verdict = [](auto&& change) {
    RequestFacts r;
    r.target = "/api/status";
    r.header_bytes = 100;
    r.header_count = 3;
    r.host = "127.0.0.1:8080";
    change(r);
    return check_request(r).status;
  };
  EXPECT_EQ(verdict([](RequestFacts&) {}), 0);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.header_bytes = 9000; }), 431);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.header_count = 65; }), 431);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.content_encoding = true; }), 415);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.range = true; }), 416);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.target = "/%2e%2e/"; }), 400);
  // Host and Origin: this machine's loopback names only (DNS rebinding), the page's own origin only.
  EXPECT_EQ(verdict([](RequestFacts& r) { r.host = ""; }), 0);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.host = "localhost:8080"; }), 0);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.host = "[::1]:8080"; }), 0);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.host = "evil.example:8080"; }), 403);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.host = "127.0.0.1.evil.example"; }), 403);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.host = "evil.example"; r.loopback = false; }), 0);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.origin = "http://127.0.0.1:8080"; }), 0);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.origin = "http://evil.example"; }), 403);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.origin = "null"; }), 403);
  EXPECT_EQ(verdict([](RequestFacts& r) { r.origin = "http://localhost:8080"; }), 403);
  for (const char* h : {"localhost", "LOCALHOST:1", "127.0.0.1", "127.1.2.3:80", "[::1]"}) EXPECT_TRUE(is_loopback_host(h)) << h;
  for (const char* h : {"", "127.0.0", "127.0.0.256", "127.0.0.1.2", "128.0.0.1", "[::2]", "localhost.evil", "0.0.0.0", "[::1"})
    EXPECT_FALSE(is_loopback_host(h)) << h;
}

TEST(ViewRequestGuard, PixelCoordinatesAreWholeNumbers) {
  int v = 0;
  EXPECT_TRUE(parse_pixel_coordinate("0", &v) && v == 0);
  EXPECT_TRUE(parse_pixel_coordinate("639", &v) && v == 639);
  EXPECT_TRUE(parse_pixel_coordinate("-3", &v) && v == -3);
  for (const char* bad : {"", "-", "1.5", "0x10", "1e3", " 1", "1 ", "+1", "12345678901", "abc", "١"})
    EXPECT_FALSE(parse_pixel_coordinate(bad, &v)) << bad;
}

TEST(ViewRequestGuard, RateLimiterRefillsAtItsRate) {
  RateLimiter limiter(100, 10);
  const auto t0 = clock_type::now();
  int admitted = 0;
  for (int i = 0; i < 50; ++i) admitted += limiter.admit(t0);
  EXPECT_EQ(admitted, 10);  // the burst
  admitted = 0;
  for (int i = 0; i < 50; ++i) admitted += limiter.admit(t0 + std::chrono::milliseconds(100));
  EXPECT_EQ(admitted, 10);  // 100/s for 0.1 s, capped at the burst
  EXPECT_FALSE(limiter.admit(t0 + std::chrono::milliseconds(100)));
  EXPECT_TRUE(limiter.admit(t0 + std::chrono::milliseconds(111)));
}

TEST(ViewServer, EveryRouteAnswers) {
  Served s;
  ASSERT_TRUE(s.wait_complete());
  httplib::Client& c = *s.client;
  for (const char* page : {"/", "/index.html", "/app.js", "/style.css"}) {
    auto r = c.Get(page);
    ASSERT_TRUE(r) << page;
    EXPECT_EQ(r->status, 200) << page;
    EXPECT_FALSE(r->body.empty()) << page;
    EXPECT_EQ(r->get_header_value("Cache-Control"), "no-store") << page;
  }
  EXPECT_NE(c.Get("/")->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(c.Get("/app.js")->get_header_value("Content-Type").find("javascript"), std::string::npos);
  EXPECT_NE(c.Get("/style.css")->get_header_value("Content-Type").find("text/css"), std::string::npos);

  ASSERT_TRUE(s.session->wait_for_diagnostics(std::chrono::seconds(30)));
  json st = s.status();
  EXPECT_TRUE(st["diagnostics_ready"].get<bool>());
  for (const char* k : {"frame", "generation", "spp", "target_spp", "samples_per_second", "eta_seconds", "running", "width",
                        "height", "preview", "state", "command", "scene", "diagnostics_ready", "normal_maps", "tangent_check"})
    EXPECT_TRUE(st.contains(k)) << k;
  EXPECT_EQ(st["width"], 64);
  EXPECT_EQ(st["height"], 48);
  EXPECT_EQ(st["spp"], 8);
  EXPECT_EQ(st["target_spp"], 8);
  EXPECT_FALSE(st["running"].get<bool>());
  EXPECT_EQ(st["scene"]["meshes"], 4);
  EXPECT_EQ(st["normal_maps"].size(), 3u);
  EXPECT_TRUE(st["tangent_check"].is_null());
  EXPECT_EQ(st["command"].get<std::string>().rfind("relief render ", 0), 0u);

  auto frame = c.Get("/api/frame.png");
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->status, 200);
  EXPECT_EQ(frame->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(frame->get_header_value("X-Relief-Spp"), "8");
  EXPECT_EQ(frame->get_header_value("X-Relief-Frame"), std::to_string(st["frame"].get<int>()));
  const Image img = decode_image(reinterpret_cast<const unsigned char*>(frame->body.data()), frame->body.size(), "frame.png");
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(img.height, 48);

  auto inspect = c.Get("/api/inspect?x=32&y=30");
  ASSERT_TRUE(inspect);
  EXPECT_EQ(inspect->status, 200);
  const json p = json::parse(inspect->body);
  EXPECT_EQ(p["x"], 32);
  EXPECT_EQ(p["samples"], 8);
  EXPECT_TRUE(p["aovs"].contains("depth"));

  auto exr = c.Get("/api/save.exr");
  ASSERT_TRUE(exr);
  EXPECT_EQ(exr->status, 200);
  EXPECT_NE(exr->get_header_value("Content-Disposition").find("attachment"), std::string::npos);
  const ExrChannels ch =
      decode_exr_channels(reinterpret_cast<const unsigned char*>(exr->body.data()), exr->body.size(), "save.exr");
  EXPECT_EQ(ch.width, 64);
  EXPECT_TRUE(ch.channels.count("normal.R") && ch.channels.count("depth") && ch.channels.count("uv.V"));
  auto png = c.Get("/api/save.png");
  ASSERT_TRUE(png);
  EXPECT_EQ(png->status, 200);
  const Image saved = decode_image(reinterpret_cast<const unsigned char*>(png->body.data()), png->body.size(), "save.png");
  EXPECT_TRUE(saved.pixels == img.pixels) << "save.png shows another image than frame.png";

  // A display change: a new frame number, the same accumulation.
  auto post = c.Post("/api/state", R"({"aov": "normal", "exposure": 1})", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 200);
  const json after = json::parse(post->body);
  EXPECT_EQ(after["state"]["aov"], "normal");
  EXPECT_EQ(after["generation"], st["generation"]);
  EXPECT_GT(after["frame"].get<int>(), st["frame"].get<int>());
  EXPECT_EQ(after["spp"], 8);
  EXPECT_NE(c.Get("/api/frame.png")->body, frame->body);

  // Stop and continue (of a finished render: it stays finished).
  auto stop = c.Post("/api/stop", "", "application/json");
  ASSERT_TRUE(stop);
  EXPECT_EQ(stop->status, 200);
  EXPECT_FALSE(json::parse(stop->body)["running"].get<bool>());
  auto cont = c.Post("/api/continue", "", "application/json");
  ASSERT_TRUE(cont);
  EXPECT_EQ(cont->status, 200);
  EXPECT_EQ(json::parse(cont->body)["spp"], 8);
}

TEST(ViewServer, StopAndContinueAMovingRender) {
  Served s(100000);
  httplib::Client& c = *s.client;
  ASSERT_TRUE(s.session->wait_until([](const ViewProgress& p) { return p.spp >= 1; }, std::chrono::seconds(30)));
  auto stop = c.Post("/api/stop", "", "application/json");
  ASSERT_TRUE(stop && stop->status == 200);
  ASSERT_TRUE(s.session->wait_until([](const ViewProgress& p) { return !p.running; }, std::chrono::seconds(10)));
  const int stopped = s.status()["spp"];
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(s.status()["spp"].get<int>(), stopped) << "rendering went on after stop";
  EXPECT_TRUE(s.status()["eta_seconds"].is_null());
  auto cont = c.Post("/api/continue", "", "application/json");
  ASSERT_TRUE(cont && cont->status == 200);
  EXPECT_TRUE(json::parse(cont->body)["running"].get<bool>());
  EXPECT_TRUE(s.session->wait_until([&](const ViewProgress& p) { return p.spp > uint32_t(stopped); }, std::chrono::seconds(30)));
  const json running = s.status();
  EXPECT_GT(running["samples_per_second"].get<double>(), 0);
  EXPECT_TRUE(running["eta_seconds"].is_number());
}

TEST(ViewServer, PathsOutsideTheRoutesAre4xx) {
  Served s;
  for (const char* target : {"/../etc/passwd", "/%2e%2e/", "/%2e%2e/%2e%2e/etc/passwd", "/api/../../x", "/api%2Fstatus",
                             "/api%2fstatus", "/api/..%2F..%2Fetc%2Fpasswd", "//etc/passwd", "/index.html/../app.js",
                             "/api/status/", "/etc/passwd", "/web/index.html", "/src/relief/tools/view/web/app.js",
                             "/api/save.exr/../../../etc/passwd", "/api/frame%2epng", "/app%2ejs", "/nothing", "/api",
                             "/api/", "/api/unknown", "/favicon.ico", "/api/saveXexr", "/app_js", "*"}) {
    const int status = raw_status(s.port(), get_request(target));
    EXPECT_GE(status, 400) << target;
    EXPECT_LT(status, 500) << target;
  }
  // Methods the routes do not take.
  EXPECT_EQ(raw_status(s.port(), "DELETE /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status(s.port(), "PUT /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}") / 100, 4);
  EXPECT_EQ(raw_status(s.port(), "BREW /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status(s.port(), "POST /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status(s.port(), "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n") / 100, 4);
  // Malformed request lines and headers.
  EXPECT_EQ(raw_status(s.port(), "GET\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status(s.port(), "GET / HTTP/9.9\r\nConnection: close\r\n\r\n") / 100, 4);
  EXPECT_EQ(raw_status(s.port(), std::string("GET /\0 HTTP/1.1\r\nConnection: close\r\n\r\n", 38)) / 100, 4);
  // Another site's name for 127.0.0.1 (DNS rebinding), another site's page posting here.
  EXPECT_EQ(raw_status(s.port(), "GET /api/status HTTP/1.1\r\nHost: evil.example:8080\r\nConnection: close\r\n\r\n"), 403);
  EXPECT_EQ(raw_status(s.port(), "POST /api/stop HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s.port()) +
                                     "\r\nOrigin: http://evil.example\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"),
            403);
  EXPECT_EQ(raw_status(s.port(), "POST /api/stop HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s.port()) + "\r\nOrigin: http://127.0.0.1:" +
                                     std::to_string(s.port()) + "\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"),
            200);
  // The server still answers.
  EXPECT_EQ(raw_status(s.port(), get_request("/api/status")), 200);
}

TEST(ViewServer, OversizedHeadersAndBodiesAre4xx) {
  Served s;
  const int port = s.port();
  // One header line over 8 KiB, many small ones over 8 KiB together, too many fields.
  EXPECT_TRUE(raw_status(port, get_request("/api/status", "X-Big: " + std::string(10000, 'a') + "\r\n")) == 400 ||
              raw_status(port, get_request("/api/status", "X-Big: " + std::string(10000, 'a') + "\r\n")) == 431);
  std::string many;
  for (int i = 0; i < 40; ++i) many += "X-H" + std::to_string(i) + ": " + std::string(300, 'b') + "\r\n";
  EXPECT_EQ(raw_status(port, get_request("/api/status", many)), 431);
  std::string fields;
  for (int i = 0; i < 100; ++i) fields += "X-F" + std::to_string(i) + ": 1\r\n";
  EXPECT_EQ(raw_status(port, get_request("/api/status", fields)), 431);
  // A target over httplib's 8 KiB URI limit.
  EXPECT_EQ(raw_status(port, get_request("/api/inspect?x=1&y=1&pad=" + std::string(9000, 'p'))) / 100, 4);
  // Bodies: over 64 KiB by Content-Length, and by chunks.
  const std::string big(70 * 1024, ' ');
  EXPECT_EQ(raw_status(port, "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: " +
                                 std::to_string(big.size()) + "\r\nConnection: close\r\n\r\n" + big),
            413);
  // (Refused at once, not after waiting for the 93 GiB announced.)
  const auto t0 = clock_type::now();
  EXPECT_EQ(raw_status(port, "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 99999999999\r\nConnection: close\r\n\r\n{}"),
            413);
  EXPECT_LT(std::chrono::duration<double>(clock_type::now() - t0).count(), 1.0);
  EXPECT_EQ(raw_status(port, "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: -5\r\nConnection: close\r\n\r\n{}") / 100, 4);
  std::string chunked = "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n";
  for (int i = 0; i < 20; ++i) chunked += "1000\r\n" + std::string(4096, ' ') + "\r\n";
  chunked += "0\r\n\r\n";
  const int chunked_status = raw_status(port, chunked);
  EXPECT_TRUE(chunked_status == 413 || chunked_status == 400) << chunked_status;
  // Compressed bodies and byte ranges are refused.
  EXPECT_EQ(raw_status(port, "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Encoding: gzip\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}"),
            415);
  EXPECT_EQ(raw_status(port, get_request("/api/frame.png", "Range: bytes=0-1,2-3,4-5\r\n")), 416);
  // A body just under the cap is read (and refused for what it says, not its size).
  const std::string padded = "{\"fov\": 30" + std::string(60 * 1024, ' ') + "}";
  auto r = s.client->Post("/api/state", padded, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(raw_status(port, get_request("/api/status")), 200);
}

TEST(ViewServer, BadJsonAndQueryValuesAre400WithOneLine) {
  Served s;
  httplib::Client& c = *s.client;
  for (const char* body : {"", "{", "nul", "[]", "{\"fov\": \"wide\"}", "{\"spp\": 0}", "{\"zoom\": 2}", "{\"env\": \"/etc/passwd\"}",
                           "{\"env\": \"map.hdr\"}", "\xff\xfe{}", "{\"look_from\": [1, 2, 3], \"look_at\": [1, 2, 3]}"}) {
    auto r = c.Post("/api/state", body, "application/json");
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, 400) << body;
    const json e = json::parse(r->body);
    const std::string m = e["error"];
    EXPECT_EQ(m.rfind("state: ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  for (const char* q : {"", "?x=1", "?y=1", "?x=a&y=1", "?x=1.5&y=1", "?x=1&y=-1", "?x=64&y=0", "?x=0&y=48", "?x=1e2&y=1",
                        "?x=0x1&y=1", "?x=1&y=1&x=2", "?x=99999999999&y=1", "?x=%20&y=1", "?x=&y="}) {
    auto r = c.Get(std::string("/api/inspect") + q);
    ASSERT_TRUE(r) << q;
    EXPECT_EQ(r->status, 400) << q << ": " << r->body;
    EXPECT_TRUE(json::parse(r->body).contains("error")) << r->body;
  }
  EXPECT_EQ(c.Get("/api/inspect?x=63&y=47")->status, 200);
  // Nothing of that changed the state.
  EXPECT_EQ(s.status()["generation"], 0);
}

// 1,000 requests in a loop (each answered 200, or 429 once over the rate cap), then stalled
// connections, half requests and resets: the server keeps answering.
TEST(ViewServer, SurvivesManyRequestsAndAbruptDisconnects) {
  Served s;
  ASSERT_TRUE(s.wait_complete());
  int ok = 0, limited = 0, other = 0;
  const char* targets[] = {"/api/status", "/api/frame.png", "/api/inspect?x=5&y=7", "/", "/nothing"};
  // (Over kept-alive connections, as a browser sends them: a thousand fresh ones would leave as
  // many in TIME_WAIT, and a later connect that reuses one can wait a second for its SYN.)
  httplib::Client keep("127.0.0.1", s.port());
  keep.set_keep_alive(true);
  keep.set_read_timeout(10, 0);
  for (int i = 0; i < 1000; ++i) {
    auto r = keep.Get(targets[i % 5]);
    if (!r) {
      ++other;
      continue;
    }
    if (r->status == 429) ++limited;
    else if (r->status == 200 || (i % 5 == 4 && r->status == 404)) ++ok;
    else ++other;
  }
  EXPECT_EQ(other, 0);
  EXPECT_GE(ok, 200);
  std::printf("1000 requests: %d answered, %d over the rate cap (429)\n", ok, limited);

  // Connections that stall mid-request and stay open occupy workers until the read timeout; the
  // pool is larger than a few of them.
  std::vector<int> stalled;
  for (int i = 0; i < 6; ++i) {
    const int fd = connect_loopback(s.port());
    ASSERT_GE(fd, 0);
    send_all(fd, "GET /api/status HTTP/1.1\r\nHost: 127.");
    stalled.push_back(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // (a fresh second of the rate cap)
  const auto t0 = clock_type::now();
  EXPECT_EQ(raw_status(s.port(), get_request("/api/status")), 200);
  EXPECT_LT(std::chrono::duration<double>(clock_type::now() - t0).count(), 2.0);
  for (int fd : stalled) close(fd);

  // Half requests closed at once, bodies cut short, and responses reset before they are read.
  for (int i = 0; i < 60; ++i) {
    const int fd = connect_loopback(s.port());
    ASSERT_GE(fd, 0);
    switch (i % 4) {
      case 0: send_all(fd, "GET /api/sta"); break;
      case 1: send_all(fd, "POST /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 100\r\n\r\n{\"fo"); break;
      case 2: break;  // connect, then nothing
      case 3: {
        send_all(fd, get_request("/api/frame.png"));
        linger l{1, 0};  // close with a reset, mid-response
        setsockopt(fd, SOL_SOCKET, SO_LINGER, &l, sizeof l);
        break;
      }
    }
    close(fd);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  EXPECT_EQ(raw_status(s.port(), get_request("/api/status")), 200);
  auto frame = s.client->Get("/api/frame.png");
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->status, 200);
}

TEST(ViewServer, RateCapAnswers429) {
  Served s(8, 20);  // 20 requests/s
  int limited = 0;
  for (int i = 0; i < 60; ++i) {
    const int status = raw_status(s.port(), get_request("/api/status"));
    EXPECT_TRUE(status == 200 || status == 429) << status;
    limited += status == 429;
  }
  EXPECT_GT(limited, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_EQ(raw_status(s.port(), get_request("/api/status")), 200);
}

// Several clients at once share the session: status, frames and inspections while the state moves.
TEST(ViewServer, ClientsShareTheSession) {
  Served s(32, 100000);
  std::atomic<int> failures{0}, answers{0};
  std::vector<std::thread> clients;
  for (int k = 0; k < 4; ++k)
    clients.emplace_back([&, k] {
      httplib::Client c("127.0.0.1", s.port());
      c.set_read_timeout(10, 0);
      for (int i = 0; i < 40; ++i) {
        httplib::Result r = k == 0 && i % 8 == 0
                                ? c.Post("/api/state", "{\"fov\": " + std::to_string(30 + i) + "}", "application/json")
                                : c.Get(i % 3 == 0 ? "/api/frame.png" : i % 3 == 1 ? "/api/status" : "/api/inspect?x=10&y=10");
        if (!r || (r->status != 200 && r->status != 503)) ++failures;
        else ++answers;
      }
    });
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(answers.load(), 160);
  EXPECT_EQ(s.status()["state"]["fov"], 62);
}

// A state change restarts the accumulation (a new generation) and its first frame arrives within
// about a second; preview frames are a quarter of the size.
TEST(ViewServer, StateChangeRestartsAndTheNextFrameFollows) {
  Served s(1000000);
  httplib::Client& c = *s.client;
  ASSERT_TRUE(s.session->wait_until([](const ViewProgress& p) { return p.spp >= 2; }, std::chrono::seconds(30)));
  const json before = s.status();
  const auto t0 = clock_type::now();
  auto post = c.Post("/api/state", R"({"look_from": [0.5, 2, 5]})", "application/json");
  ASSERT_TRUE(post);
  ASSERT_EQ(post->status, 200) << post->body;
  const json after = json::parse(post->body);
  EXPECT_EQ(after["generation"].get<int>(), before["generation"].get<int>() + 1);
  const int posted_frame = after["frame"];
  json now;
  double seconds = 0;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    now = s.status();
    seconds = std::chrono::duration<double>(clock_type::now() - t0).count();
  } while (!(now["spp"].get<int>() >= 1 && now["frame"].get<int>() > posted_frame) && seconds < 10);
  std::printf("first frame after a camera change: %.3f s\n", seconds);
  EXPECT_LT(seconds, 1.5);
  EXPECT_EQ(now["generation"], after["generation"]);
  auto frame = c.Get("/api/frame.png");
  ASSERT_TRUE(frame && frame->status == 200);
  EXPECT_GE(std::stoi(frame->get_header_value("X-Relief-Frame")), now["frame"].get<int>());

  // Preview: a smaller frame, then full size again.
  ASSERT_EQ(c.Post("/api/state", R"({"preview": true})", "application/json")->status, 200);
  ASSERT_TRUE(s.session->wait_until([](const ViewProgress& p) { return p.spp >= 1 && p.frame_generation == p.generation; },
                                    std::chrono::seconds(10)));
  auto small = c.Get("/api/frame.png");
  const Image img = decode_image(reinterpret_cast<const unsigned char*>(small->body.data()), small->body.size(), "f.png");
  EXPECT_EQ(img.width, 16);
  EXPECT_EQ(img.height, 12);
  EXPECT_TRUE(s.status()["preview"].get<bool>());
  // The inspector maps full-resolution pixels onto the preview's.
  auto p = c.Get("/api/inspect?x=63&y=47");
  ASSERT_TRUE(p && p->status == 200);
  EXPECT_GE(json::parse(p->body)["samples"].get<int>(), 1);
  ASSERT_EQ(c.Post("/api/state", R"({"preview": false})", "application/json")->status, 200);
  ASSERT_TRUE(s.session->wait_until([](const ViewProgress& p) { return p.spp >= 1 && p.frame_generation == p.generation; },
                                    std::chrono::seconds(10)));
  auto full = c.Get("/api/frame.png");
  EXPECT_EQ(decode_image(reinterpret_cast<const unsigned char*>(full->body.data()), full->body.size(), "f.png").width, 64);
}

namespace {

// `relief view ARGS` with stdout on a pipe; its pid and the read end.
pid_t spawn_view(const std::string& args, int* stdout_fd) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  const std::string cmd = std::string("exec '") + RELIEF_CLI_PATH + "' view " + args;
  const char* argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, "/bin/sh", &actions, nullptr, const_cast<char**>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return -1;
  }
  *stdout_fd = fds[0];
  return pid;
}

// The first line from `fd`, waiting at most `seconds`.
std::string read_line(int fd, double seconds) {
  std::string line;
  const auto end = clock_type::now() + std::chrono::duration<double>(seconds);
  while (line.find('\n') == std::string::npos && clock_type::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    char buf[256];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    line.append(buf, size_t(n));
  }
  return line.substr(0, line.find('\n'));
}

// The exit code of `pid` if it ends within `seconds`; -1 (and the process killed) otherwise.
int wait_exit(pid_t pid, double seconds) {
  const auto end = clock_type::now() + std::chrono::duration<double>(seconds);
  while (clock_type::now() < end) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

}  // namespace

TEST(ViewCli, PrintsItsUrlServesAndStopsOnSigintWithStatus0) {
  for (int signal_number : {SIGINT, SIGTERM}) {
    int out = -1;
    const pid_t pid = spawn_view("--port 0 --width 64 --height 48 --spp 100000", &out);
    ASSERT_GT(pid, 0);
    const std::string line = read_line(out, 30);
    std::smatch m;
    const std::regex url(R"(^relief view: http://127\.0\.0\.1:(\d+)/$)");
    ASSERT_TRUE(std::regex_match(line, m, url)) << "'" << line << "'";
    const int port = std::stoi(m[1]);
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(10, 0);
    auto r = c.Get("/api/status");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(json::parse(r->body)["width"], 64);
    // Mid-render (the target is far away): the signal stops the render thread and the server.
    const auto t0 = clock_type::now();
    kill(pid, signal_number);
    EXPECT_EQ(wait_exit(pid, 10), 0) << "signal " << signal_number;
    std::printf("exit after signal %d: %.3f s\n", signal_number, std::chrono::duration<double>(clock_type::now() - t0).count());
    close(out);
    EXPECT_EQ(raw_status(port, get_request("/api/status")), -1) << "still serving after the signal";
  }
}

TEST(ViewCli, BadInvocationsAreOneLineErrors) {
  test::expect_one_line_error(test::run_cli("view --bind localhost"), {"--bind: expected a numeric IPv4 or IPv6 address", "localhost"});
  test::expect_one_line_error(test::run_cli("view --port 70000"), {"--port: expected an integer from 0 to 65535, got '70000'"});
  test::expect_one_line_error(test::run_cli("view /no/such/scene.glb --port 0"), {"/no/such/scene.glb"});
  test::expect_one_line_error(test::run_cli("view --width 0"), {"--width"});
  test::expect_one_line_error(test::run_cli("view --tonemap filmic --port 0"), {"--tonemap", "filmic"});
  // A port in use.
  Served s;
  test::expect_one_line_error(test::run_cli("view --width 8 --height 8 --port " + std::to_string(s.port())),
                              {"cannot listen on 127.0.0.1:" + std::to_string(s.port())});
}
