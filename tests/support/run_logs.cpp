#include "run_logs.h"

#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "test_files.h"

namespace lauv::test {

std::vector<nlohmann::json> read_json_lines(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(read_file(path));
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    try {
      lines.push_back(nlohmann::json::parse(line));
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ":" << number << " is not JSON: " << e.what() << "\n" << line;
    }
  }
  return lines;
}

nlohmann::json read_json(const std::string& path) {
  try {
    return nlohmann::json::parse(read_file(path));
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " is not JSON: " << e.what();
    return {};
  }
}

std::map<std::string, FaultWindow> fault_windows(const std::string& events_path) {
  std::map<std::string, FaultWindow> out;
  for (const auto& j : read_json_lines(events_path)) {
    if (!j.contains("event")) continue;
    const std::string kind = j["event"];
    if (kind != "fault_on" && kind != "fault_off") continue;
    const std::string detail = j["detail"];
    const auto colon = detail.find(':');
    const std::string name = detail.substr(colon + 1, detail.find(' ') - colon - 1);
    FaultWindow& w = out[name];
    const double t_wall_s = j["t_wall"].get<double>(), t_sim_s = j["t_sim"].get<double>();
    if (kind == "fault_on" && w.on_wall_s > 1e299) {
      w.on_wall_s = t_wall_s;
      w.on_sim_s = t_sim_s;
    }
    if (kind == "fault_off") {
      if (w.off_wall_s > 1e299) {
        w.off_wall_s = t_wall_s;
        w.off_sim_s = t_sim_s;
      }
      w.last_off_wall_s = t_wall_s;
    }
  }
  return out;
}

std::vector<FaultMark> serial_fault_marks(const std::string& faults_log_text, const std::string& device, int id,
                                          const std::string& name) {
  std::vector<FaultMark> out;
  std::istringstream in(faults_log_text);
  const std::string tag = fmt::format(" fault={}:{} ", id, name);
  for (std::string line; std::getline(in, line);) {
    if (line.find(tag) == std::string::npos || line.find(" serial:" + device + " #") == std::string::npos) continue;
    const auto hash = line.find(" #");
    const auto space = line.find(' ', hash + 2);
    const auto action_end = line.find(" fault=");
    const auto dir_end = line.find(' ', space + 1);
    out.push_back({line.substr(dir_end + 1, action_end - dir_end - 1), (space - hash - 2) / 2});
  }
  return out;
}

std::map<std::string, std::uint64_t> frames_touched(const std::string& summary_path) {
  std::map<std::string, std::uint64_t> out;
  const auto j = nlohmann::json::parse(read_file(summary_path), nullptr, false);
  if (j.is_discarded() || !j.contains("faults")) return out;
  for (const auto& f : j["faults"]) out[f["name"].get<std::string>()] = f["frames_touched"].get<std::uint64_t>();
  return out;
}

void StampedStream::add(const std::vector<TimedBytes>& chunks) {
  for (const auto& c : chunks)
    for (char b : c.bytes) {
      bytes.push_back(b);
      t.push_back(c.t_wall_s);
    }
}

StampedStream logged_stream(const std::string& serial_log_path, bool from_device) {
  const SimStampedBytes b = serial_stream(load_serial_log(serial_log_path), from_device);
  return {b.bytes, b.t_sim_s};
}

}  // namespace lauv::test
