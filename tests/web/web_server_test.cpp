// The live view's server on real sockets (Beast clients here, its io_context on a thread):
// files and refusals, the WebSocket's hello and control requests, the bounds (pages at once,
// a page that never reads, many pages coming and going).
#include <gtest/gtest.h>

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <fstream>
#include <thread>

#include <fmt/format.h>

#include "control/control_test_support.h"
#include "bridge_facts.h"
#include "control/fake_control_handler.h"
#include "web/web_server.h"
#include "web/web_socket_session.h"

namespace lauv::bridge {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;

class FakeBackend : public WebBackend {
 public:
  std::string hello_message() override { return R"({"type":"hello","version":1})"; }
  std::string snapshot_message() override { return R"({"type":"update","seq":0,"secret":"run data"})"; }
};

struct HttpResult {
  int status = 0;
  std::string body;
  std::string content_length;
};

long rss_kib() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

class WebServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = temp_.path();
    std::ofstream(dir + "/index.html") << "<!doctype html><title>lauv-hil</title><meta content=\"{{TOKEN}}\">";
    std::ofstream(dir + "/app.js") << "console.log('app');";
    std::ofstream(dir + "/style.css") << "body{}";
    std::ofstream(dir + "/chart.js") << "/* chart */";
  }
  void TearDown() override {
    io_.call([this] {
      server_.reset();
      return 0;
    });
  }
  WebServerOptions options() {
    WebServerOptions o;
    o.page_dir = temp_.path();
    o.chart_js = temp_.path() + "/chart.js";
    return o;
  }
  std::optional<std::string> start(WebServerOptions o) {
    return io_.call([&] {
      server_ = std::make_unique<WebServer>(io_.io(), handler_, backend_);
      auto error = server_->listen(std::move(o));
      port_ = server_->port();
      token_ = server_->token();
      return error;
    });
  }
  WebCounters counters() {
    return io_.call([this] { return server_->counters(); });
  }
  std::size_t pages() {
    return io_.call([this] { return server_->pages(); });
  }
  std::string with_token(const std::string& path) const { return path + "?token=" + token_; }
  std::string host() const { return fmt::format("127.0.0.1:{}", port_); }

  HttpResult get(const std::string& target, http::verb verb = http::verb::get, const std::string& host_header = "") {
    boost::asio::io_context io;
    beast::tcp_stream stream(io);
    stream.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    http::request<http::string_body> request(verb, target, 11);
    request.set(http::field::host, host_header.empty() ? host() : host_header);
    request.prepare_payload();
    http::write(stream, request);
    beast::flat_buffer buffer;
    http::response_parser<http::string_body> parser;
    if (verb == http::verb::head) parser.skip(true);  // a reply to HEAD has no body
    http::read(stream, buffer, parser);
    const auto& response = parser.get();
    HttpResult r{static_cast<int>(response.result_int()), response.body(), ""};
    if (const auto it = response.find(http::field::content_length); it != response.end()) r.content_length = std::string(it->value());
    return r;
  }

  // The status of a WebSocket upgrade request to /ws, as plain HTTP.
  int upgrade_status(const std::string& origin) {
    boost::asio::io_context io;
    beast::tcp_stream stream(io);
    stream.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    http::request<http::string_body> request(http::verb::get, with_token("/ws"), 11);
    request.set(http::field::host, host());
    request.set(http::field::connection, "Upgrade");
    request.set(http::field::upgrade, "websocket");
    request.set(http::field::sec_websocket_version, "13");
    request.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    if (!origin.empty()) request.set(http::field::origin, origin);
    http::write(stream, request);
    beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(stream, buffer, response);
    return static_cast<int>(response.result_int());
  }

  // A page's WebSocket; rcvbuf > 0 shrinks its receive buffer first (a page that stalls).
  struct Page {
    boost::asio::io_context io;
    websocket::stream<tcp::socket> ws{io};
  };
  std::unique_ptr<Page> open_page(const std::string& origin, int* refused_status = nullptr, int rcvbuf = 0) {
    auto page = std::make_unique<Page>();
    tcp::socket& socket = page->ws.next_layer();
    socket.open(tcp::v4());
    if (rcvbuf > 0) socket.set_option(boost::asio::socket_base::receive_buffer_size(rcvbuf));
    socket.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port_)));
    page->ws.set_option(websocket::stream_base::decorator([origin](websocket::request_type& r) {
      if (!origin.empty()) r.set(http::field::origin, origin);
    }));
    websocket::response_type response;
    boost::system::error_code error;
    page->ws.handshake(response, host(), with_token("/ws"), error);
    if (error) {
      // Beast 1.74 leaves `response` empty when the upgrade is declined: ask again in plain HTTP.
      if (refused_status != nullptr) *refused_status = upgrade_status(origin);
      return nullptr;
    }
    return page;
  }
  static nlohmann::json read_message(Page& page) {
    beast::flat_buffer buffer;
    page.ws.read(buffer);
    return nlohmann::json::parse(beast::buffers_to_string(buffer.data()));
  }

  test::TempDir temp_;
  test::FakeControlHandler handler_;
  FakeBackend backend_;
  test::IoThread io_;
  std::unique_ptr<WebServer> server_;
  int port_ = 0;
  std::string token_;
};

TEST_F(WebServerTest, ServesThePageOnlyWithTheToken) {
  ASSERT_EQ(start(options()), std::nullopt);
  EXPECT_EQ(token_.size(), 64u);
  const HttpResult none = get("/");
  EXPECT_EQ(none.status, 401);
  EXPECT_NE(none.body.find("token"), std::string::npos);
  EXPECT_EQ(none.body.find("lauv-hil</title>"), std::string::npos);  // no data
  EXPECT_EQ(get("/api/snapshot").status, 401);
  EXPECT_EQ(get("/api/snapshot").body.find("run data"), std::string::npos);
  EXPECT_EQ(get("/?token=0123").status, 403);
  EXPECT_EQ(get("/app.js?token=wrong").status, 403);
  EXPECT_EQ(get(with_token("/"), http::verb::get, "evil.example:" + std::to_string(port_)).status, 403);  // DNS rebinding

  // The page carries the token in its own URLs: the server writes it in.
  const HttpResult page = get(with_token("/"));
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.body, "<!doctype html><title>lauv-hil</title><meta content=\"" + token_ + "\">");
  EXPECT_EQ(get(with_token("/app.js")).body, "console.log('app');");
  EXPECT_EQ(get(with_token("/style.css")).body, "body{}");
  EXPECT_EQ(get(with_token("/lib/chart.js")).body, "/* chart */");
  EXPECT_EQ(get(with_token("/api/snapshot")).body, backend_.snapshot_message());
  EXPECT_EQ(get(with_token("/etc/passwd")).status, 404);
  EXPECT_EQ(get(with_token("/../index.html")).status, 404);
  EXPECT_EQ(get(with_token("/"), http::verb::post).status, 405);
  const HttpResult head = get(with_token("/app.js"), http::verb::head);
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.body, "");
  EXPECT_EQ(head.content_length, "19");  // what GET sends
  const WebCounters c = counters();
  EXPECT_EQ(c.refused_no_token, 3u);
  EXPECT_EQ(c.refused_wrong_token, 2u);
  EXPECT_EQ(c.refused_origin, 1u);
  EXPECT_EQ(c.not_found, 2u);
}

TEST_F(WebServerTest, ListensOnLoopbackUnlessAllowed) {
  WebServerOptions o = options();
  o.host = "0.0.0.0";
  const auto refused = start(o);
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("--web-allow-remote"), std::string::npos) << *refused;
  o.allow_remote = true;
  EXPECT_EQ(start(o), std::nullopt);
  EXPECT_GT(port_, 0);
}

TEST_F(WebServerTest, NamesAMissingChartLibrary) {
  WebServerOptions o = options();
  o.chart_js = temp_.path() + "/no-chart.js";
  const auto error = start(o);
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("no-chart.js"), std::string::npos) << *error;
  EXPECT_NE(error->find("libjs-chart.js"), std::string::npos) << *error;
}

TEST_F(WebServerTest, APageGetsTheHelloAndDrivesTheControlCommands) {
  ASSERT_EQ(start(options()), std::nullopt);
  auto page = open_page("http://" + host());
  ASSERT_TRUE(page);
  EXPECT_EQ(read_message(*page)["type"], "hello");
  page->ws.text(true);
  page->ws.write(boost::asio::buffer(std::string(R"({"cmd":"pause","args":{},"id":7})")));
  const nlohmann::json reply = read_message(*page);
  EXPECT_EQ(reply["type"], "reply");
  EXPECT_EQ(reply["reply"]["ok"], true);
  EXPECT_EQ(reply["reply"]["id"], 7);
  page->ws.write(boost::asio::buffer(std::string(R"({"cmd":"no-such","id":8})")));
  const nlohmann::json refused = read_message(*page);
  EXPECT_EQ(refused["reply"]["ok"], false);
  EXPECT_NE(refused["reply"]["error"].get<std::string>().find("no-such"), std::string::npos);
  const auto calls = handler_.calls();
  ASSERT_EQ(calls.size(), 1u);  // the unknown command never reached the handler
  EXPECT_EQ(calls[0].command, "pause");
  EXPECT_EQ(calls[0].origin.rfind("web view (127.0.0.1:", 0), 0u) << calls[0].origin;
  EXPECT_EQ(counters().requests, 2u);
  EXPECT_EQ(counters().bad_requests, 1u);
}

TEST_F(WebServerTest, RefusesAPageOfAnotherOrigin) {
  ASSERT_EQ(start(options()), std::nullopt);
  int status = 0;
  EXPECT_FALSE(open_page("http://evil.example", &status));
  EXPECT_EQ(status, 403);
  EXPECT_EQ(counters().refused_origin, 2u);  // the handshake and the plain request that read its status
  EXPECT_TRUE(handler_.calls().empty());
}

TEST_F(WebServerTest, ServesAtMostMaxClientsPages) {
  WebServerOptions o = options();
  o.max_clients = 3;
  ASSERT_EQ(start(o), std::nullopt);
  std::vector<std::unique_ptr<Page>> held;
  for (int i = 0; i < 3; ++i) {
    held.push_back(open_page(""));
    ASSERT_TRUE(held.back());
    read_message(*held.back());
  }
  int status = 0;
  EXPECT_FALSE(open_page("", &status));
  EXPECT_EQ(status, 503);
  EXPECT_EQ(counters().refused_too_many, 2u);  // the handshake and the plain request that read its status
  held.front()->ws.close(websocket::close_code::normal);
  held.erase(held.begin());
  ASSERT_TRUE(test::wait_until([&] { return pages() == 2; }));
  EXPECT_TRUE(open_page(""));  // a slot is free again
}

TEST_F(WebServerTest, TwentyPagesComingAndGoingLeaveNothingBehind) {
  ASSERT_EQ(start(options()), std::nullopt);
  for (int i = 0; i < 20; ++i) {
    auto page = open_page("");
    ASSERT_TRUE(page) << i;
    EXPECT_EQ(read_message(*page)["type"], "hello");
    if (i % 2 == 0) {
      page->ws.close(websocket::close_code::going_away);
    }  // the others just drop the connection
  }
  EXPECT_TRUE(test::wait_until([&] { return pages() == 0; }));
  EXPECT_EQ(counters().pages_connected, 20u);
  // And the server still serves.
  auto page = open_page("");
  ASSERT_TRUE(page);
  EXPECT_EQ(read_message(*page)["type"], "hello");
}

TEST_F(WebServerTest, APageThatNeverReadsLosesUpdatesNotMemory) {
  ASSERT_EQ(start(options()), std::nullopt);
  auto stalled = open_page("", nullptr, 4096);
  ASSERT_TRUE(stalled);
  ASSERT_TRUE(test::wait_until([&] { return pages() == 1; }));
  const std::string update = R"({"type":"update",)" + std::string(R"("pad":")") + std::string(64 * 1024, 'x') + "\"}";
  const long rss_before = rss_kib();
  constexpr int kUpdates = 2000;  // 128 MiB in all
  for (int i = 0; i < kUpdates; i += 20)
    io_.call([&] {
      for (int k = 0; k < 20; ++k) server_->broadcast(update);
      return 0;
    });
  const long rss_growth_kib = rss_kib() - rss_before;
  const WebCounters c = counters();
  EXPECT_GT(c.updates_dropped, static_cast<std::uint64_t>(kUpdates) * 9 / 10);
  // Every update was sent, dropped, or is one of the few still queued.
  EXPECT_LE(c.updates_sent + c.updates_dropped, static_cast<std::uint64_t>(kUpdates));
  EXPECT_GE(c.updates_sent + c.updates_dropped + kMaxQueuedUpdates + 1, static_cast<std::uint64_t>(kUpdates));
  EXPECT_LT(rss_growth_kib, 32 * 1024) << "the stalled page's queue grew by " << rss_growth_kib << " KiB";
  EXPECT_EQ(pages(), 1u);  // updates are dropped, the page is not closed for them
  // A page that reads meanwhile is served.
  auto reader = open_page("");
  ASSERT_TRUE(reader);
  EXPECT_EQ(read_message(*reader)["type"], "hello");
}

}  // namespace
}  // namespace lauv::bridge
