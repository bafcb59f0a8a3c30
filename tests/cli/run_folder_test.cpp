// The run folder and the pty folder through `lauv-hil run` as users drive it: two runs never
// share a folder, a folder holding a run is refused unless --overwrite, --pcap never lands on
// a log of the run, another user's (or a world-writable) folder is refused with the reason,
// and a crashed run is recognisable (run.lock left, no summary.json) and its stale pty
// symlinks are cleaned by the next run. We run as root in CI: "another user" is a folder
// chowned to nobody (65534).
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <grp.h>
#include <pwd.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "child_process.h"
#include "run_command.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

constexpr uid_t kOtherUser = 65534;  // nobody

std::string fresh_dir() { return fresh_test_dir("lauv-runfolder-" + current_test_name()); }

// A short fast run of the serial twins, its ptys in TTY; EXTRA: more options.
std::string run_line(const std::string& tty, const std::string& extra, double duration_s = 0.5) {
  return fmt::format("'{}' run --config '{}' --set devices_on=serial --set serial.tty_dir='{}' --fast --duration {} --quiet "
                     "--control none {}",
                     binary_path("lauv-hil"), source_path("config/lauv.yaml"), tty, duration_s, extra);
}

std::size_t line_count(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

// Every line of an events.jsonl is one JSON object (two writers in one file break lines).
bool whole_jsonl(const std::string& text) {
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) return false;
    if (!nlohmann::json::parse(text.substr(start, end - start), nullptr, false).is_object()) return false;
    start = end + 1;
  }
  return !text.empty();
}

std::string utc_stamp(std::time_t t) {
  std::tm utc{};
  gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  return stamp;
}

TEST(RunFolder, ADefaultFolderTakenInTheSameSecondGetsASuffix) {
  const std::string dir = fresh_dir();
  // Another run's folders for this second and the next ones: the daemon's must be a new one.
  const std::time_t now = std::time(nullptr);
  std::vector<std::string> taken;
  for (int s = 0; s < 30; ++s) {
    taken.push_back(fmt::format("{}/runs/run-{}", dir, utc_stamp(now + s)));
    fs::create_directories(taken.back());
    write_file(taken.back() + "/mine.txt", "another run's\n");
  }
  const CommandResult r = run_command(fmt::format("cd '{}' && {}", dir, run_line(dir + "/tty", "")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int with_summary = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/runs")) {
    if (!fs::exists(entry.path() / "summary.json")) continue;
    ++with_summary;
    EXPECT_EQ(std::find(taken.begin(), taken.end(), entry.path().string()), taken.end()) << entry.path();
    EXPECT_EQ(entry.path().filename().string().substr(entry.path().filename().string().size() - 2), "-2") << entry.path();
  }
  EXPECT_EQ(with_summary, 1);
  for (const auto& t : taken) EXPECT_EQ(std::distance(fs::directory_iterator(t), fs::directory_iterator()), 1) << t;
}

TEST(RunFolder, TwoDaemonsStartedTogetherKeepTheirOwnLogs) {
  const std::string dir = fresh_dir();
  const CommandResult r = run_command(fmt::format("cd '{}' && {{ {} & a=$!; {} & b=$!; wait $a && wait $b; }}", dir,
                                                  run_line(dir + "/tty-a", ""), run_line(dir + "/tty-b", "")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<fs::path> runs;
  for (const auto& entry : fs::directory_iterator(dir + "/runs"))
    if (entry.is_directory() && !entry.is_symlink()) runs.push_back(entry.path());
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& run : runs) {
    EXPECT_TRUE(fs::exists(run / "summary.json")) << run;
    EXPECT_TRUE(whole_jsonl(read_file((run / "events.jsonl").string()))) << run;
    EXPECT_FALSE(fs::exists(run / "run.lock")) << run;
  }
}

TEST(RunFolder, AFolderHoldingARunIsRefusedUnlessOverwrite) {
  const std::string dir = fresh_dir();
  const std::string run = dir + "/run";
  ASSERT_EQ(run_command(run_line(dir + "/tty", "--log-dir " + run, 2.0)).exit_code, 0);
  const std::string truth = read_file(run + "/truth.csv");
  ASSERT_GT(line_count(truth), 150u);
  const CommandResult again = run_command(run_line(dir + "/tty", "--log-dir " + run));
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("an ended run"), std::string::npos) << again.err;
  EXPECT_EQ(read_file(run + "/truth.csv"), truth);
  // --overwrite: the new run's logs, nothing of the old one.
  const CommandResult overwritten = run_command(run_line(dir + "/tty", "--overwrite --log-dir " + run));
  ASSERT_EQ(overwritten.exit_code, 0) << overwritten.err;
  EXPECT_LT(line_count(read_file(run + "/truth.csv")), line_count(truth));
  // An empty folder made beforehand (tools/demo does) is fine.
  fs::create_directories(dir + "/empty");
  EXPECT_EQ(run_command(run_line(dir + "/tty", "--log-dir " + dir + "/empty")).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir + "/empty/summary.json"));
}

TEST(RunFolder, PcapOntoALogOfTheRunIsRefused) {
  const std::string dir = fresh_dir();
  for (const std::string name : {"truth.csv", "events.jsonl", "can.log", "serial-broom.log"}) {
    const CommandResult r = run_command(run_line(dir + "/tty", fmt::format("--log-dir {0}/run-{1} --pcap {0}/run-{1}/{1}", dir, name)));
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find("--pcap"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the run writes its own " + name), std::string::npos) << r.err;
  }
  // Another name in the run folder is the capture.
  const CommandResult ok = run_command(run_line(dir + "/tty", fmt::format("--log-dir {0}/run --pcap {0}/run/can.pcapng", dir)));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(dir + "/run/can.pcapng"));
}

// What is not refused: a folder writable by its owner's private group (Debian's umask 002
// makes every folder of a clone so), and under sudo the invoking user's own folders (a run
// in their checkout), whose new run folder stays theirs.
TEST(RunFolder, APrivateGroupsFolderAndTheSudoUsersOwnAreAccepted) {
  const std::string dir = fresh_dir();
  const group* own = ::getgrgid(::getegid());
  const passwd* me = ::getpwuid(::geteuid());
  if (own == nullptr || me == nullptr || me->pw_gid != ::getegid() || (own->gr_mem != nullptr && own->gr_mem[0] != nullptr))
    GTEST_SKIP() << "this user's primary group is not a private one";
  fs::create_directories(dir + "/clone/tty");
  ::chmod((dir + "/clone").c_str(), 0775);
  ::chmod((dir + "/clone/tty").c_str(), 0770);
  CommandResult r = run_command(run_line(dir + "/clone/tty", "--log-dir " + dir + "/clone/runs/one"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (::geteuid() != 0) return;
  // As root under sudo: the checkout belongs to the user who ran sudo.
  fs::create_directories(dir + "/users-checkout");
  ASSERT_EQ(::chown((dir + "/users-checkout").c_str(), kOtherUser, kOtherUser), 0);
  r = run_command(fmt::format("SUDO_UID={0} SUDO_GID={0} {1}", kOtherUser,
                              run_line(dir + "/tty", "--log-dir " + dir + "/users-checkout/runs/one")));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  struct stat made {};
  ASSERT_EQ(::stat((dir + "/users-checkout/runs/one").c_str(), &made), 0);
  EXPECT_EQ(made.st_uid, kOtherUser);  // theirs, so their next run without sudo writes there
  // Without sudo's word for it the same folder is another user's.
  r = run_command(run_line(dir + "/tty", "--log-dir " + dir + "/users-checkout/runs/two"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(RunFolder, AnotherUsersOrAWorldWritableFolderIsRefused) {
  const std::string dir = fresh_dir();
  // The pty folder: another user's, or writable by all.
  fs::create_directories(dir + "/tty-other");
  ASSERT_EQ(::chown((dir + "/tty-other").c_str(), kOtherUser, kOtherUser), 0);
  CommandResult r = run_command(run_line(dir + "/tty-other", "--log-dir " + dir + "/run1"));
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("serial.tty_dir: " + dir + "/tty-other is owned by uid 65534"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/tty-other/broom"));
  fs::create_directories(dir + "/tty-open");
  fs::permissions(dir + "/tty-open", fs::perms::all);
  r = run_command(run_line(dir + "/tty-open", "--log-dir " + dir + "/run2"));
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find("is writable by its group or others (mode 0777)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("chmod go-w"), std::string::npos) << r.err;
  // A folder of ours inside a folder anyone can write (no sticky bit): anyone could swap it.
  fs::create_directories(dir + "/open/tty");
  fs::permissions(dir + "/open", fs::perms::all);
  r = run_command(run_line(dir + "/open/tty", "--log-dir " + dir + "/run3"));
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find(dir + "/open (above " + dir + "/open/tty) is writable"), std::string::npos) << r.err;
  // The run folder likewise.
  fs::create_directories(dir + "/run-other");
  ASSERT_EQ(::chown((dir + "/run-other").c_str(), kOtherUser, kOtherUser), 0);
  r = run_command(run_line(dir + "/tty", "--log-dir " + dir + "/run-other"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--log-dir: " + dir + "/run-other is owned by uid 65534"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/run-other/truth.csv"));
  fs::create_directories(dir + "/run-open");
  fs::permissions(dir + "/run-open", fs::perms::all);
  r = run_command(run_line(dir + "/tty", "--log-dir " + dir + "/run-open"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("mode 0777"), std::string::npos) << r.err;
  // Folders the daemon makes are private whatever the umask.
  r = run_command("umask 000; " + run_line(dir + "/tty-new", "--log-dir " + dir + "/run-new"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::status(dir + "/tty-new").permissions(), fs::perms::owner_all);
  EXPECT_EQ(fs::status(dir + "/run-new").permissions() & (fs::perms::group_write | fs::perms::others_write), fs::perms::none);
}

TEST(RunFolder, TheDefaultTtyFolderIsTheUsersAndOnboardSerialLooksThere) {
  const std::string dir = fresh_dir();
  const std::string runtime = dir + "/xdg";
  fs::create_directories(runtime);
  fs::permissions(runtime, fs::perms::owner_all);
  // config/lauv-serial.yaml names no tty_dir: the default, $XDG_RUNTIME_DIR/lauv-hil/tty.
  const CommandResult r = run_command(fmt::format(
      "XDG_RUNTIME_DIR='{}' '{}' run --config '{}' --fast --duration 0.3 --control none --log-dir '{}/run'", runtime,
      binary_path("lauv-hil"), source_path("config/lauv-serial.yaml"), dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("on pty " + runtime + "/lauv-hil/tty/broom -> /dev/pts/"), std::string::npos) << r.err;
  EXPECT_EQ(fs::status(runtime + "/lauv-hil/tty").permissions(), fs::perms::owner_all);
  const CommandResult help = run_command(fmt::format("XDG_RUNTIME_DIR='{}' '{}' --help", runtime, binary_path("lauv-onboard-serial")));
  EXPECT_NE(help.out.find(runtime + "/lauv-hil/tty"), std::string::npos) << help.out;
  // Without XDG_RUNTIME_DIR (or one others can write): /tmp/lauv-hil-<uid>, for both.
  const std::string per_uid = fmt::format("/tmp/lauv-hil-{}/tty", ::geteuid());
  const CommandResult config = run_command(fmt::format("env -u XDG_RUNTIME_DIR '{}' config --describe", binary_path("lauv-hil")));
  EXPECT_NE(config.out.find("(default " + per_uid + ")"), std::string::npos) << config.out;
  fs::permissions(runtime, fs::perms::all);
  const CommandResult help_open = run_command(fmt::format("XDG_RUNTIME_DIR='{}' '{}' --help", runtime, binary_path("lauv-onboard-serial")));
  EXPECT_NE(help_open.out.find(per_uid), std::string::npos) << help_open.out;
}

TEST(RunFolder, ACrashedRunIsRecognisedAndItsPtySymlinksCleaned) {
  const std::string dir = fresh_dir();
  const std::string run = dir + "/run", tty = dir + "/tty";
  ChildProcess daemon({binary_path("lauv-hil"), "run", "--config", source_path("config/lauv.yaml"), "--set", "devices_on=serial",
                       "--set", "serial.tty_dir=" + tty, "--log-dir", run, "--quiet"},
                      dir + "/daemon.out");
  ASSERT_TRUE(wait_until([&] { return ctl_result(run, "status").is_object(); })) << read_file(dir + "/daemon.out");
  EXPECT_NE(read_file(run + "/run.lock").find(fmt::format("\"pid\":{}", daemon.pid())), std::string::npos);
  // While it runs: its folders are its own.
  CommandResult r = run_command(run_line(tty, "--log-dir " + dir + "/second"));
  EXPECT_EQ(r.exit_code, 5) << r.err;
  EXPECT_NE(r.err.find(fmt::format("serial.tty_dir {} is in use by lauv-hil pid {}", tty, daemon.pid())), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_symlink(tty + "/broom"));  // the refused run left the live one's ptys alone
  r = run_command(run_line(dir + "/tty2", "--overwrite --log-dir " + run));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("a live run"), std::string::npos) << r.err;

  EXPECT_EQ(daemon.stop(SIGKILL), -1);
  EXPECT_TRUE(fs::exists(run + "/run.lock"));
  EXPECT_FALSE(fs::exists(run + "/summary.json"));
  // Its pty went with the daemon (the link dangles, unless another process has already been
  // given the same /dev/pts number: not asserted, the suite runs tests side by side).
  ASSERT_TRUE(fs::is_symlink(tty + "/broom"));
  // ctl and the next run say what the folder holds.
  const CommandResult ctl = run_command(fmt::format("'{}' ctl --run-dir '{}' status", binary_path("lauv-hil"), run));
  EXPECT_EQ(ctl.exit_code, 3);
  EXPECT_NE(ctl.err.find(fmt::format("a crashed run: lauv-hil pid {} is gone and left no summary.json", daemon.pid())),
            std::string::npos) << ctl.err;
  r = run_command(run_line(dir + "/tty2", "--log-dir " + run));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("a crashed run"), std::string::npos) << r.err;
  // The next run on that pty folder, without the BROOM, removes the crashed run's symlinks.
  r = run_command(run_line(tty, "--set serial.devices.broom.enabled=false --log-dir " + dir + "/next"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("stale pty symlinks from " + tty), std::string::npos) << r.err;
  EXPECT_FALSE(fs::is_symlink(tty + "/broom"));
  EXPECT_FALSE(fs::exists(tty + "/lauv-hil.pid"));
  EXPECT_NE(read_file(dir + "/next/events.jsonl").find("stale_ptys"), std::string::npos);
}

}  // namespace
}  // namespace lauv::test
