// `lauv-hil ctl` as a user runs it, against a control server in this test process.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "control/control_server.h"
#include "control_test_support.h"
#include "fake_control_handler.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::bridge {
namespace {

using test::CommandResult;
using test::FakeControlHandler;
using test::IoThread;
using test::TempDir;

class CtlCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = io_.call([this] { return std::make_unique<ControlServer>(io_.io(), handler_); });
    const auto error = io_.call([this] { return server_->listen_unix(dir_.file("control.sock")); });
    ASSERT_FALSE(error) << *error;
  }
  void TearDown() override {
    io_.call([this] {
      server_.reset();
      return 0;
    });
  }
  CommandResult ctl(const std::string& arguments) {
    return test::run_command(test::binary_path("lauv-hil") + " ctl --socket " + dir_.file("control.sock") + " " +
                             arguments);
  }

  TempDir dir_;
  FakeControlHandler handler_;
  IoThread io_;
  std::unique_ptr<ControlServer> server_;
};

TEST_F(CtlCommandTest, OkReplyPrintsTheResultAndExitsZero) {
  handler_.respond_with([](const std::string&, const nlohmann::json&) {
    return nlohmann::ordered_json{{"t_s", 12.5}, {"paused", false}};
  });
  const CommandResult r = ctl("status");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "{\n  \"t_s\": 12.5,\n  \"paused\": false\n}\n");
  EXPECT_EQ(r.err, "");
  ASSERT_EQ(handler_.calls().size(), 1u);
  EXPECT_EQ(handler_.calls()[0].command, "status");
  EXPECT_EQ(handler_.calls()[0].arguments, nlohmann::json::object());
}

TEST_F(CtlCommandTest, JsonPrintsTheReplyLineAsItCame) {
  handler_.respond_with([](const std::string&, const nlohmann::json&) { return nlohmann::ordered_json{{"t_s", 12.5}}; });
  const CommandResult r = ctl("--json status");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "{\"ok\":true,\"id\":null,\"result\":{\"t_s\":12.5}}\n");
  const CommandResult raw = ctl(R"j(--json raw '{"cmd":"faults","id":"mine"}')j");
  EXPECT_EQ(raw.exit_code, 0) << raw.err;
  EXPECT_EQ(raw.out, "{\"ok\":true,\"id\":\"mine\",\"result\":{\"t_s\":12.5}}\n");
}

TEST_F(CtlCommandTest, ErrorReplyGoesToStderrAndExitsOne) {
  handler_.respond_with([](const std::string&, const nlohmann::json&) -> nlohmann::ordered_json {
    throw ControlError("no fault with id 7");
  });
  const CommandResult r = ctl("clear-fault 7");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "error: no fault with id 7\n");
  EXPECT_EQ(handler_.calls().at(0).arguments, (nlohmann::json{{"id", 7}}));
  const CommandResult json = ctl("--json clear-fault --all");
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_EQ(json.out, "{\"ok\":false,\"id\":null,\"error\":\"no fault with id 7\"}\n");
  EXPECT_EQ(handler_.calls().at(1).arguments, (nlohmann::json{{"all", true}}));
  const CommandResult raw = ctl(R"j(raw '{"cmd":"nope"}')j");
  EXPECT_EQ(raw.exit_code, 1);
  EXPECT_EQ(raw.err, "error: unknown command \"nope\" (send {\"cmd\": \"help\"} for the list)\n");
}

TEST_F(CtlCommandTest, HelpIsATable) {
  const CommandResult r = ctl("help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n', r.out.find('\n') + 1) + 1),
            "  help         list the commands with a one-line description each\n"
            "  status       the run: virtual time, real-time factor, vehicle state, counters\n");
}

TEST_F(CtlCommandTest, AddFaultFileIsSentAsJson) {
  std::ofstream(dir_.file("fragment.yaml")) << R"j(# a scenario fragment
faults:
  - name: depth-bias
    kind: bias
    device: keller
    field: depth_m
    value: 0.5
    at_s: 10
    when: "depth_m > 2"
  - kind: inject
    link: can
    frame: 123#DEADBEEF
    bytes: [0x41, 0o17, 7]
    keep_order: false
    duration_s: ~
)j";
  const CommandResult r = ctl("add-fault --file " + dir_.file("fragment.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(handler_.calls().size(), 1u);
  EXPECT_EQ(handler_.calls()[0].command, "add-fault");
  EXPECT_EQ(handler_.calls()[0].arguments.dump(),
            R"j({"faults":[{"at_s":10,"device":"keller","field":"depth_m","kind":"bias","name":"depth-bias","value":0.5,)j"
            R"j("when":"depth_m > 2"},{"bytes":[65,15,7],"duration_s":null,"frame":"123#DEADBEEF","keep_order":false,)j"
            R"j("kind":"inject","link":"can"}]})j");

  std::ofstream(dir_.file("one.yaml")) << "kind: fin_stuck\nfin: 2\nangle_deg: -5\n";
  EXPECT_EQ(ctl("add-fault --file " + dir_.file("one.yaml")).exit_code, 0);
  EXPECT_EQ(handler_.calls().at(1).arguments, nlohmann::json::parse(R"j({"fault":{"kind":"fin_stuck","fin":2,"angle_deg":-5}})j"));

  const CommandResult json = ctl(R"j(add-fault --json '{"kind":"drop","probability":0.25}')j");
  EXPECT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(handler_.calls().at(2).arguments, nlohmann::json::parse(R"j({"fault":{"kind":"drop","probability":0.25}})j"));
}

TEST_F(CtlCommandTest, SetTypesItsValue) {
  EXPECT_EQ(ctl("set depth_m 3.5").exit_code, 0);
  EXPECT_EQ(ctl("set mode fast").exit_code, 0);
  EXPECT_EQ(ctl("set offset -1").exit_code, 0);
  EXPECT_EQ(ctl("set current '[0.2, 0, 0]'").exit_code, 0);
  const auto calls = handler_.calls();
  ASSERT_EQ(calls.size(), 4u);
  EXPECT_EQ(calls[0].arguments, nlohmann::json::parse(R"j({"key":"depth_m","value":3.5})j"));
  EXPECT_EQ(calls[1].arguments, nlohmann::json::parse(R"j({"key":"mode","value":"fast"})j"));
  EXPECT_EQ(calls[2].arguments, nlohmann::json::parse(R"j({"key":"offset","value":-1})j"));
  EXPECT_EQ(calls[3].arguments, nlohmann::json::parse(R"j({"key":"current","value":[0.2,0,0]})j"));
  EXPECT_TRUE(calls[2].arguments["value"].is_number_integer());
}

TEST_F(CtlCommandTest, UsageErrorsExitTwoWithoutSending) {
  const CommandResult set = ctl("set depth_m");
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_EQ(set.err, "lauv-hil ctl: usage: lauv-hil ctl set KEY VALUE\n");
  EXPECT_EQ(ctl("reboot").exit_code, 2);
  EXPECT_EQ(ctl("").exit_code, 2);
  EXPECT_EQ(ctl("--timeout abc status").exit_code, 2);
  EXPECT_EQ(ctl("--timeout 0 status").exit_code, 2);
  EXPECT_EQ(ctl("--tcp 127.0.0.1 status").exit_code, 2);  // and --socket: only one of them
  EXPECT_EQ(ctl("add-fault --file " + dir_.file("missing.yaml")).exit_code, 2);
  EXPECT_TRUE(handler_.calls().empty());
  const CommandResult help = test::run_command(test::binary_path("lauv-hil") + " ctl --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("clear-fault ID | --all"), std::string::npos) << help.out;
}

TEST_F(CtlCommandTest, NoDaemonExitsThreeNamingTheSocket) {
  const std::string missing = dir_.file("runs/latest/control.sock");
  const CommandResult r = test::run_command(test::binary_path("lauv-hil") + " ctl --socket " + missing + " status");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "lauv-hil ctl: cannot connect to the control socket " + missing +
                       ": No such file or directory\nIs `lauv-hil run` running? It creates control.sock in its run "
                       "folder (runs/latest/ is the newest); point at it with --socket PATH, --run-dir DIR or --tcp "
                       "HOST:PORT.\n");
  // The default is runs/latest/control.sock, relative to where ctl runs.
  const CommandResult by_default = test::run_command("cd " + dir_.path() + " && " + test::binary_path("lauv-hil") + " ctl status");
  EXPECT_EQ(by_default.exit_code, 3);
  EXPECT_NE(by_default.err.find("the control socket runs/latest/control.sock: No such file"), std::string::npos)
      << by_default.err;
}

TEST_F(CtlCommandTest, RunDirMeansItsControlSocket) {
  const CommandResult r = test::run_command(test::binary_path("lauv-hil") + " ctl --run-dir " + dir_.path() + " pause");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(handler_.calls().at(0).command, "pause");
}

TEST_F(CtlCommandTest, TcpWorks) {
  ASSERT_EQ(io_.call([this] { return server_->listen_tcp("127.0.0.1", 0); }), std::nullopt);
  const int port = io_.call([this] { return server_->tcp_port(); });
  const CommandResult r = test::run_command(test::binary_path("lauv-hil") + " ctl --json --tcp 127.0.0.1:" +
                                            std::to_string(port) + " resume");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "{\"ok\":true,\"id\":null,\"result\":{\"command\":\"resume\",\"arguments\":{}}}\n");
}

TEST_F(CtlCommandTest, ADaemonThatNeverAnswersTimesOutWithFour) {
  const int silent = test::listen_without_answering(dir_.file("silent.sock"));
  const CommandResult r = test::run_command(test::binary_path("lauv-hil") + " ctl --timeout 0.3 --socket " +
                                            dir_.file("silent.sock") + " status");
  ::close(silent);
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_EQ(r.err, "lauv-hil ctl: no reply from the control socket " + dir_.file("silent.sock") + " within 0.3 s\n");
}

}  // namespace
}  // namespace lauv::bridge
