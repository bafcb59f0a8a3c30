// The DBC grammar on small texts: the statements real files carry, what is skipped, and
// name-based addressing with a second DBC of other IDs, scaling and layout.
#include <gtest/gtest.h>

#include "can_test_helpers.h"
#include "dbc.h"
#include "e2e.h"
#include "test_paths.h"

namespace lauv::can {
namespace {

TEST(DbcParser, ReadsAllStatementKindsAndSkipsTheUnknown) {
  const Database db = Database::parse(R"(VERSION ""

NS_ :
	NS_DESC_
	CM_
	SIG_GROUP_

BS_:

BU_: Ecu Dash Vector__XXX

VAL_TABLE_ OnOff 1 "On" 0 "Off" ;

BO_ 2147484672 Ext_Status: 6 Ecu
 SG_ Speed : 0|16@1+ (0.01,0) [0|655.35] "km/h" Dash, Vector__XXX
 SG_ Gear : 19|4@0- (1,0) [-8|7] "" Dash

BO_TX_BU_ 2147484672 : Ecu,Dash;
SIG_GROUP_ 2147484672 Grp 1 : Speed Gear;
EV_ EnvThing: 0 [0|1] "" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;

BO_ 100 Plain: 1 Dash
 SG_ Flag : 0|1@1+ (1,0) [0|1] "" Ecu

BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX
 SG_ Orphan : 0|8@1+ (1,0) [0|0] "" Vector__XXX

CM_ "Line one
line two with \"quotes\" and a back\slash";
CM_ BU_ Ecu "The engine ECU";
CM_ BO_ 2147484672 "Extended status";
CM_ SG_ 2147484672 Speed "Wheel speed,
averaged";
CM_ SG_ 3221225472 Orphan "not on the bus";
CM_ EV_ EnvThing "ignored";
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;
BA_DEF_ BO_ "GenMsgSendType" ENUM "Cyclic","Event","IfActive";
BA_DEF_ BU_ "NodeNumber" INT 0 255;
BA_DEF_ SG_ "GenSigStartValue" FLOAT -1E+010 1E+010;
BA_DEF_  "DBName" STRING ;
BA_DEF_DEF_ "GenMsgCycleTime" 0;
BA_DEF_DEF_ "GenMsgSendType" "Cyclic";
BA_DEF_DEF_ "DBName" "";
BA_ "DBName" "demo";
BA_ "GenMsgCycleTime" BO_ 2147484672 10;
BA_ "GenMsgSendType" BO_ 2147484672 2;
BA_ "GenMsgSendType" BO_ 100 "Event";
BA_ "NodeNumber" BU_ Dash 42;
BA_ "GenSigStartValue" SG_ 2147484672 Speed 3.5;
VAL_ 2147484672 Gear -1 "Reverse" 0 "Neutral" 1 "First" ;
VAL_ EnvThing 0 "a" 1 "b" ;
SIG_VALTYPE_ 100 Flag : 0;
)",
                                      "demo.dbc");
  EXPECT_EQ(db.bitrate_bit_s(), 0u);
  EXPECT_EQ(db.version(), "");
  EXPECT_EQ(db.comment(), "Line one\nline two with \"quotes\" and a back\\slash");
  ASSERT_EQ(db.nodes().size(), 3u);
  EXPECT_EQ(db.find_node("Ecu")->comment, "The engine ECU");
  EXPECT_EQ(db.find_node("Dash")->node_number, 42);
  EXPECT_FALSE(db.find_node("Ecu")->node_number.has_value());
  EXPECT_EQ(db.value_tables().at("OnOff").at(1), "On");

  ASSERT_EQ(db.messages().size(), 2u);  // the independent-signals pseudo-message is not on the bus
  const MessageDef& ext = db.message("Ext_Status");
  EXPECT_TRUE(ext.extended);
  EXPECT_EQ(ext.id, 0x400u);
  EXPECT_EQ(ext.length, 6);
  EXPECT_EQ(ext.transmitter, "Ecu");
  EXPECT_EQ(ext.comment, "Extended status");
  EXPECT_EQ(ext.cycle_time_ms, 10u);
  EXPECT_EQ(ext.send_type, "IfActive");
  EXPECT_EQ(db.find_message(0x400, true), &ext);
  EXPECT_EQ(db.find_message(0x400, false), nullptr);

  const SignalDef& speed = ext.signal("Speed");
  EXPECT_EQ(speed.comment, "Wheel speed,\naveraged");
  EXPECT_EQ(speed.receivers, (std::vector<std::string>{"Dash", "Vector__XXX"}));
  EXPECT_EQ(speed.unit, "km/h");
  const SignalDef& gear = ext.signal("Gear");
  EXPECT_EQ(gear.byte_order, ByteOrder::kMotorola);
  EXPECT_TRUE(gear.is_signed);
  EXPECT_DOUBLE_EQ(gear.minimum, -8);
  EXPECT_EQ(gear.value_descriptions.at(-1), "Reverse");

  const MessageDef& plain = db.message("Plain");
  EXPECT_EQ(plain.send_type, "Event");
  EXPECT_FALSE(plain.cycle_time_ms.has_value());
  EXPECT_EQ(plain.signals.size(), 1u);
}

// The bit rate as the network attribute most readers know (canmatrix, Vector's templates), with or
// without the BS_ line; when both are there they must say the same.
TEST(DbcParser, BitRateFromTheBaudrateAttribute) {
  const Database db = Database::parse("BS_:\nBU_: A\nBO_ 1 M: 8 A\nBA_DEF_ \"Baudrate\" INT 1000 1000000;\n"
                                      "BA_DEF_DEF_ \"Baudrate\" 125000;\nBA_ \"Baudrate\" 250000;\n",
                                      "baud.dbc");
  EXPECT_EQ(db.bitrate_bit_s(), 250000u);
}

TEST(DbcParser, BitRateFromBothBsAndBaudrateWhenTheyAgree) {
  const Database db = Database::parse("BS_: 500000\nBU_: A\nBO_ 1 M: 8 A\nBA_ \"Baudrate\" 500000;\n", "both.dbc");
  EXPECT_EQ(db.bitrate_bit_s(), 500000u);
}

TEST(DbcParser, BitRateBsAndBaudrateThatDisagreeAreAnErrorNamingBothLines) {
  try {
    Database::parse("BS_: 500000\nBU_: A\nBO_ 1 M: 8 A\n\nBA_ \"Baudrate\" 250000;\n", "clash.dbc");
    FAIL() << "accepted two bit rates";
  } catch (const DbcError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_STREQ(e.what(), "clash.dbc:5: BA_ \"Baudrate\" 250000 bit/s contradicts BS_: 500000 on line 1");
  }
}

TEST(DbcParser, BaudrateThatIsNotAWholeNumberIsAnError) {
  EXPECT_THROW(Database::parse("BU_: A\nBO_ 1 M: 8 A\nBA_ \"Baudrate\" \"fast\";\n", "bad.dbc"), DbcError);
  EXPECT_THROW(Database::parse("BU_: A\nBO_ 1 M: 8 A\nBA_ \"Baudrate\" 500000.5;\n", "bad.dbc"), DbcError);
}

// A Baudrate on a message or node is some other attribute that happens to share the name.
TEST(DbcParser, BaudrateOnAnObjectIsNotTheBusBitRate) {
  const Database db = Database::parse("BS_: 500000\nBU_: A\nBO_ 1 M: 8 A\nBA_ \"Baudrate\" BU_ A 9600;\n", "obj.dbc");
  EXPECT_EQ(db.bitrate_bit_s(), 500000u);
}

TEST(DbcParser, BitTimingWithRegisters) {
  const Database db = Database::parse("BS_: 250000 : 12,34\nBU_: A\nBO_ 1 M: 8 A\n", "bs.dbc");
  EXPECT_EQ(db.bitrate_bit_s(), 250000u);
  EXPECT_EQ(db.nodes().size(), 1u);
}

TEST(DbcParser, NewSymbolsListEndsAtTheNextStatementEvenIndented) {
  const Database db = Database::parse("NS_ :\n\tCM_\n\tBA_\n  BS_: 125000\n  BU_: A B\nBO_ 1 M: 8 A\n", "ns.dbc");
  EXPECT_EQ(db.bitrate_bit_s(), 125000u);
  EXPECT_EQ(db.nodes().size(), 2u);
}

// A DBC with only the pseudo-message of unassigned signals is valid (and defines nothing on
// the bus); without any BO_ it is refused (DbcErrors.NotADbcAtAll).
TEST(DbcParser, OnlyIndependentSignalsIsAnEmptyDatabase) {
  const Database db = Database::parse("BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n", "empty.dbc");
  EXPECT_TRUE(db.messages().empty());
  EXPECT_TRUE(db.nodes().empty());
  EXPECT_EQ(db.source(), "empty.dbc");
}

TEST(DbcParser, ReceiversMaySeparateBySpaces) {
  const Database db = Database::parse(R"(
BO_ 1 M: 8 A
 SG_ X : 0|8@1+ (1,0) [0|0] "" B C
 SG_ Y : 8|8@1+ (1,0) [0|0] "" D
)",
                                      "r.dbc");
  EXPECT_EQ(db.message("M").signal("X").receivers, (std::vector<std::string>{"B", "C"}));
  EXPECT_EQ(db.message("M").signal("Y").receivers, std::vector<std::string>{"D"});
}

// A DBC with the same names, other IDs, scaling and layout (Motorola, other factors).
constexpr const char* kRelaidEuler = R"(
BO_ 1300 AHRS_Euler: 8 AHRS
 SG_ Crc : 7|8@0+ (1,0) [0|255] "" OBC
 SG_ Counter : 11|4@0+ (1,0) [0|15] "" OBC
 SG_ Roll : 23|16@0- (0.001,0.5) [-3.1416|3.1416] "rad" OBC
 SG_ Pitch : 39|12@0- (0.002,0) [-1.5708|1.5708] "rad" OBC
 SG_ Yaw : 43|16@0+ (0.0002,-3.2) [-3.1416|3.1416] "rad" OBC
)";

// What a twin does: everything by name.
CanFrame write_euler(const Database& db, double roll, double pitch, double yaw, std::uint8_t counter) {
  const MessageDef& m = db.message("AHRS_Euler");
  CanFrame f = make_frame(m);
  EXPECT_TRUE(encode(m.signal("Roll"), roll, f.data.data()));
  EXPECT_TRUE(encode(m.signal("Pitch"), pitch, f.data.data()));
  EXPECT_TRUE(encode(m.signal("Yaw"), yaw, f.data.data()));
  seal(m, f, counter);
  return f;
}

TEST(DbcParser, SameNamesOtherLayoutDecodesByName) {
  const Database lauv = Database::load_file(lauv::test::source_path("can-defs/lauv.dbc"));
  const Database relaid = Database::parse(kRelaidEuler, "relaid.dbc");
  const CanFrame a = write_euler(lauv, 0.25, -0.5, 1.5, 3);
  const CanFrame b = write_euler(relaid, 0.25, -0.5, 1.5, 3);
  EXPECT_EQ(a.id, 32u);
  EXPECT_EQ(b.id, 1300u);
  EXPECT_EQ(b.len, 8);
  EXPECT_NE(test::hex(a.data), test::hex(b.data));
  // Roll raw (0.25 - 0.5) / 0.001 = -250 = 0xFF06 in bytes 2-3; Pitch -250 = 0xF06 (12 bits) from byte 4;
  // Yaw (1.5 + 3.2) / 0.0002 = 23500 = 0x5BCC from bit 43 (low nibble of byte 5) on; Counter 3 in byte 1's low nibble.
  EXPECT_EQ(test::hex(b.data).substr(2), "03FF06F065BCC0");  // byte 0 is the CRC
  for (const Database* db : {&lauv, &relaid}) {
    const CanFrame& f = db == &lauv ? a : b;
    const MessageDef* m = db->find_message(f.id, f.extended);
    ASSERT_NE(m, nullptr);
    EXPECT_NEAR(decode(m->signal("Roll"), f.data.data()), 0.25, 1e-12);
    EXPECT_NEAR(decode(m->signal("Pitch"), f.data.data()), -0.5, 1e-12);
    EXPECT_NEAR(decode(m->signal("Yaw"), f.data.data()), 1.5, 1e-12);
    EXPECT_EQ(decode_raw(m->signal("Counter"), f.data.data()), 3);
    E2eReceiver receiver;
    EXPECT_EQ(receiver.check(*m, f), E2eVerdict::kOk);
  }
}

}  // namespace
}  // namespace lauv::can
