#include "hil_runner.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "angle_units.h"
#include "config/config_error.h"
#include "faults/scenario_loader.h"
#include "logging/log_text.h"
#include "logging/run_folder.h"

namespace lauv::bridge {

namespace {
WorldConfig world_of_one(BridgeConfig config) {
  WorldConfig w;
  w.vehicles.push_back(WorldVehicle{"", std::move(config)});
  return w;
}
using sim::kDegPerRad;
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
    world_csv_ = std::make_unique<LogFile>(folder_ + "/world.csv");
    world_csv_->append_now("t_sim_s,vehicle,x_m,y_m,depth_m,roll_deg,pitch_deg,heading_deg,u_m_s,v_m_s,w_m_s,seabed_contact,vehicle_contact\n");
    world_events_ = std::make_unique<LogFile>(folder_ + "/world-events.jsonl");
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
      // A diverged state stops the run (exit status 4), logs and summary written, before ODE.
      const std::string what = is_world() ? fmt::format("vehicle {}: {}", v->name(), e.what()) : e.what();
      fmt::print(stderr, "lauv-hil: {}\n", what);
      event_all(t_start, "diverged", what);
      exit_code_ = 4;
      stop("diverged");
      return;
    }
  }
  const std::vector<sim::WorldContact>& contacts = world_.finish_step();
  report_solver_messages(t_end);
  ++steps_done_;
  for (auto& v : vehicles_) v->end_step(step_s());
  after_physics(contacts, t_end);
  if (options_.duration_s > 0.0 && t_end >= options_.duration_s - 1e-9) stop("duration reached");
}

void HilRunner::report_solver_messages(double t_s) {
  const sim::SolverMessages m = sim::take_solver_messages();
  if (m.count == 0) return;
  const std::string text = m.texts.empty() ? std::string("a message") : log_text(m.texts.front());
  if (solver_messages_ == 0)
    fmt::print(stderr, "lauv-hil: warning: the physics' contact solver: {} at t = {:.2f} s (hulls piled up or overlapping?); "
                       "events.jsonl has them as physics_solver, summary.json counts them\n",
               text, t_s);
  solver_messages_ += m.count;
  solver_messages_unreported_ += m.count;
  if (t_s < next_solver_event_s_) return;
  event_all(t_s, "physics_solver",
            fmt::format("{} ({} message{} since the last such event, {} in all)", text, solver_messages_unreported_,
                        solver_messages_unreported_ == 1 ? "" : "s", solver_messages_));
  solver_messages_unreported_ = 0;
  next_solver_event_s_ = t_s + 1.0;
}

// The world's part after a step: contacts (an event when a pair starts touching), the
// pings between vehicles, and world.csv.
void HilRunner::after_physics(const std::vector<sim::WorldContact>& contacts, double t_s) {
  std::set<std::pair<int, int>> now_touching;
  for (const auto& c : contacts) {
    const std::pair<int, int> pair{c.body_a, c.body_b};
    now_touching.insert(pair);
    if (touching_.count(pair) != 0) continue;
    ++contacts_started_;
    VehicleRunner& a = *vehicles_.at(static_cast<std::size_t>(c.body_a));
    const bool seabed = c.body_b == sim::WorldContact::kSeabed;
    const std::string other = seabed ? "the seabed" : vehicles_.at(static_cast<std::size_t>(c.body_b))->name();
    const std::string where = fmt::format("at [{:.2f}, {:.2f}, {:.2f}] m, penetration {:.4f} m", c.position_ned_m.x(),
                                          c.position_ned_m.y(), c.position_ned_m.z(), c.penetration_m);
    a.logs().event(t_s, "bridge", "contact", fmt::format("with {} {}", other, where));
    if (!seabed)
      vehicles_.at(static_cast<std::size_t>(c.body_b))->logs().event(t_s, "bridge", "contact", fmt::format("with {} {}", a.name(), where));
    if (world_events_)
      world_events_->append_now(json_text(nlohmann::ordered_json{{"t_sim", t_s}, {"event", "contact"}, {"a", a.name()},
                                                                 {"b", seabed ? std::string("seabed") : other},
                                                                 {"north_m", c.position_ned_m.x()}, {"east_m", c.position_ned_m.y()},
                                                                 {"depth_m", c.position_ned_m.z()}, {"penetration_m", c.penetration_m}}) + "\n");
  }
  touching_ = std::move(now_touching);
  if (!is_world()) return;
  route_acoustics();
  for (const auto& v : vehicles_) {
    const sim::VehicleState& s = v->simulation().state();
    world_csv_->append(fmt::format("{:.3f},{},{:.3f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{},{}\n", t_s, v->name(),
                                   s.position_ned_m.x(), s.position_ned_m.y(), s.position_ned_m.z(), s.euler.phi_rad * kDegPerRad,
                                   s.euler.theta_rad * kDegPerRad, s.euler.psi_rad * kDegPerRad, s.nu(0), s.nu(1), s.nu(2),
                                   s.seabed_contact ? 1 : 0, s.vehicle_contact ? 1 : 0));
  }
}

// Each vehicle's modem hears the others: their addresses and transducers now (for the
// wavefronts of the next step), and the pings that reached a vehicle go to its modem.
void HilRunner::route_acoustics() {
  std::vector<std::optional<shim::AcousticPeer>> identities;
  for (auto& v : vehicles_) identities.push_back(v->acoustic_identity());
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    std::vector<shim::AcousticPeer> peers;
    for (std::size_t j = 0; j < vehicles_.size(); ++j)
      if (j != i && identities[j]) peers.push_back(*identities[j]);
    vehicles_[i]->set_acoustic_peers(std::move(peers));
  }
  for (auto& v : vehicles_) {
    for (auto* modem : v->micromodems()) {
      for (const auto& ping : modem->take_pings_delivered()) {
        ++pings_delivered_;
        for (auto& target : vehicles_) {
          if (target->name() != ping.vehicle) continue;
          for (auto* heard : target->micromodems()) heard->hear_ping(ping.source_address, ping.destination_address, ping.t_arrival_s);
          if (world_events_)
            world_events_->append_now(json_text(nlohmann::ordered_json{{"t_sim", ping.t_arrival_s}, {"event", "modem_ping"},
                                                                       {"from", v->name()}, {"to", ping.vehicle},
                                                                       {"source_address", ping.source_address},
                                                                       {"destination_address", ping.destination_address}}) + "\n");
        }
      }
    }
  }
}

void HilRunner::run_due(double t_s) {
  for (auto& v : vehicles_) v->run_due(t_s);
}

// Real time: the timer fired at the earliest deadline. Every step whose end has passed runs
// (catch-up after a late wake, bounded), then everything else due.
void HilRunner::wake() {
  if (stopping_ || paused_) return;
  for (auto& v : vehicles_) v->step_timing().begin_wake();
  const std::int64_t wake_start_ns = Clock::monotonic_now_ns();
  int steps_this_wake = 0;
  while (!stopping_ && !paused_ && steps_this_wake < kMaxStepsPerWake &&
         Clock::monotonic_now_ns() - wake_start_ns < static_cast<std::int64_t>(kMaxWakeWork_s * 1e9)) {
    const std::int64_t deadline_ns = clock_.deadline_ns(next_step_end_s());
    const std::int64_t start_ns = Clock::monotonic_now_ns();
    if (start_ns < deadline_ns) break;
    ++steps_this_wake;
    max_lateness_s_ = std::max(max_lateness_s_, static_cast<double>(start_ns - deadline_ns) * 1e-9);
    note_lateness(static_cast<double>(start_ns - deadline_ns) * 1e-9);
    // (No io_.poll() here: Asio forbids polling from inside run(); input arriving during a
    // catch-up is taken by its handler right after, at its arrival time.)
    step();
    const std::int64_t end_ns = Clock::monotonic_now_ns();
    for (auto& v : vehicles_) v->step_timing().record_step(deadline_ns, start_ns, end_ns);
  }
  for (auto& v : vehicles_) v->step_timing().end_wake();
  run_due(clock_.now_s());
  housekeeping();
  if (!stopping_ && !paused_) timer_.arm(earliest_deadline_s());
}

// Fast mode: the same steps and runtimes, popped without waiting. Output due before the next
// step goes out right after a step, stamped with its nominal virtual time; input from
// outside (control socket, a process on the links) is polled once a step.
void HilRunner::run_fast() {
  while (!stopping_) {
    io_.poll();
    if (paused_) {
      io_.run_one_for(std::chrono::milliseconds(100));  // only the control socket and signals
      io_.restart();
      continue;
    }
    const std::int64_t compute_start_ns = Clock::monotonic_now_ns();
    clock_.advance_to(next_step_end_s());
    step();
    const std::int64_t took_ns = Clock::monotonic_now_ns() - compute_start_ns;
    for (auto& v : vehicles_) v->step_timing().record_unpaced_step(took_ns);
    // Everything due before the next step, at its nominal time (the logs' stamps).
    run_due(now_s() + step_s());
    if (steps_done_ % 100 == 0) housekeeping();
  }
}

void HilRunner::flush_logs(bool run_over) {
  for (auto& v : vehicles_) v->flush_logs(run_over);
  if (world_csv_) world_csv_->flush();
  if (world_events_) world_events_->flush();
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
  if (late_s < kBehindWarning_s) return;
  const std::int64_t now_ns = Clock::monotonic_now_ns();
  if (now_ns < next_behind_warning_ns_) return;
  next_behind_warning_ns_ = now_ns + static_cast<std::int64_t>(kBehindRepeat_s * 1e9);
  ++behind_warnings_;
  const std::string what = fmt::format(
      "the loop is {:.3f} s behind real time: this machine does not keep up (load, a slow disk, too many vehicles); "
      "the on-board software sees late frames and bytes, so this run's timing is not the vehicle's",
      late_s);
  warn_all("behind_real_time", what);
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
                      max_lateness_s_,   clock_step_watch_.steps(), behind_warnings_, rt_outcome_};
}

int HilRunner::run() {
  if (const auto error = claim_tty_folders()) {
    fmt::print(stderr, "lauv-hil: {}\n", *error);
    return 5;
  }
  for (auto& v : vehicles_) {
    if (const auto error = v->open()) {
      fmt::print(stderr, "lauv-hil: {}\n", *error);
      return 5;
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
  if (is_world()) route_acoustics();  // the peers of the first step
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
  if (options_.realtime) {
    timer_.arm(earliest_deadline_s());
    io_.run();
  } else {
    run_fast();
  }
  running_ = false;
  clock_step_watch_.stop();
  flush_logs(true);
  for (auto& v : vehicles_) v->write_timing(run_info());
  for (auto& v : vehicles_) v->logs().sync();  // the events above; everything handed to the log writer is written
  if (world_csv_) world_csv_->sync();
  if (world_events_) world_events_->sync();
  report_log_write_failures();
  write_summaries();
  {
    std::error_code ec;
    if (run_marker_ && std::filesystem::exists(folder_ + "/summary.json", ec)) run_marker_->keep_on_exit(false);
  }
  print_status(true);
  if (behind_warnings_ > 0)
    fmt::print(stderr, "lauv-hil: warning: the loop fell {} s or more behind real time {} time(s), at most {:.3f} s (behind_real_time events)\n",
               kBehindWarning_s, behind_warnings_, max_lateness_s_);
  for (auto& v : vehicles_) v->close();
  if (control_) control_->close();
  if (!log_write_failures().empty() && exit_code_ == 0) return 1;  // the logs are not whole
  return exit_code_;
}

}  // namespace lauv::bridge
