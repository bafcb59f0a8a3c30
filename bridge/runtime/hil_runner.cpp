#include "hil_runner.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "config/config_error.h"
#include "faults/scenario_loader.h"
#include "logging/log_text.h"
#include "logging/run_folder.h"
#include "runtime/exit_status.h"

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

HilRunner::~HilRunner() = default;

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

void HilRunner::deadlines_changed() {
  if (running_ && clock_.realtime() && !stopping_ && !paused_) timer_.arm(earliest_deadline_s());
}

double HilRunner::earliest_deadline_s() const {
  double t = next_step_end_s();
  for (const auto& v : vehicles_) t = std::min(t, v->earliest_deadline_s());
  return t;
}

void HilRunner::event_all(double t_s, const std::string& kind, const std::string& detail) {
  for (auto& v : vehicles_) v->logs().event(t_s, "bridge", kind, detail);
}

// One physics step, [t_k, t_k+1), computed when its end is due: each vehicle's faults and
// commands (from their arrival times), one ODE step for the world, then each vehicle's twins
// sample the new truth and queue what they send until the next step.
void HilRunner::step() {
  const double t_start = now_s();
  const double t_end = next_step_end_s();
  clock_.resync();
  for (auto& v : vehicles_) {
    try {
      v->begin_step(t_start, t_end);
    } catch (const sim::DivergedError& e) {
      // A diverged state stops the run (kExitDiverged), logs and summary written, before ODE.
      const std::string what = is_world() ? fmt::format("vehicle {}: {}", v->name(), e.what()) : e.what();
      fmt::print(stderr, "lauv-hil: {}\n", what);
      event_all(t_start, "diverged", what);
      exit_code_ = kExitDiverged;
      stop("diverged");
      return;
    }
  }
  const std::vector<sim::WorldContact>& contacts = world_.finish_step();
  solver_messages_.take(t_end, [this](double t, const std::string& kind, const std::string& detail) { event_all(t, kind, detail); });
  ++steps_done_;
  for (auto& v : vehicles_) v->end_step(step_s());
  after_physics(contacts, t_end);
  if (options_.duration_s > 0.0 && t_end >= options_.duration_s - 1e-9) stop("duration reached");
}

// The world's part after a step: an event for each contact that started, the pings between
// vehicles, and world.csv.
void HilRunner::after_physics(const std::vector<sim::WorldContact>& contacts, double t_s) {
  for (const auto& c : contacts_.started(contacts)) {
    VehicleRunner& a = *vehicles_.at(static_cast<std::size_t>(c.body_a));
    const bool seabed = c.body_b == sim::WorldContact::kSeabed;
    const std::string other = seabed ? "the seabed" : vehicles_.at(static_cast<std::size_t>(c.body_b))->name();
    const std::string where = fmt::format("at [{:.2f}, {:.2f}, {:.2f}] m, penetration {:.4f} m", c.position_ned_m.x(),
                                          c.position_ned_m.y(), c.position_ned_m.z(), c.penetration_m);
    a.logs().event(t_s, "bridge", "contact", fmt::format("with {} {}", other, where));
    if (!seabed)
      vehicles_.at(static_cast<std::size_t>(c.body_b))->logs().event(t_s, "bridge", "contact", fmt::format("with {} {}", a.name(), where));
    if (world_logs_) world_logs_->contact(ContactRecord{t_s, a.name(), seabed ? std::string("seabed") : other, c.position_ned_m, c.penetration_m});
  }
  if (!is_world()) return;
  acoustics_.exchange(vehicles_);
  for (const auto& v : vehicles_) world_logs_->vehicle_row(t_s, v->name(), v->simulation().state());
}

void HilRunner::run_due(double t_s) {
  for (auto& v : vehicles_) v->run_due(t_s);
}

// The timer fired (real time: the earliest deadline's wall instant came; fast mode: at once,
// the clock moved to the next step's end). Every step whose end has come runs (a catch-up
// after a late wake, bounded), then everything else due by the horizon, then the timer again.
void HilRunner::wake() {
  if (stopping_ || paused_) return;
  const bool paced = clock_.realtime();
  if (paced)
    for (auto& v : vehicles_) v->step_timing().begin_wake();
  const std::int64_t wake_start_ns = Clock::monotonic_now_ns();
  int steps_this_wake = 0;
  while (!stopping_ && !paused_ && steps_this_wake < kMaxStepsPerWake &&
         Clock::monotonic_now_ns() - wake_start_ns < static_cast<std::int64_t>(kMaxWakeWork_s * 1e9)) {
    if (!clock_.reached(next_step_end_s())) break;
    ++steps_this_wake;
    const std::int64_t deadline_ns = clock_.deadline_ns(next_step_end_s());
    const std::int64_t start_ns = Clock::monotonic_now_ns();
    if (paced) {
      max_lateness_s_ = std::max(max_lateness_s_, static_cast<double>(start_ns - deadline_ns) * 1e-9);
      note_lateness(static_cast<double>(start_ns - deadline_ns) * 1e-9);
    }
    // (No io_.poll() here: Asio forbids polling from inside run(); input arriving during a
    // catch-up is taken by its handler right after, at its arrival time.)
    step();
    const std::int64_t end_ns = Clock::monotonic_now_ns();
    for (auto& v : vehicles_) {
      if (paced) {
        v->step_timing().record_step(deadline_ns, start_ns, end_ns);
      } else {
        v->step_timing().record_unpaced_step(end_ns - start_ns);
      }
    }
  }
  if (paced)
    for (auto& v : vehicles_) v->step_timing().end_wake();
  // Real time: what is due now. Fast mode: nothing can arrive before the next step (input
  // from outside is taken between wakes), so everything due by then leaves now, stamped
  // with its own virtual time.
  run_due(paced ? clock_.now_s() : now_s() + step_s());
  if (paced || steps_done_ % 100 == 0) housekeeping();
  arm_next_wake();
}

// The pacer: real time sleeps to the earliest deadline; fast mode does not sleep, the clock
// jumps to the next step's end (after the handlers that are ready: control, links, signals).
void HilRunner::arm_next_wake() {
  if (stopping_ || paused_) return;
  if (clock_.realtime()) {
    timer_.arm(earliest_deadline_s());
    return;
  }
  if (fast_wake_posted_) return;
  fast_wake_posted_ = true;
  boost::asio::post(io_, [this] {
    fast_wake_posted_ = false;
    clock_.advance_to(next_step_end_s());
    wake();
  });
}

void HilRunner::flush_logs(bool run_over) {
  for (auto& v : vehicles_) v->flush_logs(run_over);
  if (world_logs_) world_logs_->flush();
}

void HilRunner::housekeeping() {
  flush_logs();
  report_log_write_failures();
  if (Clock::monotonic_now_ns() >= next_status_ns_) {
    print_status(false);
    next_status_ns_ = Clock::monotonic_now_ns() + static_cast<std::int64_t>(options_.status_period_s * 1e9);
  }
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
  if (!options_.quiet) fmt::print(stderr, "{}lauv-hil: warning: {}\n", ::isatty(STDERR_FILENO) != 0 ? "\r\033[K" : "", what);
  event_all(now_s(), kind, what);
}

void HilRunner::note_lateness(double late_s) {
  if (const auto warning = behind_.note(late_s, Clock::monotonic_now_ns())) warn_all("behind_real_time", *warning);
}

void HilRunner::stop(const std::string& why) {
  if (stopping_) return;
  stopping_ = true;
  event_all(now_s(), "stop", why);
  timer_.cancel();
  signals_.cancel();
  io_.stop();
}

WorldRunInfo HilRunner::run_info() const {
  return WorldRunInfo{options_.realtime, clock_.speedup(),          paused_,          steps_done_,
                      max_lateness_s_,   clock_step_watch_.steps(), behind_.warnings(), rt_outcome_};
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

}  // namespace lauv::bridge
