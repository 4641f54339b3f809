// The paper's experiment against its Table 3 (position RSME ratios as the README reports them,
// same order) and Section 5's gain rules.
#include "cpmsim/study/paper.hpp"

#include <cmath>
#include <string>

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

// Table 3 rows with given RSMEs (no trace): the paper's rows, our metrics set by hand.
std::vector<Table3Result> rows_with(const std::array<double, 4>& position,
                                    const std::array<double, 4>& velocity) {
  std::vector<Table3Result> rows;
  for (std::size_t i = 0; i < 4; ++i) {
    Table3Result r;
    r.paper = paper_table3()[i];
    r.result.metrics.position_rsme = position[i];
    r.result.metrics.velocity_rsme = velocity[i];
    rows.push_back(r);
  }
  return rows;
}

bool says(const std::vector<std::string>& sentences, const std::string& text) {
  for (const std::string& s : sentences) {
    if (s.find(text) != std::string::npos) return true;
  }
  return false;
}

// The sentence on the velocity RSMEs ("" if none).
std::string velocity_sentence(const std::vector<std::string>& sentences) {
  for (const std::string& s : sentences) {
    if (s.rfind("The velocity RSMEs", 0) == 0) return s;
  }
  return "";
}

TEST(Paper, ConclusionsFollowTheNumbers) {
  // Paper: position 2.7e-3, 3.4804e-4, 3.0256e-4, 2.3469e-4; velocity 0.0223, 0.021, 0.0182,
  // 0.0161.
  {
    // Same order, every velocity RSME below the paper's (ratios 0.5 and 0.6).
    const auto c = table3_conclusions(
        rows_with({3e-3, 4e-4, 3e-4, 2e-4}, {0.5 * 0.0223, 0.6 * 0.021, 0.5 * 0.0182, 0.5 * 0.0161}));
    EXPECT_TRUE(says(c, "Position RSMEs come out in the paper's order, worst to best: pd, "
                        "pd_gravity, pd_feedforward, computed_torque."));
    EXPECT_EQ(velocity_sentence(c),
              "The velocity RSMEs are all lower than the paper's: 0.500 to 0.600 times.");
    EXPECT_TRUE(says(c, "The position RSMEs are 0.852 to 1.149 times the paper's: higher for pd, "
                        "pd_gravity; lower for pd_feedforward, computed_torque."));
  }
  {
    // Every velocity RSME above (as at 10 Hz samples): no "lower" anywhere.
    const auto c = table3_conclusions(
        rows_with({3e-3, 4e-4, 3e-4, 2e-4}, {2.0 * 0.0223, 2.5 * 0.021, 2.0 * 0.0182, 2.0 * 0.0161}));
    EXPECT_EQ(velocity_sentence(c),
              "The velocity RSMEs are all higher than the paper's: 2.000 to 2.500 times.");
    EXPECT_FALSE(says(c, "lower than the paper's"));
  }
  {
    // Mixed velocity ratios; PD + gravity better than PD + feedforward (out of the paper's order).
    const auto c = table3_conclusions(
        rows_with({3e-3, 2.5e-4, 3e-4, 2e-4}, {2.0 * 0.0223, 0.5 * 0.021, 0.0182, 0.5 * 0.0161}));
    EXPECT_TRUE(says(c, "Position RSMEs do not come out in the paper's order: worst to best, here "
                        "pd, pd_feedforward, pd_gravity, computed_torque; in the paper pd, "
                        "pd_gravity, pd_feedforward, computed_torque."));
    EXPECT_EQ(velocity_sentence(c),
              "The velocity RSMEs are 0.500 to 2.000 times the paper's: higher for pd; lower for "
              "pd_gravity, computed_torque; equal for pd_feedforward.");
    EXPECT_FALSE(says(c, "Position RSMEs come out"));
  }
  {
    // A stopped run is named and left out.
    auto rows = rows_with({3e-3, 4e-4, 3e-4, 2e-4}, {0.01, 0.01, 0.01, 0.01});
    rows[0].result.status.code = SimulationStatusCode::singular;
    rows[0].result.status.time = 1.5;
    const auto c = table3_conclusions(rows);
    EXPECT_TRUE(says(c, "pd stopped (singular) at t = 1.5 s: left out of the comparison."));
    EXPECT_TRUE(says(c, "worst to best: pd_gravity, pd_feedforward, computed_torque."));
  }
}

// The real run at 10 Hz samples (velocity ratios about 1.9 to 2.7): the velocity sentence says
// what the ratios, computed here, say.
TEST(Paper, ConclusionsAtTenHertzSamples) {
  SimulationOptions o;
  o.sample_rate = 10.0;
  const std::vector<Table3Result> rows = run_table3(o);
  double lo = 1e300, hi = 0.0;
  for (const Table3Result& r : rows) {
    const double v = r.result.metrics.velocity_rsme / r.paper.velocity_rsme;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  ASSERT_GT(lo, 1.0);
  const auto c = table3_conclusions(rows);
  char expected[128];
  std::snprintf(expected, sizeof expected,
                "The velocity RSMEs are all higher than the paper's: %.3f to %.3f times.", lo, hi);
  EXPECT_EQ(velocity_sentence(c), expected);
  EXPECT_FALSE(says(c, "lower than the paper's"));
  // At 10 Hz only the t = 0 sample falls before 0.1 s.
  EXPECT_TRUE(says(c, "The samples before t = 0.1 s (1 of 41)"));
}

}  // namespace
}  // namespace cpmsim
