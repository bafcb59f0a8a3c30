#include "trim.h"

#include <gtest/gtest.h>

#include "vehicle_fixture.h"

namespace lauv::sim {
namespace {

TEST(TrimSolver, EquilibriumHasZeroResidualAndThePapersThrust) {
  const auto& c = test::lauv_4fin();
  const TrimSolver solver(c.vehicle, c.environment);
  const auto out = solver.solve_for_delta_s(0.0, 1.55);
  ASSERT_TRUE(out.point);
  const TrimPoint& p = *out.point;
  EXPECT_LT(solver.residual(p.u_m_s, p.w_m_s, p.theta_rad, p.delta_s_rad, p.x_prop_N).norm(), 1e-9);
  // X_prop = -X_u u - X_u|u| u|u| + (W - B) sin(theta) (model notes: 9.574 N at delta_s = 0).
  EXPECT_NEAR(p.x_prop_N, 2.4 * 1.55 + 2.4 * 1.55 * 1.55 - std::sin(p.theta_rad), 1e-9);
  EXPECT_NEAR(p.x_prop_N, 9.574, 1e-3);
}

TEST(TrimSolver, InverseTrimIsConsistentWithForwardTrim) {
  const auto& c = test::lauv_4fin();
  const TrimSolver solver(c.vehicle, c.environment);
  const auto fwd = solver.solve_for_delta_s(0.015, 1.55);
  ASSERT_TRUE(fwd.point);
  const auto inv = solver.solve_for_theta(fwd.point->theta_rad, 1.55);
  ASSERT_TRUE(inv.point);
  EXPECT_NEAR(inv.point->delta_s_rad, 0.015, 1e-9);
  EXPECT_NEAR(inv.point->w_m_s, fwd.point->w_m_s, 1e-9);
}

TEST(TrimSolver, NoEquilibriumIsReportedNotInvented) {
  const auto& c = test::lauv_4fin();
  const TrimSolver solver(c.vehicle, c.environment);
  const auto out = solver.solve_for_delta_s(-0.2, 1.55);
  EXPECT_FALSE(out.point);
  EXPECT_FALSE(out.failure.empty());
}

}  // namespace
}  // namespace lauv::sim
