// The control server on real sockets with a fake handler, its io_context on a thread.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "child_process.h"
#include "control/control_server.h"
#include "control_test_support.h"
#include "fake_control_handler.h"

namespace lauv::bridge {
namespace {

using test::FakeControlHandler;
using test::IoThread;
using test::LineClient;
using test::TempDir;

constexpr const char* kStatusReply = R"j({"ok":true,"id":1,"result":{"command":"status","arguments":{}}})j";

class ControlServerTest : public ::testing::Test {
 protected:
  void TearDown() override {
    io_.call([this] {
      servers_.clear();
      return 0;
    });
  }

  ControlServer& new_server() {
    return *io_.call([this] {
      servers_.push_back(std::make_unique<ControlServer>(io_.io(), handler_));
      return servers_.back().get();
    });
  }
  std::optional<std::string> listen_unix(ControlServer& server, const std::string& path) {
    return io_.call([&] { return server.listen_unix(path); });
  }
  std::optional<std::string> listen_tcp(ControlServer& server, const std::string& address, int port) {
    return io_.call([&] { return server.listen_tcp(address, port); });
  }
  ControlCounters counters(ControlServer& server) {
    return io_.call([&] { return server.counters(); });
  }
  // Polls the counters (they change on the io thread) until `done` or a few seconds.
  template <typename Predicate>
  ControlCounters wait_for_counters(ControlServer& server, Predicate done) {
    ControlCounters c = counters(server);
    for (int i = 0; i < 500 && !done(c); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      c = counters(server);
    }
    return c;
  }
  ControlServer& unix_server() {
    ControlServer& server = new_server();
    const auto error = listen_unix(server, socket_path());
    EXPECT_FALSE(error) << *error;
    return server;
  }
  std::string socket_path() const { return dir_.file("control.sock"); }
  std::string ask(LineClient& client, const std::string& line) {
    EXPECT_TRUE(client.send(line + "\n"));
    return client.read_line().value_or("<no reply>");
  }

  TempDir dir_;
  FakeControlHandler handler_;
  IoThread io_;  // after the handler: it stops before the handler goes
  std::vector<std::unique_ptr<ControlServer>> servers_;
};

TEST_F(ControlServerTest, TheSocketFileIsOwnerOnly) {
  const mode_t previous = ::umask(0);  // even with a permissive umask
  unix_server();
  ::umask(previous);
  struct stat info {};
  ASSERT_EQ(::stat(socket_path().c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 07777, 0600u);
}

TEST_F(ControlServerTest, ARequestGetsTheHandlersResultWithItsId) {
  ControlServer& server = unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  ASSERT_TRUE(client.connected());
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
  EXPECT_EQ(ask(client, R"j({"cmd":"add-fault","args":{"fault":{"kind":"drop"}},"id":"x"})j"),
            R"j({"ok":true,"id":"x","result":{"command":"add-fault","arguments":{"fault":{"kind":"drop"}}}})j");
  // Two requests in one write, CRLF and a blank line: two replies in order.
  ASSERT_TRUE(client.send("{\"cmd\":\"pause\",\"id\":2}\r\n\n{\"cmd\":\"resume\",\"id\":3}\n"));
  EXPECT_EQ(client.read_line(), R"j({"ok":true,"id":2,"result":{"command":"pause","arguments":{}}})j");
  EXPECT_EQ(client.read_line(), R"j({"ok":true,"id":3,"result":{"command":"resume","arguments":{}}})j");
  const auto c = counters(server);
  EXPECT_EQ(c.connections, 1u);
  EXPECT_EQ(c.requests, 4u);
  EXPECT_EQ(c.bad_requests, 0u);
  ASSERT_EQ(handler_.calls().size(), 4u);
  EXPECT_EQ(handler_.calls()[1].arguments, (nlohmann::json{{"fault", {{"kind", "drop"}}}}));
}

TEST_F(ControlServerTest, EveryBadRequestGetsItsErrorAndTheConnectionKeepsWorking) {
  ControlServer& server = unix_server();
  handler_.respond_with([](const std::string& command, const nlohmann::json& args) -> nlohmann::ordered_json {
    if (command == "clear-fault") throw ControlError("no fault with id " + args["id"].dump());
    if (command == "timing") throw std::runtime_error("histogram not ready");
    return {{"command", command}, {"arguments", args}};
  });
  LineClient client = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(client, R"j({"cmd": stat})j"),
            R"j({"ok":false,"id":null,"error":"invalid JSON at byte 9: syntax error while parsing value - invalid literal"})j");
  EXPECT_EQ(ask(client, "{\"cmd\":\"\xc3\x28\"}"),
            "{\"ok\":false,\"id\":null,\"error\":\"invalid JSON at byte 10: syntax error while parsing value - invalid "
            "string: ill-formed UTF-8 byte\"}");
  EXPECT_EQ(ask(client, "42"),
            R"j({"ok":false,"id":null,"error":"invalid request: expected a JSON object like {\"cmd\": \"status\"}, got number"})j");
  EXPECT_EQ(ask(client, R"j({"id":5})j"),
            R"j({"ok":false,"id":5,"error":"invalid request: missing \"cmd\" (try {\"cmd\": \"help\"})"})j");
  EXPECT_EQ(ask(client, R"j({"cmd":["status"],"id":6})j"),
            R"j({"ok":false,"id":6,"error":"invalid request: \"cmd\" must be a string, got array"})j");
  EXPECT_EQ(ask(client, R"j({"cmd":"set","args":"depth=3","id":7})j"),
            R"j({"ok":false,"id":7,"error":"invalid request: \"args\" must be an object, got string"})j");
  EXPECT_EQ(ask(client, R"j({"cmd":"explode","id":8})j"),
            R"j({"ok":false,"id":8,"error":"unknown command \"explode\" (send {\"cmd\": \"help\"} for the list)"})j");
  EXPECT_EQ(ask(client, R"j({"cmd":"clear-fault","args":{"id":9},"id":9})j"),
            R"j({"ok":false,"id":9,"error":"no fault with id 9"})j");
  EXPECT_EQ(ask(client, R"j({"cmd":"timing","id":10})j"),
            R"j({"ok":false,"id":10,"error":"internal error: histogram not ready"})j");
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
  const auto c = counters(server);
  EXPECT_EQ(c.requests, 10u);
  EXPECT_EQ(c.bad_requests, 8u);
  EXPECT_EQ(c.internal_errors, 1u);
  EXPECT_EQ(handler_.calls().size(), 3u);  // clear-fault, timing, status
}

TEST_F(ControlServerTest, HelpIsAnsweredByTheServer) {
  unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  const std::string reply = ask(client, R"j({"cmd":"help","id":"h"})j");
  const auto parsed = nlohmann::ordered_json::parse(reply);
  EXPECT_EQ(parsed["ok"], true);
  EXPECT_EQ(parsed["id"], "h");
  std::vector<std::string> names;
  for (const auto& c : parsed["result"]["commands"]) names.push_back(c["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"help", "status", "devices", "links", "faults", "add-fault", "clear-fault",
                                              "pause", "resume", "set", "timing"}));
  EXPECT_EQ(parsed["result"]["commands"][0]["description"], "list the commands with a one-line description each");
  EXPECT_TRUE(handler_.calls().empty());
}

TEST_F(ControlServerTest, ALineOver64KiBIsRefusedAndTheRestOfItDiscarded) {
  ControlServer& server = unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  // Exactly 64 KiB is still a line (here a valid request padded with spaces).
  std::string at_limit = R"j({"cmd":"status","id":1})j";
  at_limit.resize(64 * 1024, ' ');
  EXPECT_EQ(ask(client, at_limit), kStatusReply);
  // One byte more: the error comes at once, before the line even ends.
  std::string over(64 * 1024 + 1, ' ');
  over.replace(0, 23, R"j({"cmd":"status","id":2})j");
  ASSERT_TRUE(client.send(over));
  EXPECT_EQ(client.read_line(), R"j({"ok":false,"id":null,"error":"request line longer than 65536 bytes; it was discarded"})j");
  // The rest of that line (a valid request, were it a line of its own) is skipped.
  ASSERT_TRUE(client.send(std::string(200000, 'x') + R"j({"cmd":"pause","id":3})j" + "\n"));
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
  const auto c = counters(server);
  EXPECT_EQ(c.requests, 3u);
  EXPECT_EQ(c.bad_requests, 1u);
  EXPECT_EQ(handler_.calls().size(), 2u);
}

TEST_F(ControlServerTest, TwoClientsAtOnceEachHaveTheirOwnSession) {
  ControlServer& server = unix_server();
  LineClient first = LineClient::unix_socket(socket_path());
  LineClient second = LineClient::unix_socket(socket_path());
  ASSERT_TRUE(first.send(R"j({"cmd":"pause",)j"));  // half a line
  EXPECT_EQ(ask(second, R"j({"cmd":"status","id":1})j"), kStatusReply);
  EXPECT_EQ(ask(first, R"j("id":"first"})j"), R"j({"ok":true,"id":"first","result":{"command":"pause","arguments":{}}})j");
  EXPECT_EQ(ask(second, R"j({"cmd":"status","id":1})j"), kStatusReply);
  EXPECT_EQ(counters(server).connections, 2u);
}

TEST_F(ControlServerTest, AClientLeavingMidLineCostsNothing) {
  ControlServer& server = unix_server();
  {
    LineClient leaving = LineClient::unix_socket(socket_path());
    ASSERT_TRUE(leaving.send(R"j({"cmd":"clear-fault","args":{"all":tr)j"));
  }
  LineClient client = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
  const auto c = counters(server);
  EXPECT_EQ(c.connections, 2u);
  EXPECT_EQ(c.requests, 1u);
  EXPECT_EQ(handler_.calls().size(), 1u);
}

TEST_F(ControlServerTest, RepliesStillGoOutAfterTheClientStopsSending) {
  unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  ASSERT_TRUE(client.send(R"j({"cmd":"status","id":1})j" "\n"));
  // like `echo ... | socat - UNIX:control.sock`: the sending half closes at once
  client.shutdown_sending();
  EXPECT_EQ(client.read_line(), kStatusReply);
  EXPECT_TRUE(client.closed_by_peer());
}

TEST_F(ControlServerTest, ABurstOfRequestsInOneReadIsAnsweredOverSeveralTurnsInOrderNoneLost) {
  ControlServer& server = unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  std::string requests;
  constexpr int kRequests = 500;  // ~30 turns of kRequestsPerTurn, several reads
  for (int i = 1; i <= kRequests; ++i) requests += fmt::format("{{\"cmd\":\"status\",\"id\":{}}}\n", i);
  ASSERT_TRUE(client.send(requests));
  for (int i = 1; i <= kRequests; ++i) {
    const auto line = client.read_line();
    ASSERT_TRUE(line) << "reply " << i;
    EXPECT_NE(line->find(fmt::format("\"id\":{},", i)), std::string::npos) << *line;
  }
  EXPECT_EQ(counters(server).requests, static_cast<std::uint64_t>(kRequests));
}

TEST_F(ControlServerTest, AClientThatDoesNotReadIsDisconnected) {
  ControlServer& server = unix_server();
  LineClient greedy = LineClient::unix_socket(socket_path());
  std::string requests;
  for (int i = 0; i < 4000; ++i) requests += "{\"cmd\":\"help\"}\n";  // ~4 MB of replies, never read
  greedy.send(requests);
  const auto c = wait_for_counters(server, [](const ControlCounters& k) { return k.slow_clients_disconnected > 0; });
  EXPECT_EQ(c.slow_clients_disconnected, 1u);
  EXPECT_LT(c.requests, 4000u);
  EXPECT_TRUE(greedy.closed_by_peer());
  LineClient polite = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(polite, R"j({"cmd":"status","id":1})j"), kStatusReply);
}

// Many clients that each stay under their own cap but never read: together they cannot hold
// more than kMaxTotalPendingReplyBytes; the one whose replies waited longest goes first.
TEST_F(ControlServerTest, ManyClientsThatDoNotReadShareOneBudgetOldestDroppedFirst) {
  ControlServer& server = unix_server();
  std::string requests;
  for (int i = 0; i < 700; ++i) requests += "{\"cmd\":\"help\"}\n";  // under 1 MiB of replies each
  std::vector<LineClient> greedy;
  constexpr int kClients = 60;  // ~50 MB together
  for (int i = 0; i < kClients; ++i) {
    greedy.push_back(LineClient::unix_socket(socket_path()));
    greedy.back().send(requests);
    // In order: each client's replies queue before the next one's.
    wait_for_counters(server, [&](const ControlCounters& k) { return k.requests >= static_cast<std::uint64_t>(700 * (i + 1)); });
  }
  const auto c = wait_for_counters(server, [](const ControlCounters& k) { return k.requests >= 700u * kClients; });
  EXPECT_GT(c.dropped_over_total_budget, 0u);
  EXPECT_EQ(c.slow_clients_disconnected, 0u);
  const std::size_t pending = io_.call([&] { return server.pending_reply_bytes(); });
  EXPECT_LE(pending, kMaxTotalPendingReplyBytes);
  EXPECT_TRUE(greedy.front().closed_by_peer());  // the oldest went first
  LineClient polite = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(polite, R"j({"cmd":"status","id":1})j"), kStatusReply);
}

TEST_F(ControlServerTest, AStaleSocketFileIsReplaced) {
  test::make_stale_unix_socket(socket_path());
  ASSERT_TRUE(std::filesystem::exists(socket_path()));
  unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
}

TEST_F(ControlServerTest, ASecondServerOnALiveSocketIsRefused) {
  unix_server();
  ControlServer& second = new_server();
  EXPECT_EQ(listen_unix(second, socket_path()),
            "another lauv-hil is already answering on the control socket " + socket_path() +
                "; stop it or use another path");
  LineClient client = LineClient::unix_socket(socket_path());  // the first one is untouched
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
}

TEST_F(ControlServerTest, SomethingElseAtThePathIsNotReplaced) {
  std::ofstream(socket_path()) << "notes\n";
  ControlServer& server = new_server();
  EXPECT_EQ(listen_unix(server, socket_path()),
            socket_path() + " exists and is not a socket; not replacing it with the control socket");
  EXPECT_EQ(test::read_file(socket_path()), "notes\n");
  EXPECT_EQ(listen_unix(server, dir_.file("no/such/dir/control.sock")),
            "cannot create the control socket " + dir_.file("no/such/dir/control.sock") + ": No such file or directory");
  const std::string long_path = "/tmp/" + std::string(110, 'x');
  EXPECT_EQ(listen_unix(server, long_path),
            "the control socket path is too long for a Unix socket (115 bytes, at most 107): " + long_path);
}

TEST_F(ControlServerTest, CloseRemovesOnlyItsOwnSocketFile) {
  ControlServer& server = unix_server();
  LineClient client = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
  io_.call([&] {
    server.close();
    return 0;
  });
  EXPECT_FALSE(std::filesystem::exists(socket_path()));
  EXPECT_TRUE(client.closed_by_peer());
  EXPECT_FALSE(LineClient::unix_socket(socket_path()).connected());

  // A newer daemon's socket at the same path survives the older one's close().
  ControlServer& older = unix_server();
  ASSERT_EQ(::unlink(socket_path().c_str()), 0);
  ControlServer& newer = unix_server();
  io_.call([&] {
    older.close();
    return 0;
  });
  EXPECT_TRUE(std::filesystem::exists(socket_path()));
  LineClient again = LineClient::unix_socket(socket_path());
  EXPECT_EQ(ask(again, R"j({"cmd":"status","id":1})j"), kStatusReply);
  (void)newer;
}

TEST_F(ControlServerTest, TcpOnLoopbackPortZeroWorks) {
  ControlServer& server = new_server();
  ASSERT_EQ(listen_tcp(server, "127.0.0.1", 0), std::nullopt);
  const int port = io_.call([&] { return server.tcp_port(); });
  EXPECT_GT(port, 0);
  LineClient client = LineClient::tcp("127.0.0.1", port);
  ASSERT_TRUE(client.connected());
  EXPECT_EQ(ask(client, R"j({"cmd":"status","id":1})j"), kStatusReply);
  EXPECT_EQ(listen_tcp(server, "127.0.0.1", 0), "the control socket already listens on TCP port " + std::to_string(port));
}

TEST_F(ControlServerTest, TcpAnywhereButLoopbackIsRefused) {
  ControlServer& server = new_server();
  const std::string loopback_only =
      "the control socket listens on loopback only (127.0.0.0/8 or ::1), not on {}: it has no authentication";
  const auto refused = [&](const std::string& address) {
    std::string expected = loopback_only;
    expected.replace(expected.find("{}"), 2, address);
    return expected;
  };
  EXPECT_EQ(listen_tcp(server, "0.0.0.0", 0), refused("0.0.0.0"));
  EXPECT_EQ(listen_tcp(server, "192.168.1.20", 0), refused("192.168.1.20"));
  EXPECT_EQ(listen_tcp(server, "::", 0), refused("::"));
  EXPECT_EQ(listen_tcp(server, "::ffff:10.0.0.1", 0), refused("::ffff:10.0.0.1"));
  EXPECT_EQ(listen_tcp(server, "vehicle.local", 0), "\"vehicle.local\" is not an IP address (use 127.0.0.1 or ::1)");
  EXPECT_EQ(listen_tcp(server, "127.0.0.1", 70000), "control TCP port 70000 is out of range (0-65535; 0 picks one)");
  EXPECT_EQ(io_.call([&] { return server.tcp_port(); }), 0);
  EXPECT_EQ(listen_tcp(server, "127.0.0.2", 0), std::nullopt);  // all of 127/8 is loopback
}

}  // namespace
}  // namespace lauv::bridge
