#include "frame_reporter.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace lauv::tools {
namespace {

// Decimal places that show every step of factor and offset (0.0001 -> 4, 1E-008 -> 8).
int decimals_for(double x) {
  x = std::fabs(x);
  constexpr int kMaxDecimals = 9;
  double scale = 1;
  for (int d = 0; d < kMaxDecimals; ++d, scale *= 10) {
    const double scaled = x * scale;
    if (std::fabs(scaled - std::round(scaled)) < 1e-9 * std::fmax(1.0, scaled)) return d;
  }
  return kMaxDecimals;
}

void write_json_string(std::string_view s, fmt::memory_buffer& out) {
  out.push_back('"');
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (static_cast<unsigned char>(c) < 0x20) {
      fmt::format_to(std::back_inserter(out), "\\u{:04x}", static_cast<unsigned>(c));
    } else {
      out.push_back(c);
    }
  }
  out.push_back('"');
}

// candump pads seconds with zeros ("0000000012.5"); a JSON number may not start with them.
void write_json_timestamp(std::string_view t, fmt::memory_buffer& out) {
  while (t.size() > 1 && t[0] == '0' && t[1] != '.') t.remove_prefix(1);
  out.append(t.data(), t.data() + t.size());
}

void append(fmt::memory_buffer& out, std::string_view s) { out.append(s.data(), s.data() + s.size()); }

}  // namespace

FrameReporter::FrameReporter(const can::Database& dbc, Format format) : dbc_(dbc), format_(format) {
  for (const can::MessageDef& m : dbc.messages()) {
    std::vector<SignalFormat> formats;
    for (const can::SignalDef& s : m.signals) {
      SignalFormat f;
      f.decimals = std::max(decimals_for(s.factor), decimals_for(s.offset));
      f.integer = s.factor == 1.0 && s.offset == 0.0;
      f.hex = s.name == "Crc" && !s.is_signed && f.integer;
      formats.push_back(f);
    }
    signal_formats_.push_back(std::move(formats));
  }
}

can::E2eReceiver& FrameReporter::receiver(std::string_view iface, const can::MessageDef& message) {
  std::size_t iface_index = 0;
  while (iface_index < ifaces_.size() && ifaces_[iface_index] != iface) ++iface_index;
  if (iface_index == ifaces_.size()) ifaces_.emplace_back(iface);
  const std::uint64_t key = std::uint64_t{iface_index} << 33 | std::uint64_t{message.extended} << 32 | message.id;
  return receivers_[key];
}

void FrameReporter::report(const can::CandumpLine& line, fmt::memory_buffer& out) {
  ++counts_.frames;
  const can::MessageDef* message = dbc_.find_message(line.frame.id, line.frame.extended);
  const char* e2e = nullptr;
  if (message == nullptr) {
    ++counts_.unknown;
  } else if (line.frame.remote) {
    ++counts_.remote;
  } else {
    ++counts_.decoded;
    const can::E2eVerdict verdict = receiver(line.iface, *message).check(*message, line.frame);
    if (verdict != can::E2eVerdict::kOk) ++counts_.e2e_errors;
    e2e = can::to_string(verdict);
  }
  if (format_ == Format::kJson) {
    write_json(line, message, e2e, out);
  } else {
    write_text(line, message, e2e, out);
  }
}

void FrameReporter::write_value(const can::SignalDef& signal, const SignalFormat& format, const std::uint8_t* data,
                                fmt::memory_buffer& out) const {
  auto to = std::back_inserter(out);
  if (format.hex) {
    fmt::format_to(to, "0x{:02X}", static_cast<std::uint64_t>(can::decode_raw(signal, data)));
  } else if (format.integer) {
    const std::int64_t raw = can::decode_raw(signal, data);
    if (signal.is_signed) {
      fmt::format_to(to, "{}", raw);
    } else {
      fmt::format_to(to, "{}", static_cast<std::uint64_t>(raw));
    }
  } else {
    fmt::format_to(to, "{:.{}f}", can::decode(signal, data) + 0.0, format.decimals);  // + 0.0: no "-0.000"
  }
}

// (ts) iface [T|R] Name Sig=value unit ... e2e=ok  |  (ts) iface [T|R] Name remote  |  (ts) iface [T|R] 123#DEAD unknown
void FrameReporter::write_text(const can::CandumpLine& line, const can::MessageDef* message, const char* e2e, fmt::memory_buffer& out) const {
  out.push_back('(');
  append(out, line.timestamp);
  append(out, ") ");
  append(out, line.iface);
  out.push_back(' ');
  if (line.direction != 0) {  // candump -x's T/R, where candump prints it: after the interface
    out.push_back(line.direction);
    out.push_back(' ');
  }
  if (message == nullptr) {
    append(out, line.frame_text);
    append(out, " unknown\n");
    return;
  }
  append(out, message->name);
  if (line.frame.remote) {
    append(out, " remote\n");
    return;
  }
  const auto& formats = signal_formats_[static_cast<std::size_t>(message - dbc_.messages().data())];
  for (std::size_t i = 0; i < message->signals.size(); ++i) {
    const can::SignalDef& s = message->signals[i];
    if (!can::signal_fits(s, line.frame.len)) continue;  // a short frame: only what it carries
    out.push_back(' ');
    append(out, s.name);
    out.push_back('=');
    write_value(s, formats[i], line.frame.data.data(), out);
    if (!s.unit.empty()) {
      out.push_back(' ');
      append(out, s.unit);
    }
    if (!s.value_descriptions.empty()) {
      const auto label = s.value_descriptions.find(can::decode_raw(s, line.frame.data.data()));
      if (label != s.value_descriptions.end()) fmt::format_to(std::back_inserter(out), " ({})", label->second);
    }
  }
  append(out, " e2e=");
  append(out, e2e);
  out.push_back('\n');
}

// {"t":..., "iface":..., ["direction":"T"|"R",] "id":..., "name":..., "signals":{...}, "e2e":"ok"}
void FrameReporter::write_json(const can::CandumpLine& line, const can::MessageDef* message, const char* e2e, fmt::memory_buffer& out) const {
  append(out, "{\"t\":");
  write_json_timestamp(line.timestamp, out);
  append(out, ",\"iface\":");
  write_json_string(line.iface, out);
  if (line.direction != 0) {
    append(out, ",\"direction\":\"");
    out.push_back(line.direction);
    out.push_back('"');
  }
  fmt::format_to(std::back_inserter(out), ",\"id\":{}", line.frame.id);
  if (line.frame.extended) append(out, ",\"extended\":true");
  append(out, ",\"name\":");
  if (message == nullptr) {
    append(out, "null");
  } else {
    write_json_string(message->name, out);
  }
  if (line.frame.remote) {
    append(out, ",\"remote\":true}\n");
    return;
  }
  if (message == nullptr) {
    append(out, ",\"data\":\"");
    for (std::size_t i = 0; i < line.frame.len; ++i) fmt::format_to(std::back_inserter(out), "{:02X}", line.frame.data[i]);
    append(out, "\"}\n");
    return;
  }
  append(out, ",\"signals\":{");
  const auto& formats = signal_formats_[static_cast<std::size_t>(message - dbc_.messages().data())];
  bool first = true;
  for (std::size_t i = 0; i < message->signals.size(); ++i) {
    const can::SignalDef& s = message->signals[i];
    if (!can::signal_fits(s, line.frame.len)) continue;
    if (!first) out.push_back(',');
    first = false;
    write_json_string(s.name, out);
    out.push_back(':');
    SignalFormat numeric = formats[i];
    numeric.hex = false;  // JSON has no hex numbers
    write_value(s, numeric, line.frame.data.data(), out);
  }
  append(out, "},\"e2e\":");
  write_json_string(e2e, out);
  append(out, "}\n");
}

}  // namespace lauv::tools
