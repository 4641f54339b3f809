// The paper's experiment against its Table 3 (position RSME ratios as the README reports them,
// same order) and Section 5's gain rules.
#include "cpmsim/study/paper.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace cpmsim {
namespace {

TEST(Paper, Table3AsPrinted) {
  const auto& t = paper_table3();
  EXPECT_EQ(t[0].kp, 12691.0);
  EXPECT_EQ(t[1].kp, 8507.0);
  EXPECT_EQ(t[2].kp, 7053.0);
  // Section 5.3: Kd = floor(120 N / e_dot0) with e_dot0 = 0.175 pi / 2; critical damping for
  // computed torque, Kp = Kd^2 / 4 (eq. 46).
  const double ed0 = 0.175 * 3.14159265358979323846 / 2;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(t[i].kd, std::floor(120.0 / ed0));
  EXPECT_EQ(t[3].kp, t[3].kd * t[3].kd / 4);
}

// Position RSME over Table 3's, per controller. The paper states neither the posture nor the
// integrator nor the sample times, so nothing bounds these ratios a priori; the bands are the
// agreement the README reports for the default posture (1.069, 1.163, 1.060, 0.865) with a margin
// of 0.02 either way. That margin is 8 times what the paper's unstated choices can move them
// (at most 0.0025 for sample rates from 100 Hz to 10 kHz and RK4 steps from 1e-5 to 1e-3 s), and
// far below what a change of the model does: the next-closest posture, (+1, -1, +1), gives
// 0.881 for PD + feedforward and 0.822 for computed torque, and eq. 50 without the saturation
// of the first milliseconds gives 0.816 for computed torque.
TEST(Paper, Table3PositionRsmeRatiosAsReportedAndInOrder) {
  struct Band {
    ControllerType type;
    double ratio;
  };
  const Band bands[] = {{ControllerType::pd, 1.069},
                        {ControllerType::pd_gravity, 1.163},
                        {ControllerType::pd_feedforward, 1.060},
                        {ControllerType::computed_torque, 0.865}};
  const double margin = 0.02;
  const std::vector<Table3Result> rows = run_table3();
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Table3Result& r = rows[i];
    ASSERT_EQ(r.paper.type, bands[i].type);
    ASSERT_TRUE(r.result.status.ok()) << controller_name(r.paper.type);
    const double ratio = r.result.metrics.position_rsme / r.paper.position_rsme;
    EXPECT_NEAR(ratio, bands[i].ratio, margin) << controller_name(r.paper.type);
    EXPECT_LE(r.result.metrics.peak_force, 120.0);
    EXPECT_EQ(r.result.trace.size(), 4001u);
  }
  for (int i = 0; i + 1 < 4; ++i) {
    EXPECT_GT(rows[i].result.metrics.position_rsme, rows[i + 1].result.metrics.position_rsme);
  }
}

}  // namespace
}  // namespace cpmsim
