#pragma once
/// \file simulation.hpp
/// Closed-loop simulation of the CPM (the paper's Section 5): the Lagrangian model as plant,
/// fixed-step RK4, a controller evaluated at every RK4 stage ("continuous") or at a control rate
/// with a zero-order hold, and traces sampled at a fixed rate. After construction the run
/// neither allocates nor throws; it ends early with a status on a non-finite value, a singular
/// limb or a workspace exit.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// Settings of one run.
struct SimulationOptions {
  double dt = 1e-4;              ///< RK4 step [s]
  double sample_rate = 1000.0;   ///< trace samples per second [Hz]; its period a multiple of dt
  double settle_time = 0.3;      ///< start of the window of max_position_error_after_settle [s]
  double control_rate = 0.0;     ///< [Hz]; 0 = continuous (every RK4 stage), else zero-order hold
  std::optional<double> duration;                 ///< [s]; default: the trajectory's duration
  std::optional<Eigen::Vector3d> initial_position;  ///< [m]; default: q_d(0)
  std::optional<Eigen::Vector3d> initial_velocity;  ///< [m/s]; default: 0 (at rest)
  /// A limb with |sin(th_i1 - th_i2)| below this is treated as singular and stops the run.
  double singularity_margin = 0.01;
  /// For searches (tuning): end the run early, with status stopped_early, at the first sample
  /// with t >= settle_time and |e| >= this [m]...
  std::optional<double> stop_if_error_after_settle_exceeds;
  /// ... or at the first controller evaluation that saturates an actuator.
  bool stop_on_saturation = false;
};

/// How a run ended.
enum class SimulationStatusCode {
  ok,                ///< reached the end
  non_finite,        ///< a NaN or inf in the state, the force or the acceleration
  singular,          ///< a limb came within singularity_margin of a singularity
  left_workspace,    ///< a limb could not reach the platform position
  stopped_early,     ///< a stop condition of a search was met (not a safety status)
};

const char* status_name(SimulationStatusCode code);

struct SimulationStatus {
  SimulationStatusCode code = SimulationStatusCode::ok;
  double time = 0.0;  ///< [s] when the run stopped
  int limb = -1;      ///< 0-based limb that caused the stop, -1 if none
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< platform position at the stop [m]
  double singularity_measure = 0.0;  ///< |sin(th_i1 - th_i2)| of that limb at the stop

  bool ok() const { return code == SimulationStatusCode::ok; }
  /// Human-readable description (allocates; not for the hot path).
  std::string message() const;
};

/// Samples of a run, t = 0 included, every 1/sample_rate up to and including the duration.
struct Trace {
  std::vector<double> t;             ///< [s]
  std::vector<Eigen::Vector3d> q;    ///< platform position [m]
  std::vector<Eigen::Vector3d> qd;   ///< platform velocity [m/s]
  std::vector<Eigen::Vector3d> q_des;   ///< desired position q_d [m]
  std::vector<Eigen::Vector3d> qd_des;  ///< desired velocity [m/s]
  std::vector<Eigen::Vector3d> e;       ///< q_d - q [m]
  std::vector<Eigen::Vector3d> edot;    ///< q_d_dot - q_dot [m/s]
  std::vector<Eigen::Vector3d> force;   ///< applied actuator forces [N]
  std::vector<PassiveAngles> angles;    ///< th_i1, th_i2 [rad]
  std::vector<std::array<bool, 3>> saturated;
  bool complete = true;  ///< false when the run stopped early

  std::size_t size() const { return t.size(); }
  void reserve(std::size_t n);
  void clear();
};

/// Error metrics of a trace (eq. 48-49).
struct Metrics {
  double position_rsme = 0.0;  ///< sqrt(mean |e|^2) over the samples [m]
  double velocity_rsme = 0.0;  ///< sqrt(mean |e_dot|^2) [m/s]
  double max_position_error_after_settle = 0.0;  ///< max |e| for t >= settle_time [m]
  double peak_force = 0.0;         ///< max |F_i| over samples and actuators [N]
  double saturated_fraction = 0.0;  ///< fraction of samples with any actuator saturated
  std::size_t samples = 0;
};

Metrics compute_metrics(const Trace& trace, double settle_time);

struct SimulationResult {
  SimulationStatus status;
  Trace trace;
  Metrics metrics;
  std::int64_t steps = 0;                  ///< RK4 steps taken
  std::int64_t controller_evaluations = 0;
  std::int64_t saturated_evaluations = 0;  ///< evaluations with any actuator saturated
  /// Largest |F_i| the control law asked for, before saturation, over every evaluation [N].
  double peak_requested_force = 0.0;
};

/// Step counts of a run, derived from validated options.
struct SimulationPlan {
  double duration = 0.0;                 ///< [s]
  std::int64_t total_steps = 0;          ///< RK4 steps
  std::int64_t steps_per_sample = 1;
  std::int64_t steps_per_control = 0;    ///< 0: continuous
  std::size_t samples = 0;               ///< trace length of a complete run
};

/// Validates the options for a trajectory lasting trajectory_duration [s] and derives the plan.
/// Throws InputError whose key() names the option at fault.
SimulationPlan plan_simulation(const SimulationOptions& options, double trajectory_duration);

/// Checks that q_d at every RK4 step time (runs over 200000 steps: 200000 evenly spaced ones and
/// the end; the run's own safety stops cover the rest), and the initial
/// position if set, is reachable and at least options.singularity_margin from a singularity. Throws InputError (key "trajectory" or
/// "simulation.initial_position") naming the first time and point that fail.
void check_trajectory(const Model& model, const Trajectory& trajectory,
                      const SimulationOptions& options);

/// A configured run. The constructor validates the options against the trajectory (throws
/// InputError) and allocates the trace; run() then neither allocates nor throws. The model must
/// outlive the simulator.
class alignas(64) Simulator {
 public:
  Simulator(const Model& model, Trajectory trajectory, const ControllerParams& controller,
            const SimulationOptions& options);

  /// Runs from the initial state to the end (or the first safety stop): reset(), then step()
  /// until it returns false.
  const SimulationResult& run();

  /// Back to the initial state at t = 0, with an empty trace and zero counts.
  void reset();
  /// Advances the run by one RK4 step from time() (recording the sample at time() when one is
  /// due). Returns false, and takes no step, once the run has ended: at the end (after its last
  /// sample) or at a stop (result().status says which); the metrics are then computed. Never
  /// throws or allocates. Call reset() once before the first step().
  bool step();
  /// Time of the current state [s] and the state itself.
  double time() const { return static_cast<double>(step_) * options_.dt; }
  const Eigen::Vector3d& position() const { return q_; }
  const Eigen::Vector3d& velocity() const { return qd_; }

  const SimulationResult& result() const { return result_; }
  /// Moves the result out (no copy of the trace). The simulator keeps an empty result, and
  /// step() returns false until the next reset() or run() (which allocates the trace again).
  SimulationResult release_result();
  const SimulationPlan& plan() const { return plan_; }

 private:
  // State derivative at (t, q, qd) with the reference ref; the controller runs at every stage
  // (continuous) or, held, when control_tick. Fills qdd. Returns false (with result_.status
  // set) to stop.
  bool derivative(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                  const Eigen::Vector3d& qd, bool control_tick, Eigen::Vector3d& qdd);
  // The controller at the state whose plant terms were just computed; false to stop.
  bool control(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
               const Eigen::Vector3d& qd);
  bool finish();
  void count_evaluation();
  void record(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd);
  void stop(SimulationStatusCode code, double t, const Eigen::Vector3d& q, int limb,
            double measure);

  const Model* model_;
  Trajectory trajectory_;
  SimulationOptions options_;
  Controller controller_;
  SimulationPlan plan_;
  // Work data of the last derivative evaluation (stage 1 of a step is what a sample records).
  DynamicsData plant_;
  TrajectoryPoint ref_;      // q_d at the current step's start (stage 1)
  TrajectoryPoint ref_mid_;  // q_d at its middle (stages 2 and 3)
  bool circle_ = false;  // the trajectory is a circle: its centre, cos and sin of omega dt / 2
  Eigen::Vector3d circle_center_ = Eigen::Vector3d::Zero();
  double half_turn_cos_ = 1.0;
  double half_turn_sin_ = 0.0;
  // The force applied now: the controller's last output (held between ticks).
  const ControlOutput& applied() const { return controller_.last(); }
  SimulationResult result_;
  Eigen::Vector3d q_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd_ = Eigen::Vector3d::Zero();
  std::int64_t step_ = 0;
  bool finished_ = true;
};

/// Convenience: build a Simulator and run it.
SimulationResult simulate(const Model& model, const Trajectory& trajectory,
                          const ControllerParams& controller, const SimulationOptions& options);

/// Integer ratio a / b when it is one within a relative 1e-9, else std::nullopt.
std::optional<std::int64_t> integer_ratio(double a, double b);

}  // namespace cpmsim
