// Period statistics on synthetic timestamps with known periods, jitter, gaps and bursts.
#include "analysis/period_statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lauv::bridge::analysis {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(NearestRank, IsTheKthSmallestWithKCeilOfQTimesN) {
  const std::vector<std::int64_t> v{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(nearest_rank(v, 0.5), 5);
  EXPECT_EQ(nearest_rank(v, 0.51), 6);
  EXPECT_EQ(nearest_rank(v, 0.99), 10);
  EXPECT_EQ(nearest_rank(v, 0.1), 1);
  EXPECT_EQ(nearest_rank(v, 0.0), 1);
  EXPECT_EQ(nearest_rank(v, 1.0), 10);
  EXPECT_EQ(nearest_rank(std::vector<std::int64_t>{}, 0.5), 0);
}

TEST(PeriodStatistics, GapsBurstsAndOrderStatistics) {
  // Periods 10 10 20 10 3 7 35 10 ms against a 10 ms cycle: gaps 20 (1 missing) and
  // 35 (round(3.5) - 1 = 3 missing), burst 3.
  const std::vector<std::int64_t> t{0, 10 * kMs, 20 * kMs, 40 * kMs, 50 * kMs, 53 * kMs, 60 * kMs, 95 * kMs, 105 * kMs};
  const PeriodStatistics s = compute_period_statistics(t, 10 * kMs);
  EXPECT_EQ(s.frames, 9u);
  EXPECT_EQ(s.periods, 8u);
  EXPECT_EQ(s.gaps, 2u);
  EXPECT_EQ(s.missing_frames, 4u);
  EXPECT_EQ(s.bursts, 1u);
  EXPECT_DOUBLE_EQ(s.mean_s, 0.013125);
  EXPECT_DOUBLE_EQ(s.min_s, 0.003);
  EXPECT_DOUBLE_EQ(s.max_s, 0.035);
  EXPECT_DOUBLE_EQ(s.p50_s, 0.010);  // sorted 3 7 10 10 10 10 20 35: rank 4
  EXPECT_DOUBLE_EQ(s.p99_s, 0.035);  // rank 8
  EXPECT_DOUBLE_EQ(s.p999_s, 0.035);
  EXPECT_NEAR(s.stddev_s, std::sqrt(88.109375) * 1e-3, 1e-15);  // sum of squared deviations 704.875 ms^2 / 8
  ASSERT_TRUE(s.nominal_s);
  EXPECT_DOUBLE_EQ(*s.nominal_s, 0.010);
}

TEST(PeriodStatistics, ThresholdsAreStrict) {
  // 15 ms = 1.5 x nominal is no gap, 5 ms = 0.5 x nominal no burst; 15.001 ms is a gap of 1.
  const std::vector<std::int64_t> t{0, 15 * kMs, 20 * kMs, 35 * kMs + 1000};
  const PeriodStatistics s = compute_period_statistics(t, 10 * kMs);
  EXPECT_EQ(s.gaps, 1u);
  EXPECT_EQ(s.missing_frames, 1u);
  EXPECT_EQ(s.bursts, 0u);
  const std::vector<std::int64_t> burst{0, 10 * kMs, 15 * kMs - 1};
  EXPECT_EQ(compute_period_statistics(burst, 10 * kMs).bursts, 1u);
}

TEST(PeriodStatistics, SymmetricJitter) {
  // 1000 periods alternating 9 and 11 ms: mean 10, stddev exactly 1 ms, p50 9, p99 11.
  std::vector<std::int64_t> t{0};
  for (int i = 0; i < 1000; ++i) t.push_back(t.back() + (i % 2 == 0 ? 9 : 11) * kMs);
  const PeriodStatistics s = compute_period_statistics(t, 10 * kMs);
  EXPECT_EQ(s.periods, 1000u);
  EXPECT_DOUBLE_EQ(s.mean_s, 0.010);
  EXPECT_NEAR(s.stddev_s, 0.001, 1e-15);
  EXPECT_DOUBLE_EQ(s.p50_s, 0.009);   // rank 500 of 500 x 9, 500 x 11
  EXPECT_DOUBLE_EQ(s.p99_s, 0.011);   // rank 990
  EXPECT_DOUBLE_EQ(s.p999_s, 0.011);  // rank 999
  EXPECT_EQ(s.gaps, 0u);
  EXPECT_EQ(s.bursts, 0u);
}

TEST(PeriodStatistics, WithoutNominalNoGapsAreJudged) {
  const std::vector<std::int64_t> t{0, 10 * kMs, 100 * kMs};
  const PeriodStatistics s = compute_period_statistics(t, std::nullopt);
  EXPECT_FALSE(s.nominal_s);
  EXPECT_EQ(s.gaps, 0u);
  EXPECT_EQ(s.missing_frames, 0u);
  EXPECT_DOUBLE_EQ(s.max_s, 0.090);
}

TEST(PeriodStatistics, OneFrameHasNoPeriods) {
  const std::vector<std::int64_t> t{42};
  const PeriodStatistics s = compute_period_statistics(t, 10 * kMs);
  EXPECT_EQ(s.frames, 1u);
  EXPECT_EQ(s.periods, 0u);
  EXPECT_EQ(s.max_s, 0.0);
}

}  // namespace
}  // namespace lauv::bridge::analysis
