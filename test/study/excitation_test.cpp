// Exciting trajectories against independent oracles: the condition number against an SVD of
// the explicitly built, column-normalised matrix; the circle's null space from its geometry (z
// never moves); the optimised motion's constraints by the simulator's own reachability check and
// by inverse dynamics plus friction (not the regressor); the scenario text kept line for line.
#include "cpmsim/study/excitation.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {
namespace {

constexpr const char* kInput = R"(# the plant
[trajectory]
type = "circle"  # replaced

[controller]
type = "pd_gravity"

# the sampling
[simulation]
dt = 1e-4
control_rate = 1000

[plant]
m4 = 1.3
[plant.friction]
coulomb = [3, 3, 4]
breakaway = [3, 3, 4]
viscous = [10, 10, 12]
)";

// The stacked, column-normalised matrix built directly, and its condition by a BDC SVD.
double direct_condition(const Model& model, const Trajectory& tr, double t1, int n, double vmin,
                        int& rank) {
  Eigen::MatrixXd W(0, kNumBaseParameters);
  for (int k = 0; k < n; ++k) {
    const TrajectoryPoint p = tr.at(t1 * k / n);
    KinematicsData kin;
    Regressor Y;
    EXPECT_EQ(compute_regressor(model, p.q, p.qd, p.qdd, kin, Y), KinematicsStatus::ok);
    for (int i = 0; i < 3; ++i) {
      if (std::abs(p.qd[i]) < vmin) continue;
      W.conservativeResize(W.rows() + 1, Eigen::NoChange);
      W.row(W.rows() - 1) = Y.row(i);
    }
  }
  for (int j = 0; j < kNumBaseParameters; ++j) {
    if (W.col(j).norm() > 0.0) W.col(j).normalize();
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(W);
  const Eigen::VectorXd s = svd.singularValues();
  rank = 0;
  for (int k = 0; k < s.size(); ++k) rank += s[k] > 1e-10 * s[0];
  return s[0] / s[s.size() - 1];
}

TEST(Excitation, ConditionNumberMatchesADirectSvd) {
  const Model model;
  const FourierTrajectory f;  // the default motion moves every axis
  int rank = 0;
  const double direct = direct_condition(model, f, f.period(), 300, 0.01, rank);
  const RegressorCondition c = regressor_condition(model, f, 0.0, f.period(), 300, 0.01);
  EXPECT_EQ(rank, 10);
  EXPECT_EQ(c.rank, 10);
  EXPECT_NEAR(c.condition_number, direct, 1e-8 * direct);
  EXPECT_EQ(c.samples, 300u);
}

TEST(Excitation, TheCirclesNullSpaceIsTheFrictionOfZ) {
  // z = const: q_z' = 0, so Y_fv,z = q_z' e_z and Y_FC,z = sign(q_z') e_z are zero columns.
  const Model model;
  const CircleTrajectory circle;
  const RegressorCondition all = regressor_condition(model, circle, 0.0, circle.duration, 400, 0.0);
  EXPECT_EQ(all.rank, 8);
  EXPECT_TRUE(std::isinf(all.condition_number));
  EXPECT_EQ(all.weakest, (std::vector<int>{kParamViscous + 2, kParamCoulomb + 2}));
  // With identify's rule the z rows (all at rest) go, and E's column (-e_z) with them.
  const RegressorCondition moving = regressor_condition(model, circle, 0.0, circle.duration, 400, 0.01);
  EXPECT_EQ(moving.rank, 7);
  EXPECT_EQ(moving.weakest, (std::vector<int>{kParamE, kParamViscous + 2, kParamCoulomb + 2}));
}

TEST(Excitation, OptimisedMotionIsFeasibleBetterAndRepeatable) {
  const Scenario sc = parse_scenario(kInput, "in.toml");
  ExcitationOptions o;
  o.duration = 10.0;
  o.harmonics = 3;
  o.restarts = 1;
  o.max_evaluations = 400;
  const ExcitationResult r = optimise_excitation(sc, o);
  EXPECT_FALSE(r.hit_time_limit);
  EXPECT_DOUBLE_EQ(r.base_frequency, 0.2);  // 2 periods of 5 s
  EXPECT_EQ(r.trajectory.periods(), 2);
  EXPECT_DOUBLE_EQ(r.trajectory.duration(), 10.0);
  EXPECT_EQ(r.condition.rank, 10);
  EXPECT_LE(r.condition.condition_number, r.initial.condition_number);
  // Reachable with the margin at every step: the simulator's own check.
  SimulationOptions margin = sc.simulation;
  margin.singularity_margin = sc.simulation.singularity_margin + o.singularity_margin_extra - 1e-3;
  EXPECT_NO_THROW(check_trajectory(Model(sc.robot), r.trajectory, margin));
  // Within (1 - margin) max_force: inverse dynamics of the plant plus its friction.
  const Model plant(sc.plant.robot_for(sc.robot));
  DynamicsData data;
  double peak = 0.0;
  for (int k = 0; k <= 5000; ++k) {
    const TrajectoryPoint p = r.trajectory.at(r.trajectory.duration() * k / 5000.0);
    Eigen::Vector3d F;
    ASSERT_EQ(inverse_dynamics(plant, p.q, p.qd, p.qdd, data, F), KinematicsStatus::ok);
    for (int i = 0; i < 3; ++i) {
      const double v = p.qd[i];
      F[i] += sc.plant.friction.viscous[i] * v +
              sc.plant.friction.coulomb[i] * (v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0);
      peak = std::max(peak, std::abs(F[i]));
    }
  }
  EXPECT_LE(peak, (1.0 - o.force_margin) * sc.actuators.max_force * (1.0 + 1e-3));
  EXPECT_GT(peak, 0.0);
  // The same evaluations, the same coefficients.
  const ExcitationResult again = optimise_excitation(sc, o);
  EXPECT_EQ(again.trajectory.a(), r.trajectory.a());
  EXPECT_EQ(again.trajectory.b(), r.trajectory.b());
  EXPECT_EQ(again.trajectory.center(), r.trajectory.center());
  EXPECT_EQ(again.evaluations, r.evaluations);
}

TEST(Excitation, RejectsBadOptions) {
  const Scenario sc = parse_scenario(kInput, "in.toml");
  const auto key_of = [&](ExcitationOptions o) {
    try {
      optimise_excitation(sc, o);
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("no error");
  };
  ExcitationOptions o;
  o.max_evaluations = 5;
  o.restarts = 0;
  EXPECT_EQ(key_of(o), "duration");  // duration unset
  o.duration = 5.0;
  o.harmonics = 1;
  EXPECT_EQ(key_of(o), "harmonics");
  o.harmonics = 2;
  o.base_frequency = 0.3;  // 1.5 periods
  EXPECT_EQ(key_of(o), "base_frequency");
  o.base_frequency = 0.4;
  EXPECT_EQ(key_of(o), "no error");
  o.force_margin = 1.0;
  EXPECT_EQ(key_of(o), "force_margin");
}

TEST(Excitation, ReplaceTrajectoryKeepsEveryOtherLine) {
  const FourierTrajectory f;
  const std::string out = replace_trajectory(kInput, "in.toml", f, "# header\n");
  const Scenario sc = parse_scenario(out, "out.toml");
  const auto* g = std::get_if<FourierTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->a(), f.a());  // numbers read back exactly
  EXPECT_EQ(g->b(), f.b());
  EXPECT_EQ(g->center(), f.center());
  EXPECT_EQ(sc.plant.friction.viscous, Eigen::Vector3d(10, 10, 12));
  // Every line of the input but the [trajectory] table's (lines 2-4), in order, after the
  // header; the blank line that ended the table stays.
  const std::string input = kInput;
  const std::string expected = "# header\n# the plant\n" + fourier_trajectory_toml(f) +
                               input.substr(input.find("\n[controller]"));
  EXPECT_EQ(out, expected);
  // A file without [trajectory] gets one at its end; an inline table is refused.
  const std::string appended = replace_trajectory("[controller]\ntype = \"pd\"\n", "x.toml", f, "");
  EXPECT_EQ(appended, "[controller]\ntype = \"pd\"\n\n" + fourier_trajectory_toml(f));
  EXPECT_THROW(replace_trajectory("trajectory = { type = \"circle\" }\n", "x.toml", f, ""), InputError);
}

}  // namespace
}  // namespace cpmsim
