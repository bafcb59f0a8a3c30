// `lauv-hil campaign` as a user runs it: a campaign file's errors, the plan's job ids, a fast
// campaign run with its verdicts and report, resumed and one job rerun to the same logs;
// real-time jobs two at once, each with its own on-board program, never seeing each other;
// Ctrl-C stops every job and the next run goes on.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bridge_facts.h"
#include "run_command.h"
#include "test_files.h"
#include "test_paths.h"

namespace lauv::test {
namespace {

namespace fs = std::filesystem;

std::string hil() { return binary_path("lauv-hil"); }

nlohmann::json read_json(const std::string& path) {
  const std::string text = read_file(path);
  EXPECT_FALSE(text.empty()) << path;
  return nlohmann::json::parse(text, nullptr, false);
}

// tests/campaign/data/drift.yaml, copied into the test's folder (a campaign folder keeps its
// file's path): 4 fast jobs, 2 pass and 2 fail ("stays put" in a 0.5-m/s current).
std::string fast_campaign(const std::string& dir) {
  const std::string file = dir + "/drift.yaml";
  write_file(file, read_file(source_path("tests/campaign/data/drift.yaml")));
  return file;
}

TEST(CampaignFile, ErrorsNameTheFileLineAndKey) {
  const std::string dir = fresh_test_dir(current_test_name());
  const std::string file = dir + "/bad.yaml";
  write_file(file, "name: bad\nbridge: {config: lauv-serial}\ndurration_s: 20\nverdicts: []\n");
  const CommandResult typo = run_command(fmt::format("{} campaign plan {}", hil(), file));
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find(file + ":3"), std::string::npos) << typo.err;
  EXPECT_NE(typo.err.find("did you mean 'duration_s'"), std::string::npos) << typo.err;

  write_file(file, "name: bad\nbridge: {config: lauv-serial}\nduration_s: 20\nprogram:\n  command: [prog, \"{tty_dri}\"]\n"
                   "verdicts: [{name: exits, program_exit: 0}]\n");
  const CommandResult placeholder = run_command(fmt::format("{} campaign plan {}", hil(), file));
  EXPECT_EQ(placeholder.exit_code, 2);
  EXPECT_NE(placeholder.err.find(file + ":5"), std::string::npos) << placeholder.err;
  EXPECT_NE(placeholder.err.find("{tty_dri}"), std::string::npos) << placeholder.err;
  EXPECT_NE(placeholder.err.find("did you mean 'tty_dir'"), std::string::npos) << placeholder.err;

  // Bytes that are not UTF-8 (found by fuzz_campaign: they broke campaign.json).
  write_file(file, "name: bad\nbridge: {config: lauv-serial}\nduration_s: 20\naxes:\n  sweeps:\n    x: {key: k, values: [\"\xff\"]}\n"
                   "verdicts: []\n");
  const CommandResult bytes = run_command(fmt::format("{} campaign plan --json {}", hil(), file));
  EXPECT_EQ(bytes.exit_code, 2);
  EXPECT_NE(bytes.err.find(file + ":6"), std::string::npos) << bytes.err;
  EXPECT_NE(bytes.err.find("not UTF-8"), std::string::npos) << bytes.err;
}

TEST(CampaignPlan, JobIdsNameTheirAxisValues) {
  const std::string dir = fresh_test_dir(current_test_name());
  const CommandResult plan = run_command(fmt::format("{} campaign plan --json {}", hil(), fast_campaign(dir)));
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const nlohmann::json j = nlohmann::json::parse(plan.out);
  ASSERT_EQ(j["jobs"].size(), 4u);
  EXPECT_EQ(j["jobs"][0]["id"], "none_current0_s1");
  EXPECT_EQ(j["jobs"][1]["id"], "none_current0_s2");
  EXPECT_EQ(j["jobs"][3]["id"], "none_current1_s2");
  EXPECT_EQ(j["jobs"][3]["seed"], 2);
  EXPECT_EQ(j["jobs"][3]["sets"][0], "environment.current_ned_m_s=[0.5, 0, 0]");
  EXPECT_EQ(j["axes"], nlohmann::json::parse(R"(["scenario", "current", "seed"])"));
  // The shipped example plans too: 4 scenarios x 4 seeds.
  const CommandResult shipped = run_command(fmt::format("{} campaign plan serial-faults", hil()));
  ASSERT_EQ(shipped.exit_code, 0) << shipped.err;
  EXPECT_NE(shipped.out.find("16 jobs"), std::string::npos) << shipped.out;
  EXPECT_NE(shipped.out.find("fin-jam_s4"), std::string::npos) << shipped.out;
}

TEST(CampaignRun, AFastCampaignIsJudgedReportedResumedAndRerun) {
  const std::string dir = fresh_test_dir(current_test_name());
  const std::string file = fast_campaign(dir), cdir = dir + "/out";
  const CommandResult run = run_command(fmt::format("{} campaign run {} --dir {} --quiet", hil(), file, cdir));
  EXPECT_EQ(run.exit_code, 1) << run.out << run.err;  // two jobs fail
  EXPECT_NE(run.out.find("4 jobs: 2 pass, 2 fail, 0 invalid, 0 not run"), std::string::npos) << run.out;

  const nlohmann::json still = read_json(cdir + "/jobs/none_current0_s1/verdict.json");
  EXPECT_EQ(still["verdict"], "pass");
  const nlohmann::json drifted = read_json(cdir + "/jobs/none_current1_s2/verdict.json");
  EXPECT_EQ(drifted["verdict"], "fail");
  ASSERT_EQ(drifted["reasons"].size(), 1u);
  EXPECT_NE(drifted["reasons"][0].get<std::string>().find("x_m"), std::string::npos) << drifted.dump(1);
  const auto& stays = drifted["criteria"][0];
  EXPECT_EQ(stays["name"], "stays put");
  EXPECT_NEAR(stays["measured"].get<double>(), 10.0, 1.5);  // 0.5 m/s for 20 s, from rest
  EXPECT_GT(drifted["trace"]["t_s"].size(), 10u);
  EXPECT_LT(drifted["timing"]["overhead_s"].get<double>(), 0.5);

  const nlohmann::json report = read_json(cdir + "/report.json");
  EXPECT_EQ(report["counts"]["jobs"], 4);
  EXPECT_EQ(report["counts"]["pass"], 2);
  EXPECT_EQ(report["counts"]["fail"], 2);
  EXPECT_FALSE(read_file(cdir + "/report.html").empty());
  EXPECT_NE(read_file(cdir + "/report.csv").find("none_current1_s2"), std::string::npos);

  // Again: every job is done, nothing runs.
  const std::string truth_before = read_file(cdir + "/jobs/none_current1_s2/run/truth.csv");
  const CommandResult again = run_command(fmt::format("{} campaign run {} --dir {} --json", hil(), file, cdir));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(again.out, "") << "no job ran again";
  // One job rerun: the same seed and overrides, the same physics to the byte.
  const CommandResult rerun = run_command(fmt::format("{} campaign rerun {} none_current1_s2", hil(), cdir));
  EXPECT_EQ(rerun.exit_code, 1) << rerun.out << rerun.err;
  EXPECT_NE(rerun.out.find("none_current1_s2: fail"), std::string::npos) << rerun.out;
  EXPECT_EQ(read_file(cdir + "/jobs/none_current1_s2/run/truth.csv"), truth_before);
  const CommandResult status = run_command(fmt::format("{} campaign status {} --json", hil(), cdir));
  EXPECT_EQ(nlohmann::json::parse(status.out)["fail"], 2) << status.out;
  // Another campaign in the same folder is refused.
  write_file(dir + "/other.yaml", read_file(file) + "\n# changed\n");
  const CommandResult other = run_command(fmt::format("{} campaign run {} --dir {}", hil(), dir + "/other.yaml", cdir));
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.err.find("holds another campaign"), std::string::npos) << other.err;
}

// --pin-cpus: each job's bridge (and program) pinned to its slot's CPU (lauv-hil run --cpu).
TEST(CampaignRun, PinnedJobsRunOnTheirSlotsCpu) {
  const std::string dir = fresh_test_dir(current_test_name());
  const CommandResult run = run_command(fmt::format("{} campaign run {} --dir {}/out --jobs 2 --pin-cpus --quiet", hil(), fast_campaign(dir), dir));
  EXPECT_EQ(run.exit_code, 1) << run.err;  // the drift campaign's two failures
  const int cpus = static_cast<int>(std::thread::hardware_concurrency());
  for (const char* job : {"none_current0_s1", "none_current0_s2", "none_current1_s1", "none_current1_s2"}) {
    const nlohmann::json command = read_json(fmt::format("{}/out/jobs/{}/job.json", dir, job))["bridge_command"];
    const auto cpu = std::find(command.begin(), command.end(), "--cpu");
    ASSERT_NE(cpu, command.end()) << job << ": " << command.dump();
    const int n = std::stoi((cpu + 1)->get<std::string>());
    EXPECT_TRUE(n >= 0 && n < std::max(1, std::min(cpus, 2))) << job << " on CPU " << n;
  }
  const nlohmann::json first = read_json(dir + "/out/jobs/none_current0_s1/job.json")["bridge_command"];
  EXPECT_EQ(*(std::find(first.begin(), first.end(), "--cpu") + 1), "0");  // the first job, the first slot
}

// Real-time jobs two at once, each with its own lauv-onboard-serial: both dive and hold depth
// on their own bridge's ptys (a program that read another job's bytes would fail its CRC and
// sequence checks and exit non-zero), in their own folders, at the same time.
TEST(CampaignRun, RealTimeJobsTwoAtOnceEachFlyTheirOwnVehicle) {
  const std::string dir = fresh_test_dir(current_test_name());
  const std::string file = dir + "/pair.yaml";
  write_file(file, fmt::format(R"(name: pair
bridge: {{config: lauv-serial}}
pacing: realtime
duration_s: 28
jobs_at_once: 2
axes:
  seeds: [1, 2]
program:
  command: [{}, --tty-dir, "{{tty_dir}}", --depth, "2", --heading, "30", --duration, "26"]
verdicts:
  - name: program exits 0
    program_exit: 0
  - name: dives
    max_abs_error: {{signal: depth_m, target: 2.0, window_s: [22, 26], below: 0.5}}
)", binary_path("lauv-onboard-serial")));
  const CommandResult run = run_command(fmt::format("{} campaign run {} --dir {} --quiet", hil(), file, dir + "/out"));
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  double start[2], end[2];
  std::string tty[2];
  for (int i = 0; i < 2; ++i) {
    const std::string job = fmt::format("{}/out/jobs/none_s{}", dir, i + 1);
    const nlohmann::json v = read_json(job + "/verdict.json");
    EXPECT_EQ(v["verdict"], "pass") << v.dump(1);
    EXPECT_EQ(v["program_exit"], 0);
    start[i] = v["timing"]["started_at_s"].get<double>();
    end[i] = start[i] + v["timing"]["job_wall_s"].get<double>();
    tty[i] = read_json(job + "/job.json")["placeholders"]["tty_dir"].get<std::string>();
    EXPECT_EQ(tty[i], job + "/tty");  // its own, in its own folder
  }
  EXPECT_NE(tty[0], tty[1]);
  EXPECT_LT(std::max(start[0], start[1]), std::min(end[0], end[1])) << "the two jobs ran at the same time";
}

// Ctrl-C (SIGINT to the executor): the running job's bridge and program stop, no verdict is
// left for it, and the next run goes on with the jobs left.
TEST(CampaignRun, InterruptedThenResumed) {
  const std::string dir = fresh_test_dir(current_test_name());
  const std::string file = dir + "/two.yaml";
  write_file(file, R"(name: two
bridge: {config: lauv-serial}
pacing: realtime
duration_s: 4
jobs_at_once: 1
axes:
  seeds: [1, 2]
verdicts:
  - name: at the surface
    max_abs: {signal: depth_m, below: 1}
)");
  const std::string out = dir + "/out";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(hil().c_str(), hil().c_str(), "campaign", "run", file.c_str(), "--dir", out.c_str(), "--quiet", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Once the first job's bridge is up (its control socket), Ctrl-C.
  const std::string socket = out + "/jobs/none_s1/control.sock";
  ASSERT_TRUE(wait_until([&] { return fs::exists(socket); }, 30.0, 0.01));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  EXPECT_FALSE(fs::exists(out + "/jobs/none_s1/verdict.json"));
  EXPECT_FALSE(fs::exists(out + "/jobs/none_s2"));
  const CommandResult left = run_command(fmt::format("pgrep -f -- '[-]-log-dir {}/jobs/'", out));  // [-]: not pgrep's own shell
  EXPECT_EQ(left.out, "") << "a bridge of the stopped campaign still runs";
  const CommandResult resumed = run_command(fmt::format("{} campaign run {} --dir {} --quiet", hil(), file, out));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  EXPECT_EQ(read_json(out + "/jobs/none_s1/verdict.json")["verdict"], "pass");
  EXPECT_EQ(read_json(out + "/jobs/none_s2/verdict.json")["verdict"], "pass");
}

// CAN jobs two at once: each in its own User-Mode Linux with its own vcan0, so a frame one
// job puts on its bus is on that bus only (both name the same interface, vcan0).
TEST(CampaignRun, CanJobsAtOnceEachHaveTheirOwnBus) {
  const std::string dir = fresh_test_dir(current_test_name());
  write_file(dir + "/babble.yaml", R"(name: babble
faults:
  - name: stranger
    kind: inject
    params: {frame: "7AA#C0FFEE", rate_hz: 20}
    trigger: {at_s: 1}
)");
  write_file(dir + "/bus.yaml", fmt::format(R"(name: bus
bridge: {{config: lauv}}
pacing: fast
duration_s: 5
jobs_at_once: 2
axes:
  scenarios: [none, {}/babble.yaml]
verdicts:
  - name: on time
    timing: {{step_lateness_p99_below_s: 0.005}}
)", dir));
  const CommandResult run = run_command(fmt::format("{} campaign run {}/bus.yaml --dir {}/out --quiet", hil(), dir, dir));
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  const std::string quiet = read_file(dir + "/out/jobs/none_s1/run/can.log");
  const std::string babbling = read_file(dir + "/out/jobs/babble_s1/run/can.log");
  ASSERT_FALSE(quiet.empty());
  EXPECT_NE(babbling.find(" vcan0 7AA#C0FFEE"), std::string::npos) << "the injected frames are on their own job's bus";
  EXPECT_EQ(quiet.find("7AA#"), std::string::npos) << "and not on the other job's";
  const double t0 = read_json(dir + "/out/jobs/none_s1/verdict.json")["timing"]["started_at_s"].get<double>();
  const double t1 = read_json(dir + "/out/jobs/babble_s1/verdict.json")["timing"]["started_at_s"].get<double>();
  const double wall0 = read_json(dir + "/out/jobs/none_s1/verdict.json")["timing"]["job_wall_s"].get<double>();
  EXPECT_LT(std::abs(t1 - t0), wall0) << "the two ran at the same time";
}

}  // namespace
}  // namespace lauv::test
