#include "bus_response_view.h"

#include <map>

#include <fmt/format.h>

#include "can_response_time.h"
#include "ms_text.h"

namespace lauv::bridge::analysis {
namespace {

const nlohmann::ordered_json* classic_timing(const nlohmann::ordered_json& counters) {
  const auto it = counters.find("can_bus_timing");
  if (it == counters.end() || !it->is_object() || it->value("mode", "") != "classic") return nullptr;
  return &*it;
}

struct Bound {
  std::string name;
  std::optional<double> response_s;  // periodic messages only
};

std::map<std::uint32_t, Bound> bounds_of(const BusResponseOptions& o, double bit_rate_bps) {
  std::map<std::uint32_t, Bound> out;
  if (o.dbc == nullptr) return out;
  std::vector<CanPeriodicMessage> periodic;
  for (const auto& m : o.dbc->messages()) {
    out[m.id].name = m.name;
    if (m.cycle_time_ms && *m.cycle_time_ms > 0)
      periodic.push_back({m.name, m.id, m.extended, static_cast<int>(m.length), *m.cycle_time_ms / 1000.0, o.jitter_s});
  }
  for (const auto& b : analyse_can_bus(periodic, bit_rate_bps).messages)
    if (b.schedulable) out[b.id].response_s = b.response_s;
  return out;
}

double number(const nlohmann::ordered_json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
}

}  // namespace

std::optional<nlohmann::ordered_json> bus_response_json(const nlohmann::ordered_json& counters, const BusResponseOptions& o) {
  const nlohmann::ordered_json* timing = classic_timing(counters);
  if (timing == nullptr) return std::nullopt;
  const double rate = number(*timing, "bit_rate_bps") > 0 ? number(*timing, "bit_rate_bps") : 500000.0;
  const auto bounds = bounds_of(o, rate);
  nlohmann::ordered_json ids = nlohmann::ordered_json::array();
  if (const auto it = timing->find("ids"); it != timing->end() && it->is_object()) {
    for (const auto& [key, m] : it->items()) {
      const auto id = static_cast<std::uint32_t>(std::stoul(key, nullptr, 16));
      nlohmann::ordered_json row{{"id", key}};
      const auto b = bounds.find(id);
      if (b != bounds.end()) row["name"] = b->second.name;
      for (const char* k : {"frames", "errors", "queueing_mean_s", "queueing_max_s", "response_p50_s", "response_p99_s", "response_max_s"})
        if (m.contains(k)) row[k] = m[k];
      if (b != bounds.end() && b->second.response_s) {
        row["bound_s"] = *b->second.response_s;
        row["within_bound"] = number(m, "response_max_s") <= *b->second.response_s;
      }
      ids.push_back(std::move(row));
    }
  }
  nlohmann::ordered_json j{{"bit_rate_bps", rate},
                           {"load", number(*timing, "load")},
                           {"max_load_100ms", number(*timing, "max_load_100ms")},
                           {"error_frames", number(*timing, "error_frames")},
                           {"ids", std::move(ids)}};
  if (o.dbc != nullptr) {
    j["dbc"] = o.dbc_name;
    j["jitter_s"] = o.jitter_s;
  }
  if (const auto it = timing->find("nodes"); it != timing->end()) j["nodes"] = *it;
  return j;
}

std::optional<std::string> bus_response_table(const nlohmann::ordered_json& counters, const BusResponseOptions& o) {
  const auto j = bus_response_json(counters, o);
  if (!j) return std::nullopt;
  std::string out = fmt::format("CAN bus model (classic, {:g} bit/s): load {:.1f} %, 100-ms peak {:.1f} %, {} error frames\n",
                                (*j)["bit_rate_bps"].get<double>(), 100.0 * (*j)["load"].get<double>(),
                                100.0 * (*j)["max_load_100ms"].get<double>(), (*j)["error_frames"].get<double>());
  out += fmt::format("response time [ms]: release to the end of the frame (quantiles: bucket upper edge){}\n",
                     o.dbc != nullptr ? fmt::format("; bound: {} at {:g} ms release jitter", o.dbc_name, o.jitter_s * 1e3) : "");
  out += fmt::format("{:<5}  {:<18}  {:>7}  {:>6}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}\n", "id", "message", "frames", "errors",
                     "queue avg", "queue max", "p50", "p99", "max", "bound");
  for (const auto& row : (*j)["ids"]) {
    const std::string bound = row.contains("bound_s") ? ms_text(row["bound_s"].get<double>()) +
                                                            (row["within_bound"].get<bool>() ? "" : " EXCEEDED")
                                                      : "-";
    out += fmt::format("{:<5}  {:<18}  {:>7}  {:>6}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}\n", row["id"].get<std::string>(),
                       row.value("name", std::string("-")), number(row, "frames"), number(row, "errors"),
                       ms_text(number(row, "queueing_mean_s")), ms_text(number(row, "queueing_max_s")),
                       ms_text(number(row, "response_p50_s")), ms_text(number(row, "response_p99_s")),
                       ms_text(number(row, "response_max_s")), bound);
  }
  if (j->contains("nodes")) {
    out += "nodes:";
    for (const auto& n : (*j)["nodes"]) {
      if (!n.value("controller", true)) continue;
      out += fmt::format(" {} {} (TEC {}, REC {}, {} bus-off)", n.value("node", std::string("?")), n.value("state", std::string("?")),
                         n.value("tec", 0), n.value("rec", 0), n.value("bus_off_count", 0));
    }
    out += "\n";
  }
  return out;
}

}  // namespace lauv::bridge::analysis
