#pragma once
/// \file simulation.hpp
/// The closed loop (the paper's Section 5, and every study built on it): a plant (the robot
/// simulated; plant/plant.hpp), a control law with its own model (control/controller.hpp), the
/// actuators' saturation between them (plant/actuators.hpp), a reference trajectory, fixed steps
/// of dt, the controller evaluated at every stage of the plant's integrator ("continuous") or at
/// a control rate with a zero-order hold, and traces sampled at a fixed rate. This is the one
/// implementation of stepping, control ticks, hold, saturation, sampling, stops, trace and
/// metrics, for every plant. After construction a run neither allocates nor throws; it ends
/// early with a status on a non-finite value, a singular limb or a workspace exit.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <memory>

#include "cpmsim/numeric.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/plant/plant.hpp"
#include "cpmsim/plant/sensors.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// Settings of one run.
struct SimulationOptions {
  double dt = 1e-4;              ///< RK4 step [s]
  double sample_rate = 1000.0;   ///< trace samples per second [Hz]; its period a multiple of dt
  double settle_time = 0.3;      ///< start of the window of max_position_error_after_settle [s]
  /// Band of the pick-and-place metrics (sim/moves.hpp): a move has settled once |e| stays
  /// within it [m]; > 0 and finite.
  double settle_band = 1e-4;
  double control_rate = 0.0;     ///< [Hz]; 0 = continuous (every RK4 stage), else zero-order hold
  std::optional<double> duration;                 ///< [s]; default: the trajectory's duration
  std::optional<Eigen::Vector3d> initial_position;  ///< [m]; default: q_d(0)
  std::optional<Eigen::Vector3d> initial_velocity;  ///< [m/s]; default: 0 (at rest)
  /// The initial position and velocity of a run on trajectory: the options' if set, else q_d(0)
  /// and rest.
  Eigen::Vector3d start_position(const Trajectory& trajectory) const {
    return initial_position ? *initial_position : trajectory.at(0.0).q;
  }
  Eigen::Vector3d start_velocity() const {
    return initial_velocity ? *initial_velocity : Eigen::Vector3d::Zero();
  }
  /// A limb with |sin(th_i1 - th_i2)| below this is treated as singular and stops the run.
  double singularity_margin = 0.01;
  /// For searches (tuning): end the run early, with status stopped_early, at the first sample
  /// with t >= settle_time and |e| >= this [m]...
  std::optional<double> stop_if_error_after_settle_exceeds;
  /// ... or at the first controller evaluation that saturates an actuator.
  bool stop_on_saturation = false;
  /// What a sampled controller measures ([sensors]; default: the plant's state itself).
  SensorParams sensors;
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
  /// 0-based index of the limb that caused the stop, -1 if none; the paper's limb number (in
  /// message() and in JSON, "limb") is index + 1.
  int limb = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< platform position at the stop [m]
  double singularity_measure = 0.0;  ///< |sin(th_i1 - th_i2)| of that limb at the stop
  /// The plant's own message (PlantEvent::detail), NUL-terminated, or empty: e.g. MuJoCo's
  /// error for a non_finite stop of the MuJoCo plant.
  std::array<char, kPlantDetailSize> detail{};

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
  std::vector<Eigen::Vector3d> qdd_des;  ///< desired acceleration q_d'' [m/s^2]
  std::vector<Eigen::Vector3d> e;       ///< q_d - q [m]
  std::vector<Eigen::Vector3d> edot;    ///< q_d_dot - q_dot [m/s]
  std::vector<Eigen::Vector3d> force;   ///< applied actuator forces [N]
  std::vector<Eigen::Vector3d> requested;  ///< what the law asked for, before saturation [N]
  std::vector<Eigen::Vector3d> friction;   ///< the sliders' friction force (Plant::friction) [N]
  /// What the law read at its last evaluation at or before the sample (the control tick whose
  /// force is applied): the sensors' position and velocity ([sensors]), or the plant's own state
  /// when sensing is exact. With continuous control the law reads the plant at each sample, so
  /// these equal q and qd; with a zero-order hold they are the state of the last tick [m], [m/s].
  std::vector<Eigen::Vector3d> q_sensed;
  std::vector<Eigen::Vector3d> qd_sensed;
  std::vector<PassiveAngles> angles;    ///< th_i1, th_i2 [rad]
  std::vector<std::array<bool, 3>> saturated;
  /// The names of the control law's internal state (ControlLaw::state_name: "A_hat", ... for the
  /// adaptive law); empty for a law without one.
  std::vector<std::string> state_names;
  /// That state at each sample: state_names.size() values a sample, sample after sample.
  std::vector<double> state;
  bool complete = true;  ///< false when the run stopped early

  std::size_t size() const { return t.size(); }
  /// Entry i of the law's state at sample k.
  double state_at(std::size_t k, std::size_t i) const { return state[k * state_names.size() + i]; }
  void reserve(std::size_t n);
  /// Empties the samples (state_names, which describe the columns, stay).
  void clear();
  /// Empties the samples and frees their storage (state_names stay).
  void release_samples();
  /// The law's state at the last sample into out[0, out.size()) (out.size() <= state_names'
  /// size); out is left as it is when there is no sample.
  void last_state(std::vector<double>& out) const;
};

/// Sizing figures of one actuator (slider i, whose speed is the platform's q_i' since the CPM's
/// active joints are its Cartesian coordinates) over the samples of a trace. Peaks and RMS are
/// over the samples (RMS = sqrt(mean F_i^2), every sample weighing the same); the power is
/// p_i = F_i q_i' with the applied force; the works are trapezoidal integrals of p_i (net) and
/// of max(p_i, 0) (positive) over consecutive samples. docs/sizing.md has the definitions.
struct ActuatorSizing {
  double peak_force = 0.0;            ///< max |F_i| of the applied force [N]
  double rms_force = 0.0;             ///< sqrt(mean F_i^2) of the applied force [N]
  double peak_requested_force = 0.0;  ///< max |F_i| the law requested, at the samples [N]
  double rms_requested_force = 0.0;   ///< sqrt(mean F_i^2) of the requested force [N]
  double peak_speed = 0.0;            ///< max |q_i'| [m/s]
  double peak_power = 0.0;            ///< max |F_i q_i'| [W]
  double positive_work = 0.0;         ///< trapezoid of max(F_i q_i', 0) over the run [J]
  double net_work = 0.0;              ///< trapezoid of F_i q_i' over the run [J]
  /// The same two over the whole periods of a periodic path, divided by their number
  /// (Metrics::periods; 0 without one) [J].
  double positive_work_per_period = 0.0;
  double net_work_per_period = 0.0;
};

/// Error metrics of a trace (eq. 48-49) and the actuators' sizing figures.
struct Metrics {
  double position_rsme = 0.0;  ///< sqrt(mean |e|^2) over the samples [m]
  double velocity_rsme = 0.0;  ///< sqrt(mean |e_dot|^2) [m/s]
  double max_position_error_after_settle = 0.0;  ///< max |e| for t >= settle_time [m]
  double peak_force = 0.0;  ///< max |F_i| over samples and over the three actuators [N]
  double saturated_fraction = 0.0;  ///< fraction of samples with any actuator saturated
  /// The same over the samples with t >= settle_time (0 when there are none).
  double saturated_fraction_after_settle = 0.0;
  /// The applied force's mean step between consecutive samples with t >= settle_time, for the
  /// actuator where it is largest [N]: a loop that limit-cycles jumps by a sizeable share of the
  /// force limit every sample, a smooth one by a fraction of a newton.
  double force_step_after_settle = 0.0;
  /// The applied force's total variation per second over the samples with t >= settle_time,
  /// summed over the actuators [N/s] (sim/chattering.hpp: chattering(trace, settle_time).sum()).
  double chattering = 0.0;
  std::size_t samples = 0;
  /// Samples with t >= settle_time, those max_position_error_after_settle covers (0: it covers
  /// none and reads 0).
  std::size_t samples_after_settle = 0;
  /// Per actuator x, y, z (index 0, 1, 2).
  std::array<ActuatorSizing, 3> actuators{};
  /// The path's period that the per-period works use [s] (0: not periodic), and the whole
  /// periods from t = 0 that the trace covers up to one of its samples (0: none, the per-period
  /// works read 0).
  double period = 0.0;
  std::size_t periods = 0;
};

/// The metrics of a trace; `period` > 0 [s] (a periodic path's, repeat_period of moves.hpp)
/// adds the per-period works over the whole periods the trace covers. Allocates nothing.
Metrics compute_metrics(const Trace& trace, double settle_time, double period = 0.0);

/// compute_metrics one sample at a time, for a run that keeps no trace: add() each sample in
/// order, then metrics() gives the bits compute_metrics gives the trace of those samples. Holds
/// a few running sums; allocates nothing and never throws.
class MetricsAccumulator {
 public:
  MetricsAccumulator() = default;
  MetricsAccumulator(double settle_time, double period) : settle_(settle_time), period_(period) {}

  /// The sample at time t [s]: the errors e = q_d - q and e_dot, the applied and requested
  /// forces, the platform's velocity and which actuators saturate (the trace's columns).
  void add(double t, const Eigen::Vector3d& e, const Eigen::Vector3d& edot,
           const Eigen::Vector3d& force, const Eigen::Vector3d& requested,
           const Eigen::Vector3d& qd, const std::array<bool, 3>& saturated);
  Metrics metrics() const;

 private:
  double settle_ = 0.0;
  double period_ = 0.0;
  std::size_t samples_ = 0;
  double t_prev_ = 0.0;
  // The sizing sums: of F^2 and of the requested force's, the peaks, the works (all of them,
  // then those up to the last whole period's end) and the power at the previous sample.
  Eigen::Vector3d sum_f2_ = Eigen::Vector3d::Zero(), sum_r2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d peak_f_ = Eigen::Vector3d::Zero(), peak_r_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d peak_v_ = Eigen::Vector3d::Zero(), peak_p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d net_ = Eigen::Vector3d::Zero(), positive_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d net_at_period_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d positive_at_period_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_prev_ = Eigen::Vector3d::Zero();
  std::size_t periods_ = 0;
  // The errors' sums, the settled figures and the force's steps between settled samples (from
  // the sample at t_steps_from_).
  double sum_e2_ = 0.0, sum_v2_ = 0.0;
  double max_error_after_ = 0.0, peak_force_ = 0.0;
  std::size_t saturated_ = 0, saturated_after_ = 0, after_ = 0, steps_ = 0;
  Eigen::Vector3d step_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_prev_ = Eigen::Vector3d::Zero();
  double t_steps_from_ = 0.0;
};

/// What a run keeps of its samples: every sample in SimulationResult::trace (the default), or
/// only what its metrics and health need (the metrics accumulated as it runs, the law's state
/// at the last sample: SimulationResult::last_state), which is what a study keeps of a run.
/// The metrics are the same bits either way.
enum class Recording { trace, metrics };

struct SimulationResult {
  SimulationStatus status;
  /// Every sample (Recording::trace), or none but the law's state_names (Recording::metrics).
  Trace trace;
  Metrics metrics;
  /// The law's internal state at the last sample (Trace::state_names; empty for a law without
  /// one), whatever the recording.
  std::vector<double> last_state;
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

/// Budget of check_trajectory: the trajectory points it evaluates (+ the end) for a trajectory
/// of evaluation weight 1 (Trajectory::evaluation_weight: a Fourier series of N harmonics
/// weighs ceil(N / 5)) checked on one model; with a weight w and two models, a budget of
/// max_checks makes max_checks / (2 w) points. About 0.1 us a point and model in a Release
/// build, so about 20 ms at most.
inline constexpr std::int64_t kMaxTrajectoryChecks = 200'000;

/// Checks that q_d at every RK4 step time, and the initial position if set, is reachable, at
/// least options.singularity_margin from a singularity and within every slider's stroke
/// (RobotParams::stroke_min, stroke_max) for `model`, and for `plant_model` too
/// when not null (the real robot, whose lengths may differ; each point is evaluated once for
/// both). The step times are thinned to at most max_checks / (evaluation_weight x models) evenly
/// spaced ones and the end (the run's own safety stops cover the rest); a periodic trajectory
/// (Trajectory::period) is checked over its first period, which every later one repeats.
/// Throws InputError (key "trajectory" or "simulation.initial_position"; "robot.stroke" for a
/// stroke) naming the first time and point that fail, and for `plant_model` that it is the plant's robot. Returns the number
/// of trajectory points evaluated.
std::int64_t check_trajectory(const Model& model, const Trajectory& trajectory,
                              const SimulationOptions& options, const Model* plant_model = nullptr,
                              std::int64_t max_checks = kMaxTrajectoryChecks);

/// A configured run: the closed loop over a plant and a control law. The constructor validates
/// the options against the trajectory and places the plant at the initial state (throws
/// InputError); run() and step() then neither allocate nor throw.
///
/// Each step at t = k dt: the plant is observed (a safety stop ends the run); at a control tick
/// (every step when continuous, else every 1/control_rate) the law computes its request from the
/// observed state and the reference, the actuators saturate it, and the result is applied (and
/// held until the next tick); a sample is recorded when due; then the plant advances by dt,
/// asking for the force at each stage of its integrator when the control is continuous. When
/// the plant integrates the same model as the law's (same RobotParams), the law receives the
/// plant's dynamics terms at the state instead of evaluating its model again. A law with an
/// internal state (ControlLaw::state_size) has it integrated with the plant: with the analytic
/// plant's RK4 stages when the control is continuous, else by forward Euler over each hold
/// (control/controller.hpp); the trace records it at each sample.
class alignas(64) Simulator final : private StageForce {
 public:
  /// The general loop. plant and law must outlive the simulator; the actuators' limit is
  /// applied between them.
  Simulator(Plant& plant, ControlLaw& law, Trajectory trajectory,
            const SimulationOptions& options, const ActuatorParams& actuators = {});
  /// The analytic plant of `model` driven by the paper's controller designed on the same model
  /// (both owned by the simulator).
  Simulator(const Model& model, Trajectory trajectory, const ControllerParams& controller,
            const SimulationOptions& options, const ActuatorParams& actuators = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Runs from the initial state to the end (or the first safety stop): reset(), then step()
  /// until it returns false.
  const SimulationResult& run();

  /// Back to the initial state at t = 0, with an empty trace and zero counts.
  void reset();
  /// Advances the run by one step from time() (recording the sample at time() when one is
  /// due). Returns false, and takes no step, once the run has ended: at the end (after its last
  /// sample) or at a stop (result().status says which); the metrics are then computed. Never
  /// throws or allocates. Call reset() once before the first step().
  bool step();
  /// Time of the current state [s] and the state itself.
  double time() const { return static_cast<double>(step_) * options_.dt; }
  const Eigen::Vector3d& position() const { return plant_->position(); }
  const Eigen::Vector3d& velocity() const { return plant_->velocity(); }
  /// The actuators' last output: the force applied now (held between ticks) and what the law
  /// requested.
  const ActuatorOutput& actuators() const { return out_; }
  /// Whether the law receives the plant's dynamics terms (same model).
  bool shares_plant_terms() const { return share_terms_; }

  /// What the runs keep of their samples (Recording::trace unless set), from the next reset()
  /// or run() on; Recording::metrics frees the trace's storage (set-up: it may allocate).
  void set_recording(Recording recording);
  Recording recording() const { return recording_; }

  const SimulationResult& result() const { return result_; }
  /// Moves the result out (no copy of the trace). The simulator keeps an empty result, and
  /// step() returns false until the next reset() or run() (which allocates the trace again).
  SimulationResult release_result();
  const SimulationPlan& plan() const { return plan_; }
  Plant& plant() { return *plant_; }
  ControlLaw& law() { return *law_; }

 private:
  template <class P, class L>
  bool step_with(P& plant, L& law);
  template <class L>
  bool control(L& law, double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
               const Eigen::Vector3d& qd, const DynamicsTerms* plant_terms);
  bool control_failed(ControlStatus status, double t, const Eigen::Vector3d& q);
  template <class L>
  bool stage_control(L& law, double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                     const DynamicsTerms* plant_terms, Eigen::Vector3d& force);
  template <class L>
  void law_state_before(L& law, std::int64_t k);
  template <class L>
  void law_state_after(L& law, std::int64_t k);
  template <class L>
  struct Stages;
  struct LagStages;
  // StageForce for any plant and law (the generic path).
  bool stage_force(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                   const DynamicsTerms* plant_terms, Eigen::Vector3d& force) override;
  const TrajectoryPoint& reference_at(double t);
  void init();
  bool finish();
  bool plant_stopped(const Plant& plant);
  void record(double t, const Plant& plant);
  void stop(SimulationStatusCode code, double t, const Eigen::Vector3d& q, int limb,
            double measure, const char* detail = nullptr);

  std::unique_ptr<AnalyticPlant> owned_plant_;
  std::unique_ptr<ControlLaw> owned_law_;
  Plant* plant_;
  ControlLaw* law_;
  AnalyticPlant* analytic_ = nullptr;  // plant_ when it is the analytic plant (fast path)
  Controller* builtin_ = nullptr;      // law_ when it is the paper's controller (fast path)
  bool share_terms_ = false;
  bool sensing_ = false;  // the law sees the sensors' measurement, not the plant's state
  bool sensed_is_state_ = false;  // ... nor a held one: sensed_q_, sensed_qd_ are the plant's state
  bool dynamic_ = false;  // the actuators have a lag or a delay
  ActuatorDynamics actuators_;
  Sensors sensors_;
  Eigen::Vector3d held_ = Eigen::Vector3d::Zero();  // applied by a plant without stages
  bool stages_ = false;  // the law runs at the plant's stages (continuous, plant with stages)
  Trajectory trajectory_;
  SimulationOptions options_;
  ActuatorParams actuator_params_;
  SimulationPlan plan_;
  ActuatorOutput out_;       // the actuators' output: applied now, and requested
  TrajectoryPoint ref_;      // q_d at the current step's start, then at its end
  TrajectoryPoint ref_mid_;  // q_d at its middle (stages 2 and 3 of RK4)
  TrajectoryPoint ref_other_;  // q_d at a stage time of another integrator
  double t_mid_ = 0.0;
  double t_end_ = 0.0;
  double period_ = 0.0;  // repeat_period of the trajectory, for the per-period works
  // The law's internal state (ControlLaw::state_size): its size, integrated with the plant's RK4
  // stages (else by Euler over each hold, due at the next evaluation when pending).
  int law_states_ = 0;
  bool law_rk4_ = false;
  bool law_pending_ = false;
  int law_stage_ = 0;               // RK4: the stage whose x' comes next (1-3), 0 outside a step
  std::int64_t law_tick_step_ = 0;  // Euler: the step of the evaluation that gave law_k_
  LawState law_x0_ = LawState::Zero();   // x at the step's start
  LawState law_k_ = LawState::Zero();    // x' of the last stage (or evaluation)
  LawState law_sum_ = LawState::Zero();  // k1 + 2 k2 + 2 k3 + k4 so far
  LawState law_tmp_ = LawState::Zero();
  bool circle_ = false;  // the trajectory is a circle, whose mid-step references circle_back_ gives
  CircleHalfStepBack circle_back_;
  Eigen::Vector3d q0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sensed_q_ = Eigen::Vector3d::Zero();   // what the law read at its last tick
  Eigen::Vector3d sensed_qd_ = Eigen::Vector3d::Zero();
  SimulationResult result_;
  Recording recording_ = Recording::trace;
  MetricsAccumulator metrics_;
  std::int64_t step_ = 0;
  bool finished_ = true;
};

/// Convenience: build a Simulator and run it.
SimulationResult simulate(const Model& model, const Trajectory& trajectory,
                          const ControllerParams& controller, const SimulationOptions& options,
                          const ActuatorParams& actuators = {},
                          Recording recording = Recording::trace);
SimulationResult simulate(Plant& plant, ControlLaw& law, const Trajectory& trajectory,
                          const SimulationOptions& options, const ActuatorParams& actuators = {},
                          Recording recording = Recording::trace);

}  // namespace cpmsim
