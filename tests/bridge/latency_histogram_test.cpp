#include "timing/latency_histogram.h"

#include <gtest/gtest.h>

namespace lauv::bridge {
namespace {

TEST(LatencyHistogram, QuantilesWithinOneBucket) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.record(i * 1e-6);  // 1 us .. 1 ms uniformly
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_DOUBLE_EQ(h.max_s(), 1e-3);
  EXPECT_NEAR(h.mean_s(), 500.5e-6, 1e-12);
  // Bucket edges are 10^(1/10) apart: the reported quantile is its bucket's upper edge.
  EXPECT_GE(h.quantile_s(0.5), 500e-6);
  EXPECT_LE(h.quantile_s(0.5), 500e-6 * 1.26);
  EXPECT_GE(h.quantile_s(0.99), 990e-6);
  EXPECT_LE(h.quantile_s(0.99), 1e-3);
  EXPECT_DOUBLE_EQ(h.quantile_s(1.0), 1e-3);
}

TEST(LatencyHistogram, EarlyAndHugeValues) {
  LatencyHistogram h;
  h.record(-0.001);  // early: counts in the lowest bucket
  h.record(5.0);
  EXPECT_EQ(h.count(), 2u);
  EXPECT_DOUBLE_EQ(h.quantile_s(0.5), 1e-6);
  EXPECT_DOUBLE_EQ(h.quantile_s(1.0), 5.0);
}

}  // namespace
}  // namespace lauv::bridge
