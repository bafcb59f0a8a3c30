// Request -> reply latency: first reply after a request and before the next one.
#include "analysis/pair_latency.h"

#include <gtest/gtest.h>

#include "dbc.h"
#include "test_paths.h"

namespace lauv::bridge::analysis {
namespace {

const can::Database& lauv_dbc() {
  static const can::Database db = can::Database::load_file(test::source_path("can-defs/lauv.dbc"));
  return db;
}

TEST(PairLatency, AnsweredUnansweredAndUnsolicited) {
  const std::string text =
      "(10.000000) vcan0 012#00\n"   // request
      "(10.005000) vcan0 060#00\n"   // reply after 5 ms
      "(10.100000) vcan0 012#00\n"   // request
      "(10.101000) vcan1 060#00\n"   // other bus: no answer
      "(10.107000) vcan0 060#00\n"   // reply after 7 ms
      "(10.150000) vcan0 060#00\n"   // unsolicited
      "(10.200000) vcan0 012#00\n"   // unanswered (next request comes first)
      "(10.300000) vcan0 012#00\n"   // request
      "(10.302000) vcan0 060#00\n"   // reply after 2 ms
      "(10.400000) vcan0 012#00\n";  // unanswered (end of capture)
  const Capture capture = parse_capture(text, "pairs.log");
  const PairLatency p = compute_pair_latency(capture, capture.frames, parse_pair_spec("012:060", nullptr));
  EXPECT_EQ(p.requests, 5u);
  EXPECT_EQ(p.answered, 3u);
  EXPECT_EQ(p.unanswered, 2u);
  EXPECT_EQ(p.unsolicited_replies, 2u);  // the vcan1 one and the one at 10.150
  EXPECT_DOUBLE_EQ(p.p50_s, 0.005);      // sorted 2 5 7 ms: rank 2
  EXPECT_DOUBLE_EQ(p.p99_s, 0.007);
  EXPECT_DOUBLE_EQ(p.max_s, 0.007);
  EXPECT_NEAR(p.mean_s, 0.014 / 3.0, 1e-15);
}

TEST(PairSpec, NamesFromTheDbcAndHexIds) {
  const PairSpec by_name = parse_pair_spec("OBC_LblPingReq:LBL_Range", &lauv_dbc());
  EXPECT_EQ(by_name.request.id, 18u);
  EXPECT_EQ(by_name.reply.id, 96u);
  EXPECT_EQ(by_name.reply.label, "LBL_Range");
  const PairSpec by_id = parse_pair_spec("0x12:060", &lauv_dbc());
  EXPECT_EQ(by_id.request.id, 0x12u);
  EXPECT_FALSE(by_id.request.extended);
  EXPECT_EQ(by_id.request.label, "OBC_LblPingReq");  // named from the DBC
  const PairSpec extended = parse_pair_spec("18FF0001:800", nullptr);
  EXPECT_TRUE(extended.request.extended);
  EXPECT_TRUE(extended.reply.extended);  // above 0x7FF
}

TEST(PairSpec, BadSpecsAreRejected) {
  EXPECT_THROW(parse_pair_spec("012", nullptr), std::invalid_argument);
  EXPECT_THROW(parse_pair_spec("012:060:070", nullptr), std::invalid_argument);
  EXPECT_THROW(parse_pair_spec("012:012", nullptr), std::invalid_argument);
  EXPECT_THROW(parse_pair_spec("LBL_Range:012", nullptr), std::invalid_argument);  // a name needs the DBC
  EXPECT_THROW(parse_pair_spec("NoSuchMessage:012", &lauv_dbc()), std::invalid_argument);
  EXPECT_THROW(parse_pair_spec("123456789:012", nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace lauv::bridge::analysis
