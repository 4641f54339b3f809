// Identification against independent oracles: the filter against the Butterworth response,
// least squares from exact data against the theta that generated it, and identification of
// simulated experiments against the plant's true parameters (base_parameters of the plant's
// robot and friction), with the issue's bounds.
#include "cpmsim/identification/identify.hpp"

#include <cmath>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/batch.hpp"
#include "support/constants.hpp"

namespace cpmsim {
namespace {

using test_constants::kPi;

// A multisine per axis around a reachable centre: q, q', q'' exactly.
struct Multisine {
  Eigen::Vector3d centre{0.45, 0.42, 0.35};
  double amp[3][3] = {{0.05, 0.03, 0.02}, {0.04, 0.035, 0.02}, {0.05, 0.02, 0.025}};
  double freq[3] = {0.31, 0.73, 1.17};  // [Hz]
  double phase[3][3] = {{0.0, 1.0, 2.0}, {0.5, 2.5, 4.0}, {1.5, 0.2, 3.3}};
  void eval(double t, Eigen::Vector3d& q, Eigen::Vector3d& qd, Eigen::Vector3d& qdd) const {
    q = centre;
    qd.setZero();
    qdd.setZero();
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) {
        const double w = 2.0 * kPi * freq[k] * (1.0 + 0.1 * i);
        const double a = amp[i][k];
        const double ph = w * t + phase[i][k];
        q[i] += a * std::sin(ph);
        qd[i] += a * w * std::cos(ph);
        qdd[i] -= a * w * w * std::sin(ph);
      }
    }
  }
};

RobotParams plant_robot() {
  RobotParams p;
  p.m4 = 1.3;  // a tool
  return p;
}

FrictionParams plant_friction() {
  FrictionParams f;
  f.coulomb = Eigen::Vector3d(3.0, 3.0, 4.0);
  f.breakaway = f.coulomb;
  f.viscous = Eigen::Vector3d(10.0, 10.0, 12.0);
  return f;
}

// F = inverse dynamics + viscous + Coulomb sign, the regressor's model exactly.
Eigen::Vector3d exact_force(const Model& model, const FrictionParams& fr, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd) {
  DynamicsData data;
  Eigen::Vector3d F;
  EXPECT_EQ(inverse_dynamics(model, q, qd, qdd, data, F), KinematicsStatus::ok);
  for (int i = 0; i < 3; ++i) {
    F[i] += fr.viscous[i] * qd[i] + fr.coulomb[i] * (qd[i] > 0.0 ? 1.0 : qd[i] < 0.0 ? -1.0 : 0.0);
  }
  return F;
}

Measurements sample_multisine(const Model& model, const FrictionParams& fr, double duration,
                              double dt, double resolution, double force_noise, unsigned seed) {
  Multisine ms;
  Measurements m;
  m.dt = dt;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = static_cast<int>(std::round(duration / dt)) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    Eigen::Vector3d q, qd, qdd;
    ms.eval(t, q, qd, qdd);
    Eigen::Vector3d F = exact_force(model, fr, q, qd, qdd);
    if (resolution > 0.0) q = (q / resolution).array().round().matrix() * resolution;
    if (force_noise > 0.0) {
      for (int i = 0; i < 3; ++i) F[i] += force_noise * noise(rng);
    }
    m.t.push_back(t);
    m.q.push_back(q);
    m.force.push_back(F);
  }
  return m;
}

TEST(ZeroPhaseLowpass, PassesTheBandWithoutLagAndHalvesTheCutoff) {
  const double dt = 1e-3, fc = 20.0;
  for (const double f : {1.0, 20.0, 60.0}) {
    std::vector<double> x(20000);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(2.0 * kPi * f * k * dt);
    const std::vector<double> y = zero_phase_lowpass(x, fc, dt);
    // Butterworth of order 4, twice: |H|^2 = 1 / (1 + (f / fc)^8) with prewarped f (tan).
    const double r = std::tan(kPi * f * dt) / std::tan(kPi * fc * dt);
    const double gain = 1.0 / (1.0 + std::pow(r, 8));
    double worst = 0.0;
    for (std::size_t k = 5000; k < 15000; ++k) worst = std::max(worst, std::abs(y[k] - gain * x[k]));
    EXPECT_LE(worst, 1e-9) << f << " Hz, gain " << gain;  // zero phase: y = gain x
  }
  EXPECT_THROW(zero_phase_lowpass({1.0, 2.0}, 600.0, 1e-3), InputError);
}

TEST(Identify, ExactRegressorRowsGiveThetaToRounding) {
  const Model model(plant_robot());
  const FrictionParams fr = plant_friction();
  const BaseParameters truth = base_parameters(model, fr);
  Multisine ms;
  std::vector<Regressor> Y;
  std::vector<Eigen::Vector3d> F;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Vector3d q, qd, qdd;
    ms.eval(0.01 * k, q, qd, qdd);
    KinematicsData kin;
    Regressor Yk;
    ASSERT_EQ(compute_regressor(model, q, qd, qdd, kin, Yk), KinematicsStatus::ok);
    Y.push_back(Yk);
    F.push_back(exact_force(model, fr, q, qd, qdd));
  }
  const IdentificationResult r = solve_identification(Y, F, 0.25);
  for (int j = 0; j < kNumBaseParameters; ++j) {
    EXPECT_NEAR(r.wls.theta[j], truth[j], 1e-9 * std::abs(truth[j])) << base_parameter_name(j);
    EXPECT_NEAR(r.ols.theta[j], truth[j], 1e-9 * std::abs(truth[j])) << base_parameter_name(j);
  }
  EXPECT_LE(r.validation_rms.maxCoeff(), 1e-9 * r.validation_force_rms.maxCoeff());
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_GT(r.condition_number, 1.0);
}

TEST(Identify, NoiseFreePositionsAt1kHzWithinTheIssuesBounds) {
  // Positions only (velocities and accelerations by the filter): 0.1% on A, B, C, E, 1% on
  // friction.
  const Model model(plant_robot());
  const FrictionParams fr = plant_friction();
  const BaseParameters truth = base_parameters(model, fr);
  const Measurements m = sample_multisine(model, fr, 30.0, 1e-3, 0.0, 0.0, 1);
  const IdentificationResult r = identify(Model(RobotParams{}), m);
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double bound = j < kParamViscous ? 1e-3 : 1e-2;
    EXPECT_NEAR(r.wls.theta[j], truth[j], bound * std::abs(truth[j])) << base_parameter_name(j);
  }
}

TEST(Identify, StandardDeviationsAreHonest) {
  // Over 30 records with independent noise, (estimate - truth) / std has an RMS near 1 for
  // every parameter (the sampling spread of an RMS of 30 is about 13%).
  const Model model(plant_robot());
  const FrictionParams fr = plant_friction();
  const BaseParameters truth = base_parameters(model, fr);
  const int records = 30;
  BaseParameters sum = BaseParameters::Zero();
  for (int s = 0; s < records; ++s) {
    const Measurements m = sample_multisine(model, fr, 30.0, 1e-3, 1e-6, 0.5, 100u + s);
    const IdentificationResult r = identify(Model(RobotParams{}), m);
    sum += (r.wls.theta - truth).cwiseQuotient(r.wls.std).cwiseAbs2();
  }
  const BaseParameters z_rms = (sum / records).cwiseSqrt();
  for (int j = 0; j < kNumBaseParameters; ++j) {
    EXPECT_GE(z_rms[j], 0.7) << base_parameter_name(j);
    EXPECT_LE(z_rms[j], 1.4) << base_parameter_name(j);
  }
}

TEST(Identify, EncodersAndForceNoiseWithinOnePercentAndThreeSigma) {
  // 1 um quantisation and 0.5 N force noise: A, B, C, E within 1%, friction within 3 std.
  const Model model(plant_robot());
  const FrictionParams fr = plant_friction();
  const BaseParameters truth = base_parameters(model, fr);
  for (unsigned seed : {2u, 3u}) {
    const Measurements m = sample_multisine(model, fr, 30.0, 1e-3, 1e-6, 0.5, seed);
    const IdentificationResult r = identify(Model(RobotParams{}), m);
    for (int j = 0; j < kNumBaseParameters; ++j) {
      const double err = std::abs(r.wls.theta[j] - truth[j]);
      if (j < kParamViscous) {
        EXPECT_LE(err, 1e-2 * std::abs(truth[j])) << base_parameter_name(j);
      }
      EXPECT_LE(err, 3.0 * r.wls.std[j]) << base_parameter_name(j) << " std " << r.wls.std[j];
    }
  }
}

// Waypoints reversing on every axis, tracked by PD + gravity on the nominal model; the plant has
// a 1.3 kg tool and friction (breakaway = coulomb: no Stribeck bump), 1 kHz sampling.
Scenario experiment() {
  return parse_scenario(R"(
[trajectory]
type = "waypoints"
points = [[0.45, 0.42, 0.35], [0.6, 0.3, 0.45], [0.35, 0.5, 0.25], [0.55, 0.5, 0.45],
          [0.35, 0.3, 0.3], [0.6, 0.45, 0.25], [0.4, 0.35, 0.45], [0.45, 0.42, 0.35],
          [0.58, 0.48, 0.28], [0.38, 0.32, 0.42], [0.45, 0.42, 0.35]]
segment_duration = 0.8
[controller]
type = "pd_gravity"
kp = [8507.0, 8507.0, 8507.0]
kd = 436.0
[simulation]
dt = 1e-4
sample_rate = 1000
control_rate = 1000
[plant]
m4 = 1.3
[plant.friction]
coulomb = [3, 3, 4]
breakaway = [3, 3, 4]
viscous = [10, 10, 12]
)",
                        "experiment.toml");
}

TEST(Identify, SimulatedPlantGivesThePlantsParameters) {
  const Scenario sc = experiment();
  const SimulationResult run = simulate(job_from_scenario(sc));
  ASSERT_TRUE(run.status.ok()) << run.status.message();
  const Model plant_model(sc.plant.robot_for(sc.robot));
  const BaseParameters truth = base_parameters(plant_model, sc.plant.friction);
  Measurements m;
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (std::size_t k = 0; k < run.trace.size(); ++k) {
    m.t.push_back(run.trace.t[k]);
    m.q.push_back((run.trace.q[k] / 1e-6).array().round().matrix() * 1e-6);  // 1 um encoders
    m.force.push_back(run.trace.force[k] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  m.dt = (m.t.back() - m.t.front()) / static_cast<double>(m.t.size() - 1);
  IdentifyOptions opt;
  opt.zoh_forces = true;  // control_rate = sample_rate: each force held to the next sample
  const IdentificationResult r = identify(Model(sc.robot), m, opt);
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double err = std::abs(r.wls.theta[j] - truth[j]);
    if (j < kParamViscous) {
      EXPECT_LE(err, 1e-2 * std::abs(truth[j])) << base_parameter_name(j);
    }
    EXPECT_LE(err, 3.0 * r.wls.std[j] + 1e-3 * std::abs(truth[j]))
        << base_parameter_name(j) << " = " << r.wls.theta[j] << " +- " << r.wls.std[j]
        << ", truth " << truth[j];
  }
}

// The experiment `cpmsim excite` made (scenarios/identification_fourier.toml: a Fourier
// excitation on a plant with a 1.3 kg tool and friction, PD + gravity at 1 kHz, 1 um encoders),
// identified from its trace with the positions rounded to 1 um and 0.5 N noise on the forces:
// A, B, C, E within 1% and friction within 3 standard deviations of the plant's.
TEST(Identify, FourierExcitationScenarioWithinTheIssuesBounds) {
  const Scenario sc = load_scenario(std::string(CPMSIM_SOURCE_DIR) + "/scenarios/identification_fourier.toml");
  ASSERT_NE(std::get_if<FourierTrajectory>(&sc.trajectory.variant()), nullptr);
  ASSERT_EQ(sc.plant.robot_for(sc.robot).m4, 1.3);
  ASSERT_EQ(sc.simulation.sensors.position_resolution, 1e-6);
  const SimulationResult run = simulate(job_from_scenario(sc));
  ASSERT_TRUE(run.status.ok()) << run.status.message();
  const Model plant_model(sc.plant.robot_for(sc.robot));
  const BaseParameters truth = base_parameters(plant_model, sc.plant.friction);
  for (unsigned seed : {5u, 6u}) {
    Measurements m;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.5);
    for (std::size_t k = 0; k < run.trace.size(); ++k) {
      m.t.push_back(run.trace.t[k]);
      m.q.push_back((run.trace.q[k] / 1e-6).array().round().matrix() * 1e-6);
      m.force.push_back(run.trace.force[k] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    m.dt = (m.t.back() - m.t.front()) / static_cast<double>(m.t.size() - 1);
    IdentifyOptions opt;
    opt.zoh_forces = true;  // control_rate = sample_rate
    const IdentificationResult r = identify(Model(sc.robot), m, opt);
    for (int j = 0; j < kNumBaseParameters; ++j) {
      const double err = std::abs(r.wls.theta[j] - truth[j]);
      if (j < kParamViscous) {
        EXPECT_LE(err, 1e-2 * std::abs(truth[j])) << base_parameter_name(j);
      } else {
        EXPECT_LE(err, 3.0 * r.wls.std[j])
            << base_parameter_name(j) << " = " << r.wls.theta[j] << " +- " << r.wls.std[j]
            << ", truth " << truth[j];
      }
    }
  }
}

TEST(Identify, MotionInAPlaneCannotSeparateTheFrictionOfTheFixedAxis) {
  const Model model;
  const FrictionParams fr = plant_friction();
  std::vector<Regressor> Y;
  std::vector<Eigen::Vector3d> F;
  Multisine ms;
  for (int k = 0; k < 500; ++k) {
    Eigen::Vector3d q, qd, qdd;
    ms.eval(0.01 * k, q, qd, qdd);
    q.z() = 0.35;
    qd.z() = qdd.z() = 0.0;  // the plane z = 0.35
    KinematicsData kin;
    Regressor Yk;
    ASSERT_EQ(compute_regressor(model, q, qd, qdd, kin, Yk), KinematicsStatus::ok);
    Y.push_back(Yk);
    F.push_back(exact_force(model, fr, q, qd, qdd));
  }
  try {
    solve_identification(Y, F, 0.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("viscous_z"), std::string::npos) << msg;
    EXPECT_NE(msg.find("coulomb_z"), std::string::npos) << msg;
  }
}

TEST(MeasurementsCsv, ReadsColumnsByNameInAnyOrder) {
  const Measurements m = parse_measurements_csv(
      "F_z,extra,z,y,x,t,F_y,F_x\n3,9,0.3,0.2,0.1,0,2,1\n6,9,0.6,0.5,0.4,0.001,5,4\n"
      "9,9,0.9,0.8,0.7,0.002,8,7\n",
      "m.csv");
  ASSERT_EQ(m.t.size(), 3u);
  EXPECT_EQ(m.q[1], Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(m.force[2], Eigen::Vector3d(7.0, 8.0, 9.0));
  EXPECT_NEAR(m.dt, 0.001, 1e-15);
}

void ExpectCsvError(const std::string& text, const std::string& what) {
  try {
    parse_measurements_csv(text, "bad.csv");
    FAIL() << "expected InputError containing " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(MeasurementsCsv, ErrorsNameTheFileLineAndColumn) {
  const std::string h = "t,x,y,z,F_x,F_y,F_z\n";
  ExpectCsvError("t,x,y,F_x,F_y,F_z\n0,1,2,3,4,5\n", "bad.csv:1: the header has no column 'z'");
  ExpectCsvError(h + "0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0\n0.003,0,0,0,0,0,0\n",
                 "bad.csv:4:1: t = 0.003: a step of 0.002 s");
  ExpectCsvError(h + "0,0,0,0,0,0,0\n0.001,0,abc,0,0,0,0\n", "bad.csv:3:9: column 'y' = 'abc'");
  ExpectCsvError(h + "0,0,0,0,0,0,0\n0.001,0,nan,0,0,0,0\n", "bad.csv:3:9: column 'y' = 'nan'");
  ExpectCsvError(h + "0,0,0,0,0,0\n", "bad.csv:2: 6 cells, the header has 7");
  ExpectCsvError(h + "0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n", "bad.csv:3:1: t = 0 does not increase");
}

}  // namespace
}  // namespace cpmsim
