// lauv-onboard-demo: a stand-in for the LAUV's on-board computer (OBC). It knows only
// SocketCAN and the bus's DBC (messages and signals by name), exactly what the vehicle's
// own software sees, so it drives `lauv-hil run` (or a real vehicle's devices) unchanged.
//
//   lauv-onboard-demo [--can vcan0] [--dbc can-defs/lauv.dbc] [--boot-timeout 20]
//                     [--depth 3] [--speed 1.5] [--heading 45] [--turn-heading 135]
//                     [--leg-duration 60] [--duration S] [--log run.csv] [--summary run.json]
//                     [--quiet] [--require-lbl]
//
// What it does: waits until the MCU, SCU, AHRS, DEPTH and GPS heartbeats say Operational;
// then, at 20 Hz on absolute CLOCK_MONOTONIC deadlines, reads AHRS_Euler, AHRS_Rates and
// DEPTH_Data (every frame checked end-to-end: length, CRC, counter), runs the depth/heading/
// roll autopilot of controller.h and sends OBC_FinCmd (20 Hz) and OBC_ThrusterCmd (10 Hz).
// Mission: dive to --depth at --speed on --heading for --leg-duration, turn to --turn-heading
// for another leg, climb until shallower than 0.5 m, stop the thruster.
//
// Exit status: 0 mission completed; 1 runtime error; 2 bad arguments (or DBC); 3 devices
// never operational; 4 sensor data lost > 2 s (thruster stopped, fins centred first);
// 5 --duration reached before the mission completed; 128+N on signal N (SIGINT 130,
// SIGTERM 143) after stopping the thruster and writing the log and summary.
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "can_link.h"
#include "controller.h"
#include "dbc.h"
#include "e2e.h"
#include "config/data_paths.h"
#include "lauv_version.h"

namespace {

using lauv::can::CanFrame;
using lauv::can::MessageDef;
using lauv::can::SignalDef;
using namespace lauv::onboard;

constexpr int kExitCompleted = 0;
constexpr int kExitRuntimeError = 1;
constexpr int kExitBadArguments = 2;
constexpr int kExitDevicesNotOperational = 3;
constexpr int kExitSensorDataLost = 4;
constexpr int kExitDurationReached = 5;

constexpr long kControlPeriod_ns = 50'000'000;  // 20 Hz
constexpr int kTicksPerThrusterCommand = 2;     // 10 Hz
constexpr int kTicksPerStatusLine = 20;         // 1 Hz
constexpr double kSensorTimeout_s = 2.0;

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

struct Options {
  std::string can_interface = "vcan0";
  std::string dbc_path;  // empty: the shipped can-defs/lauv.dbc, searched as lauv-hil does
  double boot_timeout_s = 20.0;
  MissionPlan plan;
  std::optional<double> duration_s;
  std::string log_path;
  std::string summary_path;
  bool quiet = false;
  bool require_lbl = false;
};

// --- time ---------------------------------------------------------------------------------

timespec monotonic_now() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return now;
}
double seconds_between(const timespec& from, const timespec& to) {
  return double(to.tv_sec - from.tv_sec) + double(to.tv_nsec - from.tv_nsec) * 1e-9;
}
void add_ns(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1'000'000'000L) {
    t.tv_nsec -= 1'000'000'000L;
    ++t.tv_sec;
  }
}
bool before(const timespec& a, const timespec& b) {
  return a.tv_sec < b.tv_sec || (a.tv_sec == b.tv_sec && a.tv_nsec < b.tv_nsec);
}

// --- the bus, resolved by name once -----------------------------------------------------------

struct Device {
  std::string name;  // node name in the DBC: MCU, SCU, ...
  const MessageDef* heartbeat = nullptr;
  const SignalDef* state = nullptr;
  bool required = true;
  std::optional<std::int64_t> last_state;  // raw State of the last intact heartbeat
};

struct Bus {
  const MessageDef* thruster_cmd;
  const SignalDef *rpm_setpoint, *enable;
  const MessageDef* fin_cmd;
  std::array<const SignalDef*, kFinCount> fin_angle;
  const MessageDef* euler;
  const SignalDef *roll, *pitch, *yaw;
  const MessageDef* rates;
  const SignalDef *roll_rate, *pitch_rate, *yaw_rate;
  const MessageDef* depth;
  const SignalDef* depth_m;
  const MessageDef* thruster_status;
  const SignalDef* actual_rpm;
  const MessageDef* fin_status;
  std::array<const SignalDef*, kFinCount> fin_actual;
  std::vector<Device> devices;
  std::int64_t operational_state = 1;

  // Throws std::out_of_range naming what the DBC lacks.
  Bus(const lauv::can::Database& db, bool require_lbl) {
    const auto message = [&](const char* name) { return &db.message(name); };
    thruster_cmd = message("OBC_ThrusterCmd");
    rpm_setpoint = &thruster_cmd->signal("RpmSetpoint");
    enable = &thruster_cmd->signal("Enable");
    fin_cmd = message("OBC_FinCmd");
    euler = message("AHRS_Euler");
    roll = &euler->signal("Roll");
    pitch = &euler->signal("Pitch");
    yaw = &euler->signal("Yaw");
    rates = message("AHRS_Rates");
    roll_rate = &rates->signal("RollRate");
    pitch_rate = &rates->signal("PitchRate");
    yaw_rate = &rates->signal("YawRate");
    depth = message("DEPTH_Data");
    depth_m = &depth->signal("Depth");
    thruster_status = message("MCU_ThrusterStatus");
    actual_rpm = &thruster_status->signal("ActualRpm");
    fin_status = message("SCU_FinStatus");
    for (std::size_t i = 0; i < kFinCount; ++i) {
      fin_angle[i] = &fin_cmd->signal(fmt::format("Fin{}Angle", i));
      fin_actual[i] = &fin_status->signal(fmt::format("Fin{}Actual", i));
    }
    for (const char* name : {"MCU", "SCU", "AHRS", "DEPTH", "GPS", "LBL"}) {
      Device d;
      d.name = name;
      d.heartbeat = message(fmt::format("{}_Heartbeat", name).c_str());
      d.state = &d.heartbeat->signal("State");
      d.required = d.name != "LBL" || require_lbl;
      devices.push_back(std::move(d));
    }
    // "Operational" by its value description, so a DBC with other state numbers still works.
    for (const auto& [value, text] : devices.front().state->value_descriptions)
      if (text == "Operational") operational_state = value;
  }
};

// --- what has been received ----------------------------------------------------------------

struct MessageStats {
  std::uint64_t frames = 0;
  std::uint64_t ok = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t stale = 0;
  std::uint64_t wrong_length = 0;
  lauv::can::E2eReceiver receiver;
};

struct E2eTotals {
  std::uint64_t bad_crc = 0, stale = 0, wrong_length = 0, lost = 0;
  std::uint64_t errors() const { return bad_crc + stale + wrong_length + lost; }
};

struct SensorCache {
  std::optional<double> euler_time_s, rates_time_s, depth_time_s;  // of the last intact frame
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  double roll_rate_rad_s = 0, pitch_rate_rad_s = 0, yaw_rate_rad_s = 0;
  double depth_m = 0;
  std::optional<double> actual_rpm;
  std::optional<FinAngles> actual_fins_rad;
  bool complete() const { return euler_time_s && rates_time_s && depth_time_s; }
};

class Receiver {
 public:
  Receiver(const lauv::can::Database& db, Bus& bus) : db_(db), bus_(bus) {}

  void handle(const CanFrame& frame, double now_s) {
    ++frames_total_;
    const MessageDef* message = db_.find_message(frame.id, frame.extended);
    if (message == nullptr || frame.remote) {
      ++unknown_frames_;
      return;
    }
    MessageStats& stats = stats_[message];
    ++stats.frames;
    switch (stats.receiver.check(*message, frame)) {
      case lauv::can::E2eVerdict::kOk: ++stats.ok; break;
      case lauv::can::E2eVerdict::kBadCrc: ++stats.bad_crc; return;
      case lauv::can::E2eVerdict::kStale: ++stats.stale; return;
      case lauv::can::E2eVerdict::kWrongLength: ++stats.wrong_length; return;
    }
    const std::uint8_t* data = frame.data.data();
    using lauv::can::decode;
    if (message == bus_.euler) {
      sensors_.roll_rad = decode(*bus_.roll, data);
      sensors_.pitch_rad = decode(*bus_.pitch, data);
      sensors_.yaw_rad = decode(*bus_.yaw, data);
      sensors_.euler_time_s = now_s;
    } else if (message == bus_.rates) {
      sensors_.roll_rate_rad_s = decode(*bus_.roll_rate, data);
      sensors_.pitch_rate_rad_s = decode(*bus_.pitch_rate, data);
      sensors_.yaw_rate_rad_s = decode(*bus_.yaw_rate, data);
      sensors_.rates_time_s = now_s;
    } else if (message == bus_.depth) {
      sensors_.depth_m = decode(*bus_.depth_m, data);
      sensors_.depth_time_s = now_s;
    } else if (message == bus_.thruster_status) {
      sensors_.actual_rpm = decode(*bus_.actual_rpm, data);
    } else if (message == bus_.fin_status) {
      FinAngles fins{};
      for (std::size_t i = 0; i < kFinCount; ++i) fins[i] = decode(*bus_.fin_actual[i], data);
      sensors_.actual_fins_rad = fins;
    } else {
      for (Device& d : bus_.devices)
        if (message == d.heartbeat) d.last_state = lauv::can::decode_raw(*d.state, data);
    }
  }

  E2eTotals totals() const {
    E2eTotals t;
    for (const auto& [message, s] : stats_) {
      t.bad_crc += s.bad_crc;
      t.stale += s.stale;
      t.wrong_length += s.wrong_length;
      t.lost += s.receiver.lost_frames();
    }
    return t;
  }
  std::uint64_t frames_total() const { return frames_total_; }
  std::uint64_t unknown_frames() const { return unknown_frames_; }
  const SensorCache& sensors() const { return sensors_; }

  nlohmann::ordered_json frames_by_message_json() const {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const MessageDef& m : db_.messages())
      if (const auto it = stats_.find(&m); it != stats_.end()) j[m.name] = it->second.frames;
    j["unknown_id"] = unknown_frames_;
    return j;
  }
  nlohmann::ordered_json e2e_by_message_json() const {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const MessageDef& m : db_.messages()) {
      const auto it = stats_.find(&m);
      if (it == stats_.end()) continue;
      const MessageStats& s = it->second;
      j[m.name] = {{"ok", s.ok}, {"bad_crc", s.bad_crc}, {"stale", s.stale}, {"wrong_length", s.wrong_length},
                   {"lost", s.receiver.lost_frames()}};
    }
    return j;
  }

 private:
  const lauv::can::Database& db_;
  Bus& bus_;
  std::unordered_map<const MessageDef*, MessageStats> stats_;
  std::uint64_t frames_total_ = 0;
  std::uint64_t unknown_frames_ = 0;
  SensorCache sensors_;
};

// --- what is sent ---------------------------------------------------------------------------

class Commander {
 public:
  Commander(CanLink& link, const Bus& bus) : link_(link), bus_(bus) {}

  void send_thruster(double rpm, bool enabled) {
    CanFrame frame = lauv::can::make_frame(*bus_.thruster_cmd);
    lauv::can::encode(*bus_.rpm_setpoint, enabled ? rpm : 0.0, frame.data.data());
    lauv::can::encode(*bus_.enable, enabled ? 1.0 : 0.0, frame.data.data());
    lauv::can::seal(*bus_.thruster_cmd, frame, thruster_counter_++);
    count(link_.send(frame), thruster_frames_);
  }
  void send_fins(const FinAngles& fins_rad) {
    CanFrame frame = lauv::can::make_frame(*bus_.fin_cmd);
    for (std::size_t i = 0; i < kFinCount; ++i) lauv::can::encode(*bus_.fin_angle[i], fins_rad[i], frame.data.data());
    lauv::can::seal(*bus_.fin_cmd, frame, fin_counter_++);
    count(link_.send(frame), fin_frames_);
  }
  // Thruster off and disabled, fins centred; twice, so that one lost frame does not matter.
  void send_safe_state() {
    for (int i = 0; i < 2; ++i) {
      send_thruster(0.0, false);
      send_fins(FinAngles{});
      if (i == 0) {
        timespec pause{0, 20'000'000};
        nanosleep(&pause, nullptr);
      }
    }
  }
  bool sent_anything() const { return thruster_frames_ + fin_frames_ + send_failures_ > 0; }
  nlohmann::ordered_json json() const {
    return {{bus_.thruster_cmd->name, thruster_frames_}, {bus_.fin_cmd->name, fin_frames_},
            {"send_failures", send_failures_}};
  }

 private:
  void count(bool sent, std::uint64_t& counter) { sent ? ++counter : ++send_failures_; }

  CanLink& link_;
  const Bus& bus_;
  std::uint8_t thruster_counter_ = 0;
  std::uint8_t fin_counter_ = 0;
  std::uint64_t thruster_frames_ = 0;
  std::uint64_t fin_frames_ = 0;
  std::uint64_t send_failures_ = 0;
};

// --- people and files -----------------------------------------------------------------------

class StatusLine {
 public:
  explicit StatusLine(bool quiet) : quiet_(quiet), live_(isatty(STDERR_FILENO) == 1) {}
  ~StatusLine() { end(); }
  void show(const std::string& text) {
    if (quiet_) return;
    if (live_) {
      std::fprintf(stderr, "\r%s\x1b[K", text.c_str());
      open_ = true;
    } else {
      std::fprintf(stderr, "%s\n", text.c_str());
    }
    std::fflush(stderr);
  }
  // A message that must stay readable (always shown, --quiet or not).
  void message(const std::string& text) {
    end();
    std::fprintf(stderr, "lauv-onboard-demo: %s\n", text.c_str());
    std::fflush(stderr);
  }
  void end() {
    if (open_) std::fputc('\n', stderr);
    open_ = false;
  }

 private:
  bool quiet_;
  bool live_;
  bool open_ = false;
};

// Opens a file for writing or throws with its name and the reason.
std::FILE* open_for_writing(const std::string& path, const char* what) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error(fmt::format("cannot write the {} '{}': {}", what, path, std::strerror(errno)));
  return f;
}

class CsvLog {
 public:
  explicit CsvLog(const std::string& path) : file_(path.empty() ? nullptr : open_for_writing(path, "log")) {
    if (file_ == nullptr) return;
    // t_s: the controller's own clock (CLOCK_MONOTONIC since it started); t_wall_s: CLOCK_REALTIME,
    // the clock of truth.csv's t_wall_s, so the two logs line up row by row.
    std::fputs("t_s,t_wall_s,phase,depth_m,depth_ref_m,pitch_deg,pitch_ref_deg,heading_deg,heading_ref_deg,roll_deg,"
               "rpm_cmd,rpm_actual,delta_s_rad,delta_r_rad,delta_roll_rad,"
               "fin0_cmd_rad,fin1_cmd_rad,fin2_cmd_rad,fin3_cmd_rad\n",
               file_);
    std::fflush(file_);
  }
  ~CsvLog() {
    if (file_ != nullptr) std::fclose(file_);
  }
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  void row(double t_s, const Measurements& m, const ControlOutput& out, const std::optional<double>& actual_rpm) {
    if (file_ == nullptr) return;
    const std::string rpm_actual = actual_rpm ? fmt::format("{:.0f}", *actual_rpm) : "";
    timespec wall{};
    clock_gettime(CLOCK_REALTIME, &wall);
    const double wall_s = static_cast<double>(wall.tv_sec) + static_cast<double>(wall.tv_nsec) * 1e-9;
    fmt::print(file_, "{:.3f},{:.6f},{},{:.3f},{:.3f},{:.2f},{:.2f},{:.2f},{:.2f},{:.2f},{:.0f},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
               t_s, wall_s, to_string(out.phase), m.depth_m, out.depth_ref_m, rad_to_deg(m.pitch_rad),
               rad_to_deg(out.pitch_ref_rad), heading_deg_0_360(m.heading_rad), heading_deg_0_360(out.heading_ref_rad),
               rad_to_deg(m.roll_rad), out.thruster_enabled ? out.rpm : 0.0, rpm_actual, out.delta_s_rad,
               out.delta_r_rad, out.delta_roll_rad, out.fin_angles_rad[0], out.fin_angles_rad[1],
               out.fin_angles_rad[2], out.fin_angles_rad[3]);
    std::fflush(file_);  // a crash must not lose what was already logged
  }
  bool failed() const { return file_ != nullptr && std::ferror(file_) != 0; }

 private:
  std::FILE* file_;
};

nlohmann::ordered_json legs_json(const std::vector<LegMetrics>& legs) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const LegMetrics& leg : legs) {
    j.push_back({{"name", leg.name},
                 {"depth_ref_m", leg.depth_ref_m},
                 {"heading_ref_deg", leg.heading_ref_deg},
                 {"window_start_s", leg.window_start_s},
                 {"window_end_s", leg.window_end_s},
                 {"samples", leg.samples},
                 {"leg_finished", leg.leg_finished},
                 {"depth_error_mean_m", leg.depth_error_mean_m()},
                 {"depth_error_max_m", leg.depth_error_max_m},
                 {"heading_error_mean_deg", leg.heading_error_mean_deg()},
                 {"heading_error_max_deg", leg.heading_error_max_deg}});
  }
  return j;
}

std::string device_report(const Bus& bus) {
  std::string report;
  for (const Device& d : bus.devices) {
    if (!d.required) continue;
    std::string state = "no heartbeat";
    if (d.last_state) {
      const auto& names = d.state->value_descriptions;
      const auto it = names.find(*d.last_state);
      state = it != names.end() ? it->second : fmt::format("state {}", *d.last_state);
    }
    report += fmt::format("{}{} {}", report.empty() ? "" : ", ", d.name, state);
  }
  return report;
}

bool all_required_operational(const Bus& bus) {
  for (const Device& d : bus.devices)
    if (d.required && d.last_state != bus.operational_state) return false;
  return true;
}

// --- the run --------------------------------------------------------------------------------

struct Outcome {
  int exit_code = kExitRuntimeError;
  std::string reason;
};

int parse_options(int argc, char** argv, Options& o) {
  CLI::App app{
      "lauv-onboard-demo: stands in for the LAUV's on-board computer on a SocketCAN bus. Waits for the\n"
      "device heartbeats (MCU, SCU, AHRS, DEPTH, GPS) to say Operational, then flies a mission with a\n"
      "depth/heading/roll autopilot at 20 Hz: dive to --depth at --speed on --heading for --leg-duration,\n"
      "turn to --turn-heading for another leg, climb to < 0.5 m and stop the thruster.\n"
      "Exit status: 0 mission completed, 1 runtime error, 2 bad arguments or DBC, 3 devices never\n"
      "operational, 4 sensor data lost > 2 s, 5 --duration reached first, 128+N on signal N.",
      "lauv-onboard-demo"};
  app.get_formatter()->column_width(40);
  app.set_version_flag("--version", lauv::version_line("lauv-onboard-demo"));
  app.add_option("--can", o.can_interface, "SocketCAN interface")->capture_default_str();
  app.add_option("--dbc", o.dbc_path,
                 "bus definition (messages and signals are used by name; default can-defs/lauv.dbc searched in the "
                 "checkout, $LAUV_HIL_DATA, PREFIX/share/lauv-hil)");
  app.add_option("--boot-timeout", o.boot_timeout_s, "seconds to wait for every device to be Operational (else exit 3)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--depth", o.plan.depth_m, "mission depth [m]")->capture_default_str()->check(CLI::Range(1.0, 100.0));
  app.add_option("--speed", o.plan.speed_m_s, "mission speed [m/s] (900 rpm = 1.0 m/s, 1150 rpm = 1.3 m/s)")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 2.5));
  app.add_option("--heading", o.plan.first_heading_deg, "heading of the dive leg [deg, clockwise from north]")
      ->capture_default_str();
  app.add_option("--turn-heading", o.plan.second_heading_deg, "heading of the second leg [deg]")->capture_default_str();
  app.add_option("--leg-duration", o.plan.leg_duration_s, "length of each leg [s]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", o.duration_s, "cap on the mission time after boot [s] (reached first: exit 5)")
      ->check(CLI::PositiveNumber);
  app.add_option("--log", o.log_path, "CSV log at 20 Hz, flushed line by line");
  app.add_option("--summary", o.summary_path, "JSON summary written at the end (frames, E2E errors, leg metrics)");
  app.add_flag("-q,--quiet", o.quiet, "no live status line on stderr");
  app.add_flag("--require-lbl", o.require_lbl, "also wait for the LBL modem to be Operational");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadArguments;
  }
  return -1;  // go on
}

class Run {
 public:
  Run(const Options& options, const lauv::can::Database& db, Bus& bus, CanLink& link, CsvLog& log)
      : options_(options),
        bus_(bus),
        link_(link),
        receiver_(db, bus),
        commander_(link, bus),
        mission_(options.plan, ControlGains{}),
        status_(options.quiet),
        log_(log),
        start_(monotonic_now()) {}

  Outcome execute() {
    if (auto outcome = wait_for_devices()) return *outcome;
    return control_loop();
  }

  nlohmann::ordered_json summary(const Outcome& outcome) const {
    const E2eTotals e2e = receiver_.totals();
    nlohmann::ordered_json j;
    j["program"] = "lauv-onboard-demo";
    j["can_interface"] = link_.interface_name();
    j["mission_completed"] = mission_.completed();
    j["exit_code"] = outcome.exit_code;
    j["outcome"] = outcome.reason;
    j["final_phase"] = started_ ? to_string(phase_at_stop_.value_or(mission_.phase())) : "boot";
    j["run_time_s"] = seconds_between(start_, monotonic_now());
    j["boot_time_s"] = boot_time_s_ ? nlohmann::ordered_json(*boot_time_s_) : nlohmann::ordered_json();
    j["mission_time_s"] = started_ ? mission_.mission_time_s() : 0.0;
    const MissionPlan& p = options_.plan;
    j["mission"] = {{"depth_m", p.depth_m},
                    {"speed_m_s", p.speed_m_s},
                    {"rpm", rpm_for_speed(p.speed_m_s)},
                    {"first_heading_deg", p.first_heading_deg},
                    {"second_heading_deg", p.second_heading_deg},
                    {"leg_duration_s", p.leg_duration_s},
                    {"metrics_window_s", p.metrics_window_s}};
    j["frames_received"] = receiver_.frames_by_message_json();
    j["frames_received_total"] = receiver_.frames_total();
    j["e2e"] = {{"bad_crc", e2e.bad_crc},
                {"stale", e2e.stale},
                {"wrong_length", e2e.wrong_length},
                {"lost", e2e.lost},
                {"per_message", receiver_.e2e_by_message_json()}};
    j["kernel_receive_queue_drops"] = link_.receive_queue_drops();
    j["frames_sent"] = commander_.json();
    j["control"] = {{"period_s", double(kControlPeriod_ns) * 1e-9},
                    {"ticks", ticks_},
                    {"missed_ticks", missed_ticks_},
                    {"max_wakeup_lateness_ms", max_lateness_s_ * 1e3}};
    j["legs"] = legs_json(mission_.leg_metrics());
    j["devices"] = nlohmann::ordered_json::object();
    for (const Device& d : bus_.devices) {
      if (!d.last_state) {
        j["devices"][d.name] = nullptr;
        continue;
      }
      const auto& names = d.state->value_descriptions;
      const auto it = names.find(*d.last_state);
      j["devices"][d.name] = it != names.end() ? nlohmann::ordered_json(it->second) : nlohmann::ordered_json(*d.last_state);
    }
    return j;
  }

  // On the way out, whatever the reason: the vehicle must not keep driving. True when
  // there was something to stop (commands had been sent).
  bool stop_vehicle() {
    if (!phase_at_stop_) phase_at_stop_ = mission_.phase();
    mission_.stop();
    if (!commander_.sent_anything()) return false;
    commander_.send_safe_state();
    return true;
  }
  StatusLine& status() { return status_; }
  bool log_failed() const { return log_.failed(); }

 private:
  double now_s() const { return seconds_between(start_, monotonic_now()); }

  void drain() {
    const double t = now_s();
    while (const auto frame = link_.receive()) receiver_.handle(*frame, t);
  }

  std::optional<Outcome> interrupted() const {
    if (g_stop_signal == 0) return std::nullopt;
    return Outcome{128 + g_stop_signal,
                   fmt::format("interrupted by {}", g_stop_signal == SIGINT ? "SIGINT" : g_stop_signal == SIGTERM ? "SIGTERM" : "a signal")};
  }

  std::optional<Outcome> wait_for_devices() {
    const double deadline_s = now_s() + options_.boot_timeout_s;
    double next_status_s = 0.0;
    for (;;) {
      if (auto outcome = interrupted()) return outcome;
      drain();
      if (all_required_operational(bus_)) {
        boot_time_s_ = now_s();
        status_.show(fmt::format("[{:6.1f} s] devices operational: {}", *boot_time_s_, device_report(bus_)));
        return std::nullopt;
      }
      const double t = now_s();
      if (t >= deadline_s) {
        const std::string why = fmt::format("devices not operational after {:g} s on {}: {}", options_.boot_timeout_s,
                                            link_.interface_name(), device_report(bus_));
        status_.message(why + (receiver_.frames_total() == 0 ? " (no frames at all: is lauv-hil run on this bus?)" : ""));
        return Outcome{kExitDevicesNotOperational, why};
      }
      if (t >= next_status_s) {
        status_.show(fmt::format("[{:6.1f} s] waiting for devices: {}  rx {}", t, device_report(bus_),
                                 receiver_.frames_total()));
        next_status_s = t + 1.0;
      }
      link_.wait_readable(static_cast<int>(std::ceil(std::min(0.1, deadline_s - t) * 1e3)));
    }
  }

  void warn_about_devices() {
    for (const Device& d : bus_.devices) {
      const bool operational = d.last_state == bus_.operational_state;
      bool& was = device_was_operational_[d.name];
      if (d.required && was && !operational) status_.message(fmt::format("warning: {} left Operational ({})", d.name, device_report(bus_)));
      was = operational;
    }
  }

  std::optional<std::string> stale_sensors(double t) const {
    const SensorCache& s = receiver_.sensors();
    std::string stale;
    const auto check = [&](const std::optional<double>& last_s, const std::string& name) {
      const double age_s = t - last_s.value_or(control_start_s_);
      if (age_s > kSensorTimeout_s) stale += fmt::format("{}{} ({:.1f} s)", stale.empty() ? "" : ", ", name, age_s);
    };
    check(s.euler_time_s, bus_.euler->name);
    check(s.rates_time_s, bus_.rates->name);
    check(s.depth_time_s, bus_.depth->name);
    if (stale.empty()) return std::nullopt;
    return stale;
  }

  Outcome control_loop() {
    timespec deadline = monotonic_now();
    control_start_s_ = seconds_between(start_, deadline);
    long long grid_tick = 0;  // index on the 20 Hz grid: missed ticks are skipped, not squeezed in
    for (const Device& d : bus_.devices) device_was_operational_[d.name] = d.last_state == bus_.operational_state;
    for (;;) {
      if (auto outcome = interrupted()) return *outcome;
      drain();
      const double t = now_s();
      warn_about_devices();
      if (const auto stale = stale_sensors(t)) {
        const std::string why = fmt::format("sensor data lost for more than {:g} s: {}", kSensorTimeout_s, *stale);
        status_.message(why + "; thruster stopped, fins centred");
        return Outcome{kExitSensorDataLost, why};
      }
      if (options_.duration_s && started_ && mission_.mission_time_s() >= *options_.duration_s) {
        const std::string why = fmt::format("--duration {:g} s reached in phase {}", *options_.duration_s,
                                            to_string(mission_.phase()));
        status_.message(why);
        return Outcome{kExitDurationReached, why};
      }

      const SensorCache& s = receiver_.sensors();
      ControlOutput out;  // thruster off, fins centred until the first full set of measurements
      Measurements m;
      if (s.complete()) {
        m = {.time_s = t, .depth_m = s.depth_m, .roll_rad = s.roll_rad, .pitch_rad = s.pitch_rad,
             .heading_rad = s.yaw_rad, .roll_rate_rad_s = s.roll_rate_rad_s, .pitch_rate_rad_s = s.pitch_rate_rad_s,
             .yaw_rate_rad_s = s.yaw_rate_rad_s};
        out = mission_.update(m);
        started_ = true;
        log_.row(t, m, out, s.actual_rpm);
      }
      commander_.send_fins(out.fin_angles_rad);
      if (grid_tick % kTicksPerThrusterCommand == 0) commander_.send_thruster(out.rpm, out.thruster_enabled);
      if (mission_.completed()) {
        status_.show(status_text(t, m, out));
        return Outcome{kExitCompleted, fmt::format("mission completed in {:.1f} s", mission_.mission_time_s())};
      }
      if (grid_tick % kTicksPerStatusLine == 0) status_.show(started_ ? status_text(t, m, out) : "waiting for sensor data");
      ++ticks_;

      // Next deadline on the absolute grid; after an overrun, skip to the next future tick.
      add_ns(deadline, kControlPeriod_ns);
      ++grid_tick;
      const timespec now = monotonic_now();
      while (before(deadline, now)) {
        add_ns(deadline, kControlPeriod_ns);
        ++grid_tick;
        ++missed_ticks_;
      }
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR && g_stop_signal == 0) {
      }
      max_lateness_s_ = std::max(max_lateness_s_, seconds_between(deadline, monotonic_now()));
    }
  }

  std::string status_text(double t, const Measurements& m, const ControlOutput& out) const {
    return fmt::format("[{:6.1f} s] {:<9} depth {:5.2f}/{:4.2f} m  hdg {:5.1f}/{:5.1f}°  pitch {:5.1f}°  roll {:5.1f}°  "
                       "rpm {:4.0f}  rx {}  e2e err {}",
                       t, to_string(out.phase), m.depth_m, out.depth_ref_m, heading_deg_0_360(m.heading_rad),
                       heading_deg_0_360(out.heading_ref_rad), rad_to_deg(m.pitch_rad), rad_to_deg(m.roll_rad),
                       out.thruster_enabled ? out.rpm : 0.0, receiver_.frames_total(), receiver_.totals().errors());
  }

  const Options& options_;
  Bus& bus_;
  CanLink& link_;
  Receiver receiver_;
  Commander commander_;
  MissionController mission_;
  StatusLine status_;
  CsvLog& log_;
  timespec start_;
  std::optional<double> boot_time_s_;
  double control_start_s_ = 0.0;
  bool started_ = false;
  std::uint64_t ticks_ = 0;
  std::uint64_t missed_ticks_ = 0;
  double max_lateness_s_ = 0.0;
  std::map<std::string, bool> device_was_operational_;
  std::optional<MissionPhase> phase_at_stop_;  // the phase the run ended in, before the safe stop
};

void install_signal_handlers() {
  struct sigaction action{};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: the sleep returns and the loop sees the signal
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const int code = parse_options(argc, argv, options); code >= 0) return code;
  const auto error = [](const std::string& text, int code) {
    std::fprintf(stderr, "lauv-onboard-demo: %s\n", text.c_str());
    return code;
  };
  if (options.plan.depth_m <= options.plan.surfaced_depth_m)
    return error(fmt::format("--depth must be deeper than {} m", options.plan.surfaced_depth_m), kExitBadArguments);
  if (options.dbc_path.empty()) {
    try {
      options.dbc_path = lauv::bridge::require_data_file("can-defs/lauv.dbc");
    } catch (const lauv::bridge::DataFileError& e) {
      return error(e.what(), kExitBadArguments);
    }
  }

  std::optional<lauv::can::Database> db;
  std::optional<Bus> bus;
  try {
    db = lauv::can::Database::load_file(options.dbc_path);
    bus.emplace(*db, options.require_lbl);
  } catch (const lauv::can::DbcError& e) {
    return error(fmt::format("bad DBC: {}", e.what()), kExitBadArguments);
  } catch (const std::out_of_range& e) {
    return error(fmt::format("the DBC lacks what the on-board software needs: {}", e.what()), kExitBadArguments);
  }

  // Both files are opened before anything happens on the bus: a typo in a path is a bad argument.
  std::FILE* summary_file = nullptr;
  std::optional<CsvLog> log;
  try {
    if (!options.summary_path.empty()) summary_file = open_for_writing(options.summary_path, "summary");
    log.emplace(options.log_path);
  } catch (const std::exception& e) {
    return error(e.what(), kExitBadArguments);
  }
  const auto write_summary = [&](const nlohmann::ordered_json& j) {
    if (summary_file == nullptr) return;
    const std::string text = j.dump(2) + "\n";
    std::fwrite(text.data(), 1, text.size(), summary_file);
    if (std::fclose(summary_file) != 0) error(fmt::format("cannot write the summary '{}'", options.summary_path), 0);
    summary_file = nullptr;
  };

  install_signal_handlers();
  std::optional<CanLink> link;
  try {
    link.emplace(options.can_interface);
  } catch (const std::exception& e) {
    write_summary({{"program", "lauv-onboard-demo"}, {"can_interface", options.can_interface},
                   {"mission_completed", false}, {"exit_code", kExitRuntimeError}, {"outcome", e.what()}});
    return error(e.what(), kExitRuntimeError);
  }

  std::optional<Run> run;
  Outcome outcome;
  try {
    run.emplace(options, *db, *bus, *link, *log);
    outcome = run->execute();
  } catch (const std::exception& e) {
    outcome = {kExitRuntimeError, e.what()};
    if (run) run->status().message(e.what());
    else error(e.what(), 0);
  }
  if (run) {
    bool stopped = false;
    try {
      stopped = run->stop_vehicle();
    } catch (const std::exception& e) {
      run->status().message(fmt::format("could not send the stop commands: {}", e.what()));
      if (outcome.exit_code == kExitCompleted) outcome = {kExitRuntimeError, e.what()};
    }
    if (outcome.exit_code > 128) run->status().message(outcome.reason + (stopped ? "; thruster stopped, fins centred" : ""));
    run->status().end();
    if (run->log_failed()) run->status().message(fmt::format("writing the log '{}' failed", options.log_path));
    write_summary(run->summary(outcome));
  } else {
    write_summary({{"program", "lauv-onboard-demo"}, {"mission_completed", false}, {"exit_code", outcome.exit_code},
                   {"outcome", outcome.reason}});
  }
  return outcome.exit_code;
}
