#include "campaign_job.h"

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "logging/log_text.h"
#include "campaign/child_process.h"
#include "control/control_client.h"

namespace lauv::bridge {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }

constexpr auto kBridgeReadyTimeout = std::chrono::seconds(60);
constexpr std::size_t kTracePoints = 400;
constexpr const char* kLibFaketime = "/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1";

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// {name} -> its value; every name was checked when the campaign file was read.
std::string render(const std::string& text, const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t open = text.find('{', i);
    if (open == std::string::npos) break;
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) break;
    const auto it = values.find(text.substr(open + 1, close - open - 1));
    out.append(text, i, open - i);
    if (it == values.end()) {
      out.append(text, open, close - open + 1);  // not a placeholder ({} in a JSON template, say)
    } else {
      out += it->second;
    }
    i = close + 1;
  }
  out.append(text, i, std::string::npos);
  return out;
}

// A port the kernel picks: bound, read, closed (the program binds it a moment later).
int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return 0;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  int port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0)
    port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

void write_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, path);  // whole or not at all: a reader never sees half a verdict
}

std::string speedup_text(double f) { return fmt::format("{:g}", f); }

std::vector<std::string> bridge_command(const CampaignSpec& spec, const CampaignJob& job, const JobRunOptions& options,
                                        const JobPaths& paths) {
  std::vector<std::string> argv{options.self_exe, "run"};
  if (!spec.config.empty()) argv.insert(argv.end(), {"--config", spec.config});
  else argv.insert(argv.end(), {"--world", spec.world});
  argv.insert(argv.end(), {"--seed", std::to_string(job.seed)});
  for (const auto& s : spec.sets) argv.insert(argv.end(), {"--set", s});
  for (const auto& s : job_sweep_sets(spec, job)) argv.insert(argv.end(), {"--set", s});
  if (spec.config.empty()) {
    // A world's vehicles each have their own tty folder in the world file.
  } else {
    argv.insert(argv.end(), {"--set", "serial.tty_dir=" + paths.tty_dir});
    argv.insert(argv.end(), {"--can", options.can_interface});
  }
  if (job.scenario != "none") argv.insert(argv.end(), {"--scenario", job.scenario});
  argv.insert(argv.end(), {"--duration", fmt::format("{:g}", spec.duration_s), "--log-dir", paths.run_dir, "--quiet",
                           "--control", paths.control_socket});
  if (spec.pacing == CampaignPacing::kFast) argv.push_back("--fast");
  if (spec.pacing == CampaignPacing::kSpeedup) argv.insert(argv.end(), {"--speedup", speedup_text(spec.speedup)});
  if (options.cpu) argv.insert(argv.end(), {"--cpu", std::to_string(*options.cpu)});
  return argv;
}

// What the bridge said last (its error, when it did not start), for the verdict's reason.
std::string last_line_of(const std::string& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  if (last.size() > 400) last = last.substr(0, 400) + "...";
  return last.empty() ? "see bridge.log" : last;
}

bool bridge_answers(const std::string& socket) {
  const ExchangeResult r = exchange_request(ControlEndpoint{socket, "", 0}, R"({"cmd":"status"})", std::chrono::milliseconds(1000));
  return r.status == ExchangeStatus::kReplied;
}

// truth.csv's depth, roll and pitch, at most kTracePoints of them, for the report's plots.
nlohmann::ordered_json trace_of(const std::string& truth_csv) {
  std::ifstream in(truth_csv);
  std::string line;
  nlohmann::ordered_json trace{{"t_s", nlohmann::ordered_json::array()},
                               {"depth_m", nlohmann::ordered_json::array()},
                               {"roll_deg", nlohmann::ordered_json::array()},
                               {"pitch_deg", nlohmann::ordered_json::array()}};
  if (!std::getline(in, line)) return trace;
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    std::string c;
    while (std::getline(h, c, ',')) header.push_back(c);
  }
  auto column = [&](const char* name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  const int ct = column("t_sim_s"), cd = column("depth_m"), cr = column("roll_deg"), cp = column("pitch_deg");
  if (ct < 0 || cd < 0 || cr < 0 || cp < 0) return trace;
  std::vector<std::array<double, 4>> rows;
  while (std::getline(in, line)) {
    std::array<double, 4> r{};
    int col = 0;
    std::size_t start = 0;
    bool ok = true;
    while (start <= line.size() && ok) {
      const std::size_t end = std::min(line.find(',', start), line.size());
      const auto put = [&](int c, int slot) {
        if (col == c) r[static_cast<std::size_t>(slot)] = std::strtod(line.c_str() + start, nullptr);
      };
      put(ct, 0);
      put(cd, 1);
      put(cr, 2);
      put(cp, 3);
      ++col;
      start = end + 1;
      if (end == line.size()) break;
    }
    rows.push_back(r);
  }
  const std::size_t step = std::max<std::size_t>(1, (rows.size() + kTracePoints - 1) / kTracePoints);
  for (std::size_t i = 0; i < rows.size(); i += step) {
    trace["t_s"].push_back(std::round(rows[i][0] * 100.0) / 100.0);
    trace["depth_m"].push_back(std::round(rows[i][1] * 1000.0) / 1000.0);
    trace["roll_deg"].push_back(std::round(rows[i][2] * 100.0) / 100.0);
    trace["pitch_deg"].push_back(std::round(rows[i][3] * 100.0) / 100.0);
  }
  return trace;
}

std::optional<double> summary_p99(const std::string& summary_json) {
  std::ifstream in(summary_json);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.at("timing").at("step_lateness").at("p99_s").get<double>();
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

void catch_stop_signals() {
  struct sigaction a {};
  a.sa_handler = on_stop_signal;
  sigemptyset(&a.sa_mask);
  ::sigaction(SIGINT, &a, nullptr);
  ::sigaction(SIGTERM, &a, nullptr);
}

bool stop_requested() { return g_stop.load(); }

JobPaths job_paths(const std::string& campaign_dir, const CampaignJob& job) {
  JobPaths p;
  p.job_dir = (fs::path(campaign_dir) / "jobs" / job.id).string();
  p.run_dir = p.job_dir + "/run";
  p.tty_dir = p.job_dir + "/tty";
  p.control_socket = p.job_dir + "/control.sock";
  return p;
}

std::optional<VerdictKind> run_campaign_job(const CampaignSpec& spec, const CampaignJob& job, const JobRunOptions& options) {
  const auto job_start = Clock::now();
  const double started_at_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const JobPaths paths = job_paths(options.campaign_dir, job);
  std::error_code ec;
  fs::remove_all(paths.job_dir, ec);  // a job stopped half-way starts again from nothing
  fs::create_directories(paths.job_dir);

  std::map<std::string, std::string> values{{"job", job.id},
                                            {"job_dir", paths.job_dir},
                                            {"run_dir", paths.run_dir},
                                            {"tty_dir", paths.tty_dir},
                                            {"control_socket", paths.control_socket},
                                            {"can_interface", options.can_interface},
                                            {"speedup", speedup_text(spec.pacing == CampaignPacing::kSpeedup ? spec.speedup : 1.0)},
                                            {"duration_s", fmt::format("{:g}", spec.duration_s)},
                                            {"seed", std::to_string(job.seed)},
                                            {"campaign_dir", options.campaign_dir}};
  for (int i = 0; i < 4; ++i) values[fmt::format("port{}", i)] = std::to_string(free_tcp_port());
  for (const auto& f : spec.files) values["file:" + f.output] = paths.job_dir + "/" + f.output;
  for (const auto& f : spec.files) write_file(paths.job_dir + "/" + f.output, render(f.text, values));
  std::vector<std::string> program;
  for (const auto& a : spec.program) program.push_back(render(a, values));
  // A bare name that is one of lauv-hil's own programs (lauv-onboard-serial) is the one beside
  // this lauv-hil: a build tree's or an install's, never a stray older copy on PATH.
  if (!program.empty() && program[0].find('/') == std::string::npos) {
    const fs::path sibling = fs::path(options.self_exe).parent_path() / program[0];
    if (fs::is_regular_file(sibling, ec) && ::access(sibling.c_str(), X_OK) == 0) program[0] = sibling.string();
  }
  const std::vector<std::string> bridge = bridge_command(spec, job, options, paths);

  nlohmann::ordered_json job_json{{"id", job.id}, {"index", job.index}, {"axes", job_axes_json(spec, job)}, {"seed", job.seed},
                                  {"bridge_command", bridge}, {"program_command", program}, {"placeholders", values}};
  write_file(paths.job_dir + "/job.json", json_text(job_json, 2) + "\n");

  JobOutcome outcome;
  outcome.run_dir = paths.run_dir;
  outcome.timeout_s = spec.job_timeout_s();
  ChildProcess bridge_process, program_process;
  const auto bridge_start = Clock::now();
  double bridge_wall_s = 0.0;
  if (auto error = bridge_process.start({bridge, paths.job_dir, paths.job_dir + "/bridge.log", {}, std::nullopt})) {
    outcome.start_error = "cannot start lauv-hil run: " + *error;
  } else {
    // Up when its control socket answers: its devices are on their lines by then.
    const auto ready_by = Clock::now() + kBridgeReadyTimeout;
    while (!stop_requested() && bridge_process.running() && Clock::now() < ready_by && !bridge_answers(paths.control_socket))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!bridge_process.running()) {
      // A fast job without a program may be over before anyone asked; with one, it never saw a bridge.
      if (bridge_process.exit_status() != 0 || !program.empty())
        outcome.start_error = fmt::format("lauv-hil run ended before it answered on its control socket (exit status {}): {}",
                                          bridge_process.exit_status().value_or(-1), last_line_of(paths.job_dir + "/bridge.log"));
    } else if (Clock::now() >= ready_by) {
      outcome.start_error = "lauv-hil run did not answer on its control socket within 60 s";
    }
  }
  if (outcome.start_error.empty() && !stop_requested()) {
    outcome.started = true;
    if (!program.empty()) {
      ChildSpec p{program, paths.job_dir, paths.job_dir + "/program.log", {"LAUV_HIL_JOB=" + job.id}, options.cpu};
      if (spec.faketime) {
        // The program's clocks and sleeps at the bridge's pace (measured: README, Campaigns;
        // tools/faketime-check). The MT library: a program may have threads.
        p.environment.push_back(std::string("LD_PRELOAD=") + kLibFaketime);
        p.environment.push_back("FAKETIME=+0 x" + speedup_text(spec.pacing == CampaignPacing::kSpeedup ? spec.speedup : 1.0));
      }
      if (auto error = program_process.start(p)) {
        outcome.started = false;
        outcome.start_error = "cannot start the program under test: " + *error;
      }
    }
  }
  // The job runs until the bridge's duration ends, the program exits, or the timeout.
  const auto deadline = job_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(spec.job_timeout_s()));
  while (outcome.started && !stop_requested()) {
    if (!bridge_process.running()) break;
    if (!program.empty() && !program_process.running()) break;
    if (Clock::now() >= deadline) {
      outcome.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (program_process.running()) {
    outcome.program_stopped_by_campaign = true;
    program_process.stop(std::chrono::seconds(5));
  } else if (!program.empty() && bridge_process.running() && !stop_requested()) {
    // The program ended on its own: the bridge sees its last acts (ports closed, a last frame)
    // only in its next wakes, so it gets a moment before it is stopped.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  bridge_process.stop(std::chrono::seconds(30));  // SIGTERM: a clean stop, its summary written
  bridge_wall_s = seconds_since(bridge_start);
  if (stop_requested()) return std::nullopt;  // stopped by the user: no verdict, the job runs again
  outcome.bridge_exit = bridge_process.exit_status();
  if (!program.empty() && program_process.exit_status() && outcome.started) outcome.program_exit = program_process.exit_status();

  Verdict verdict = judge_job(spec.criteria, outcome);
  nlohmann::ordered_json v{{"id", job.id}};
  const nlohmann::ordered_json judged = verdict_json(verdict);
  for (const auto& [key, value] : judged.items()) v[key] = value;
  v["axes"] = job_axes_json(spec, job);
  v["bridge_exit"] = outcome.bridge_exit ? nlohmann::ordered_json(*outcome.bridge_exit) : nlohmann::ordered_json();
  v["program_exit"] = outcome.program_exit ? nlohmann::ordered_json(*outcome.program_exit) : nlohmann::ordered_json();
  v["program_stopped_by_campaign"] = outcome.program_stopped_by_campaign;
  v["timed_out"] = outcome.timed_out;
  const auto p99 = summary_p99(paths.run_dir + "/summary.json");
  v["trace"] = trace_of(paths.run_dir + "/truth.csv");
  const double job_wall_s = seconds_since(job_start);
  v["timing"] = {{"step_lateness_p99_s", p99 ? nlohmann::ordered_json(*p99) : nlohmann::ordered_json()},
                 {"started_at_s", started_at_s},  // CLOCK_REALTIME, to see which jobs overlapped
                 {"job_wall_s", job_wall_s},
                 // What the campaign adds beside the bridge's own life: setup, judging, collecting.
                 {"overhead_s", job_wall_s - bridge_wall_s}};
  write_file(paths.job_dir + "/verdict.json", json_text(v, 1) + "\n");
  return verdict.kind;
}

}  // namespace lauv::bridge
