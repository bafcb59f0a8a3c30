#include "umodem_client.h"

#include <algorithm>
#include <cctype>
#include <charconv>

#include <fmt/format.h>

namespace lauv::onboard_serial {

namespace {
std::string trim_blanks(const std::string& s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  std::size_t begin = 0, end = s.size();
  while (begin < end && blank(s[begin])) ++begin;
  while (end > begin && blank(s[end - 1])) --end;
  return s.substr(begin, end - begin);
}

std::string with_checksum(const std::string& body) { return fmt::format("${}*{:02X}\r\n", body, nmea_checksum(body)); }

std::optional<double> parse_number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}
}  // namespace

std::uint8_t nmea_checksum(const std::string& body) {
  std::uint8_t sum = 0;
  for (const char c : body) sum ^= static_cast<std::uint8_t>(c);
  return sum;
}

bool nmea_line_acceptable(const std::string& raw) {
  const std::string line = trim_blanks(raw);
  if (line.empty() || line[0] != '$') return false;
  const std::size_t star = line.find('*');
  if (star == std::string::npos) return true;  // accepted unchecked
  if (star + 3 != line.size()) return false;
  unsigned value = 0;
  const char* first = line.data() + star + 1;
  const auto [end, error] = std::from_chars(first, first + 2, value, 16);
  if (error != std::errc() || end != first + 2) return false;
  return value == nmea_checksum(line.substr(1, star - 1));
}

std::vector<std::string> nmea_fields(const std::string& raw) {
  std::string line = trim_blanks(raw);
  if (!line.empty() && line[0] == '$') line.erase(0, 1);
  if (const std::size_t star = line.find('*'); star != std::string::npos) line.resize(star);
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

UmodemClient::UmodemClient(SerialPort& port, const UmodemSettings& settings, RunLog& log)
    : port_(port), settings_(settings), log_(log) {
  config_ = {{"SRC", std::to_string(settings_.own_address)},
             {"NRV", "0"},
             {"CTO", "10"},
             {"TAT", std::to_string(settings_.turnaround_ms)},
             {"XST", "0"}};
  port_.flush_input();
}

void UmodemClient::send_config(double now_s) {
  const auto& [name, value] = config_[step_];
  port_.write_all(with_checksum(fmt::format("CCCFG,{},{}", name, value)));
  config_sent_ = true;
  config_acked_ = false;
  config_deadline_s_ = now_s + settings_.config_window_s;
}

void UmodemClient::send_ping(double now_s) {
  // One $CCPNT covers the first four transponders of the list, in list order (no checksum,
  // as DUNE writes it): query Hz, 5 ms tx and rx pings, 2000 ms timeout, reply Hz A..D, 1.
  std::string body = fmt::format("CCPNT,{},5,5,2000", settings_.query_hz);
  for (std::size_t ch = 0; ch < 4; ++ch) body += fmt::format(",{}", ch < settings_.reply_hz.size() ? settings_.reply_hz[ch] : 0);
  body += ",1";
  ping_sent_wall_s_ = wall_now_s();
  port_.write_all("$" + body + "\r\n");
  ping_sent_mono_s_ = now_s;
  ping_accepted_ = false;
  ping_answered_ = false;
  ++pings_;
  log_.write("lbl_ping", {{"t_wall", ping_sent_wall_s_}, {"sentence", "$" + body}});
  next_ping_s_ = now_s + std::max(settings_.ping_period_s, settings_.listen_s);
}

void UmodemClient::handle_line(const std::string& raw, double now_s) {
  const std::string line = trim_blanks(raw);
  if (line.empty()) return;  // the CR of a CR LF pair split by the read
  ++lines_;
  last_line_s_ = now_s;
  if (!nmea_line_acceptable(line)) {
    ++malformed_lines_;  // DUNE's task would die and restart here
    log_.write("warning", {{"device", "umodem"}, {"what", "malformed line"}, {"line", line}});
    return;
  }
  const std::vector<std::string> f = nmea_fields(line);
  const std::string& code = f[0];
  if (code == "CACFG" && step_ < kConfigSteps && f.size() >= 3 && f[1] == config_[step_].first &&
      f[2] == config_[step_].second) {
    config_acked_ = true;
  } else if (code == "SNPNT") {
    ping_accepted_ = true;
  } else if (code == "SNTTA" && ping_sent_mono_s_ >= 0.0) {
    ping_answered_ = true;
    const double t_wall_reply_s = wall_now_s();
    for (std::size_t ch = 0; ch < 4 && ch + 1 < f.size(); ++ch) {
      const std::optional<double> tt = parse_number(f[ch + 1]);
      if (!tt) continue;  // empty: no reply on that channel
      if (*tt <= 0.0) {
        ++invalid_ranges_;
        continue;
      }
      LblRange r;
      r.t_wall_ping_s = ping_sent_wall_s_;
      r.t_wall_reply_s = t_wall_reply_s;
      r.beacon_index = ch;
      r.reply_hz = ch < settings_.reply_hz.size() ? settings_.reply_hz[ch] : 0;
      r.travel_time_s = *tt;
      r.range_m = *tt * settings_.sound_speed_m_s;
      ranges_.push_back(r);
      log_.write("lbl_range", {{"t_wall_ping", r.t_wall_ping_s},
                               {"t_wall_reply", r.t_wall_reply_s},
                               {"beacon", r.beacon_index},
                               {"reply_hz", r.reply_hz},
                               {"travel_time_s", r.travel_time_s},
                               {"range_m", r.range_m}});
    }
  }
}

void UmodemClient::service(double now_s) {
  const auto bytes = port_.read_available();
  for (const std::uint8_t b : bytes) {
    if (b == '\n') {
      handle_line(partial_, now_s);
      partial_.clear();
    } else if (partial_.size() < 255) {
      partial_.push_back(static_cast<char>(b));
    }
  }
  if (step_ < kConfigSteps) {
    if (!config_sent_) return send_config(now_s);
    if (config_acked_) {
      log_.write("startup", {{"device", "umodem"}, {"step", fmt::format("{} configured", config_[step_].first)}});
      config_sent_ = false;
      if (++step_ == kConfigSteps) log_.write("startup", {{"device", "umodem"}, {"step", "configured, idle"}});
      return;
    }
    if (now_s >= config_deadline_s_) {  // DUNE: entity ERROR, restart, configure again
      ++config_failures_;
      log_.write("warning", {{"device", "umodem"}, {"what", fmt::format("no $CACFG echo for {}", config_[step_].first)}});
      step_ = 0;
      config_sent_ = false;
    }
    return;
  }
  if (ping_sent_mono_s_ >= 0.0 && !ping_answered_ && now_s - ping_sent_mono_s_ >= settings_.listen_s) {
    ++busy_warnings_;
    log_.write("warning", {{"device", "umodem"}, {"what", "failed to ping beacons, modem seems busy"}});
    ping_answered_ = true;
  }
  if (pinging_ && now_s >= next_ping_s_) send_ping(now_s);
}

nlohmann::ordered_json UmodemClient::counters() const {
  return {{"lines", lines_},
          {"malformed_lines", malformed_lines_},
          {"pings", pings_},
          {"ranges", ranges_.size()},
          {"busy_warnings", busy_warnings_},
          {"config_failures", config_failures_},
          {"invalid_ranges", invalid_ranges_}};
}

}  // namespace lauv::onboard_serial
