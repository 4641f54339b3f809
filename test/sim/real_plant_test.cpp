// The closed loop on a plant that is not the controller's model ([plant], issue "a plant like a
// real robot"), against independent oracles: a plant equal to the model reproduces the model's
// run bit for bit; a heavier tool under PD + gravity settles at the offset statics predicts; the
// actuators' lag and delay follow their analytic step responses; the sensors quantise, add
// noise of the stated spread and estimate velocity with the lag a first-order filter has.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {
namespace {

const Eigen::Vector3d kP1(0.6, 0.425, 0.3);

void ExpectSameTrace(const Trace& a, const Trace& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a.q[k], b.q[k]) << k;
    ASSERT_EQ(a.qd[k], b.qd[k]) << k;
    ASSERT_EQ(a.force[k], b.force[k]) << k;
  }
}

// [plant] keys equal to [robot]'s, and an explicit frictionless AnalyticPlant: the same bits as
// the model alone.
TEST(RealPlant, PlantEqualToTheModelReproducesTheRunBitForBit) {
  for (const char* type : {"pd_gravity", "computed_torque"}) {
    const std::string base = fmt::format("[controller]\ntype = \"{}\"\n", type);
    const Scenario plain = parse_scenario(base, "plain.toml");
    const Scenario same = parse_scenario(
        base + "[plant]\nm4 = 0.3\nL1 = 0.5\n[plant.friction]\ncoulomb = 0\n", "same.toml");
    EXPECT_FALSE(same.plant.robot.has_value());
    const SimulationResult a = simulate(job_from_scenario(plain));
    const SimulationResult b = simulate(job_from_scenario(same));
    ExpectSameTrace(a.trace, b.trace);
    const Model model(plain.robot);
    AnalyticPlant plant(model, FrictionParams{});
    Controller law(model, plain.controller);
    const SimulationResult c =
        simulate(plant, law, plain.trajectory, plain.simulation, plain.actuators);
    ExpectSameTrace(a.trace, c.trace);
  }
}

// PD + gravity designed on m4 = 0.3 kg holding a point with a 1.3 kg tool: at rest the law's
// force Kp e + K_model(q_d) balances the plant's gravity K_plant(q), so e solves
// Kp e = K_plant(q_d - e) - K_model(q_d) (a fixed point, found here from gravity_terms alone).
TEST(RealPlant, HeavierToolUnderPdGravitySettlesAtTheStaticOffset) {
  Scenario sc = parse_scenario(
      "[controller]\ntype = \"pd_gravity\"\n[plant]\nm4 = 1.3\n"
      "[trajectory]\ntype = \"line\"\nstart = [0.6, 0.425, 0.3]\nend = [0.6, 0.425, 0.3001]\n"
      "duration = 0.2\n[simulation]\nduration = 3.0\n",
      "heavy.toml");
  ASSERT_TRUE(sc.plant.robot.has_value());
  EXPECT_EQ(sc.plant.robot->m4, 1.3);
  EXPECT_EQ(sc.plant.robot->m1, sc.robot.m1);
  const SimulationResult r = simulate(job_from_scenario(sc));
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const Model model(sc.robot);
  const Model real(*sc.plant.robot);
  const Eigen::Vector3d qd = sc.trajectory.at(10.0).q;
  KinematicsData kin;
  ASSERT_EQ(inverse_kinematics(model, qd, kin), KinematicsStatus::ok);
  const Eigen::Vector3d k_model = gravity_terms(model, kin);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (int it = 0; it < 50; ++it) {
    ASSERT_EQ(inverse_kinematics(real, qd - e, kin), KinematicsStatus::ok);
    e = (gravity_terms(real, kin) - k_model).cwiseQuotient(sc.controller.kp);
  }
  // About -Delta m4 g / Kp = -1.15 mm along z (the links' weight moves a little with q).
  EXPECT_NEAR(e.z(), -1.0 * 9.81 / sc.controller.kp.z(), 0.02 * 9.81 / sc.controller.kp.z());
  EXPECT_NEAR((r.trace.e.back() - e).norm(), 0.0, 1e-9) << r.trace.e.back().transpose();
}

// A law that asks for a constant force.
class ConstantLaw final : public ControlLaw {
 public:
  explicit ConstantLaw(const Eigen::Vector3d& u) : u_(u) {}
  ControlStatus compute(double, const TrajectoryPoint&, const Eigen::Vector3d&,
                        const Eigen::Vector3d&, const DynamicsTerms*,
                        Eigen::Vector3d& requested) override {
    requested = u_;
    return ControlStatus::ok;
  }

 private:
  Eigen::Vector3d u_;
};

// The applied force of a step command through the actuators, at every sample:
// lag only u (1 - e^{-t/tau}); delay only 0 before d, u from d on; both u (1 - e^{-(t-d)/tau}).
TEST(RealPlant, ActuatorLagAndDelayFollowTheirStepResponses) {
  const Model model;
  // About the gravity force, so that the platform hardly moves.
  KinematicsData kin;
  ASSERT_EQ(inverse_kinematics(model, kP1, kin), KinematicsStatus::ok);
  const Eigen::Vector3d u = gravity_terms(model, kin) + Eigen::Vector3d(2.0, -1.0, 0.5);
  struct Case {
    double tau, delay;
  };
  for (const Case c : {Case{5e-3, 0.0}, Case{0.0, 2.5e-3}, Case{2e-3, 1e-3}}) {
    for (double control_rate : {0.0, 1000.0}) {
      AnalyticPlant plant(model);
      ConstantLaw law(u);
      SimulationOptions o;
      o.duration = 0.05;
      o.sample_rate = 1.0 / o.dt;
      o.control_rate = control_rate;
      o.initial_position = kP1;
      ActuatorParams a;
      a.time_constant = c.tau;
      a.delay = c.delay;
      Simulator sim(plant, law, LineTrajectory{kP1, kP1 + Eigen::Vector3d(0.01, 0, 0), 1.0}, o,
                    a);
      const SimulationResult& r = sim.run();
      ASSERT_TRUE(r.status.ok()) << r.status.message();
      for (std::size_t k = 0; k < r.trace.size(); ++k) {
        const double t = r.trace.t[k];
        const double since = t - c.delay;
        Eigen::Vector3d expected = Eigen::Vector3d::Zero();
        // Steps are whole: the k-th sample is step k; the delay is delay / dt steps.
        const long steps_since = static_cast<long>(k) - std::lround(c.delay / o.dt);
        if (steps_since >= 0) {
          expected = c.tau > 0.0 ? Eigen::Vector3d(u * -std::expm1(-since / c.tau)) : u;
        }
        ASSERT_LT((r.trace.force[k] - expected).norm(), 1e-12 * u.norm())
            << "tau " << c.tau << " delay " << c.delay << " t " << t;
        ASSERT_EQ(r.trace.requested[k], u);
      }
    }
  }
}

TEST(RealPlant, DelayMustBeWholeSteps) {
  const Model model;
  AnalyticPlant plant(model);
  ConstantLaw law(Eigen::Vector3d::Zero());
  SimulationOptions o;
  o.duration = 0.01;
  ActuatorParams a;
  a.delay = 1.5e-4;  // 1.5 steps of 1e-4 s
  try {
    Simulator sim(plant, law, CircleTrajectory{}, o, a);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "plant.actuators.delay");
  }
}

// Records the state the law is given at each of its evaluations.
class RecordingLaw final : public ControlLaw {
 public:
  RecordingLaw(const Model& model, const ControllerParams& p) : inner_(model, p) {
    q.reserve(5000);
    qd.reserve(5000);
  }
  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& qs,
                        const Eigen::Vector3d& qds, const DynamicsTerms* terms,
                        Eigen::Vector3d& requested) override {
    q.push_back(qs);
    qd.push_back(qds);
    return inner_.compute(t, ref, qs, qds, terms, requested);
  }
  const Model* model() const override { return inner_.model(); }
  void reset() override {
    q.clear();
    qd.clear();
  }
  std::vector<Eigen::Vector3d> q, qd;

 private:
  Controller inner_;
};

struct SensedRun {
  SimulationResult result;
  std::vector<Eigen::Vector3d> q, qd;  // what the law saw, one per tick (= per sample)
};

SensedRun run_sensed(const SensorParams& sensors) {
  const Scenario sc = paper_scenario(ControllerType::pd_gravity);
  const Model model(sc.robot);
  AnalyticPlant plant(model);
  RecordingLaw law(model, sc.controller);
  SimulationOptions o = sc.simulation;
  o.control_rate = 1000.0;
  o.sample_rate = 1000.0;
  o.sensors = sensors;
  Simulator sim(plant, law, sc.trajectory, o, sc.actuators);
  EXPECT_FALSE(sim.shares_plant_terms() && !sensors.exact());
  SensedRun out;
  out.result = sim.run();
  out.q = law.q;
  out.qd = law.qd;
  EXPECT_TRUE(out.result.status.ok()) << out.result.status.message();
  EXPECT_EQ(out.q.size(), out.result.trace.size());
  // The trace's sensed columns are what the law was given, tick by tick (one tick a sample).
  const Trace& tr = out.result.trace;
  EXPECT_EQ(tr.q_sensed.size(), tr.size());
  EXPECT_EQ(tr.qd_sensed.size(), tr.size());
  for (std::size_t k = 0; k < std::min(out.q.size(), tr.q_sensed.size()); ++k) {
    EXPECT_EQ(tr.q_sensed[k], out.q[k]) << k;
    EXPECT_EQ(tr.qd_sensed[k], out.qd[k]) << k;
  }
  return out;
}

TEST(Sensors, EncoderQuantisesThePosition) {
  SensorParams s;
  s.position_resolution = 1e-6;
  const SensedRun r = run_sensed(s);
  for (std::size_t k = 0; k < r.q.size(); ++k) {
    const Eigen::Vector3d& q = r.result.trace.q[k];
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(std::abs(r.q[k][i] - q[i]), 0.5e-6 + 1e-15) << k;
      // A whole number of counts.
      ASSERT_NEAR(r.q[k][i] / 1e-6, std::round(r.q[k][i] / 1e-6), 1e-6) << k;
    }
    ASSERT_EQ(r.qd[k], r.result.trace.qd[k]);  // velocity exact
  }
}

TEST(Sensors, NoiseHasTheStatedSpreadAndRepeatsWithItsSeed) {
  SensorParams s;
  s.position_noise = 1e-5;
  s.seed = 42;
  const SensedRun r = run_sensed(s);
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < r.q.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double d = r.q[k][i] - r.result.trace.q[k][i];
      sum += d;
      sum2 += d * d;
      ++n;
    }
  }
  const double mean = sum / static_cast<double>(n);
  const double sd = std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
  // n = 12003: the sample's mean within 5 standard errors, its spread within 5% (8 of its own
  // standard errors, 1/sqrt(2n)).
  EXPECT_LT(std::abs(mean), 5.0 * 1e-5 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd, 1e-5, 0.05e-5);
  const SensedRun again = run_sensed(s);
  EXPECT_EQ(again.q, r.q);
  s.seed = 43;
  EXPECT_NE(run_sensed(s).q, r.q);
}

// Velocity by difference, then low-passed: on the circle (slow against the 50 Hz cutoff) the
// estimate is the true velocity delayed by half a period (the difference) plus the filter's
// group delay T (1 - alpha) / alpha.
TEST(Sensors, VelocityByDifferenceAndItsFilterLag) {
  SensorParams s;
  s.velocity = VelocitySensing::difference;
  const SensedRun d = run_sensed(s);
  const double T = 1e-3;
  for (std::size_t k = 1; k < d.q.size(); ++k) {
    ASSERT_EQ(d.qd[k], ((d.q[k] - d.q[k - 1]) / T).eval()) << k;
  }
  s.velocity_cutoff = 50.0;
  const SensedRun f = run_sensed(s);
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * 50.0 * T);
  const double lag = 0.5 * T + T * (1.0 - alpha) / alpha;
  const Trace& tr = f.result.trace;
  double worst = 0.0;
  for (std::size_t k = 1000; k + 1 < tr.size(); ++k) {  // after 1 s
    const double t = tr.t[k] - lag;
    const std::size_t j = static_cast<std::size_t>(std::floor(t / T));
    const double w = t / T - static_cast<double>(j);
    const Eigen::Vector3d v = (1.0 - w) * tr.qd[j] + w * tr.qd[j + 1];
    worst = std::max(worst, (f.qd[k] - v).norm());
  }
  // Speed 0.275 m/s: within 1% of it (the curvature of the motion over the lag and the loop's
  // own ripple).
  EXPECT_LT(worst, 0.01 * 0.275);
  s.velocity_cutoff = 600.0;  // above Nyquist (500 Hz)
  SimulationOptions o;
  o.control_rate = 1000.0;
  o.sensors = s;
  EXPECT_THROW(plan_simulation(o, 4.0), InputError);
}

TEST(Sensors, NeedSampledControl) {
  SimulationOptions o;
  o.sensors.position_resolution = 1e-6;
  try {
    plan_simulation(o, 4.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "sensors.position_resolution");
  }
}

// Friction compensation in closed loop. The plant's Stribeck curve with breakaway = coulomb is
// F_C tanh(v / v_C) + f_v v, v_C = v_brk / 10; a law compensating f_v v + F_C tanh(v / v_eps) at
// the measured velocity with the same f_v, F_C and v_eps = v_C cancels it at every RK4 stage
// (continuous control sees the stage's velocity), so the run is the frictionless plant's up to
// rounding, for each of the four laws. Without compensation the same friction moves the path by
// F_C / Kp or more (3 N / 7053 N/m = 0.4 mm for PD + feedforward).
struct FrictionRuns {
  Trace frictionless, compensated, uncompensated;
};

FrictionRuns friction_runs(ControllerType type, FrictionVelocity velocity) {
  Scenario sc = paper_scenario(type);
  // No force limit: the paper's gains put every law at 120 N at t = 0, where the limit would
  // clip the compensation (the oracle is the law's, not the actuators').
  sc.actuators.max_force = std::numeric_limits<double>::infinity();
  FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = f.coulomb;
  f.viscous = {10, 10, 12};
  f.breakaway_velocity.setConstant(0.01);
  RobotParams believed = sc.robot;
  believed.viscous = f.viscous;
  believed.coulomb = f.coulomb;
  const Model model(believed);
  ControllerParams comp = sc.controller;
  comp.friction_compensation = true;
  comp.friction_velocity = velocity;
  comp.friction_smoothing = 0.1 * 0.01;  // the plant's v_C, computed as friction.hpp does
  FrictionRuns out;
  {
    AnalyticPlant plant(Model(sc.robot), FrictionParams{});
    Controller law(model, sc.controller);
    out.frictionless = simulate(plant, law, sc.trajectory, sc.simulation, sc.actuators).trace;
  }
  {
    AnalyticPlant plant(Model(sc.robot), f);
    Controller law(model, comp);
    out.compensated = simulate(plant, law, sc.trajectory, sc.simulation, sc.actuators).trace;
  }
  {
    AnalyticPlant plant(Model(sc.robot), f);
    Controller law(model, sc.controller);
    out.uncompensated = simulate(plant, law, sc.trajectory, sc.simulation, sc.actuators).trace;
  }
  return out;
}

// max |q_a - q_b| over the samples at t >= t0.
double max_deviation(const Trace& a, const Trace& b, double t0 = 0.0) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (a.t[k] >= t0) d = std::max(d, (a.q[k] - b.q[k]).norm());
  }
  return d;
}

TEST(FrictionCompensation, MeasuredVelocityCancelsEqualPlantFrictionToRounding) {
  for (ControllerType type : kAllControllers) {
    const FrictionRuns r = friction_runs(type, FrictionVelocity::measured);
    ASSERT_EQ(r.compensated.size(), 4001u);
    // Rounding: force differences of about 1e-15 N accumulated over 40000 steps.
    EXPECT_LT(max_deviation(r.compensated, r.frictionless), 1e-10) << controller_name(type);
    EXPECT_GT(max_deviation(r.uncompensated, r.frictionless), 1e-5) << controller_name(type);
  }
}

// With the desired velocity (the default, a feedforward) the cancellation is not exact: the
// force left is f_v e' + F_C (tanh(q_d'/v_eps) - tanh(q'/v_eps)), small once the law tracks,
// and after 0.3 s the path stays closer to the frictionless one than without compensation: at
// least 5 times for the three model-based laws, which track to within 0.4 mm; at least 2 times
// for PD, whose 3 mm of lag and sag move its reversals away from the reference's, where the
// Coulomb term of q_d' then pushes the wrong way for a while.
TEST(FrictionCompensation, DesiredVelocityRemovesMostOfTheFrictionError) {
  for (ControllerType type : kAllControllers) {
    const FrictionRuns r = friction_runs(type, FrictionVelocity::desired);
    const double with = max_deviation(r.compensated, r.frictionless, 0.3);
    const double without = max_deviation(r.uncompensated, r.frictionless, 0.3);
    const double factor = type == ControllerType::pd ? 2.0 : 5.0;
    EXPECT_LT(factor * with, without) << controller_name(type) << ": " << with << " vs " << without;
  }
}

}  // namespace
}  // namespace cpmsim
