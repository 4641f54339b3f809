// The paper's experiment against its Table 3 (within 25%, same order) and Section 5's gain rules.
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

TEST(Paper, Table3PositionRsmeWithin25PercentAndInOrder) {
  const std::vector<Table3Result> rows = run_table3();
  ASSERT_EQ(rows.size(), 4u);
  for (const Table3Result& r : rows) {
    ASSERT_TRUE(r.result.status.ok()) << controller_name(r.paper.type);
    const double ratio = r.result.metrics.position_rsme / r.paper.position_rsme;
    EXPECT_GT(ratio, 0.75) << controller_name(r.paper.type);
    EXPECT_LT(ratio, 1.25) << controller_name(r.paper.type);
    EXPECT_LE(r.result.metrics.peak_force, 120.0);
    EXPECT_EQ(r.result.trace.size(), 4001u);
  }
  for (int i = 0; i + 1 < 4; ++i) {
    EXPECT_GT(rows[i].result.metrics.position_rsme, rows[i + 1].result.metrics.position_rsme);
  }
}

}  // namespace
}  // namespace cpmsim
