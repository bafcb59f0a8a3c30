// lauv-candump-decode run as a user runs it: logs with frames sealed by the codec, unknown
// IDs and malformed lines, text and JSON output, exit status and summary.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "can_test_helpers.h"
#include "candump.h"
#include "dbc.h"
#include "e2e.h"
#include "run_command.h"
#include "test_paths.h"

namespace lauv::can {
namespace {

const Database& lauv_dbc() {
  static const Database db = Database::load_file(lauv::test::source_path("can-defs/lauv.dbc"));
  return db;
}

CanFrame sealed_euler(std::uint8_t counter) {
  const MessageDef& m = lauv_dbc().message("AHRS_Euler");
  CanFrame f = make_frame(m);
  encode(m.signal("Roll"), 0.0123, f.data.data());
  encode(m.signal("Pitch"), -0.0871, f.data.data());
  encode(m.signal("Yaw"), 0.7854, f.data.data());
  seal(m, f, counter);
  return f;
}

// The timestamp as given: some tests write it padded or short, as other tools do.
std::string log_line(const std::string& timestamp, const std::string& iface, const CanFrame& f) {
  return "(" + timestamp + ") " + iface + " " + candump_frame_text(f) + "\n";
}

class CandumpDecode : public ::testing::Test {
 protected:
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write_log(const std::string& name, const std::string& text) {
    std::filesystem::create_directories(dir_);
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  const std::filesystem::path dir_ = std::filesystem::temp_directory_path() / fmt::format("lauv-candump-test-{}", ::getpid());

  static std::string decoder(const std::string& args) {
    return fmt::format("'{}' --dbc '{}' {}", lauv::test::binary_path("lauv-candump-decode"),
                       lauv::test::source_path("can-defs/lauv.dbc"), args);
  }

  static std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }
};

TEST_F(CandumpDecode, DecodesKnownFramesReportsUnknownAndMalformedLines) {
  const CanFrame euler = sealed_euler(5);
  const std::string log = write_log("mixed.log", "# recorded on vcan0\n" + log_line("1702450000.123456", "vcan0", euler) +
                                                     "not a frame at all\n"
                                                     "\n"
                                                     "(1702450000.223456) vcan0 123#DEADBEEF   # trailing comment\n");
  const auto r = lauv::test::run_command(decoder("'" + log + "'"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.out, fmt::format("(1702450000.123456) vcan0 AHRS_Euler Roll=0.0123 rad Pitch=-0.0871 rad Yaw=0.7854 rad "
                               "Counter=5 Crc=0x{:02X} e2e=ok\n"
                               "(1702450000.223456) vcan0 123#DEADBEEF unknown\n",
                               euler.data[7]));
  EXPECT_EQ(r.err, fmt::format("{}:3: warning: malformed line: expected '(' and the timestamp\n"
                               "lauv-candump-decode: frames=2 decoded=1 remote=0 unknown=1 malformed=1 e2e_errors=0\n",
                               log));
}

// lauv-hil's can.log: candump -x's direction flag after each frame decodes as without it, and
// the output keeps it after the interface (text) or as "direction" (JSON): who sent the frame.
TEST_F(CandumpDecode, DirectionFlaggedLinesKeepTheirFlag) {
  const CanFrame euler = sealed_euler(5);
  std::string plain = log_line("1702450000.123456", "vcan0", euler);
  plain.pop_back();
  const std::string log = write_log("flagged.log", plain + " T\n(1702450000.223456) vcan0 123#DEADBEEF R\n");
  const auto r = lauv::test::run_command(decoder("'" + log + "'"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, fmt::format("(1702450000.123456) vcan0 T AHRS_Euler Roll=0.0123 rad Pitch=-0.0871 rad Yaw=0.7854 rad "
                               "Counter=5 Crc=0x{:02X} e2e=ok\n"
                               "(1702450000.223456) vcan0 R 123#DEADBEEF unknown\n",
                               euler.data[7]));
  EXPECT_EQ(r.err, "lauv-candump-decode: frames=2 decoded=1 remote=0 unknown=1 malformed=0 e2e_errors=0\n");

  const auto json = lauv::test::run_command(decoder("--json '" + log + "'"));
  EXPECT_EQ(json.exit_code, 0) << json.err;
  const auto out = lines(json.out);
  ASSERT_EQ(out.size(), 2u) << json.out;
  EXPECT_EQ(nlohmann::json::parse(out[0]).at("direction"), "T");
  EXPECT_EQ(nlohmann::json::parse(out[1]).at("direction"), "R");
  const auto unflagged = lauv::test::run_command("printf '(1.0) vcan0 123#DEADBEEF\\n' | " + decoder("--json -"));
  EXPECT_FALSE(nlohmann::json::parse(unflagged.out).contains("direction")) << unflagged.out;
}

TEST_F(CandumpDecode, E2eVerdictsPerInterfaceFromStdin) {
  CanFrame flipped = sealed_euler(6);
  flipped.data[0] ^= 0x01;
  CanFrame short_frame = sealed_euler(7);
  short_frame.len = 7;
  const std::string log = write_log("e2e.log", log_line("1.000000", "vcan0", sealed_euler(5)) +  //
                                                   log_line("1.020000", "vcan0", sealed_euler(5)) +  // a repeat
                                                   log_line("1.020001", "vcan1", sealed_euler(5)) +  // other bus: fresh
                                                   log_line("1.040000", "vcan0", flipped) +          //
                                                   log_line("1.060000", "vcan0", short_frame) +      //
                                                   log_line("1.080000", "vcan0", sealed_euler(9)));
  const auto r = lauv::test::run_command(decoder("- < '" + log + "'"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 6u) << r.out;
  EXPECT_TRUE(out[0].ends_with(" e2e=ok")) << out[0];
  EXPECT_TRUE(out[1].ends_with(" e2e=stale")) << out[1];
  EXPECT_TRUE(out[2].starts_with("(1.020001) vcan1 AHRS_Euler ")) << out[2];
  EXPECT_TRUE(out[2].ends_with(" e2e=ok")) << out[2];
  EXPECT_TRUE(out[3].starts_with("(1.040000) vcan0 AHRS_Euler Roll=0.0122 rad ")) << out[3];
  EXPECT_TRUE(out[3].ends_with(" e2e=bad_crc")) << out[3];
  // A 7-byte frame carries everything but the CRC byte.
  EXPECT_EQ(out[4], "(1.060000) vcan0 AHRS_Euler Roll=0.0123 rad Pitch=-0.0871 rad Yaw=0.7854 rad Counter=7 e2e=wrong_length");
  EXPECT_TRUE(out[5].ends_with(" Counter=9 Crc=" + fmt::format("0x{:02X}", sealed_euler(9).data[7]) + " e2e=ok")) << out[5];
  EXPECT_EQ(r.err, "lauv-candump-decode: frames=6 decoded=6 remote=0 unknown=0 malformed=0 e2e_errors=3\n");
}

TEST_F(CandumpDecode, RemoteFramesValueLabelsAndExtendedIds) {
  const MessageDef& hb = lauv_dbc().message("MCU_Heartbeat");
  CanFrame heartbeat = make_frame(hb);
  encode(hb.signal("State"), 1, heartbeat.data.data());
  encode(hb.signal("Uptime"), 73, heartbeat.data.data());
  seal(hb, heartbeat, 0);
  const std::string log = write_log("misc.log", "(0000000012.500000) vcan0 701#R\n" + log_line("0000000013.000000", "vcan0", heartbeat) +
                                                    "(0000000013.5) vcan0 00000020#0102\n");
  const auto r = lauv::test::run_command(decoder("'" + log + "'"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, fmt::format("(0000000012.500000) vcan0 MCU_Heartbeat remote\n"
                               "(0000000013.000000) vcan0 MCU_Heartbeat State=1 (Operational) Uptime=73 s Counter=0 Crc=0x{:02X} e2e=ok\n"
                               "(0000000013.5) vcan0 00000020#0102 unknown\n",
                               heartbeat.data[7]));
  EXPECT_EQ(r.err, "lauv-candump-decode: frames=3 decoded=1 remote=1 unknown=1 malformed=0 e2e_errors=0\n");
}

TEST_F(CandumpDecode, JsonLines) {
  const CanFrame euler = sealed_euler(5);
  const std::string log = write_log("json.log", log_line("0000000001.500000", "vcan0", euler) + "(2.25) vcan\"0 123#DEADBEEF\n" +
                                                    "(3) vcan0 701#R\n");
  const auto r = lauv::test::run_command(decoder("--json '" + log + "'"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;

  const auto decoded = nlohmann::json::parse(out[0]);
  EXPECT_DOUBLE_EQ(decoded.at("t").get<double>(), 1.5);
  EXPECT_EQ(decoded.at("iface"), "vcan0");
  EXPECT_EQ(decoded.at("id"), 32);
  EXPECT_EQ(decoded.at("name"), "AHRS_Euler");
  EXPECT_EQ(decoded.at("e2e"), "ok");
  const auto& signals = decoded.at("signals");
  EXPECT_EQ(signals.size(), 5u);
  EXPECT_DOUBLE_EQ(signals.at("Roll").get<double>(), 0.0123);
  EXPECT_DOUBLE_EQ(signals.at("Pitch").get<double>(), -0.0871);
  EXPECT_DOUBLE_EQ(signals.at("Yaw").get<double>(), 0.7854);
  EXPECT_EQ(signals.at("Counter"), 5);
  EXPECT_EQ(signals.at("Crc"), euler.data[7]);
  EXPECT_TRUE(out[0].starts_with(R"({"t":1.500000,"iface":"vcan0","id":32,"name":"AHRS_Euler","signals":{"Roll":0.0123,)")) << out[0];

  const auto unknown = nlohmann::json::parse(out[1]);
  EXPECT_EQ(unknown.at("iface"), "vcan\"0");  // escaped
  EXPECT_EQ(unknown.at("id"), 0x123);
  EXPECT_TRUE(unknown.at("name").is_null());
  EXPECT_EQ(unknown.at("data"), "DEADBEEF");

  const auto remote = nlohmann::json::parse(out[2]);
  EXPECT_EQ(remote.at("name"), "MCU_Heartbeat");
  EXPECT_EQ(remote.at("remote"), true);
}

TEST_F(CandumpDecode, HelpBadDbcAndMissingLog) {
  const auto help = lauv::test::run_command(fmt::format("'{}' --help", lauv::test::binary_path("lauv-candump-decode")));
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--dbc"), std::string::npos);
  EXPECT_NE(help.out.find("--json"), std::string::npos);

  const std::string bad = write_log("bad.dbc", "BO_ 1 M: 8 A\n SG_ X : 0|8@1 (1,0) [0|0] \"\" B\n");
  const auto bad_dbc = lauv::test::run_command(fmt::format("'{}' --dbc '{}' /dev/null", lauv::test::binary_path("lauv-candump-decode"), bad));
  EXPECT_EQ(bad_dbc.exit_code, 2);
  EXPECT_EQ(bad_dbc.err, fmt::format("error: {}:2: SG_ 'X': expected '+' (unsigned) or '-' (signed) after the byte order, got '('\n", bad));

  const auto missing = lauv::test::run_command(decoder("/nonexistent/trace.log"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("error: cannot open /nonexistent/trace.log"), std::string::npos) << missing.err;

  // Without --dbc: the shipped can-defs/lauv.dbc (here the build's source tree; installed: the
  // package's, tests/package/install_test.sh).
  const CanFrame euler = sealed_euler(5);
  const auto no_dbc = lauv::test::run_command(fmt::format("cd / && '{}' '{}'", lauv::test::binary_path("lauv-candump-decode"),
                                                          write_log("default.log", log_line("1.0", "vcan0", euler))));
  EXPECT_EQ(no_dbc.exit_code, 0) << no_dbc.err;
  EXPECT_TRUE(no_dbc.out.starts_with("(1.0) vcan0 AHRS_Euler Roll=0.0123 rad")) << no_dbc.out;
}

// Input that is no candump log, or a machine without memory: an error exit, never "ok, 0 frames".
TEST_F(CandumpDecode, EndlessLineOrNoMemoryIsAnError) {
  const auto zero = lauv::test::run_command(decoder("/dev/zero"));
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_EQ(zero.err, "error: /dev/zero:1: line longer than 4096 bytes: not a candump -l log\n");
  // 150 MB of address space: enough to start, not to hold an endless line (the old reader
  // grew its buffer until getline failed, then reported frames=0 and exit 0).
  const auto limited = lauv::test::run_command("ulimit -v 150000; " + decoder("/dev/zero"));
  EXPECT_EQ(limited.exit_code, 2) << limited.err;
  EXPECT_EQ(limited.err.find("frames=0"), std::string::npos) << limited.err;
  // A line after 4095 good bytes of another line is still counted right.
  const std::string log = write_log("long.log", "(1.0) vcan0 020#00\n" + std::string(5000, 'x') + "\n");
  const auto long_line = lauv::test::run_command(decoder(log));
  EXPECT_EQ(long_line.exit_code, 2);
  EXPECT_NE(long_line.err.find(log + ":2: line longer than 4096 bytes"), std::string::npos) << long_line.err;
}

TEST_F(CandumpDecode, JunkDbcIsRefusedAndUnknownKeywordsWarned) {
  const std::string junk = write_log("junk.dbc", "hello world\n");
  const auto refused = lauv::test::run_command(fmt::format("'{}' --dbc '{}' /dev/null", lauv::test::binary_path("lauv-candump-decode"), junk));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, fmt::format("error: {}: no message (BO_) defined: not a DBC file, or an empty one\n", junk));
  const std::string cut = write_log("cut.dbc", "BO_ 1 M: 8 A\n SG_ X : 0|8@1+ (1,0) [0|0] \"\" B\n SG\n");
  const auto warned = lauv::test::run_command(fmt::format("'{}' --dbc '{}' /dev/null", lauv::test::binary_path("lauv-candump-decode"), cut));
  EXPECT_EQ(warned.exit_code, 0);
  EXPECT_NE(warned.err.find(fmt::format("warning: {}:3: unknown keyword 'SG' skipped", cut)), std::string::npos) << warned.err;
}

TEST_F(CandumpDecode, FullStdoutIsAnError) {
  const std::string log = write_log("one.log", log_line("1.000000", "vcan0", sealed_euler(0)));
  const auto full = lauv::test::run_command(decoder(log) + " > /dev/full");
  EXPECT_EQ(full.exit_code, 2);
  EXPECT_NE(full.err.find("error: cannot write the output: No space left on device"), std::string::npos) << full.err;
}

}  // namespace
}  // namespace lauv::can
