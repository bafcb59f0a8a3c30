// The bench check of a CAN interface from `ip -details -json link show`: parsed from what
// iproute2 prints for a real controller and for vcan, and the warnings a user gets.
#include <gtest/gtest.h>

#include "transport/can_interface_info.h"

namespace lauv::bridge {
namespace {

// In the shape iproute2 6.1 prints for a gs_usb adapter set up with `bitrate 250000` and no restart-ms
// (written after its JSON fields; vcan0's below is what this machine's UML prints, abridged).
const char* const kCan0 = R"([{"ifindex":5,"ifname":"can0","flags":["NOARP","UP","LOWER_UP","ECHO"],"mtu":16,
  "qdisc":"pfifo_fast","operstate":"UP","linkmode":"DEFAULT","group":"default","txqlen":10,"link_type":"can",
  "promiscuity":0,"min_mtu":0,"max_mtu":0,"linkinfo":{"info_kind":"can","info_data":{"ctrlmode":[],
  "state":"ERROR-PASSIVE","berr_counter":{"tx":128,"rx":0},"restart_ms":0,"bittiming":{"bitrate":250000,
  "sample_point":"0.875","tq":250,"prop_seg":6,"phase_seg1":7,"phase_seg2":2,"sjw":1,"brp":10},
  "bittiming_const":{"name":"gs_usb","tseg1":{"min":1,"max":16},"tseg2":{"min":1,"max":8},"sjw":{"min":1,"max":4},
  "brp":{"min":1,"max":1024},"brp_inc":1},"clock":40000000}},"num_tx_queues":1,"num_rx_queues":1}])";
const char* const kVcan0 = R"([{"ifindex":3,"ifname":"vcan0","flags":["NOARP","UP","LOWER_UP"],"mtu":72,
  "qdisc":"noqueue","operstate":"UNKNOWN","link_type":"can","linkinfo":{"info_kind":"vcan"}}])";

TEST(CanInterfaceInfo, ARealControllersBitRateStateAndRestartAreRead) {
  const auto info = parse_ip_link_json(kCan0);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->kind, "can");
  EXPECT_EQ(info->bitrate_bit_s, 250000);
  EXPECT_EQ(info->state, "ERROR-PASSIVE");
  EXPECT_EQ(info->restart_ms, 0);
}

TEST(CanInterfaceInfo, ABitRateOtherThanTheDbcsABadStateAndNoRestartAreEachSaid) {
  const auto warnings = can_interface_warnings(*parse_ip_link_json(kCan0), 500000, "can0");
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_EQ(warnings[0], "can0 runs at 250000 bit/s but the DBC says 500000 bit/s: no node on this bus will understand the other");
  EXPECT_NE(warnings[1].find("ERROR-PASSIVE"), std::string::npos);
  EXPECT_NE(warnings[2].find("restart-ms 0"), std::string::npos);
  CanInterfaceInfo good{"can", 500000, "ERROR-ACTIVE", 100};
  EXPECT_TRUE(can_interface_warnings(good, 500000, "can0").empty());
  good.bitrate_bit_s = 0;  // bit timing never set
  ASSERT_EQ(can_interface_warnings(good, 500000, "can0").size(), 1u);
  EXPECT_NE(can_interface_warnings(good, 500000, "can0")[0].find("ip link set can0 type can bitrate 500000"), std::string::npos);
}

TEST(CanInterfaceInfo, VcanHasNothingToCheckAndGarbageIsNoInfo) {
  const auto vcan = parse_ip_link_json(kVcan0);
  ASSERT_TRUE(vcan);
  EXPECT_EQ(vcan->kind, "vcan");
  EXPECT_TRUE(can_interface_warnings(*vcan, 500000, "vcan0").empty());
  EXPECT_FALSE(parse_ip_link_json(""));
  EXPECT_FALSE(parse_ip_link_json("Device \"can9\" does not exist."));
  EXPECT_FALSE(parse_ip_link_json("[]"));
  EXPECT_FALSE(read_can_interface_info("can0; rm -rf /"));  // never reaches a shell
  EXPECT_FALSE(read_can_interface_info("an-interface-name-too-long"));
}

}  // namespace
}  // namespace lauv::bridge
