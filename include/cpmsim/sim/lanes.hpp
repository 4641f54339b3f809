#pragma once
/// \file lanes.hpp
/// The lane engine: W runs of the closed loop advanced in lockstep, one run per SIMD lane
/// (structure of arrays), for the common case of the studies: the analytic plant with or without
/// its slider friction, one of the paper's four laws (with its friction compensation if set),
/// sliding mode or adaptive (its estimates, the law's state, per lane and integrated as the
/// Simulator integrates them), ANFIS + PD (each lane's networks evaluated by the scalar code at
/// the shared reference), continuous or zero-order-hold, the sensors of [sensors] (encoder quantisation, noise,
/// velocity by difference and its low-pass), the actuators' saturation, lag and delay, the full
/// trace or (Recording::metrics, what a study keeps) only the Metrics accumulated as the lanes
/// run, and the safety stops (non_finite, singular, left_workspace) masked per lane. The runs share the trajectory, the step plan and the sensors (SimulationOptions) and
/// differ in their parameters (each lane its plant robot, friction, controller model, gains,
/// force limit, lag and delay).
///
/// Same answers: a lane run equals the scalar Simulator's run bit for bit (status, time, limb,
/// position, every trace sample, Metrics, counts), whatever the lane width W. The kernels do
/// only IEEE-exact operations (+ - * / sqrt, comparisons, selects) in the scalar code's order,
/// compiled without contraction into FMA (-ffp-contract=off); the Stribeck friction's exp and
/// tanh are SLEEF's deterministic functions, which the scalar path calls too (dynamics/
/// friction.hpp: the same bits at every width), and every other transcendental (the
/// compensation's tanh, LuGre's exponentials, the trace's atan2) is computed lane by lane by the
/// same libm call the scalar path makes (Stribeck's exp is skipped where the scalar result does
/// not depend on its bits: no Stribeck peak). The sensors' noise is drawn lane by
/// lane from each lane's own generator, seeded as the scalar run's (Sensors), so each lane draws
/// its scalar run's numbers; the rounding to the encoder's quantum is std::round's, done in exact
/// operations. Runs the lanes cannot take
/// (lanes_unsupported) go to the scalar Simulator.
///
/// Width: 8 doubles on AVX-512, 4 on AVX2, 1 elsewhere, chosen at run time
/// (lane_width_available); each kernel is compiled for its instruction set alone, so the rest of
/// the library keeps its baseline flags.

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/sensors.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// One lane's own parameters: the analytic plant of `plant` with `friction`, driven by the
/// paper's `controller` designed on `model`, through `actuators`.
struct LaneRun {
  RobotParams plant;  ///< the robot simulated (its posture is the model's, as make_plant does)
  FrictionParams friction;
  RobotParams model;  ///< the controller's model
  ControllerParams controller;
  ActuatorParams actuators;
};

/// Why the lanes cannot run this (empty: they can): a search's stop condition (the lanes run
/// every law: the paper's four, sliding mode, adaptive and ANFIS + PD). The plant kind (MuJoCo) is the caller's to check: a LaneRun is always
/// the analytic plant.
std::string lanes_unsupported(const LaneRun& run, const SimulationOptions& options);

/// Why two runs cannot share one batch of lanes (empty: they can): the law, its friction
/// compensation and the velocity it compensates at must be the same in every lane, and the
/// actuators have a lag or a delay in every lane or in none. The settings of sliding mode and
/// adaptive (a boundary layer or sign(s), rho, eta; gains, adaptation off, box, dead zone)
/// may differ lane by lane.
std::string lanes_incompatible(const LaneRun& a, const LaneRun& b);

/// The widest lane width this machine runs: 8 (AVX-512F), 4 (AVX2) or 1.
int lane_width_available();
/// Whether width (1, 4 or 8) can run on this machine.
bool lane_width_supported(int width);

namespace lanes {
struct Block;  // the kernels' structure of arrays (src/sim/lane_block.hpp)
struct Kernel;
struct AnfisLanes;  // the ANFIS law's networks per lane (src/sim/lanes.cpp)
}  // namespace lanes

/// Up to width() runs in lockstep. The constructor validates the plan as the Simulator does
/// (throws InputError); start() sets up the lanes (validates each run as the Simulator's plant
/// and controller would, throws InputError; allocates the traces and the delay lines); step()
/// then neither allocates nor throws.
class LaneSimulator {
 public:
  /// width: 1, 4 or 8 (0: lane_width_available()); throws std::invalid_argument for a width
  /// this machine cannot run.
  LaneSimulator(Trajectory trajectory, const SimulationOptions& options, int width = 0);
  ~LaneSimulator();
  LaneSimulator(const LaneSimulator&) = delete;
  LaneSimulator& operator=(const LaneSimulator&) = delete;

  int width() const { return width_; }
  const SimulationPlan& plan() const { return plan_; }
  /// What the runs keep of their samples (Recording::trace unless set), from the next start()
  /// on: with Recording::metrics a lane accumulates its metrics and keeps no trace.
  void set_recording(Recording recording) { recording_ = recording; }
  Recording recording() const { return recording_; }

  /// Places count <= width() runs in the lanes at the initial state. Throws InputError for a run
  /// the lanes cannot take (lanes_unsupported) or an invalid one, std::invalid_argument for runs
  /// that cannot share a batch (lanes_incompatible) or count out of range.
  void start(const LaneRun* runs, int count);
  /// One step of every running lane; false once every lane has ended (results are then final).
  bool step();
  /// Runs the lanes of start() to their end.
  void run();
  /// Lane i's result (final once step() returned false).
  const SimulationResult& result(int i) const { return results_[static_cast<std::size_t>(i)]; }
  /// Moves lane i's result out.
  SimulationResult release_result(int i) {
    return std::move(results_[static_cast<std::size_t>(i)]);
  }

 private:
  void record(std::int64_t k, double t);
  void finish_lane(int i);
  void finish_stopped();

  int width_ = 1;
  const lanes::Kernel* kernel_ = nullptr;
  Trajectory trajectory_;
  SimulationOptions options_;
  SimulationPlan plan_;
  double period_ = 0.0;
  bool circle_ = false;
  CircleHalfStepBack circle_back_;
  std::unique_ptr<lanes::Block> block_;
  std::vector<FrictionParams> friction_;  // per lane, read by the friction callbacks
  std::vector<SimulationResult> results_;
  std::vector<MetricsAccumulator> metrics_;  // per lane
  Recording recording_ = Recording::trace;
  std::vector<bool> finished_;
  int count_ = 0;
  int stops_finished_ = 0;  // lanes stopped whose results finish_stopped() has made
  std::int64_t step_ = 0;
  bool running_ = false;
  TrajectoryPoint ref_, ref_mid_;
  // Per lane (lanes::kMaxWidth of each): the sensors' noise generators (Sensors' own: each lane
  // draws its scalar run's numbers), the actuators' lag and delay as configured, and the storage
  // of the kernels' delay lines.
  std::vector<std::mt19937_64> rng_;
  std::vector<std::normal_distribution<double>> normal_;
  std::vector<ActuatorDynamics> actuators_;
  std::vector<std::vector<double>> delay_lines_;
  std::unique_ptr<lanes::AnfisLanes> anfis_;
};

/// Runs every run, width() at a time (0: the machine's), in order; results[i] for runs[i].
/// The runs must share one batch (lanes_incompatible) and be supported (lanes_unsupported).
std::vector<SimulationResult> simulate_lanes(const Trajectory& trajectory,
                                             const SimulationOptions& options,
                                             const std::vector<LaneRun>& runs, int width = 0,
                                             Recording recording = Recording::trace);

}  // namespace cpmsim
