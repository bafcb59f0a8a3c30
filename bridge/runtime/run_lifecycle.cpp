// The run's life around the scheduler: the world built from its config, the scenarios'
// faults routed to their vehicles, the links opened, the loop run, and what is left after it.
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include <fmt/format.h>

#include "config/config_error.h"
#include "faults/scenario_loader.h"
#include "logging/run_folder.h"
#include "runtime/exit_status.h"
#include "runtime/hil_runner.h"
#include "runtime/terminal_line.h"

namespace lauv::bridge {

namespace {
WorldConfig world_of_one(BridgeConfig config) {
  WorldConfig w;
  w.vehicles.push_back(WorldVehicle{"", std::move(config)});
  return w;
}
}  // namespace

HilRunner::HilRunner(BridgeConfig config, RunOptions options) : HilRunner(world_of_one(std::move(config)), std::move(options)) {}

HilRunner::HilRunner(WorldConfig world, RunOptions options)
    : world_config_(std::move(world)),
      options_(std::move(options)),
      clock_(options_.realtime, options_.speedup),
      timer_(io_, clock_, [this] { wake(); }),
      signals_(io_, SIGINT, SIGTERM, SIGHUP),  // each a clean stop: logs flushed, summary written, exit 0
      clock_step_watch_(io_),
      world_(world_config_.vehicles.at(0).config.simulation.environment, world_config_.vehicles.at(0).config.simulation.step_s) {
  check_command_table();
  folder_ = create_run_folder(options_.log_dir, options_.overwrite);
  run_marker_ = std::make_unique<PidMarker>(folder_ + "/" + kRunMarkerName, folder_);
  // A world of one keeps today's layout; a world gives each vehicle its own folder.
  if (is_world())
    for (const auto& v : world_config_.vehicles) create_vehicle_folder(folder_ + "/" + v.name);
  check_output_paths();
  for (auto& v : world_config_.vehicles) {
    const auto& sim = v.config.simulation;
    const std::size_t index = static_cast<std::size_t>(world_.add_vehicle(sim.vehicle, sim.environment, sim.initial));
    const std::string folder = is_world() ? folder_ + "/" + v.name : folder_;
    vehicles_.push_back(std::make_unique<VehicleRunner>(v.name, v.config, io_, clock_, world_, index, folder, pcap_path_of(v.name),
                                                        [this] { deadlines_changed(); }));
  }
  if (is_world()) {
    world_logs_ = std::make_unique<WorldLogs>(folder_);
    acoustics_ = AcousticExchange(world_logs_.get());
  }
  if (options_.replay) {
    if (is_world()) throw std::logic_error("replay runs in a world of one (--config)");
    vehicles_.front()->set_replay(options_.replay);
  }
  add_scenarios();
}

// The live view's taps point into web_feeds_: gone before the vehicles' logs.
HilRunner::~HilRunner() { close_web(); }

// --scenario files: in a world of one every fault is the vehicle's; in a world each names
// its vehicle (target.vehicle), or the error names the file and line.
void HilRunner::add_scenarios() {
  for (const auto& file : options_.scenario_files) {
    const Scenario scenario = load_scenario_file(file, vehicles_.front()->dbc());
    for (const auto& fault : scenario.faults) {
      const int line = fault.origin.line;
      VehicleRunner* target = nullptr;
      for (auto& v : vehicles_)
        if (v->name() == fault.vehicle) target = v.get();
      if (target == nullptr && !is_world() && fault.vehicle.empty()) target = vehicles_.front().get();
      if (target == nullptr) {
        std::string names;
        for (const auto& v : vehicles_) names += (names.empty() ? "" : ", ") + (v->name().empty() ? "(unnamed)" : v->name());
        throw ConfigError(file, line, "target.vehicle",
                          fault.vehicle.empty() ? fmt::format("in a world of {} vehicles a fault names its vehicle: one of {}", vehicles_.size(), names)
                                                : fmt::format("no vehicle '{}' in this run (vehicles: {})", fault.vehicle, names));
      }
      target->add_fault(fault, file);
    }
  }
}

int HilRunner::run() {
  if (const auto error = claim_tty_folders()) {
    fmt::print(stderr, "lauv-hil: {}\n", *error);
    return kExitCannotOpenLink;
  }
  for (auto& v : vehicles_) {
    if (const auto error = v->open()) {
      fmt::print(stderr, "lauv-hil: {}\n", *error);
      return kExitCannotOpenLink;
    }
  }
  if (is_world() && !options_.quiet)
    fmt::print(stderr, "lauv-hil: world {} ({} vehicles), logs in {}\n", world_config_.file, vehicles_.size(), folder_);
  for (auto& v : vehicles_) v->start(options_.quiet, options_.realtime);
  open_control();
  open_web();
  signals_.async_wait([this](const boost::system::error_code& ec, int signal_number) {
    if (!ec) stop(fmt::format("signal {}", signal_number));
  });
  // --rt (SCHED_FIFO, mlockall) and --cpu, each refusal a clear warning.
  if (options_.rt.fifo_and_lock || options_.rt.cpu) {
    rt_outcome_ = apply_realtime(options_.rt);
    for (const auto& a : rt_outcome_.applied) {
      fmt::print(stderr, "lauv-hil: real-time: {}\n", a);
      event_all(0.0, "realtime", a);
    }
    for (const auto& w : rt_outcome_.warnings) {
      fmt::print(stderr, "lauv-hil: warning: {}\n", w);
      event_all(0.0, "realtime_warning", w);
    }
  }
  if (is_world()) acoustics_.exchange(vehicles_);  // the peers of the first step
  clock_.start();
  if (options_.realtime) {
    if (const auto error = clock_step_watch_.start([this] { on_clock_step(); }))
      fmt::print(stderr, "lauv-hil: warning: {} (a step of the system clock is then seen only at the next physics step)\n", *error);
  }
  running_ = true;
  // From here a run that ends without its summary (a crash, a full disk) leaves run.lock: the
  // next run in this folder sees a crashed run and keeps its logs unless --overwrite.
  if (run_marker_) run_marker_->keep_on_exit(true);
  // The twins' first frames (heartbeats at power-on) before the first step.
  for (auto& v : vehicles_) v->power_on(step_s());
  run_due(0.0);
  arm_next_wake();
  io_.run();
  running_ = false;
  close_web();
  clock_step_watch_.stop();
  flush_logs(true);
  for (auto& v : vehicles_) v->write_timing(run_info());
  for (auto& v : vehicles_) v->logs().sync();  // the events above; everything handed to the log writer is written
  if (world_logs_) world_logs_->sync();
  report_log_write_failures();
  write_summaries();
  {
    std::error_code ec;
    if (run_marker_ && std::filesystem::exists(folder_ + "/summary.json", ec)) run_marker_->keep_on_exit(false);
  }
  print_status(true);
  if (behind_.warnings() > 0)
    fmt::print(stderr, "lauv-hil: warning: the loop fell {} s or more behind real time {} time(s), at most {:.3f} s (behind_real_time events)\n",
               BehindRealTime::kWarning_s, behind_.warnings(), max_lateness_s_);
  for (auto& v : vehicles_) v->close();
  if (control_) control_->close();
  if (!log_write_failures().empty() && exit_code_ == kExitOk) return kExitRuntimeError;  // the logs are not whole
  return exit_code_;
}

void HilRunner::on_clock_step() {
  const double jump_s = clock_.resync();
  const std::string what = fmt::format(
      "CLOCK_REALTIME was set ({:+.3f} s): the wall stamps in the logs follow it from here, the loop and the virtual "
      "times do not",
      jump_s);
  warn_all("clock_step", what);
}

// A warning on stderr (over the status line; not with --quiet) and the same as an event.
void HilRunner::warn_all(const std::string& kind, const std::string& what) {
  if (!options_.quiet) fmt::print(stderr, "{}lauv-hil: warning: {}\n", clear_status_prefix(stderr_style()), what);
  event_all(now_s(), kind, what);
}

}  // namespace lauv::bridge
