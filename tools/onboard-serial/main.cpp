// lauv-onboard-serial: a stand-in for the LAUV's on-board software on the vehicle's serial
// lines. It knows only the devices' wire protocols, so it drives `lauv-hil run --set
// devices_on=serial` (whose ptys behave byte for byte like the real devices) or the real
// devices unchanged.
//
//   lauv-onboard-serial [--tty-dir DIR] [--broom PATH] [--scrtv4 PATH] [--keller PATH]
//                       [--ahrs PATH] [--umodem-port PATH] [--umodem]
//                       [--depth 3] [--speed 1.2] [--heading 60] [--duration 70]
//                       [--declination-deg D] [--servo-directions -1,1,-1,1]
//                       [--log run.jsonl] [--quiet]
//
// What it does: opens the BROOM, SCRTv4, Keller and 3DM-GX3 lines (and the Micro-Modem with
// --umodem) and runs each device's start-up as DUNE's driver does; then, at 20 Hz on
// CLOCK_MONOTONIC deadlines, takes depth from the Keller's P1 and attitude and rates from the
// 3DM-GX3, runs the depth/pitch/heading/roll autopilot and fin allocation of the CAN demo's
// controller (tools/onboard-demo/controller.h), commands the fins with SCRTv4 SERVO_SET and the
// propeller with BROOM ACTUATE (10 Hz). Mission: dive to --depth at --speed on --heading and
// hold for --duration seconds in all, then stop the thruster and centre the fins. With
// --umodem it also configures the Micro-Modem and pings the LBL transponders every 3 s,
// logging every range.
//
// Exit status: 0 mission completed; 1 runtime error; 2 bad arguments; 3 a device missing or
// never answering its start-up; 4 data lost during the mission (> --data-timeout without
// depth or attitude, or a silent actuator); 128+N on signal N after stopping the thruster.
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "broom_client.h"
#include "controller.h"
#include "gx3_client.h"
#include "keller_client.h"
#include "lauv_version.h"
#include "run_log.h"
#include "scrtv4_client.h"
#include "serial_port.h"
#include "umodem_client.h"

namespace {

using namespace lauv::onboard;
using namespace lauv::onboard_serial;

constexpr int kExitCompleted = 0;
constexpr int kExitRuntimeError = 1;
constexpr int kExitBadArguments = 2;
constexpr int kExitDeviceNotAnswering = 3;
constexpr int kExitDataLost = 4;

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

// lauv-hil's default serial.tty_dir (bridge/config/runtime_dir.cpp, same rule; this program
// shares no code with the bridge): $XDG_RUNTIME_DIR/lauv-hil/tty when that folder is this
// user's and private, else /tmp/lauv-hil-<uid>/tty.
std::string default_tty_dir() {
  const char* xdg = std::getenv("XDG_RUNTIME_DIR");
  struct stat st {};
  if (xdg != nullptr && xdg[0] == '/' && ::stat(xdg, &st) == 0 && S_ISDIR(st.st_mode) && st.st_uid == ::geteuid() &&
      (st.st_mode & 077) == 0)
    return fmt::format("{}/lauv-hil/tty", xdg);
  return fmt::format("/tmp/lauv-hil-{}/tty", ::geteuid());
}

struct Options {
  std::string tty_dir = default_tty_dir();
  std::string broom_path, scrtv4_path, keller_path, ahrs_path, umodem_path;
  bool umodem = false;
  double depth_m = 3.0;
  double speed_m_s = 1.2;
  double heading_deg = 60.0;
  double duration_s = 70.0;
  double control_rate_hz = 20.0;
  double declination_deg = 0.0;
  std::vector<int> servo_directions{-1, 1, -1, 1};
  double open_timeout_s = 10.0;
  double startup_timeout_s = 15.0;
  double data_timeout_s = 2.0;
  double actuator_timeout_s = 5.0;
  bool keller_zero = true;
  bool keller_echo = true;
  double metrics_window_s = 20.0;
  std::string log_path;
  bool quiet = false;
};

std::string device_path(const Options& o, const std::string& override_path, const char* name) {
  return override_path.empty() ? o.tty_dir + "/" + name : override_path;
}

struct DataLost : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OnboardSoftware {
 public:
  explicit OnboardSoftware(const Options& o)
      : options_(o),
        log_(o.log_path),
        broom_port_("broom", device_path(o, o.broom_path, "broom"), 115200),
        scrtv4_port_("scrtv4", device_path(o, o.scrtv4_path, "scrtv4"), 115200),
        keller_port_("keller", device_path(o, o.keller_path, "keller"), 9600),
        ahrs_port_("ahrs", device_path(o, o.ahrs_path, "ahrs"), 115200),
        umodem_port_("umodem", device_path(o, o.umodem_path, "umodem"), 19200),
        broom_(broom_port_, BroomSettings{}, log_),
        scrtv4_(scrtv4_port_, scrtv4_settings(o), log_),
        keller_(keller_port_, KellerSettings{.local_echo = o.keller_echo, .zero_at_start = o.keller_zero}, log_),
        gx3_(ahrs_port_, Gx3Settings{}, log_),
        mission_(mission_plan(o), ControlGains{}) {
    log_.set_echo(!o.quiet);
  }

  void start_up() {
    const double t0_s = monotonic_now_s();
    for (SerialPort* port : {&keller_port_, &ahrs_port_, &scrtv4_port_, &broom_port_})
      port->open(std::max(0.0, options_.open_timeout_s - (monotonic_now_s() - t0_s)));
    keller_.start_up(options_.startup_timeout_s);
    gx3_.start_up(options_.startup_timeout_s);
    scrtv4_.start_up(options_.startup_timeout_s);
    broom_.start_up(options_.startup_timeout_s);
    if (options_.umodem) {
      umodem_port_.open(options_.open_timeout_s);
      umodem_.emplace(umodem_port_, UmodemSettings{}, log_);
    }
    // Fly only with fresh depth and attitude, as DUNE's navigation waits for them.
    const double deadline_s = monotonic_now_s() + options_.startup_timeout_s;
    while (!keller_.last_sample() || !gx3_.last_sample()) {
      if (monotonic_now_s() >= deadline_s)
        throw DeviceError(keller_.last_sample() ? "ahrs" : "keller", "no sample after start-up");
      service_all(0.005);
    }
    log_.write("startup", {{"device", "all"}, {"step", "devices ready, mission starts"}});
  }

  int fly() {
    const double period_s = 1.0 / options_.control_rate_hz;
    const double start_s = monotonic_now_s();
    double next_control_s = start_s;
    double next_status_s = start_s;
    if (umodem_) umodem_->set_pinging(true);
    log_.write("mission", {{"event", "start"},
                           {"depth_m", options_.depth_m},
                           {"speed_m_s", options_.speed_m_s},
                           {"heading_deg", options_.heading_deg},
                           {"duration_s", options_.duration_s}});
    while (!g_stop_signal) {
      service_all(std::max(0.0, std::min(0.002, next_control_s - monotonic_now_s())));
      const double now_s = monotonic_now_s();
      if (now_s < next_control_s) continue;
      next_control_s += period_s;
      if (next_control_s < now_s) next_control_s = now_s + period_s;  // late: never a burst
      if (now_s - start_s >= options_.duration_s) break;
      control_step(now_s);
      if (!options_.quiet && now_s >= next_status_s) {
        next_status_s += 1.0;
        print_status(now_s - start_s);
      }
    }
    // Logged before the thruster stops: the record's t_wall ends the steady-state window.
    log_.write("mission", {{"event", g_stop_signal ? "interrupted" : "completed"},
                           {"mission_time_s", monotonic_now_s() - start_s}});
    mission_.stop();
    stop_actuators();
    return g_stop_signal ? 128 + g_stop_signal : kExitCompleted;
  }

  void stop_actuators() {
    broom_.set_rpm(0.0);
    scrtv4_.command({0.0, 0.0, 0.0, 0.0});
    const double until_s = monotonic_now_s() + 0.35;  // a few ACTUATE 0 exchanges
    while (monotonic_now_s() < until_s) service_all(0.005);
  }

  nlohmann::ordered_json summary(const std::string& outcome) const {
    nlohmann::ordered_json s{{"outcome", outcome}, {"control_steps", control_steps_}};
    const auto& legs = mission_.leg_metrics();
    if (!legs.empty() && legs[0].samples > 0) {
      s["measured_steady_state"] = {{"window_s", options_.metrics_window_s},
                                    {"samples", legs[0].samples},
                                    {"depth_error_mean_m", legs[0].depth_error_mean_m()},
                                    {"depth_error_max_m", legs[0].depth_error_max_m},
                                    {"heading_error_mean_deg", legs[0].heading_error_mean_deg()},
                                    {"heading_error_max_deg", legs[0].heading_error_max_deg}};
    }
    s["broom"] = broom_.counters();
    s["scrtv4"] = scrtv4_.counters();
    s["keller"] = keller_.counters();
    s["ahrs"] = gx3_.counters();
    if (umodem_) s["umodem"] = umodem_->counters();
    return s;
  }

  RunLog& log() { return log_; }

 private:
  static Scrtv4Settings scrtv4_settings(const Options& o) {
    Scrtv4Settings s;
    for (std::size_t i = 0; i < kServoCount; ++i) s.servo_directions[i] = o.servo_directions[i];
    return s;
  }

  static MissionPlan mission_plan(const Options& o) {
    MissionPlan plan;
    plan.depth_m = o.depth_m;
    plan.speed_m_s = o.speed_m_s;
    plan.first_heading_deg = o.heading_deg;
    plan.second_heading_deg = o.heading_deg;
    plan.leg_duration_s = o.duration_s;  // one leg: dive and hold until the end
    plan.metrics_window_s = o.metrics_window_s;
    return plan;
  }

  void service_all(double wait_s) {
    std::vector<pollfd> fds;
    for (const SerialPort* port : {&keller_port_, &ahrs_port_, &scrtv4_port_, &broom_port_, &umodem_port_})
      if (port->is_open()) fds.push_back({port->fd(), POLLIN, 0});
    ::poll(fds.data(), fds.size(), static_cast<int>(std::lround(wait_s * 1000.0)));
    const double now_s = monotonic_now_s();
    keller_.service(now_s);
    gx3_.service(now_s);
    scrtv4_.service(now_s);
    broom_.service(now_s);
    if (umodem_) umodem_->service(now_s);
  }

  void control_step(double now_s) {
    const auto& depth = keller_.last_sample();
    const auto& attitude = gx3_.last_sample();
    if (now_s - depth->t_s > options_.data_timeout_s)
      throw DataLost(fmt::format("keller: no depth for {:.1f} s", now_s - depth->t_s));
    if (now_s - attitude->t_s > options_.data_timeout_s)
      throw DataLost(fmt::format("ahrs: no attitude for {:.1f} s", now_s - attitude->t_s));
    if (now_s - broom_.last_valid_reply_s() > options_.actuator_timeout_s)
      throw DataLost(fmt::format("broom: no valid reply for {:.1f} s", now_s - broom_.last_valid_reply_s()));
    if (now_s - scrtv4_.last_state_s() > options_.actuator_timeout_s)
      throw DataLost(fmt::format("scrtv4: no STATE frame for {:.1f} s", now_s - scrtv4_.last_state_s()));

    Measurements m;
    m.time_s = now_s;
    m.depth_m = depth->depth_m;
    m.roll_rad = attitude->roll_rad;
    m.pitch_rad = attitude->pitch_rad;
    // The AHRS heading is magnetic; the mission's heading is true.
    m.heading_rad = wrap_angle_rad(attitude->yaw_rad + deg_to_rad(options_.declination_deg));
    m.roll_rate_rad_s = attitude->angular_rate_rad_s[0];
    m.pitch_rate_rad_s = attitude->angular_rate_rad_s[1];
    m.yaw_rate_rad_s = attitude->angular_rate_rad_s[2];
    last_ = mission_.update(m);
    scrtv4_.command(last_.fin_angles_rad);
    broom_.set_rpm(last_.thruster_enabled ? last_.rpm : 0.0);
    ++control_steps_;

    nlohmann::ordered_json line{{"t_s", mission_.mission_time_s()},
                                {"depth_m", m.depth_m},
                                {"roll_deg", rad_to_deg(m.roll_rad)},
                                {"pitch_deg", rad_to_deg(m.pitch_rad)},
                                {"heading_deg", heading_deg_0_360(m.heading_rad)},
                                {"p_rad_s", m.roll_rate_rad_s},
                                {"q_rad_s", m.pitch_rate_rad_s},
                                {"r_rad_s", m.yaw_rate_rad_s},
                                {"depth_ref_m", last_.depth_ref_m},
                                {"pitch_ref_deg", rad_to_deg(last_.pitch_ref_rad)},
                                {"heading_ref_deg", heading_deg_0_360(last_.heading_ref_rad)},
                                {"rpm_cmd", last_.rpm},
                                {"fin_cmd_rad", last_.fin_angles_rad}};
    if (broom_.last_actuate()) line["rpm_measured"] = broom_.last_actuate()->rpm;
    if (scrtv4_.last_state()) line["fin_measured_rad"] = scrtv4_.last_state()->angle_rad;
    if (depth->temperature_degC) line["water_temperature_degC"] = *depth->temperature_degC;
    log_.write("control", std::move(line));
  }

  void print_status(double mission_time_s) const {
    const auto& a = gx3_.last_sample();
    std::printf("t %5.1f s  depth %5.2f m  heading %6.1f deg  pitch %5.1f deg  roll %5.1f deg  rpm %4.0f/%d%s\n",
                mission_time_s, static_cast<double>(keller_.last_sample()->depth_m),
                heading_deg_0_360(a->yaw_rad + deg_to_rad(options_.declination_deg)), rad_to_deg(a->pitch_rad),
                rad_to_deg(a->roll_rad), last_.rpm, broom_.last_actuate() ? broom_.last_actuate()->rpm : 0,
                umodem_ ? fmt::format("  lbl ranges {}", umodem_->ranges().size()).c_str() : "");
    std::fflush(stdout);
  }

  Options options_;
  RunLog log_;
  SerialPort broom_port_, scrtv4_port_, keller_port_, ahrs_port_, umodem_port_;
  BroomClient broom_;
  Scrtv4Client scrtv4_;
  KellerClient keller_;
  Gx3Client gx3_;
  std::optional<UmodemClient> umodem_;
  MissionController mission_;
  ControlOutput last_;
  std::uint64_t control_steps_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"lauv-onboard-serial: the LAUV's on-board software on its serial lines (BROOM, SCRTv4, Keller, "
               "3DM-GX3, Micro-Modem): dive, hold depth and heading"};
  app.set_version_flag("--version", lauv::version_line("lauv-onboard-serial"));
  app.add_option("--tty-dir", o.tty_dir, "folder of the device nodes (lauv-hil's serial.tty_dir)")->capture_default_str();
  app.add_option("--broom", o.broom_path, "BROOM motor controller line (default TTY_DIR/broom)");
  app.add_option("--scrtv4", o.scrtv4_path, "SCRTv4 servo controller line (default TTY_DIR/scrtv4)");
  app.add_option("--keller", o.keller_path, "Keller depth sensor line (default TTY_DIR/keller)");
  app.add_option("--ahrs", o.ahrs_path, "3DM-GX3 AHRS line (default TTY_DIR/ahrs)");
  app.add_option("--umodem-port", o.umodem_path, "Micro-Modem line (default TTY_DIR/umodem)");
  app.add_flag("--umodem", o.umodem, "configure the Micro-Modem and ping the LBL transponders every 3 s");
  app.add_option("--depth", o.depth_m, "depth to hold, m")->check(CLI::Range(0.5, 50.0));
  app.add_option("--speed", o.speed_m_s, "speed through the on-board rpm map, m/s")->check(CLI::Range(0.5, 2.0));
  app.add_option("--heading", o.heading_deg, "true heading to hold, deg")->check(CLI::Range(-360.0, 360.0));
  app.add_option("--duration", o.duration_s, "mission length (dive + hold), s")->check(CLI::Range(1.0, 36000.0));
  app.add_option("--rate", o.control_rate_hz, "control rate, Hz")->check(CLI::Range(5.0, 50.0));
  app.add_option("--declination-deg", o.declination_deg, "magnetic declination added to the AHRS heading, deg");
  app.add_option("--servo-directions", o.servo_directions, "DUNE `Servo Directions` of servos 0..3")
      ->delimiter(',')
      ->expected(4);
  app.add_option("--open-timeout", o.open_timeout_s, "wait this long for the device nodes to appear, s");
  app.add_option("--startup-timeout", o.startup_timeout_s, "a device's start-up must complete within this, s");
  app.add_option("--data-timeout", o.data_timeout_s, "abort when depth or attitude is older than this, s");
  app.add_flag("!--no-keller-zero", o.keller_zero, "do not zero the Keller (F95) at the surface at start-up");
  app.add_flag("!--no-keller-echo", o.keller_echo, "the Keller line has no local echo");
  app.add_option("--metrics-window", o.metrics_window_s, "steady-state window at the end of the mission, s");
  app.add_option("--log", o.log_path, "JSON-lines log of what was measured and commanded");
  app.add_flag("--quiet", o.quiet, "no status lines");
  try {
    app.parse(argc, argv);
    for (const int d : o.servo_directions)
      if (d != 1 && d != -1) throw CLI::ValidationError("--servo-directions", "each direction is 1 or -1");
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadArguments;
  }

  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::optional<OnboardSoftware> onboard;
  try {
    onboard.emplace(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lauv-onboard-serial: %s\n", e.what());
    return kExitBadArguments;
  }
  const auto finish = [&](const std::string& outcome, int code) {
    const nlohmann::ordered_json s = onboard->summary(outcome);
    onboard->log().write("summary", s);
    if (!o.quiet) std::printf("%s\n", s.dump(2).c_str());
    return code;
  };
  try {
    onboard->start_up();
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "lauv-onboard-serial: %s\n", e.what());
    onboard->log().write("error", {{"what", e.what()}});
    return finish("device not answering", kExitDeviceNotAnswering);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lauv-onboard-serial: %s\n", e.what());
    return finish("runtime error", kExitRuntimeError);
  }
  try {
    const int code = onboard->fly();
    return finish(code == kExitCompleted ? "completed" : "interrupted", code);
  } catch (const DataLost& e) {
    std::fprintf(stderr, "lauv-onboard-serial: %s: thruster stopped\n", e.what());
    onboard->log().write("error", {{"what", e.what()}});
    try {
      onboard->stop_actuators();
    } catch (const std::exception&) {
    }
    return finish("data lost", kExitDataLost);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lauv-onboard-serial: %s\n", e.what());
    return finish("runtime error", kExitRuntimeError);
  }
}
