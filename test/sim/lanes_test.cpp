// The lane engine (sim/lanes.hpp) against its oracle, the scalar Simulator (simulate(BatchJob)):
// every lane's run must equal the scalar run bit for bit (the bound stated in lanes.hpp is 0:
// status, stop time, limb, position and measure, every sample of every trace column, every
// field of Metrics with the per-actuator sizing, the counts), on every shipped scenario the
// lanes take, on 200 Monte Carlo draws of montecarlo_payload.toml (plant masses and friction
// differing lane by lane) and draws of robot_payload_friction.toml (sampled control, encoders,
// velocity by difference), on the four laws with and without friction compensation, Stribeck and
// LuGre friction, continuous and held control, the sensors (quantisation, its halfway cases,
// noise, velocity by difference and low-passed), the actuators' lag and delay, and on lanes
// that stop early beside lanes that do not; and on the laws of Slotine and Li (sliding mode,
// adaptive with its estimates, the trace's state, and their health at the projection bounds)
// under all of these, their shipped scenarios and Monte Carlo draws of them; and ANFIS + PD
// (test/anfis/circle_anfis.toml) under these too. Widths 1, 4 and 8
// are each compared with the scalar run (so with each other); a width the CPU cannot run is
// skipped.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/lanes.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/study.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define CPMSIM_LANES_INSTRUMENTED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define CPMSIM_LANES_INSTRUMENTED 1
#endif
#endif

namespace cpmsim {
namespace {

// The Monte Carlo draws: 200 in a Release build; 40 under the sanitizers, where a run is 10-15
// times slower (the same code paths).
#if defined(CPMSIM_LANES_INSTRUMENTED)
constexpr std::size_t kDraws = 40;
#else
constexpr std::size_t kDraws = 200;
#endif

const std::filesystem::path kScenarios = std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios";

std::uint64_t bits_of(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

// Bit-for-bit equality (NaN and the sign of zero included), with the value in the message.
::testing::AssertionResult same(double a, double b) {
  if (bits_of(a) == bits_of(b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (difference " << (a - b) << ")";
}

bool same3(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return bits_of(a.x()) == bits_of(b.x()) && bits_of(a.y()) == bits_of(b.y()) &&
         bits_of(a.z()) == bits_of(b.z());
}

// The first sample where a column differs, or -1.
template <class T, class Eq>
long first_difference(const std::vector<T>& a, const std::vector<T>& b, Eq eq) {
  if (a.size() != b.size()) return 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!eq(a[k], b[k])) return static_cast<long>(k);
  }
  return -1;
}

void expect_same_metrics(const Metrics& a, const Metrics& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(same(a.position_rsme, b.position_rsme)) << "position_rsme";
  EXPECT_TRUE(same(a.velocity_rsme, b.velocity_rsme)) << "velocity_rsme";
  EXPECT_TRUE(same(a.max_position_error_after_settle, b.max_position_error_after_settle));
  EXPECT_TRUE(same(a.peak_force, b.peak_force)) << "peak_force";
  EXPECT_TRUE(same(a.saturated_fraction, b.saturated_fraction));
  EXPECT_TRUE(same(a.saturated_fraction_after_settle, b.saturated_fraction_after_settle));
  EXPECT_TRUE(same(a.force_step_after_settle, b.force_step_after_settle));
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.samples_after_settle, b.samples_after_settle);
  EXPECT_TRUE(same(a.period, b.period));
  EXPECT_EQ(a.periods, b.periods);
  for (std::size_t i = 0; i < 3; ++i) {
    const ActuatorSizing& x = a.actuators[i];
    const ActuatorSizing& y = b.actuators[i];
    SCOPED_TRACE("actuator " + std::to_string(i));
    EXPECT_TRUE(same(x.peak_force, y.peak_force));
    EXPECT_TRUE(same(x.rms_force, y.rms_force));
    EXPECT_TRUE(same(x.peak_requested_force, y.peak_requested_force));
    EXPECT_TRUE(same(x.rms_requested_force, y.rms_requested_force));
    EXPECT_TRUE(same(x.peak_speed, y.peak_speed));
    EXPECT_TRUE(same(x.peak_power, y.peak_power));
    EXPECT_TRUE(same(x.positive_work, y.positive_work));
    EXPECT_TRUE(same(x.net_work, y.net_work));
    EXPECT_TRUE(same(x.positive_work_per_period, y.positive_work_per_period));
    EXPECT_TRUE(same(x.net_work_per_period, y.net_work_per_period));
  }
}

// The lane run `lane` equals the scalar run `scalar` bit for bit.
void expect_same_run(const SimulationResult& lane, const SimulationResult& scalar,
                     const std::string& what) {
  SCOPED_TRACE(what);
  const SimulationStatus& a = lane.status;
  const SimulationStatus& b = scalar.status;
  EXPECT_EQ(status_name(a.code), std::string(status_name(b.code)));
  EXPECT_TRUE(same(a.time, b.time)) << "status time";
  EXPECT_EQ(a.limb, b.limb);
  EXPECT_TRUE(same3(a.position, b.position)) << "status position";
  EXPECT_TRUE(same(a.singularity_measure, b.singularity_measure));
  EXPECT_STREQ(a.detail.data(), b.detail.data());
  EXPECT_EQ(lane.steps, scalar.steps);
  EXPECT_EQ(lane.controller_evaluations, scalar.controller_evaluations);
  EXPECT_EQ(lane.saturated_evaluations, scalar.saturated_evaluations);
  EXPECT_TRUE(same(lane.peak_requested_force, scalar.peak_requested_force));
  const Trace& x = lane.trace;
  const Trace& y = scalar.trace;
  EXPECT_EQ(x.complete, y.complete);
  ASSERT_EQ(x.size(), y.size());
  const auto eq1 = [](double p, double q) { return bits_of(p) == bits_of(q); };
  EXPECT_EQ(first_difference(x.t, y.t, eq1), -1) << "t";
  EXPECT_EQ(first_difference(x.q, y.q, same3), -1) << "q";
  EXPECT_EQ(first_difference(x.qd, y.qd, same3), -1) << "qd";
  EXPECT_EQ(first_difference(x.q_des, y.q_des, same3), -1) << "q_des";
  EXPECT_EQ(first_difference(x.qd_des, y.qd_des, same3), -1) << "qd_des";
  EXPECT_EQ(first_difference(x.e, y.e, same3), -1) << "e";
  EXPECT_EQ(first_difference(x.edot, y.edot, same3), -1) << "edot";
  EXPECT_EQ(first_difference(x.force, y.force, same3), -1) << "force";
  EXPECT_EQ(first_difference(x.requested, y.requested, same3), -1) << "requested";
  EXPECT_EQ(first_difference(x.friction, y.friction, same3), -1) << "friction";
  EXPECT_EQ(first_difference(x.qdd_des, y.qdd_des, same3), -1) << "qdd_des";
  EXPECT_EQ(first_difference(x.q_sensed, y.q_sensed, same3), -1) << "q_sensed";
  EXPECT_EQ(first_difference(x.qd_sensed, y.qd_sensed, same3), -1) << "qd_sensed";
  EXPECT_EQ(first_difference(x.angles, y.angles,
                             [](const PassiveAngles& p, const PassiveAngles& q) {
                               return same3(p.theta1, q.theta1) && same3(p.theta2, q.theta2);
                             }),
            -1)
      << "angles";
  EXPECT_EQ(first_difference(x.saturated, y.saturated,
                             [](const std::array<bool, 3>& p, const std::array<bool, 3>& q) {
                               return p == q;
                             }),
            -1)
      << "saturated";
  // The law's state (the adaptive law's estimates) at every sample, and at the last.
  EXPECT_EQ(x.state_names, y.state_names);
  EXPECT_EQ(first_difference(x.state, y.state, eq1), -1) << "state";
  EXPECT_EQ(first_difference(lane.last_state, scalar.last_state, eq1), -1) << "last_state";
  expect_same_metrics(lane.metrics, scalar.metrics, what);
}

// A run that recorded only its metrics (Recording::metrics) against the same run's full trace:
// no sample kept, the same status, counts and metrics bit for bit, and the law's state at the
// last sample is the trace's last row.
void expect_same_outcome(const SimulationResult& only, const SimulationResult& full,
                         const std::string& what) {
  SCOPED_TRACE(what + ", metrics only");
  EXPECT_EQ(only.trace.size(), 0u);
  EXPECT_TRUE(only.trace.state.empty());
  EXPECT_EQ(only.trace.state_names, full.trace.state_names);
  EXPECT_EQ(status_name(only.status.code), std::string(status_name(full.status.code)));
  EXPECT_TRUE(same(only.status.time, full.status.time)) << "status time";
  EXPECT_EQ(only.status.limb, full.status.limb);
  EXPECT_EQ(only.steps, full.steps);
  EXPECT_EQ(only.controller_evaluations, full.controller_evaluations);
  EXPECT_EQ(only.saturated_evaluations, full.saturated_evaluations);
  EXPECT_TRUE(same(only.peak_requested_force, full.peak_requested_force));
  const std::size_t n = full.trace.state_names.size();
  ASSERT_EQ(only.last_state.size(), n);
  ASSERT_EQ(full.last_state.size(), n);
  if (n > 0 && full.trace.size() > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_TRUE(same(only.last_state[i], full.trace.state_at(full.trace.size() - 1, i)))
          << full.trace.state_names[i];
      EXPECT_TRUE(same(full.last_state[i], full.trace.state_at(full.trace.size() - 1, i)))
          << full.trace.state_names[i];
    }
  }
  expect_same_metrics(only.metrics, full.metrics, what + ", metrics only");
}

const std::vector<int>& widths() {
  static const std::vector<int> w{1, 4, 8};
  return w;
}

// The jobs in lanes of width w, each compared with its scalar run.
void expect_lanes_equal_scalar(const std::vector<BatchJob>& jobs,
                               const std::vector<SimulationResult>& scalar, int w,
                               const std::string& what) {
  std::vector<LaneRun> runs;
  for (const BatchJob& j : jobs) runs.push_back(lane_run_from(j));
  const std::vector<SimulationResult> lanes =
      simulate_lanes(jobs.front().trajectory, jobs.front().options, runs, w);
  ASSERT_EQ(lanes.size(), jobs.size());
  // The same lanes keeping only the metrics, as a study runs them.
  const std::vector<SimulationResult> only = simulate_lanes(
      jobs.front().trajectory, jobs.front().options, runs, w, Recording::metrics);
  ASSERT_EQ(only.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string run = what + ", W = " + std::to_string(w) + ", run " + std::to_string(i);
    expect_same_run(lanes[i], scalar[i], run);
    expect_same_outcome(only[i], scalar[i], run);
  }
}

// The scalar runs of the jobs, each also run keeping only its metrics and compared with its
// full trace.
std::vector<SimulationResult> scalar_runs(const std::vector<BatchJob>& jobs) {
  std::vector<SimulationResult> out;
  for (const BatchJob& j : jobs) {
    out.push_back(simulate(j));
    expect_same_outcome(simulate(j, Recording::metrics), out.back(),
                        "scalar run " + std::to_string(out.size() - 1));
  }
  return out;
}

TEST(Lanes, WidthsOfThisMachine) {
  EXPECT_TRUE(lane_width_supported(1));
  const int w = lane_width_available();
  EXPECT_TRUE(w == 1 || w == 4 || w == 8);
  EXPECT_TRUE(lane_width_supported(w));
  EXPECT_FALSE(lane_width_supported(2));
  EXPECT_THROW(LaneSimulator(Trajectory(CircleTrajectory{}), SimulationOptions{}, 3),
               std::invalid_argument);
}

// Every shipped scenario: the lanes take those with the analytic plant and one of the paper's
// laws, and give the scalar run's bits, alone in its batch and as W identical copies; the others
// say why not.
TEST(Lanes, ShippedScenariosEqualTheScalarRunBitForBit) {
  // Read from the files: these have the analytic plant and one of the paper's four laws, or
  // (the last two: 1 kHz control, a plant apart from the model) sliding mode and adaptive; the
  // ten before them have [sensors] (1 um encoders, velocity by difference, 1 kHz), pick_and_place also
  // an actuator lag ([plant.actuators]).
  const std::set<std::string> expected_in_lanes{
      "line.toml", "montecarlo_payload.toml", "paper_circle.toml", "pd_circle.toml",
      "spline.toml", "waypoints.toml", "zoh_500hz.toml",
      "compare_exact.toml", "compare_montecarlo.toml", "compare_payload.toml",
      "identification_experiment.toml", "identification_fourier.toml", "pick_and_place.toml",
      "robot_exact_1khz.toml", "robot_friction.toml", "robot_payload.toml",
      "robot_payload_friction.toml", "sliding_mode_payload.toml", "adaptive_payload.toml"};
  std::set<std::string> in_lanes;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".toml") continue;
    const std::string name = entry.path().filename().string();
    Scenario sc;
    try {
      sc = load_scenario(entry.path());
    } catch (const InputError& e) {
      // A scenario needing a file of its own (an ANFIS model) is not one the lanes could take.
      ADD_FAILURE() << name << ": " << e.what();
      continue;
    }
    const BatchJob job = job_from_scenario(sc);
    const std::string why = lanes_unsupported(job);
    if (!why.empty()) {
      std::printf("  %-32s scalar: %s\n", name.c_str(), why.c_str());
      continue;
    }
    in_lanes.insert(name);
    std::printf("  %-32s lanes\n", name.c_str());
    const SimulationResult scalar = simulate(job);
    expect_same_outcome(simulate(job, Recording::metrics), scalar, name + " scalar");
    for (int w : widths()) {
      if (!lane_width_supported(w)) continue;
      const std::vector<BatchJob> copies(static_cast<std::size_t>(w), job);
      expect_lanes_equal_scalar({job}, {scalar}, w, name + " alone");
      if (w > 1) {
        expect_lanes_equal_scalar(copies, std::vector<SimulationResult>(copies.size(), scalar), w,
                                  name + " in copies");
      }
    }
  }
  EXPECT_EQ(in_lanes, expected_in_lanes);
}

std::vector<BatchJob> montecarlo_jobs(std::size_t runs,
                                      const std::string& scenario = "montecarlo_payload.toml",
                                      const std::string& uncertainty = "",
                                      const std::vector<Override>& overrides = {}) {
  const std::filesystem::path path = kScenarios / scenario;
  const StudyPlan plan =
      plan_study(read_scenario_text(path) + uncertainty, path.string(), overrides, {}, runs, 1);
  std::vector<BatchJob> jobs;
  for (std::size_t j = 0; j < study_jobs(plan); ++j) {
    ScenarioChecks checks;
    checks.uncertainty = false;
    checks.reachability = plan.check_reachability_per_job;
    const Scenario sc =
        parse_scenario(plan.text, plan.source, study_job_overrides(plan, j), checks);
    jobs.push_back(job_from_scenario(sc));
  }
  return jobs;
}

// 200 draws of the Monte Carlo scenario (tool and slider masses, Coulomb and viscous friction of
// the plant), W different plants side by side, in the machine's widest lanes.
TEST(Lanes, MonteCarloDrawsEqualTheScalarRuns) {
  const std::vector<BatchJob> jobs = montecarlo_jobs(kDraws);
  ASSERT_EQ(jobs.size(), kDraws);
  for (const BatchJob& j : jobs) ASSERT_EQ(lanes_unsupported(j), "");
  // The draws do differ lane by lane (else the test would compare one run with itself).
  EXPECT_NE(jobs[0].plant.robot->m4, jobs[1].plant.robot->m4);
  EXPECT_NE(jobs[0].plant.friction.coulomb.x(), jobs[1].plant.friction.coulomb.x());
  expect_lanes_equal_scalar(jobs, scalar_runs(jobs), lane_width_available(), "montecarlo");
}

// Draws of a scenario with sensors (robot_payload_friction.toml: 1 kHz control, 1 um encoders,
// velocity by difference, Stribeck friction with its peak), the plant's masses and friction
// drawn as montecarlo_payload.toml draws them (Coulomb below the file's breakaway), at widths 1,
// 4 and 8. kDraws / 4 (50) of them: each is a 4 s run on both paths at every width.
TEST(Lanes, MonteCarloDrawsWithSensorsEqualTheScalarRuns) {
  const std::string uncertainty =
      "\n[uncertainty]\n"
      "\"plant.m4\" = {truncated_normal = [0.8, 0.4, 0.05, 2.0]}\n"
      "\"plant.m3\" = {uniform = [0.15, 0.25]}\n"
      "\"plant.friction.coulomb\" = {uniform = [0, 4]}\n"
      "\"plant.friction.viscous\" = {uniform = [0, 12]}\n";
  const std::vector<BatchJob> jobs =
      montecarlo_jobs(kDraws / 4, "robot_payload_friction.toml", uncertainty);
  ASSERT_EQ(jobs.size(), kDraws / 4);
  for (const BatchJob& j : jobs) ASSERT_EQ(lanes_unsupported(j), "");
  ASSERT_FALSE(jobs[0].options.sensors.exact());
  ASSERT_GT(jobs[0].options.control_rate, 0.0);
  EXPECT_NE(jobs[0].plant.robot->m4, jobs[1].plant.robot->m4);
  EXPECT_NE(jobs[0].plant.friction.coulomb.x(), jobs[1].plant.friction.coulomb.x());
  const std::vector<SimulationResult> scalar = scalar_runs(jobs);
  for (int w : widths()) {
    if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, "sensors montecarlo");
  }
}

// Widths 1, 4 and 8 on the same draws (31: the last batch of 4 and of 8 is partial), each equal to
// the scalar runs and so to each other.
TEST(Lanes, WidthsOneFourEightGiveTheSameRuns) {
  const std::vector<BatchJob> jobs = montecarlo_jobs(31);
  const std::vector<SimulationResult> scalar = scalar_runs(jobs);
  int ran = 0;
  for (int w : widths()) {
    if (!lane_width_supported(w)) continue;
    expect_lanes_equal_scalar(jobs, scalar, w, "montecarlo");
    ++ran;
  }
  if (ran < 3) GTEST_SKIP() << "this CPU runs " << ran << " of the widths 1, 4, 8";
}

// Every law, with and without friction compensation (at the measured and the desired velocity),
// on plants with Stribeck and LuGre friction, continuous and held at 1 kHz; the controller's
// model equal to the plant's in some lanes (computed torque then takes the plant's terms) and
// not in others.
TEST(Lanes, LawsFrictionAndHoldEqualTheScalarRuns) {
  const Scenario base = load_scenario(kScenarios / "paper_circle.toml");
  for (ControllerType law : kAllControllers) {
    for (int variant = 0; variant < 3; ++variant) {
      for (double rate : {0.0, 1000.0}) {
        std::vector<BatchJob> jobs;
        for (int l = 0; l < 5; ++l) {
          BatchJob j = job_from_scenario(base);
          j.controller.type = law;
          if (law != ControllerType::computed_torque) {
            j.controller.kp = Eigen::Vector3d::Constant(8507.0);
            j.controller.kd = Eigen::Vector3d::Constant(436.0);
          }
          j.options.control_rate = rate;
          j.options.duration = 1.0;
          j.robot.viscous = Eigen::Vector3d(8.0, 9.0, 10.0);
          j.robot.coulomb = Eigen::Vector3d(2.0, 3.0, 4.0);
          if (l % 2 == 1) {  // a real robot apart from the model
            RobotParams r = j.robot;
            r.m4 += 0.1 * l;
            r.m3 += 0.01 * l;
            j.plant.robot = r;
          }
          if (variant >= 1) {
            j.controller.friction_compensation = true;
            j.controller.friction_velocity =
                variant == 1 ? FrictionVelocity::measured : FrictionVelocity::desired;
            j.controller.friction_smoothing = 1e-3 * (1 + l);
            FrictionParams& f = j.plant.friction;
            f.model = variant == 1 ? FrictionModel::stribeck : FrictionModel::lugre;
            f.coulomb = Eigen::Vector3d(2.0, 3.0, 4.0) * (0.5 + 0.25 * l);
            f.breakaway = f.coulomb * 1.5;
            f.viscous = Eigen::Vector3d(8.0, 9.0, 10.0);
          }
          jobs.push_back(j);
        }
        const std::vector<SimulationResult> scalar = scalar_runs(jobs);
        const std::string what = std::string(controller_name(law)) + " variant " +
                                 std::to_string(variant) + " rate " + std::to_string(rate);
        for (int w : widths()) {
          if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
        }
      }
    }
  }
}

// Lanes that stop early (a plant left without control falls out of the workspace or into a
// singularity; one driven by a gain far beyond RK4's stability blows up) stop as their scalar
// runs stop, at the same time, limb, position and measure, while the lanes beside them run to
// the end unchanged.
TEST(Lanes, AStoppedLaneIsMaskedAndReportedAsTheScalarRun) {
  const Scenario base = load_scenario(kScenarios / "pd_circle.toml");
  for (double rate : {0.0, 500.0}) {
    std::vector<BatchJob> jobs;
    for (int l = 0; l < 8; ++l) {
      BatchJob j = job_from_scenario(base);
      j.options.control_rate = rate;
      if (l == 1) {
        j.controller.kp.setZero();
        j.controller.kd.setZero();
      }
      if (l == 4) {
        j.controller.kp = Eigen::Vector3d::Constant(1e11);
        j.actuators.max_force = std::numeric_limits<double>::infinity();
      }
      if (l == 6) {
        j.controller.kp = Eigen::Vector3d::Constant(3e4);
        j.controller.kd = Eigen::Vector3d::Constant(0.0);
        j.actuators.max_force = 1e4;
      }
      jobs.push_back(j);
    }
    const std::vector<SimulationResult> scalar = scalar_runs(jobs);
    // The oracle's own verdicts: lanes 1 and 4 stop early, the rest run to the end.
    EXPECT_FALSE(scalar[1].status.ok()) << status_name(scalar[1].status.code);
    EXPECT_FALSE(scalar[4].status.ok()) << status_name(scalar[4].status.code);
    EXPECT_LT(scalar[1].trace.size(), scalar[0].trace.size());
    EXPECT_LT(scalar[4].trace.size(), scalar[0].trace.size());
    for (int l : {0, 2, 3, 5, 7}) EXPECT_TRUE(scalar[static_cast<std::size_t>(l)].status.ok());
    std::printf("  control_rate %g: lane 1 %s, lane 4 %s, lane 6 %s\n", rate,
                scalar[1].status.message().c_str(), scalar[4].status.message().c_str(),
                scalar[6].status.message().c_str());
    for (int w : widths()) {
      if (lane_width_supported(w)) {
        expect_lanes_equal_scalar(jobs, scalar, w, "stops, rate " + std::to_string(rate));
      }
    }
  }
}

// Jobs of paper_circle.toml for the sensor and actuator tests: every law, 1 s, the controller's
// model with friction (the compensation's), lane l's plant a heavier robot for odd l, and lane 3
// (of 5) stopping early (PD-type gains far beyond RK4's stability without a force limit).
std::vector<BatchJob> varied_jobs(ControllerType law, double control_rate, int lanes) {
  const Scenario base = load_scenario(kScenarios / "paper_circle.toml");
  std::vector<BatchJob> jobs;
  for (int l = 0; l < lanes; ++l) {
    BatchJob j = job_from_scenario(base);
    j.controller.type = law;
    if (law != ControllerType::computed_torque) {
      j.controller.kp = Eigen::Vector3d::Constant(8507.0);
      j.controller.kd = Eigen::Vector3d::Constant(436.0);
    }
    j.options.control_rate = control_rate;
    j.options.duration = 1.0;
    if (l % 2 == 1) {
      RobotParams r = j.robot;
      r.m4 += 0.1 * l;
      j.plant.robot = r;
    }
    if (l == 3) {
      j.controller.kp = Eigen::Vector3d::Constant(1e11);
      j.actuators.max_force = std::numeric_limits<double>::infinity();
    }
    jobs.push_back(j);
  }
  return jobs;
}

// The sensors of [sensors] in lanes: quantisation alone (velocity by difference), noise alone
// (velocity exact), both with the difference low-passed, and each with the friction compensation
// at the measured (so sensed) velocity, on every law and on plants apart from the model; each
// lane's noise is its scalar run's draws. The scalar runs' own traces show the sensing is on
// (q_sensed differs from q), so the test cannot pass with the lanes sensing exactly.
TEST(Lanes, SensorsEqualTheScalarRuns) {
  for (ControllerType law : kAllControllers) {
    for (int variant = 0; variant < 4; ++variant) {
      std::vector<BatchJob> jobs = varied_jobs(law, 1000.0, 5);
      for (BatchJob& j : jobs) {
        SensorParams& s = j.options.sensors;
        s.position_resolution = variant == 1 ? 0.0 : 1e-6;
        s.position_noise = variant == 0 ? 0.0 : 2e-6;
        s.velocity = variant == 1 ? VelocitySensing::exact : VelocitySensing::difference;
        s.velocity_cutoff = variant >= 2 ? 150.0 : 0.0;
        s.seed = 11;
        if (variant == 3) {
          j.controller.friction_compensation = true;
          j.controller.friction_velocity = FrictionVelocity::measured;
          j.robot.coulomb = Eigen::Vector3d(2.0, 3.0, 4.0);
          j.robot.viscous = Eigen::Vector3d(8.0, 9.0, 10.0);
          j.plant.friction.coulomb = Eigen::Vector3d(2.0, 3.0, 4.0);
          j.plant.friction.breakaway = Eigen::Vector3d(3.0, 4.5, 6.0);
          j.plant.friction.viscous = Eigen::Vector3d(8.0, 9.0, 10.0);
        }
      }
      const std::vector<SimulationResult> scalar = scalar_runs(jobs);
      ASSERT_GT(scalar[0].trace.size(), 2u);
      EXPECT_FALSE(same3(scalar[0].trace.q_sensed[1], scalar[0].trace.q[1]));
      EXPECT_FALSE(scalar[3].status.ok());
      const std::string what =
          std::string(controller_name(law)) + " sensors variant " + std::to_string(variant);
      for (int w : widths()) {
        if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
      }
    }
  }
}

// The encoder's halfway cases: a start position whose coordinates are odd multiples of half the
// quantum r = 2^-20 m (so q / r is k + 1/2 exactly) is sensed, at the first tick, as std::round
// rounds: away from zero. The scalar run's q_sensed there is the oracle's own check of it.
TEST(Lanes, QuantisationRoundsHalfwayCasesAsTheScalarRun) {
  const double r = std::ldexp(1.0, -20);
  for (ControllerType law : kAllControllers) {
    std::vector<BatchJob> jobs = varied_jobs(law, 1000.0, 4);
    const Eigen::Vector3d qd = jobs[0].trajectory.at(0.0).q;
    Eigen::Vector3d q0;
    for (int i = 0; i < 3; ++i) q0[i] = (std::floor(qd[i] / r) + 0.5) * r;
    for (BatchJob& j : jobs) {
      j.options.initial_position = q0;
      j.options.sensors.position_resolution = r;
      j.options.sensors.velocity = VelocitySensing::difference;
    }
    const std::vector<SimulationResult> scalar = scalar_runs(jobs);
    ASSERT_FALSE(scalar[0].trace.q_sensed.empty());
    for (int i = 0; i < 3; ++i) {
      const double k = q0[i] / r;
      ASSERT_EQ(k - std::floor(k), 0.5);  // a halfway case indeed
      const double away = (k > 0.0 ? std::floor(k) + 1.0 : std::floor(k)) * r;
      EXPECT_TRUE(same(scalar[0].trace.q_sensed[0][i], away)) << i;
    }
    for (int w : widths()) {
      if (lane_width_supported(w)) {
        expect_lanes_equal_scalar(jobs, scalar, w,
                                  std::string(controller_name(law)) + " halfway cases");
      }
    }
  }
}

// The actuators' lag and delay in lanes, each lane its own (a lag alone, a delay alone, both,
// a slower lag with a longer delay), with continuous control (the law once a step, the command
// held) and held at 1 kHz, on every law; lane 3 stops early. At 1 kHz the sensors of
// pick_and_place.toml too.
TEST(Lanes, ActuatorLagAndDelayEqualTheScalarRuns) {
  for (ControllerType law : kAllControllers) {
    for (double rate : {0.0, 1000.0}) {
      std::vector<BatchJob> jobs = varied_jobs(law, rate, 5);
      for (std::size_t l = 0; l < jobs.size(); ++l) {
        ActuatorParams& a = jobs[l].actuators;
        a.time_constant = l % 4 == 1 ? 0.0 : 1e-3 * static_cast<double>(l + 1);
        a.delay = l % 4 == 0 ? 0.0 : 1e-4 * static_cast<double>(l);  // l steps of dt = 1e-4 s
        if (rate > 0.0) {
          jobs[l].options.sensors.position_resolution = 1e-6;
          jobs[l].options.sensors.velocity = VelocitySensing::difference;
        }
      }
      const std::vector<SimulationResult> scalar = scalar_runs(jobs);
      // The lag shows: the force applied differs from the command requested, within the limit.
      ASSERT_GT(scalar[0].trace.size(), 2u);
      EXPECT_FALSE(same3(scalar[0].trace.force[1], scalar[0].trace.requested[1]));
      EXPECT_FALSE(scalar[3].status.ok());
      const std::string what =
          std::string(controller_name(law)) + " actuators, rate " + std::to_string(rate);
      for (int w : widths()) {
        if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
      }
    }
  }
}

// A study (run_study) in lanes and one at a time: the same outcomes, bit for bit, with jobs of
// two laws in one group (the second law's jobs run alone), jobs with an actuator lag beside jobs
// without (they cannot share lanes: the first's kind in a group runs in lanes), and jobs that stop early (a gain far beyond RK4's stability without a force
// limit) beside jobs that do not. A sweep of a [simulation] key runs one at a time.
TEST(Lanes, AStudyInLanesHasTheOutcomesOfOneRunAtATime) {
  const std::filesystem::path path = kScenarios / "paper_circle.toml";
  const StudyPlan plan = plan_study(
      read_scenario_text(path), path.string(),
      {{make_override("simulation.duration", "1.0", "test")}},
      {{"controller.type", {"pd", "pd_gravity"}, "--set"},
       {"actuators.max_force", {"120", "1e12"}, "--set"},
       {"controller.kp", {"[8507, 8507, 8507]", "[1e11, 1e11, 1e11]"}, "--set"},
       {"plant.actuators.time_constant", {"0", "0.002"}, "--set"}},
      0, 1);
  std::vector<std::size_t> jobs(study_jobs(plan));
  for (std::size_t j = 0; j < jobs.size(); ++j) jobs[j] = j;
  BatchOptions one;
  one.threads = 1;
  one.lanes = 1;
  std::vector<StudyOutcome> scalar;
  ASSERT_EQ(run_study(plan, jobs, scalar, one), jobs.size());
  std::size_t stopped = 0;
  for (const StudyOutcome& o : scalar) stopped += o.status != "ok";
  EXPECT_GT(stopped, 0u);
  EXPECT_LT(stopped, jobs.size());
  for (int w : {0, 4, 8}) {
    if (w != 0 && !lane_width_supported(w)) continue;
    BatchOptions lanes;
    lanes.threads = 2;
    lanes.lanes = w;
    EXPECT_EQ(study_lane_width(plan, lanes), w == 0 ? lane_width_available() : w);
    std::vector<StudyOutcome> out;
    ASSERT_EQ(run_study(plan, jobs, out, lanes), jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const std::string what = "W = " + std::to_string(w) + ", job " + std::to_string(j);
      EXPECT_TRUE(out[j].ran) << what;
      EXPECT_EQ(out[j].status, scalar[j].status) << what;
      EXPECT_EQ(out[j].message, scalar[j].message) << what;
      EXPECT_EQ(out[j].health, scalar[j].health) << what;
      EXPECT_TRUE(same(out[j].peak_requested_force, scalar[j].peak_requested_force)) << what;
      expect_same_metrics(out[j].metrics, scalar[j].metrics, what);
    }
  }
  const StudyPlan dt = plan_study(read_scenario_text(path), path.string(), {},
                                  {{"simulation.dt", {"1e-4", "2e-4"}, "--set"}}, 0, 1);
  BatchOptions widest;
  widest.lanes = 0;
  EXPECT_EQ(study_lane_width(dt, widest), 1);
}

// Jobs of paper_circle.toml for the laws of Slotine and Li (sliding_mode.hpp, adaptive.hpp): 1 s,
// lane l's plant a heavier robot for odd l and with Stribeck friction for l % 3 == 2 (the model
// has none, so the robust term and the adaptation have an error to work on), and settings that
// differ lane by lane in one batch: sliding mode's boundary layer (sign(s) in lane 1, phi = 0 on
// every axis; phi = 0 on the z axis alone in lane 4), rho given in lane 2, eta; the adaptive law's
// dead zone (lane 2), no adaptation (gain 0, lane 4), a box tight around the initial estimates
// (lane 5: estimates driven onto their bounds). Lane 3 stops early (K_D far beyond RK4's
// stability, no force limit).
std::vector<BatchJob> slotine_li_jobs(ControllerType law, double control_rate, int lanes) {
  const Scenario base = load_scenario(kScenarios / "paper_circle.toml");
  std::vector<BatchJob> jobs;
  for (int l = 0; l < lanes; ++l) {
    BatchJob j = job_from_scenario(base);
    j.controller.type = law;
    j.controller.kd = Eigen::Vector3d::Constant(law == ControllerType::sliding_mode ? 100.0 : 250.0);
    j.controller.lambda = Eigen::Vector3d(25.0, 25.0 + l, 30.0);
    j.options.control_rate = control_rate;
    j.options.duration = 1.0;
    if (l % 2 == 1) {
      RobotParams r = j.robot;
      r.m4 += 0.15 * l;
      r.m3 += 0.01 * l;
      j.plant.robot = r;
    }
    if (l % 3 == 2) {
      FrictionParams& f = j.plant.friction;
      f.coulomb = Eigen::Vector3d(2.0, 3.0, 4.0);
      f.breakaway = f.coulomb * 1.5;
      f.viscous = Eigen::Vector3d(8.0, 9.0, 10.0);
    }
    SlidingModeParams& sm = j.controller.sliding_mode;
    sm.eta = Eigen::Vector3d::Constant(1.0 + 0.5 * l);
    sm.phi = Eigen::Vector3d::Constant(0.01 + 0.005 * l);
    if (l == 1) sm.phi.setZero();
    if (l == 4) sm.phi.z() = 0.0;
    if (l == 2) sm.rho = Eigen::Vector3d(10.0, 12.0, 25.0);
    AdaptiveParams& a = j.controller.adaptive;
    if (l == 2) a.dead_zone = 0.004;
    if (l == 4) a.gain = BaseParameters::Zero();
    if (l == 5) {
      const BaseParameters theta = base_parameters(Model(j.robot));
      BaseParameters lower = theta, upper = theta;
      for (int k = 0; k < kNumBaseParameters; ++k) {
        const double w = 1e-3 * std::abs(theta[k]) + 1e-3;
        upper[k] = theta[k] + w;
        lower[k] = k == kParamA || k == kParamB ? theta[k] - 1e-3 * theta[k]
                                                  : std::max(0.0, theta[k] - w);
        if (k >= kParamViscous) lower[k] = 0.0;
      }
      a.lower = lower;
      a.upper = upper;
    }
    if (l == 3) {
      j.controller.kd = Eigen::Vector3d::Constant(1e8);
      j.actuators.max_force = std::numeric_limits<double>::infinity();
    }
    jobs.push_back(j);
  }
  return jobs;
}

const std::vector<ControllerType>& slotine_li_laws() {
  static const std::vector<ControllerType> laws{ControllerType::sliding_mode,
                                                ControllerType::adaptive};
  return laws;
}

// The oracle's own evidence that lane l's settings act: the adaptive estimates move (lane 0),
// stay put without adaptation (lane 4), and end on a bound of the tight box (lane 5); lane 3
// stops early.
void expect_slotine_li_variety(ControllerType law, const std::vector<SimulationResult>& scalar) {
  ASSERT_GE(scalar.size(), 6u);
  EXPECT_FALSE(scalar[3].status.ok());
  for (int l : {0, 1, 2, 4, 5}) EXPECT_TRUE(scalar[static_cast<std::size_t>(l)].status.ok()) << l;
  if (law != ControllerType::adaptive) return;
  const Trace& t0 = scalar[0].trace;
  ASSERT_EQ(t0.state_names.size(), static_cast<std::size_t>(kNumBaseParameters));
  const std::size_t last = t0.size() - 1;
  EXPECT_NE(t0.state_at(last, kParamA), t0.state_at(0, kParamA));
  const Trace& t4 = scalar[4].trace;
  for (int k = 0; k < kNumBaseParameters; ++k) {
    EXPECT_EQ(t4.state_at(t4.size() - 1, static_cast<std::size_t>(k)),
              t4.state_at(0, static_cast<std::size_t>(k)));
  }
  const Trace& t5 = scalar[5].trace;
  // The jobs kept alive: the bounds are read through them (ASan: a temporary's were freed).
  const auto bounds_jobs = slotine_li_jobs(law, 0.0, 6);
  const BaseParameters upper = *bounds_jobs[5].controller.adaptive.upper;
  const BaseParameters lower = *bounds_jobs[5].controller.adaptive.lower;
  int at_bound = 0;
  for (int k = 0; k < kNumBaseParameters; ++k) {
    const double x = t5.state_at(t5.size() - 1, static_cast<std::size_t>(k));
    at_bound += x == upper[k] || x == lower[k];
  }
  EXPECT_GT(at_bound, 0);
}

// Sliding mode and adaptive in lanes, continuous (the law at every RK4 stage; the adaptive
// estimates integrated by RK4 over the stages) and held at 1 kHz (the estimates by Euler over
// each hold), on plants apart from the model, with and without friction, the laws' settings
// differing lane by lane; the estimates (the trace's state) at every sample too.
TEST(Lanes, SlidingModeAndAdaptiveEqualTheScalarRuns) {
  for (ControllerType law : slotine_li_laws()) {
    for (double rate : {0.0, 1000.0}) {
      const std::vector<BatchJob> jobs = slotine_li_jobs(law, rate, 6);
      const std::vector<SimulationResult> scalar = scalar_runs(jobs);
      const std::string what = std::string(controller_name(law)) + " rate " + std::to_string(rate);
      SCOPED_TRACE(what);
      expect_slotine_li_variety(law, scalar);
      for (int w : widths()) {
        if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
      }
    }
  }
}

// The same laws with the sensors of [sensors] (1 um encoders, noise, velocity by difference
// low-passed, at 1 kHz): the law reads the sensed state, each lane its own noise.
TEST(Lanes, SlidingModeAndAdaptiveWithSensorsEqualTheScalarRuns) {
  for (ControllerType law : slotine_li_laws()) {
    for (int variant = 0; variant < 2; ++variant) {
      std::vector<BatchJob> jobs = slotine_li_jobs(law, 1000.0, 6);
      for (BatchJob& j : jobs) {
        SensorParams& s = j.options.sensors;
        s.position_resolution = 1e-6;
        s.position_noise = variant == 0 ? 0.0 : 2e-6;
        s.velocity = VelocitySensing::difference;
        s.velocity_cutoff = variant == 0 ? 0.0 : 150.0;
        s.seed = 13;
      }
      const std::vector<SimulationResult> scalar = scalar_runs(jobs);
      ASSERT_GT(scalar[0].trace.size(), 2u);
      EXPECT_FALSE(same3(scalar[0].trace.q_sensed[1], scalar[0].trace.q[1]));
      EXPECT_FALSE(scalar[3].status.ok());
      const std::string what =
          std::string(controller_name(law)) + " sensors variant " + std::to_string(variant);
      for (int w : widths()) {
        if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
      }
    }
  }
}

// ... with the actuators' lag and delay (the law once a step with continuous control, the
// adaptive estimates then by Euler over each step), continuous and at 1 kHz.
TEST(Lanes, SlidingModeAndAdaptiveWithActuatorLagEqualTheScalarRuns) {
  for (ControllerType law : slotine_li_laws()) {
    for (double rate : {0.0, 1000.0}) {
      std::vector<BatchJob> jobs = slotine_li_jobs(law, rate, 6);
      for (std::size_t l = 0; l < jobs.size(); ++l) {
        ActuatorParams& a = jobs[l].actuators;
        a.time_constant = l % 4 == 1 ? 0.0 : 1e-3 * static_cast<double>(l + 1);
        a.delay = l % 4 == 0 ? 0.0 : 1e-4 * static_cast<double>(l);
      }
      const std::vector<SimulationResult> scalar = scalar_runs(jobs);
      ASSERT_GT(scalar[0].trace.size(), 2u);
      EXPECT_FALSE(same3(scalar[0].trace.force[1], scalar[0].trace.requested[1]));
      EXPECT_FALSE(scalar[3].status.ok());
      const std::string what =
          std::string(controller_name(law)) + " actuators, rate " + std::to_string(rate);
      for (int w : widths()) {
        if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
      }
    }
  }
}

// Monte Carlo draws of the shipped sliding-mode and adaptive scenarios (1 kHz control, a plant
// apart from the model) with the plant's masses and friction drawn, 2 s each, at widths 1, 4, 8.
TEST(Lanes, SlidingModeAndAdaptiveMonteCarloDrawsEqualTheScalarRuns) {
  const std::string uncertainty =
      "\n[uncertainty]\n"
      "\"plant.m4\" = {truncated_normal = [1.3, 0.4, 0.3, 2.5]}\n"
      "\"plant.m3\" = {uniform = [0.15, 0.25]}\n"
      "\"plant.friction.coulomb\" = {uniform = [0, 5]}\n"
      "\"plant.friction.viscous\" = {uniform = [0, 15]}\n";
  for (const char* scenario : {"sliding_mode_payload.toml", "adaptive_payload.toml"}) {
    const std::vector<BatchJob> jobs =
        montecarlo_jobs(kDraws / 8, scenario, uncertainty,
                        {make_override("trajectory.duration", "2.0", "test")});
    ASSERT_EQ(jobs.size(), kDraws / 8);
    for (const BatchJob& j : jobs) ASSERT_EQ(lanes_unsupported(j), "");
    EXPECT_NE(jobs[0].plant.robot->m4, jobs[1].plant.robot->m4);
    EXPECT_NE(jobs[0].plant.friction.coulomb.x(), jobs[1].plant.friction.coulomb.x());
    const std::vector<SimulationResult> scalar = scalar_runs(jobs);
    for (int w : widths()) {
      if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, scenario);
    }
  }
}

// A study of the adaptive law in lanes and one at a time: the same outcomes, health included,
// with a projection box tight enough that the estimates end on their bounds (the oracle's
// health says estimates_at_bound) beside jobs with the default box, with a dead zone and without.
TEST(Lanes, AnAdaptiveStudyInLanesHasTheHealthOfOneRunAtATime) {
  const std::filesystem::path path = kScenarios / "adaptive_payload.toml";
  const BaseParameters theta = base_parameters(Model(load_scenario(path).robot));
  const auto array = [](const BaseParameters& v) {
    std::string out = "[";
    for (int k = 0; k < kNumBaseParameters; ++k) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", v[k]);
      out += (k > 0 ? ", " : "") + std::string(buf);
    }
    return out + "]";
  };
  BaseParameters upper = theta * 1.002;
  for (int k = kParamViscous; k < kNumBaseParameters; ++k) upper[k] = 0.05;
  const StudyPlan plan = plan_study(
      read_scenario_text(path), path.string(),
      {{make_override("trajectory.duration", "1.0", "test")}},
      {{"controller.upper_bounds", {array(upper), "[20, 2, 100, 400, 1000, 1000, 1000, 100, 100, 100]"},
        "--set"},
       {"controller.dead_zone", {"0", "0.003"}, "--set"},
       {"plant.m4", {"1.3", "0.7"}, "--set"}},
      0, 1);
  std::vector<std::size_t> jobs(study_jobs(plan));
  for (std::size_t j = 0; j < jobs.size(); ++j) jobs[j] = j;
  BatchOptions one;
  one.threads = 1;
  one.lanes = 1;
  std::vector<StudyOutcome> scalar;
  ASSERT_EQ(run_study(plan, jobs, scalar, one), jobs.size());
  std::size_t at_bound = 0;
  for (const StudyOutcome& o : scalar) at_bound += o.health.find("estimates_at_bound") != std::string::npos;
  EXPECT_GT(at_bound, 0u);
  EXPECT_LT(at_bound, jobs.size());
  for (int w : {0, 4, 8}) {
    if (w != 0 && !lane_width_supported(w)) continue;
    BatchOptions lanes;
    lanes.threads = 2;
    lanes.lanes = w;
    std::vector<StudyOutcome> out;
    ASSERT_EQ(run_study(plan, jobs, out, lanes), jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const std::string what = "W = " + std::to_string(w) + ", job " + std::to_string(j);
      EXPECT_TRUE(out[j].ran) << what;
      EXPECT_EQ(out[j].status, scalar[j].status) << what;
      EXPECT_EQ(out[j].health, scalar[j].health) << what;
      EXPECT_TRUE(same(out[j].peak_requested_force, scalar[j].peak_requested_force)) << what;
      expect_same_metrics(out[j].metrics, scalar[j].metrics, what);
    }
  }
}

// Jobs of test/anfis/circle_anfis.toml (ANFIS feedforward + PD, its networks trained on the
// circle; a plant with Stribeck friction apart from the model): 1 s, lane l's tool mass and gains
// its own, the networks read twice (lanes 0-2 and 4 share one copy, evaluated once for them;
// lanes 3 and 5 the other), lane 3 stopping early (Kp far beyond RK4's stability, no force limit).
std::vector<BatchJob> anfis_jobs(double control_rate, int lanes) {
  const std::filesystem::path path =
      std::filesystem::path(CPMSIM_SOURCE_DIR) / "test" / "anfis" / "circle_anfis.toml";
  const Scenario base = load_scenario(path);
  const Scenario again = load_scenario(path);
  EXPECT_NE(base.controller.anfis, again.controller.anfis);
  std::vector<BatchJob> jobs;
  for (int l = 0; l < lanes; ++l) {
    BatchJob j = job_from_scenario(l == 3 || l == 5 ? again : base);
    j.options.control_rate = control_rate;
    j.options.duration = 1.0;
    RobotParams r = j.plant.robot_for(j.robot);
    r.m4 += 0.1 * l;
    j.plant.robot = r;
    j.controller.kp = Eigen::Vector3d(3000.0 + 200.0 * l, 3500.0, 4000.0);
    j.controller.kd = Eigen::Vector3d::Constant(150.0 + 10.0 * l);
    if (l == 3) {
      j.controller.kp = Eigen::Vector3d::Constant(1e11);
      j.actuators.max_force = std::numeric_limits<double>::infinity();
    }
    jobs.push_back(j);
  }
  return jobs;
}

// ANFIS + PD in lanes: continuous (the feedforward at every RK4 stage) and held at 1 kHz, with
// the sensors (1 um encoders, noise, velocity by difference low-passed) and with the actuators'
// lag and delay, each lane its scalar run.
TEST(Lanes, AnfisEqualsTheScalarRuns) {
  for (int variant = 0; variant < 4; ++variant) {
    const double rate = variant == 0 || variant == 3 ? 0.0 : 1000.0;
    std::vector<BatchJob> jobs = anfis_jobs(rate, 6);
    for (std::size_t l = 0; l < jobs.size(); ++l) {
      BatchJob& j = jobs[l];
      if (variant == 2) {
        SensorParams& s = j.options.sensors;
        s.position_resolution = 1e-6;
        s.position_noise = 2e-6;
        s.velocity = VelocitySensing::difference;
        s.velocity_cutoff = 150.0;
        s.seed = 17;
      }
      if (variant == 3) {
        j.actuators.time_constant = l % 4 == 1 ? 0.0 : 1e-3 * static_cast<double>(l + 1);
        j.actuators.delay = l % 4 == 0 ? 0.0 : 1e-4 * static_cast<double>(l);
      }
    }
    const std::vector<SimulationResult> scalar = scalar_runs(jobs);
    EXPECT_FALSE(scalar[3].status.ok());
    for (int l : {0, 1, 2, 4, 5}) EXPECT_TRUE(scalar[static_cast<std::size_t>(l)].status.ok()) << l;
    const std::string what = "anfis variant " + std::to_string(variant);
    for (int w : widths()) {
      if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, what);
    }
  }
}

// Monte Carlo draws of the ANFIS scenario (the plant's masses and friction drawn), 2 s each.
TEST(Lanes, AnfisMonteCarloDrawsEqualTheScalarRuns) {
  const std::string uncertainty =
      "\n[uncertainty]\n"
      "\"plant.m4\" = {uniform = [0.8, 1.8]}\n"
      "\"plant.friction.coulomb\" = {uniform = [1, 3.5]}\n";
  const std::filesystem::path path =
      std::filesystem::path(CPMSIM_SOURCE_DIR) / "test" / "anfis" / "circle_anfis.toml";
  const StudyPlan plan = plan_study(read_scenario_text(path) + uncertainty, path.string(),
                                    {make_override("trajectory.duration", "2.0", "test")}, {},
                                    kDraws / 8, 1);
  std::vector<BatchJob> jobs;
  for (std::size_t j = 0; j < study_jobs(plan); ++j) {
    ScenarioChecks checks;
    checks.uncertainty = false;
    checks.reachability = plan.check_reachability_per_job;
    jobs.push_back(job_from_scenario(
        parse_scenario(plan.text, plan.source, study_job_overrides(plan, j), checks)));
  }
  ASSERT_EQ(jobs.size(), kDraws / 8);
  for (const BatchJob& j : jobs) ASSERT_EQ(lanes_unsupported(j), "");
  EXPECT_NE(jobs[0].plant.robot->m4, jobs[1].plant.robot->m4);
  const std::vector<SimulationResult> scalar = scalar_runs(jobs);
  for (int w : widths()) {
    if (lane_width_supported(w)) expect_lanes_equal_scalar(jobs, scalar, w, "anfis montecarlo");
  }
}

TEST(Lanes, RefusesWhatTheLanesDoNotRun) {
  const Scenario sc = load_scenario(kScenarios / "paper_circle.toml");
  BatchJob j = job_from_scenario(sc);
  EXPECT_EQ(lanes_unsupported(j), "");
  // Every law: taken (an ANFIS law without its networks is refused by start(), below).
  BatchJob a = j;
  a.controller.type = ControllerType::anfis_pd;
  a.controller.anfis = nullptr;
  for (ControllerType law : {ControllerType::sliding_mode, ControllerType::adaptive,
                             ControllerType::anfis_pd}) {
    BatchJob sl = j;
    sl.controller.type = law;
    EXPECT_EQ(lanes_unsupported(sl), "") << controller_name(law);
  }
  // Sensors, actuator lag and delay: taken.
  BatchJob s = j;
  s.options.control_rate = 1000.0;
  s.options.sensors.position_resolution = 1e-6;
  EXPECT_EQ(lanes_unsupported(s), "");
  BatchJob d = j;
  d.actuators.time_constant = 2e-3;
  d.actuators.delay = 3e-4;
  EXPECT_EQ(lanes_unsupported(d), "");
  // ... but runs with a lag or a delay do not share a batch with runs without.
  EXPECT_NE(lanes_incompatible(lane_run_from(j), lane_run_from(d)).find("plant.actuators"),
            std::string::npos);
  BatchJob m = j;
  m.plant.kind = PlantKind::mujoco;
  EXPECT_NE(lanes_unsupported(m).find("plant.type = mujoco"), std::string::npos);
  BatchJob e = j;
  e.options.stop_on_saturation = true;
  EXPECT_NE(lanes_unsupported(e), "");
  // Runs of different laws cannot share a batch.
  BatchJob p = j;
  p.controller.type = ControllerType::pd;
  const std::vector<LaneRun> mixed{lane_run_from(j), lane_run_from(p)};
  LaneSimulator sim(j.trajectory, j.options, 4 <= lane_width_available() ? 4 : 1);
  const std::vector<LaneRun> lagged{lane_run_from(j), lane_run_from(d)};
  if (sim.width() >= 2) {
    EXPECT_THROW(sim.start(mixed.data(), 2), std::invalid_argument);
    EXPECT_THROW(sim.start(lagged.data(), 2), std::invalid_argument);
  }
  const LaneRun bad = lane_run_from(a);
  EXPECT_THROW(sim.start(&bad, 1), InputError);
}

}  // namespace
}  // namespace cpmsim
