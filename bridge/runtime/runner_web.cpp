// The live view (`run --web`): the runner opens the web server, feeds each vehicle's
// VehicleFeed after every step, and builds the page's messages (bridge/web/page/PROTOCOL.md)
// from the same replies `ctl status|devices|links|faults` gives. Nothing of it exists
// without --web; with it and no page connected, only the 0.1-s samples are taken.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "angle_units.h"
#include "config/data_paths.h"
#include "control/loopback_address.h"
#include "control/yaml_to_json.h"
#include "faults/fault_kind_table.h"
#include "hil_runner.h"
#include "logging/log_text.h"

namespace lauv::bridge {
namespace {

constexpr auto kWebUpdatePeriod = std::chrono::milliseconds(100);  // 10 Hz on the wall clock

// The shipped scenarios (config/scenarios/*.yaml) as the page offers them: name and faults.
nlohmann::ordered_json shipped_scenarios() {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const std::string& dir : data_file_candidates("config/scenarios")) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    std::vector<std::string> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
      if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      try {
        const nlohmann::json scenario = yaml_file_to_json(file);
        if (!scenario.is_object() || !scenario.contains("faults")) continue;
        list.push_back({{"name", std::filesystem::path(file).stem().string()},
                        {"description", scenario.value("description", "")},
                        {"faults", scenario["faults"]}});
      } catch (const std::exception&) {
        // A scenario that does not read is refused where it is used (run --scenario); not offered here.
      }
    }
    break;  // the first folder that exists, as for every shipped file
  }
  return list;
}

nlohmann::ordered_json histogram_stats(const LatencyHistogram& h) {
  return {{"p50_s", h.quantile_s(0.5)}, {"p99_s", h.quantile_s(0.99)}, {"max_s", h.max_s()}, {"count", h.count()}};
}

}  // namespace

void HilRunner::open_web() {
  if (options_.web.empty()) return;
  const HostPort where = parse_host_port(options_.web);
  if (!where.error.empty()) throw std::runtime_error("--web: " + where.error);
  WebServerOptions web;
  web.host = where.host;
  web.port = where.port;
  web.allow_remote = options_.web_allow_remote;
  std::vector<std::string> searched;
  web.page_dir = web_page_dir(&searched);
  if (web.page_dir.empty()) {
    std::string places;
    for (const auto& s : searched) places += "\n  " + s;
    throw std::runtime_error("--web: the page (index.html) is in none of:" + places);
  }
  web.chart_js = chart_js_path();
  web_scenarios_ = shipped_scenarios();  // read once: a page's hello never reads the disk
  for (auto& v : vehicles_) {
    web_feeds_.push_back(std::make_unique<VehicleFeed>(v->can() != nullptr ? &v->dbc() : nullptr));
    v->logs().set_live_tap(web_feeds_.back().get());
  }
  web_ = std::make_unique<WebServer>(io_, *this, *this);
  if (const auto error = web_->listen(std::move(web))) throw std::runtime_error("--web: " + *error);
  // The URL holds the token: printed for the user (even with --quiet: nobody could open the
  // page otherwise) and in the run folder, owner-only; the event names the port, not the token.
  fmt::print(stderr, "lauv-hil: web view {}\n", web_->url());
  // Created owner-only (never readable by others, not even for a moment) and never through a link.
  const std::string url_file = folder_ + "/web-url";
  const int fd = ::open(url_file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd >= 0) {
    const std::string line = web_->url() + "\n";
    const bool written = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
    ::close(fd);
    if (!written) fmt::print(stderr, "lauv-hil: warning: cannot write {}\n", url_file);
  } else {
    fmt::print(stderr, "lauv-hil: warning: cannot create {}: {}\n", url_file, std::strerror(errno));
  }
  event_all(0.0, "web", fmt::format("{}:{}", where.host, web_->port()));
  web_timer_ = std::make_unique<boost::asio::steady_timer>(io_);
  arm_web_timer();
}

void HilRunner::arm_web_timer() {
  web_timer_->expires_after(kWebUpdatePeriod);
  web_timer_->async_wait([this](const boost::system::error_code& error) {
    if (error || stopping_ || !web_) return;
    // Built only for pages that are there: an update costs the replies of four commands.
    // Without one the feeds move on alone, so a page that comes gets no backlog.
    if (web_->pages() > 0) {
      web_->broadcast(web_message(true));
    } else {
      for (auto& feed : web_feeds_) feed->skip_to_now();
    }
    arm_web_timer();
  });
}

void HilRunner::close_web() {
  if (web_timer_) web_timer_->cancel();
  if (web_) web_->close();
  for (auto& v : vehicles_) v->logs().set_live_tap(nullptr);
}

void HilRunner::feed_web(double t_s) {
  for (std::size_t i = 0; i < web_feeds_.size(); ++i) {
    const VehicleRunner& v = *vehicles_[i];
    web_feeds_[i]->after_step(t_s, v.simulation().state(), v.simulation().actuators(), v.setpoints());
  }
}

std::string HilRunner::hello_message() {
  nlohmann::ordered_json vehicles = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const VehicleRunner& v = *vehicles_[i];
    nlohmann::ordered_json beacons = nlohmann::ordered_json::array();
    for (const auto& b : v.config().simulation.environment.lbl_beacons)
      beacons.push_back({{"id", b.id}, {"north_m", b.position_ned_m.x()}, {"east_m", b.position_ned_m.y()}, {"depth_m", b.position_ned_m.z()}});
    vehicles.push_back({{"name", v.name()},
                        {"fins", v.simulation().actuators().fin_angles_rad.size()},
                        {"beacons", beacons},
                        {"samples", web_feeds_[i]->all_samples()},
                        {"events", web_feeds_[i]->recent_events()}});
  }
  nlohmann::ordered_json kinds = nlohmann::ordered_json::array();
  for (const FaultKind* k : fault_kinds()) kinds.push_back(k->name);
  const nlohmann::ordered_json hello{{"type", "hello"},
                                     {"version", 1},
                                     {"update_hz", 1000 / kWebUpdatePeriod.count()},
                                     {"history_s", VehicleFeed::kHistory_s},
                                     {"run",
                                      {{"mode", options_.realtime ? "realtime" : "fast"},
                                       {"speedup", clock_.speedup()},
                                       {"world", log_text(world_config_.file)},
                                       {"run_folder", folder_}}},
                                     {"vehicles", vehicles},
                                     {"scenarios", web_scenarios_},
                                     {"fault_kinds", kinds}};
  return hello.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string HilRunner::snapshot_message() { return web_message(false); }

// An update: `take` (the broadcast) moves the feeds on; a snapshot shows the newest sample and
// the recent events and leaves them for the pages.
std::string HilRunner::web_message(bool take) {
  const double wall = clock_.real_elapsed_s();
  const WorldRunInfo info = run_info();
  nlohmann::ordered_json vehicles = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    VehicleRunner& v = *vehicles_[i];
    VehicleFeed& feed = *web_feeds_[i];
    nlohmann::ordered_json samples;
    if (take) {
      samples = feed.take_new_samples();
    } else {
      const nlohmann::ordered_json all = feed.all_samples();
      samples = nlohmann::ordered_json::array();
      if (!all.empty()) samples.push_back(all.back());
    }
    nlohmann::ordered_json bus;  // null without a CAN bus
    if (const CanBusRuntime* can = v.can()) {
      const nlohmann::ordered_json timing = can->bus_timing_json();
      bus = {{"interface", can->interface()},
             {"load", timing.value("load", 0.0)},
             {"max_load_100ms", timing.value("max_load_100ms", 0.0)},
             {"frames", timing.value("frames", 0)},
             {"ids", feed.id_periods_json()}};
    }
    vehicles.push_back({{"name", v.name()},
                        {"status", v.status_json(info, wall)},
                        {"samples", std::move(samples)},
                        {"devices", v.cmd_devices({})["devices"]},
                        {"links", v.cmd_links({})["links"]},
                        {"faults", v.cmd_faults({})["faults"]},
                        {"events", take ? feed.take_new_events() : feed.recent_events()},
                        {"events_skipped", feed.events_skipped()},
                        {"bus", std::move(bus)}});
  }
  const WebCounters& c = web_->counters();
  nlohmann::ordered_json j{{"type", "update"},
                           {"seq", take ? ++web_updates_ : web_updates_},
                           {"t_wall_s", wall},
                           {"run",
                            {{"t_sim_s", now_s()},
                             {"paused", paused_},
                             {"real_time_factor", wall > 0 ? now_s() / wall : 0.0},
                             {"mode", options_.realtime ? "realtime" : "fast"},
                             {"step_lateness", histogram_stats(vehicles_.front()->step_timing().step_lateness())},
                             {"web",
                              {{"clients", web_->pages()},
                               {"updates_sent", c.updates_sent},
                               {"updates_dropped", c.updates_dropped},
                               {"requests", c.requests}}}}},
                           {"vehicles", std::move(vehicles)}};
  if (is_world()) j["world"] = {{"contacts_started", contacts_.contacts_started()}, {"pings_between_vehicles", acoustics_.pings_delivered()}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::ordered_json HilRunner::web_status_json() const {
  if (!web_) return nullptr;
  const WebCounters& c = web_->counters();
  return {{"port", web_->port()},
          {"pages", web_->pages()},
          {"pages_connected", c.pages_connected},
          {"http_requests", c.http_requests},
          {"refused_no_token", c.refused_no_token},
          {"refused_wrong_token", c.refused_wrong_token},
          {"refused_origin", c.refused_origin},
          {"refused_too_many", c.refused_too_many},
          {"not_found", c.not_found},
          {"bad_http", c.bad_http},
          {"updates_sent", c.updates_sent},
          {"updates_dropped", c.updates_dropped},
          {"slow_pages_closed", c.slow_pages_closed},
          {"requests", c.requests},
          {"bad_requests", c.bad_requests}};
}

}  // namespace lauv::bridge
