// lauv_dbc_dump DBC: the project's own parse of a DBC as one JSON object (messages, signals,
// bit rate, version), for comparing with other readers (tests/can-defs/canmatrix_compare.py).
#include <cstdio>
#include <exception>

#include <nlohmann/json.hpp>

#include "dbc.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: lauv_dbc_dump DBC\n");
    return 2;
  }
  try {
    const lauv::can::Database db = lauv::can::Database::load_file(argv[1]);
    nlohmann::ordered_json out;
    out["version"] = db.version();
    out["bitrate_bit_s"] = db.bitrate_bit_s();
    out["nodes"] = nlohmann::json::array();
    for (const auto& n : db.nodes()) out["nodes"].push_back(n.name);
    out["messages"] = nlohmann::json::array();
    for (const auto& m : db.messages()) {
      nlohmann::ordered_json jm;
      jm["id"] = m.id;
      jm["extended"] = m.extended;
      jm["name"] = m.name;
      jm["length"] = m.length;
      jm["transmitter"] = m.transmitter;
      jm["cycle_time_ms"] = m.cycle_time_ms.value_or(0);
      jm["send_type"] = m.send_type;
      jm["signals"] = nlohmann::json::array();
      for (const auto& s : m.signals) {
        jm["signals"].push_back({{"name", s.name},
                                 {"start_bit", s.start_bit},
                                 {"length", s.length},
                                 {"little_endian", s.byte_order == lauv::can::ByteOrder::kIntel},
                                 {"signed", s.is_signed},
                                 {"factor", s.factor},
                                 {"offset", s.offset},
                                 {"minimum", s.minimum},
                                 {"maximum", s.maximum},
                                 {"unit", s.unit},
                                 {"receivers", s.receivers}});
      }
      out["messages"].push_back(jm);
    }
    std::printf("%s\n", out.dump(1).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lauv_dbc_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
