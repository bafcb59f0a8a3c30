#include "micromodem_twin.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

namespace lauv::shim {

namespace {
// $CAERR codes. Only 3 ("Bad checksum") is documented (spec vector 16); DUNE logs them all.
constexpr int kErrorMalformed = 1;
constexpr int kErrorUnknownCommand = 2;
constexpr int kErrorBadChecksum = 3;
constexpr int kErrorBadArguments = 4;
constexpr std::size_t kMaxDataFrameBytes = 32;  // one frame at rate 0
constexpr int kMiniPacketBytes = 2;             // 13 bits

bool parse_all(const std::vector<std::string>& f, std::size_t first, std::vector<long>& values) {
  values.clear();
  for (std::size_t i = first; i < f.size(); ++i) {
    long v = 0;
    if (!nmea::parse_int(f[i], v)) return false;
    values.push_back(v);
  }
  return true;
}

bool is_address(long v) { return v >= 0 && v <= 127; }

bool is_parameter_name(const std::string& s) {
  if (s.empty() || s.size() > 8) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); });
}

std::string hex_upper(const std::vector<std::uint8_t>& bytes) {
  std::string s;
  for (auto b : bytes) s += fmt::format("{:02X}", b);
  return s;
}

// The decoded line of a modem sentence: the sentence and what it tells DUNE.
std::string modem_line_meaning(const std::string& body) {
  const std::vector<std::string> f = nmea::split_fields(body);
  const std::string& code = f[0];
  constexpr double kDuneSoundSpeed_m_s = 1500.0;  // DUNE's default: range = tt * 1500
  const auto range = [&](const std::string& tt) {
    return tt.empty() ? std::string("-") : fmt::format("{:.1f}", std::strtod(tt.c_str(), nullptr) * kDuneSoundSpeed_m_s);
  };
  std::string meaning;
  if (code == "SNTTA" && f.size() >= 5) {
    meaning = fmt::format("ranges {}/{}/{}/{} m", range(f[1]), range(f[2]), range(f[3]), range(f[4]));
  } else if (code == "CAMPR" && f.size() >= 4) {
    meaning = fmt::format("modem {} range {} m", f[1], range(f[3]));
  } else if (code == "CACFG") {
    meaning = "config echo";
  } else if (code == "SNPNT") {
    meaning = "ping accepted";
  } else if (code == "CAREV") {
    meaning = "heartbeat";
  } else if (code == "CAERR") {
    meaning = "error report";
  } else if (code == "CATXP") {
    meaning = "transmission started";
  } else if (code == "CATXF") {
    meaning = "transmission finished";
  } else if (code == "CAMUC" || code == "CAMPC" || code == "CATXD" || code == "CACYC") {
    meaning = "command echo";
  } else if (code == "CAMPA" && f.size() >= 3) {
    meaning = fmt::format("ping from modem {} heard", f[1]);
  } else if (code == "CAMUA" || code == "CARXD") {
    meaning = "heard acoustically";
  }
  return fmt::format("${} {}", body, meaning);
}

// What DUNE's command asks for.
std::string modem_command_meaning(const std::vector<std::string>& f) {
  const std::string& code = f[0];
  if (code == "CCCFG" && f.size() >= 3) return fmt::format("config {}={}", f[1], f[2]);
  if (code == "CCPNT" && f.size() >= 10)
    return fmt::format("ping transponders at {}/{}/{}/{} Hz (query {} Hz), listen {} ms", f[5], f[6], f[7], f[8], f[1], f[4]);
  if (code == "CCMPC" && f.size() >= 3) return fmt::format("ping modem {}", f[2]);
  if (code == "CCMUC" && f.size() >= 4) return fmt::format("mini-packet {} to {}", f[3], f[2]);
  if (code == "CCTXD") return "data frame";
  if (code == "CCCYC") return "transmit cycle";
  if (code == "CCCFQ") return "config query";
  if (code == "CCCLK") return "set clock";
  return "unknown command";
}

std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    bytes.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return bytes;
}
}  // namespace

MicroModemTwin::MicroModemTwin(const MicroModemParams& params, std::uint64_t seed, EventSink* events)
    : SerialTwin("micromodem", events), params_(params), random_(sim::derive_seed(seed, "micromodem")) {
  // The modem's factory NVRAM, as far as DUNE's five parameters and the heartbeat go.
  nvram_ = {{"SRC", std::lround(params_.address)},
            {"NRV", 150},
            {"CTO", 10},
            {"TAT", std::lround(params_.turnaround_ms)},
            {"XST", 1},
            {"REV", 1}};
  reset(0.0);
}

int MicroModemTwin::address() const { return static_cast<int>(nvram_.at("SRC")); }

void MicroModemTwin::reset(double t_s) {
  power_on_s_ = t_s;
  announced_boot_ = false;
  next_heartbeat_s_ = t_s;
  channel_free_s_ = t_s;
  discard_unsent();
  nb_pings_.clear();
  modem_pings_.clear();
  peer_pings_.clear();
  pending_data_frame_.clear();
  parser_.clear();
  parser_discarded_ = parser_.discarded_bytes();
  if (t_s > 0.0) log_event(t_s, "reset", "power cycle: booting");
}

void MicroModemTwin::on_port_reopened(double t_s) {
  // The modem does not see the host closing its port; nothing changes on this side.
  log_event(t_s, "port_reopened", "");
}

void MicroModemTwin::on_baud_changed(int baud, double t_s) {
  if (baud != default_baud())
    log_event(t_s, "baud_mismatch", fmt::format("host at {} baud, modem at {}", baud, default_baud()));
}

std::string MicroModemTwin::hhmmss(double t_s, int decimals) const {
  return nmea::utc_stamp(clock_utc_s(t_s), decimals).hhmmss;
}

void MicroModemTwin::queue(double t_s, const std::string& body) {
  send(t_s, nmea::sentence_bytes(body), decoding() ? modem_line_meaning(body) : std::string());
}

void MicroModemTwin::reply_error(double t_s, int code, const std::string& text) {
  queue(t_s + params_.reply_latency_s, fmt::format("CAERR,{},NMEA,{},{}", hhmmss(t_s, 0), code, text));
}

sim::Vector3 MicroModemTwin::transducer_ned_m(const sim::VehicleState& truth) const {
  const sim::Vector3 offset(params_.transducer_x_m, params_.transducer_y_m, params_.transducer_z_m);
  return truth.position_ned_m + truth.body_to_earth * offset;
}

double MicroModemTwin::acoustic_start_s(double t_s) const { return std::max(t_s, channel_free_s_); }

void MicroModemTwin::receive(const std::uint8_t* data, std::size_t n, double t_s, const DeviceWorld& world) {
  counters_.bytes_in += n;
  std::vector<nmea::Line> lines;
  parser_.feed(data, n, lines);
  counters_.discarded_bytes += parser_.discarded_bytes() - parser_discarded_;
  parser_discarded_ = parser_.discarded_bytes();
  if (!booted(t_s)) {
    if (!lines.empty()) log_event(t_s, "ignored_while_booting", fmt::format("{} line(s)", lines.size()));
    return;
  }
  for (const auto& line : lines) handle_line(line, t_s, world);
}

void MicroModemTwin::handle_line(const nmea::Line& line, double t_s, const DeviceWorld& world) {
  if (line.status == nmea::LineStatus::kBadChecksum) {
    ++counters_.bad_requests;
    decoded_request(t_s, "rejected {}: bad checksum", line.text.substr(0, 80));
    log_event(t_s, "bad_checksum", line.text);
    reply_error(t_s, kErrorBadChecksum, "Bad checksum");
    return;
  }
  if (line.status == nmea::LineStatus::kMalformed) {
    ++counters_.bad_requests;
    decoded_request(t_s, "rejected {}: malformed", line.text.substr(0, 80));
    log_event(t_s, "malformed_line", line.text.substr(0, 80));
    reply_error(t_s, kErrorMalformed, "Malformed sentence");
    return;
  }
  const auto& f = line.fields;
  const std::string& code = f[0];
  if (decoding()) decoded_request(t_s, "{} {}", line.text, modem_command_meaning(f));
  if (code == "CCCFG") return handle_cfg(f, t_s);
  if (code == "CCCFQ") return handle_cfq(f, t_s);
  if (code == "CCCLK") return handle_clk(f, t_s);
  if (code == "CCPNT") return handle_pnt(f, t_s, world);
  if (code == "CCMPC") return handle_mpc(f, t_s, world);
  if (code == "CCMUC") return handle_muc(f, t_s);
  if (code == "CCTXD") return handle_txd(f, t_s);
  if (code == "CCCYC") return handle_cyc(f, t_s);
  ++counters_.bad_requests;
  log_event(t_s, "unknown_command", line.text.substr(0, 80));
  reply_error(t_s, kErrorUnknownCommand, "Unknown command");
}

void MicroModemTwin::handle_cfg(const std::vector<std::string>& f, double t_s) {
  long value = 0;
  if (f.size() != 3 || !is_parameter_name(f[1]) || !nmea::parse_int(f[2], value)) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad CFG arguments");
  }
  if (f[1] == "SRC" && !is_address(value)) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad address");
  }
  ++counters_.requests;
  nvram_[f[1]] = value;
  log_event(t_s, "config", fmt::format("{}={}", f[1], value));
  queue(t_s + params_.reply_latency_s, fmt::format("CACFG,{},{}", f[1], value));
}

void MicroModemTwin::handle_cfq(const std::vector<std::string>& f, double t_s) {
  if (f.size() != 2 || (f[1] != "ALL" && nvram_.find(f[1]) == nvram_.end())) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad CFQ arguments");
  }
  ++counters_.requests;
  for (const auto& [name, value] : nvram_)
    if (f[1] == "ALL" || f[1] == name) queue(t_s + params_.reply_latency_s, fmt::format("CACFG,{},{}", name, value));
}

void MicroModemTwin::handle_clk(const std::vector<std::string>& f, double t_s) {
  std::vector<long> v;
  if (f.size() != 7 || !parse_all(f, 1, v) || v[0] < 1970 || v[0] > 2100 || v[1] < 1 || v[1] > 12 || v[2] < 1 ||
      v[2] > 31 || v[3] < 0 || v[3] > 23 || v[4] < 0 || v[4] > 59 || v[5] < 0 || v[5] > 59) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad CLK arguments");
  }
  ++counters_.requests;
  using namespace std::chrono;
  const year_month_day date{year{static_cast<int>(v[0])}, month{static_cast<unsigned>(v[1])},
                            day{static_cast<unsigned>(v[2])}};
  const double days_since_epoch = static_cast<double>(sys_days{date}.time_since_epoch().count());
  const double target_s = days_since_epoch * 86400.0 + static_cast<double>(v[3] * 3600 + v[4] * 60 + v[5]);
  clock_offset_s_ = target_s - (params_.utc_at_t0_s + t_s);
  log_event(t_s, "clock_set", fmt::format("{:.0f}", target_s));
  queue(t_s + params_.reply_latency_s,
        fmt::format("CACLK,{:04},{:02},{:02},{:02},{:02},{:02}", v[0], v[1], v[2], v[3], v[4], v[5]));
}

AcousticReply MicroModemTwin::query_beacon(int beacon_id, const sim::Vector3& beacon_ned_m, double t_query_s,
                                           double turnaround_s) {
  AcousticReply r;
  r.beacon_id = beacon_id;
  r.beacon_ned_m = beacon_ned_m;
  r.t_query_s = t_query_s;
  r.turnaround_s = turnaround_s;
  const ReplyFate fate = draw_reply_fate(t_query_s, fmt::format("beacon {}", beacon_id));
  r.lost = fate.lost;
  r.extra_delay_s = fate.extra_delay_s;
  r.detection_jitter_s = fate.detection_jitter_s;
  return r;
}

ReplyFate MicroModemTwin::draw_reply_fate(double t_query_s, const std::string& who) {
  // Always three draws per reply, so one outcome never shifts the stream of the next.
  ReplyFate fate;
  const double u_dropout = random_.uniform();
  const double u_outlier = random_.uniform();
  fate.detection_jitter_s = params_.timing_noise_s * random_.normal();
  fate.lost = u_dropout < params_.dropout_probability;
  if (fate.lost) log_event(t_query_s, "lbl_dropout", who);
  if (u_outlier < params_.outlier_probability) {
    fate.extra_delay_s = params_.outlier_extra_s;
    log_event(t_query_s, "lbl_outlier", who);
  }
  return fate;
}

void MicroModemTwin::propagate(AcousticReply& r, double t_s, double dt_s, const DeviceWorld& world) const {
  if (r.beacon_id < 0) return;
  r.propagate(t_s + dt_s, transducer_ned_m(world.truth), world.environment.sound_speed_m_s, params_.max_range_m);
}

void MicroModemTwin::handle_pnt(const std::vector<std::string>& f, double t_s, const DeviceWorld& world) {
  std::vector<long> v;
  // Fq, Ttx, Trx, To, FA, FB, FC, FD, transmit flag
  if (f.size() != 10 || !parse_all(f, 1, v) || v[3] < 1 || v[3] > 20000 ||
      std::any_of(v.begin(), v.end(), [](long x) { return x < 0 || x > 100000; })) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad PNT arguments");
  }
  ++counters_.requests;
  std::string echo = "SNPNT";
  for (long x : v) echo += fmt::format(",{}", x);
  queue(t_s + params_.reply_latency_s, echo);

  NarrowBandPing ping;
  ping.t_query_s = acoustic_start_s(t_s);
  ping.listen_s = static_cast<double>(v[3]) / 1000.0;
  ping.t_report_s = ping.t_query_s + ping.listen_s + params_.nb_report_delay_s;
  const bool transponders_hear_query = std::lround(params_.transponder_query_hz) == v[0];
  for (int ch = 0; ch < 4; ++ch) {
    const long hz = v[4 + ch];
    if (hz == 0 || !transponders_hear_query) continue;
    for (const auto& beacon : world.environment.lbl_beacons) {
      if (beacon.id < 0 || beacon.id >= kMicroModemBeaconSlots) continue;
      if (std::lround(params_.beacon_reply_hz[beacon.id]) != hz) continue;
      ping.replies[ch] = query_beacon(beacon.id, beacon.position_ned_m, ping.t_query_s, params_.transponder_turnaround_s);
      break;
    }
  }
  channel_free_s_ = ping.t_report_s;
  nb_pings_.push_back(ping);
}

void MicroModemTwin::handle_mpc(const std::vector<std::string>& f, double t_s, const DeviceWorld& world) {
  std::vector<long> v;
  if (f.size() != 3 || !parse_all(f, 1, v) || !is_address(v[0]) || !is_address(v[1])) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad MPC arguments");
  }
  ++counters_.requests;
  queue(t_s + params_.reply_latency_s, fmt::format("CAMPC,{},{}", v[0], v[1]));
  ModemPing ping;
  ping.remote_address = static_cast<int>(v[1]);
  const double t_query = acoustic_start_s(t_s);
  ping.t_deadline_s = t_query + params_.modem_ping_timeout_s;
  channel_free_s_ = ping.t_deadline_s;
  const sim::LblBeacon* beacon = nullptr;
  for (const auto& b : world.environment.lbl_beacons) {
    if (b.id < 0 || b.id >= kMicroModemBeaconSlots) continue;
    if (v[1] == 0 || std::lround(params_.beacon_modem_address[b.id]) != v[1]) continue;  // 0: not a modem
    beacon = &b;
    break;
  }
  // Another vehicle's modem wins over a world beacon of the same address (a config conflict,
  // reported): the vehicles are the live modems of this world, and the first one listed answers.
  const AcousticPeer* peer = nullptr;
  std::string others;
  for (const auto& p : world.acoustic_peers) {
    if (v[1] == 0 || p.address != v[1]) continue;
    if (peer == nullptr) {
      peer = &p;
    } else {
      others += " " + p.vehicle;
    }
  }
  if (peer != nullptr) {
    if (!others.empty())
      log_event(t_s, "lbl_address_conflict",
                fmt::format("address {} is vehicle {} and also{}; {} answers", v[1], peer->vehicle, others, peer->vehicle));
    if (beacon != nullptr)
      log_event(t_s, "lbl_address_conflict",
                fmt::format("address {} is vehicle {} and world beacon {}; {} answers", v[1], peer->vehicle, beacon->id,
                            peer->vehicle));
    start_peer_ping(*peer, static_cast<int>(v[0]), t_query, ping.t_deadline_s);
    return;
  }
  if (beacon != nullptr) {
    ping.reply = query_beacon(beacon->id, beacon->position_ned_m, t_query, params_.modem_turnaround_s);
  } else {
    log_event(t_s, "lbl_no_such_modem", fmt::format("address {}", v[1]));
  }
  modem_pings_.push_back(ping);
}

void MicroModemTwin::schedule_transmission(double t_s, double tx_delay_s, double duration_s, int nbytes) {
  const double t_start = std::max(t_s + params_.reply_latency_s, channel_free_s_) + tx_delay_s;
  queue(t_start, fmt::format("CATXP,{}", nbytes));
  queue(t_start + duration_s, fmt::format("CATXF,{}", nbytes));
  channel_free_s_ = t_start + duration_s;
}

void MicroModemTwin::handle_muc(const std::vector<std::string>& f, double t_s) {
  // src, dst, 13-bit value as up to 4 hex digits (DUNE writes its acknowledgements in lower case)
  long src = 0, dst = 0;
  if (f.size() != 4 || !nmea::parse_int(f[1], src) || !nmea::parse_int(f[2], dst) || !is_address(src) ||
      !is_address(dst) || f[3].size() > 4 || !nmea::is_hex(f[3]) || std::stoul(f[3], nullptr, 16) > 0x1FFF) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad MUC arguments");
  }
  ++counters_.requests;
  const unsigned long value = std::stoul(f[3], nullptr, 16);
  queue(t_s + params_.reply_latency_s, fmt::format("CAMUC,{},{},{:04X}", src, dst, value));
  schedule_transmission(t_s, params_.minipacket_tx_delay_s, params_.minipacket_duration_s, kMiniPacketBytes);
}

void MicroModemTwin::handle_txd(const std::vector<std::string>& f, double t_s) {
  std::vector<long> v;
  if (f.size() != 5 || !nmea::is_hex(f[4]) || f[4].size() % 2 != 0 || f[4].size() > 2 * kMaxDataFrameBytes) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad TXD arguments");
  }
  const std::vector<std::string> head(f.begin(), f.begin() + 4);
  if (!parse_all(head, 1, v) || !is_address(v[0]) || !is_address(v[1])) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad TXD arguments");
  }
  ++counters_.requests;
  pending_data_frame_ = from_hex(f[4]);
  queue(t_s + params_.reply_latency_s,
        fmt::format("CATXD,{},{},{},{}", v[0], v[1], v[2], pending_data_frame_.size()));
}

void MicroModemTwin::handle_cyc(const std::vector<std::string>& f, double t_s) {
  std::vector<long> v;
  // CMD, ADR1 (sender), ADR2 (receiver), packet type (rate), ACK, number of frames
  if (f.size() != 7 || !parse_all(f, 1, v) || !is_address(v[1]) || !is_address(v[2]) || v[5] < 0 || v[5] > 8) {
    ++counters_.bad_requests;
    return reply_error(t_s, kErrorBadArguments, "Bad CYC arguments");
  }
  ++counters_.requests;
  queue(t_s + params_.reply_latency_s,
        fmt::format("CACYC,{},{},{},{},{},{}", v[0], v[1], v[2], v[3], v[4], v[5]));
  // Only a cycle this modem sends with a frame waiting goes on the air.
  if (v[1] != address() || pending_data_frame_.empty() || v[5] == 0) return;
  const int nbytes = static_cast<int>(pending_data_frame_.size());
  schedule_transmission(t_s, params_.data_tx_delay_s, params_.data_frame_duration_s * static_cast<double>(v[5]),
                        nbytes);
  log_event(t_s, "data_frame_sent", hex_upper(pending_data_frame_));
  pending_data_frame_.clear();
}

void MicroModemTwin::hear_minipacket(int source_address, int destination_address, unsigned value, double t_s) {
  if (!booted(t_s) || !is_address(source_address) || !is_address(destination_address)) return;
  queue(t_s, fmt::format("CAMUA,{},{},{:04X}", source_address, destination_address, value & 0x1FFFu));
}

void MicroModemTwin::hear_data_frame(int source_address, int destination_address,
                                     const std::vector<std::uint8_t>& frame, double t_s) {
  if (!booted(t_s) || !is_address(source_address) || !is_address(destination_address) || frame.empty() ||
      frame.size() > kMaxDataFrameBytes)
    return;
  queue(t_s, fmt::format("CARXD,{},{},0,1,{}", source_address, destination_address, hex_upper(frame)));
}

void MicroModemTwin::advance(double t_s, double dt_s, const DeviceWorld& world) {
  const double t_end = t_s + dt_s;
  const double t_boot = power_on_s_ + params_.boot_time_s;
  if (!announced_boot_ && t_boot < t_end) {
    const double t_init = std::max(t_s, t_boot);
    queue(t_init, fmt::format("CAREV,{},INIT,{}", hhmmss(t_init, 0), kFirmwareVersion));
    log_event(t_init, "boot", "modem ready");
    announced_boot_ = true;
    next_heartbeat_s_ = t_init + params_.heartbeat_period_s;
  }
  while (announced_boot_ && next_heartbeat_s_ < t_end) {
    // NVRAM REV = 0 switches the revision heartbeat off (DUNE leaves it on).
    if (nvram_["REV"] != 0)
      queue(next_heartbeat_s_, fmt::format("CAREV,{},AUV,{}", hhmmss(next_heartbeat_s_, 0), kFirmwareVersion));
    next_heartbeat_s_ += params_.heartbeat_period_s;
  }

  const double tat_s = static_cast<double>(nvram_["TAT"]) / 1000.0;
  for (auto& ping : nb_pings_) {
    for (auto& reply : ping.replies) propagate(reply, t_s, dt_s, world);
    if (ping.t_report_s >= t_end) continue;
    std::string body = "SNTTA";
    for (const auto& reply : ping.replies) {
      const double t_heard = reply.t_arrival_s + reply.detection_jitter_s;
      const bool heard = reply.arrived && t_heard <= ping.t_query_s + ping.listen_s;
      body += heard ? "," + nmea::fixed((t_heard - ping.t_query_s - tat_s) / 2.0, 4) : ",";
    }
    body += "," + hhmmss(ping.t_query_s, 2);
    queue(ping.t_report_s, body);
  }
  std::erase_if(nb_pings_, [&](const NarrowBandPing& p) { return p.t_report_s < t_end; });

  for (auto& ping : modem_pings_) {
    propagate(ping.reply, t_s, dt_s, world);
    if (ping.reply.arrived && ping.reply.t_arrival_s <= ping.t_deadline_s) {
      const AcousticReply& r = ping.reply;
      const double t_heard = r.t_arrival_s + r.detection_jitter_s;
      const double one_way_s = (t_heard - r.t_query_s - params_.modem_turnaround_s) / 2.0;
      // Never before the wavefront is physically there, whatever the detection jitter says.
      queue(std::max(r.t_arrival_s, t_heard),
            fmt::format("CAMPR,{},{},{}", ping.remote_address, address(), nmea::fixed(one_way_s, 4)));
      ping.t_deadline_s = -1.0;  // done
    } else if (ping.t_deadline_s < t_end || ping.reply.arrived) {
      log_event(t_s, "lbl_no_reply", fmt::format("modem {}", ping.remote_address));
      ping.t_deadline_s = -1.0;
    }
  }
  std::erase_if(modem_pings_, [](const ModemPing& p) { return p.t_deadline_s < 0.0; });
  advance_peer_pings(t_s, world);
}

}  // namespace lauv::shim
