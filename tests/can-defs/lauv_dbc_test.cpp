// Facts of the shipped bus definition, can-defs/lauv.dbc, as the parser reads them.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "dbc.h"
#include "lauv_version.h"
#include "test_paths.h"

namespace lauv::can {
namespace {

const Database& lauv_dbc() {
  static const Database db = Database::load_file(lauv::test::source_path("can-defs/lauv.dbc"));
  return db;
}

TEST(DbcLauvFile, LoadsWithBitrateVersionAndBusComment) {
  const Database& db = lauv_dbc();
  EXPECT_EQ(db.bitrate_bit_s(), 500000u);
  EXPECT_EQ(db.version(), "lauv-hil " LAUV_HIL_VERSION);  // the one version: project(VERSION) in CMakeLists.txt
  EXPECT_EQ(db.messages().size(), 20u);
  EXPECT_NE(db.comment().find("AUTOSAR CRC-8H2F; check value over '123456789' is 0xDF"), std::string::npos);
  EXPECT_EQ(db.source(), lauv::test::source_path("can-defs/lauv.dbc"));
}

// Portable notation (issue 14): some readers drop signals whose factor is written 1E-008, others
// ignore BS_; the file says the bit rate in both ways and GenMsgSendType is the usual ENUM.
TEST(DbcLauvFile, WritesNumbersInDecimalAndTheBitRateAsAnAttributeToo) {
  std::ifstream in(lauv::test::source_path("can-defs/lauv.dbc"));
  std::stringstream text;
  text << in.rdbuf();
  const std::regex exponent(R"([0-9][eE][-+]?[0-9])");
  std::string line;
  int line_number = 0;
  while (std::getline(text, line)) {
    ++line_number;
    if (line.rfind(" SG_ ", 0) == 0 || line.rfind("BA_", 0) == 0) {
      EXPECT_FALSE(std::regex_search(line, exponent)) << "line " << line_number << ": " << line;
    }
  }
  const std::string all = text.str();
  EXPECT_NE(all.find("\nBS_: 500000\n"), std::string::npos);
  EXPECT_NE(all.find("\nBA_ \"Baudrate\" 500000;\n"), std::string::npos);
  EXPECT_NE(all.find("\nBA_DEF_ BO_ \"GenMsgSendType\" ENUM \"Cyclic\",\"Event\""), std::string::npos);
  const Database& db = lauv_dbc();
  EXPECT_EQ(db.message("AHRS_MagField").signal("MagX").factor, 1e-8);
  EXPECT_EQ(db.message("LBL_Range").signal("TravelTime").factor, 1e-6);
  EXPECT_EQ(db.message("GPS_FixLatitude").signal("Latitude").factor, 1e-7);
}

TEST(DbcLauvFile, EveryMessageHasCounterAndCrcInTheSamePlace) {
  for (const MessageDef& m : lauv_dbc().messages()) {
    SCOPED_TRACE(m.name);
    EXPECT_FALSE(m.extended);
    EXPECT_EQ(m.length, 8);
    const SignalDef& counter = m.signal("Counter");
    EXPECT_EQ(counter.start_bit, 52u);
    EXPECT_EQ(counter.length, 4u);
    const SignalDef& crc = m.signal("Crc");
    EXPECT_EQ(crc.start_bit, 56u);
    EXPECT_EQ(crc.length, 8u);
    EXPECT_EQ(crc.byte_order, ByteOrder::kIntel);
    EXPECT_FALSE(crc.is_signed);
  }
}

TEST(DbcLauvFile, CycleTimesAndSendTypes) {
  const Database& db = lauv_dbc();
  EXPECT_EQ(db.message("AHRS_Euler").cycle_time_ms, 20u);
  EXPECT_EQ(db.message("AHRS_MagField").cycle_time_ms, 100u);
  EXPECT_EQ(db.message("MCU_ThrusterStatus").cycle_time_ms, 100u);
  EXPECT_EQ(db.message("SCU_FinStatus").cycle_time_ms, 50u);
  EXPECT_EQ(db.message("OBC_ThrusterCmd").cycle_time_ms, 100u);
  EXPECT_EQ(db.message("OBC_FinCmd").cycle_time_ms, 50u);
  EXPECT_EQ(db.message("GPS_FixLatitude").cycle_time_ms, 1000u);
  EXPECT_EQ(db.message("GPS_FixLongitude").cycle_time_ms, 1000u);
  for (const char* hb : {"MCU_Heartbeat", "SCU_Heartbeat", "AHRS_Heartbeat", "DEPTH_Heartbeat", "LBL_Heartbeat", "GPS_Heartbeat"}) {
    EXPECT_EQ(db.message(hb).cycle_time_ms, 1000u) << hb;
  }
  EXPECT_FALSE(db.message("OBC_LblPingReq").cycle_time_ms.has_value());
  EXPECT_EQ(db.message("OBC_LblPingReq").send_type, "Event");
  EXPECT_EQ(db.message("OBC_NodeCmd").send_type, "Event");
  EXPECT_EQ(db.message("LBL_Range").send_type, "Event");
  EXPECT_EQ(db.message("AHRS_Euler").send_type, "");  // only what BA_ gives
}

TEST(DbcLauvFile, IdsTransmittersAndReceivers) {
  const Database& db = lauv_dbc();
  const MessageDef& euler = db.message("AHRS_Euler");
  EXPECT_EQ(euler.id, 32u);
  EXPECT_EQ(euler.transmitter, "AHRS");
  EXPECT_EQ(db.find_message(32), &euler);
  EXPECT_EQ(db.find_message(32, true), nullptr);
  EXPECT_EQ(db.find_message(0x123), nullptr);
  EXPECT_EQ(db.find_message("NoSuchMessage"), nullptr);
  EXPECT_EQ(db.message("MCU_ThrusterStatus").transmitter, "MCU");
  EXPECT_EQ(db.message("OBC_FinCmd").transmitter, "OBC");
  EXPECT_EQ(db.message("GPS_Heartbeat").id, 0x706u);
  EXPECT_EQ(db.message("OBC_NodeCmd").signal("TargetNode").receivers,
            (std::vector<std::string>{"MCU", "SCU", "AHRS", "DEPTH", "LBL", "GPS"}));
  EXPECT_EQ(db.message("OBC_FinCmd").signal("Fin2Angle").receivers, std::vector<std::string>{"SCU"});
}

TEST(DbcLauvFile, SignalLayoutAndScaling) {
  const Database& db = lauv_dbc();
  const SignalDef& pitch = db.message("AHRS_Euler").signal("Pitch");
  EXPECT_EQ(pitch.start_bit, 16u);
  EXPECT_EQ(pitch.length, 16u);
  EXPECT_TRUE(pitch.is_signed);
  EXPECT_DOUBLE_EQ(pitch.factor, 0.0001);
  EXPECT_DOUBLE_EQ(pitch.minimum, -1.5708);
  EXPECT_DOUBLE_EQ(pitch.maximum, 1.5708);
  EXPECT_EQ(pitch.unit, "rad");
  const SignalDef& mag = db.message("AHRS_MagField").signal("MagX");
  EXPECT_DOUBLE_EQ(mag.factor, 1e-8);
  EXPECT_EQ(mag.unit, "T");
  const SignalDef& temperature = db.message("MCU_ThrusterStatus").signal("Temperature");
  EXPECT_DOUBLE_EQ(temperature.offset, -40);
  EXPECT_FALSE(temperature.is_signed);
  EXPECT_EQ(temperature.unit, "degC");
  EXPECT_THROW(db.message("AHRS_Euler").signal("Heading"), std::out_of_range);
  EXPECT_THROW(db.message("AHRS_Attitude"), std::out_of_range);
}

TEST(DbcLauvFile, NodesAndNodeNumbers) {
  const Database& db = lauv_dbc();
  std::vector<std::string> names;
  for (const NodeDef& n : db.nodes()) names.push_back(n.name);
  EXPECT_EQ(names, (std::vector<std::string>{"OBC", "MCU", "SCU", "AHRS", "DEPTH", "LBL", "GPS"}));
  const std::vector<std::pair<std::string, int>> numbers = {{"OBC", 0}, {"MCU", 1}, {"SCU", 2}, {"AHRS", 3},
                                                            {"DEPTH", 4}, {"LBL", 5}, {"GPS", 6}};
  for (const auto& [name, number] : numbers) {
    ASSERT_NE(db.find_node(name), nullptr) << name;
    EXPECT_EQ(db.find_node(name)->node_number, number) << name;
    // Heartbeats at 0x700 + node number.
    if (number > 0) {
      EXPECT_EQ(db.message(name + "_Heartbeat").id, 0x700u + static_cast<unsigned>(number));
    }
  }
  EXPECT_EQ(db.find_node("ROV"), nullptr);
}

TEST(DbcLauvFile, ValueTablesAndValueDescriptions) {
  const Database& db = lauv_dbc();
  ASSERT_EQ(db.value_tables().count("NodeState"), 1u);
  EXPECT_EQ(db.value_tables().at("NodeState"), (std::map<std::int64_t, std::string>{{0, "Booting"}, {1, "Operational"}, {2, "Error"}}));
  EXPECT_EQ(db.value_tables().at("Enable"), (std::map<std::int64_t, std::string>{{0, "Disabled"}, {1, "Enabled"}}));
  EXPECT_EQ(db.message("OBC_NodeCmd").signal("Command").value_descriptions,
            (std::map<std::int64_t, std::string>{{1, "Reset"}, {2, "SetReportPeriod"}}));
  EXPECT_EQ(db.message("OBC_NodeCmd").signal("TargetNode").value_descriptions.at(255), "All");
  EXPECT_EQ(db.message("GPS_FixLatitude").signal("FixType").value_descriptions.at(3), "Fix3D");
  EXPECT_EQ(db.message("LBL_Heartbeat").signal("State").value_descriptions.at(1), "Operational");
  EXPECT_TRUE(db.message("AHRS_Euler").signal("Roll").value_descriptions.empty());
}

TEST(DbcLauvFile, Comments) {
  const Database& db = lauv_dbc();
  EXPECT_EQ(db.find_node("MCU")->comment, "Motor controller of the single thruster (node 1).");
  EXPECT_EQ(db.message("AHRS_Euler").comment, "Euler angles, ZYX, NED.");
  EXPECT_EQ(db.message("OBC_ThrusterCmd").signal("Enable").comment, "0 stops the motor (FaultDisabled).");
  EXPECT_EQ(db.message("GPS_FixLatitude").signal("FixType").comment, "0 no fix, 2 2D, 3 3D.");
  EXPECT_EQ(db.message("AHRS_Rates").comment, "");
}

TEST(DbcLauvFile, NoTwoSignalsOfAMessageShareABit) {
  for (const MessageDef& m : lauv_dbc().messages()) {
    std::uint64_t used = 0;
    for (const SignalDef& s : m.signals) {
      ASSERT_EQ(s.byte_order, ByteOrder::kIntel);
      const std::uint64_t bits = (s.length == 64 ? ~0ull : (1ull << s.length) - 1) << s.start_bit;
      EXPECT_EQ(used & bits, 0u) << m.name << "." << s.name;
      used |= bits;
    }
  }
}

}  // namespace
}  // namespace lauv::can
