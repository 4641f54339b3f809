#pragma once
// Internal to the lane engine (sim/lanes.hpp): the structure of arrays its kernels work on, and
// the table of one kernel. Shared by the driver (lanes.cpp, baseline flags) and the kernels
// (lane_kernel_*.cpp, each compiled for its instruction set), so it holds only trivial types:
// no constructor, default member initialiser or inline function that a kernel's translation
// unit could emit with its own instructions for the driver to link to (the driver zeroes a
// Block with memset). Every array holds one value per lane, kMaxWidth lanes; a kernel of width W
// reads and writes the first W.

#include <cstdint>

namespace cpmsim {
struct FrictionParams;
}

namespace cpmsim::lanes {

inline constexpr int kMaxWidth = 8;

/// One value per lane.
struct alignas(64) Row {
  double v[kMaxWidth];
};
/// Three values per lane (x, y, z; or limbs 1-3), component-major.
struct alignas(64) Vec {
  Row c[3];
};

/// A Model's constants as kinematics and dynamics read them (model/model.hpp), per lane.
struct ModelRows {
  Row L, D_minus_L, L1, L2, inv_L1, inv_L2, L1sq, c, inv_L1L2, L1L2, minus_L2;
  Row twoA, twoB, minus_moment;  // 2A, 2B, -link_moment
  Vec sigma, gravity, K0;
};

/// The reference q_d, q_d', q_d'' at one time (shared by every lane).
struct Ref {
  double q[3], qd[3], qdd[3];
};

/// Law types as the kernels switch on them (ControllerType's paper four, the two laws of Slotine
/// and Li on the regressor: sliding mode and adaptive, and ANFIS + PD).
enum LawKind : int {
  kPd = 0,
  kPdGravity = 1,
  kPdFeedforward = 2,
  kComputedTorque = 3,
  kSlidingMode = 4,
  kAdaptive = 5,
  kAnfisPd = 6
};

/// The regressor's base parameters (identification/regressor.hpp, kNumBaseParameters).
inline constexpr int kParams = 10;

/// Stop codes as the kernels record them (SimulationStatusCode's safety stops).
enum StopCode : int { kRunning = 0, kNonFinite = 1, kSingular = 2, kLeftWorkspace = 3 };

struct Block;

/// The driver's per-lane functions for what is not IEEE-exact arithmetic: each computes, lane
/// by lane, the same libm expression as the scalar path.
struct Callbacks {
  /// The plant's friction at velocity qd, s seconds into the step (AnalyticPlant's
  /// friction_force; LuGre from the step's bristles Block::z), 0 for a lane without friction.
  void (*friction)(const Block& b, const Vec& qd, double s, Vec& ff);
  /// tanh(v_i / friction_smoothing) of each lane's controller (Controller::add_friction).
  void (*compensation_tanh)(const Block& b, const Vec& v, Vec& out);
  /// LuGre: the bristles advanced over the whole step with its mean velocity dq / h.
  void (*lugre_end)(Block& b, const Vec& dq, double h);
  /// std::exp and std::tanh of x in the lanes whose bit is set in `lanes` (the others of out
  /// untouched): the Stribeck friction's transcendentals, its arithmetic being the kernel's.
  void (*exp_lanes)(const Row& x, unsigned lanes, int width, Row& out);
  void (*tanh_lanes)(const Row& x, unsigned lanes, int width, Row& out);
  /// The ANFIS feedforward of each lane's networks at the shared reference
  /// (AnfisPdLaw::feedforward, lane by lane; Block::anfis is the driver's).
  void (*anfis_feedforward)(Block& b, const Ref& ref, Vec& ff);
};

struct Block {
  int width;  // the kernel's W
  // The shared plan.
  double margin;  // singularity margin
  int law;        // LawKind
  bool compensate;        // friction compensation
  bool measured_velocity; // ... at the measured velocity (else the desired)
  bool any_friction;      // some lane's plant has friction
  bool lugre;             // the plants' friction is LuGre
  bool all_share;         // every lane's law takes its plant's terms
  Callbacks cb;
  const FrictionParams* friction;  // per lane (driver)
  void* anfis;                     // the ANFIS law's networks per lane (driver)

  // Per-lane constants.
  ModelRows plant, ctrl;
  Vec kp, kd;      // gains
  Vec fv, fc;      // the controller model's friction (compensation)
  Row fmax;        // actuator limit [N]
  Row has_friction;  // 1: the plant has friction
  // The plants' Stribeck friction (stribeck_force), per slider: sqrt(2e) (F_brk - F_C), F_C,
  // f_v, v_St = sqrt(2) v_brk, v_C = v_brk / 10, each as stribeck_force computes it.
  Vec st_peak, st_fc, st_fv, st_vst, st_vc;
  Row share;         // 1: the law takes the plant's terms (same RobotParams)
  Row smoothing;     // the compensation's v_eps [m/s]

  // State (AnalyticPlant's): q, q', q'' at the step's start, the force applied (held), the
  // friction at the observed state, LuGre's bristles.
  Vec q, qd, k1v, held, ff, z;
  // The observed kinematics (for the trace's angles): link directions per limb.
  Vec e1x, e1y, e2x, e2y;
  // The actuators' output: requested, commanded (saturated, held between ticks), applied
  // (the command, or the output of the lag and delay), saturated (1/0).
  Vec requested, commanded, force, saturated;
  Row live;  // 1 while the lane runs

  // The sensors ([sensors], shared by the lanes; Sensors::measure) at the control ticks.
  bool sensing;           // not exact: the law reads the sensed state
  bool sense_noise;       // position_noise > 0
  bool sense_quantise;    // position_resolution > 0
  bool sense_difference;  // the velocity by difference of the sensed positions
  bool sense_filter;      // ... low-passed (velocity_cutoff > 0)
  bool sense_first;       // the next tick is the run's first
  double noise_sigma, resolution, sense_period, sense_alpha;
  double qd0[3];          // the run's initial velocity (the first tick's estimate)
  Vec noise;              // the tick's standard normal draws, lane by lane (the driver's)
  Vec sensed_q, sensed_qd;  // what the law read at the last tick (the trace's q/qd_sensed)
  Vec sense_previous;     // the previous tick's sensed position

  // The actuators' lag and delay ([plant.actuators]; ActuatorDynamics), per lane.
  bool dynamic;      // the lanes' actuators have a lag or a delay
  bool any_delay;    // some lane's have a delay
  Row lag;           // 1: a lag (time_constant > 0)
  Row e_half, e_full;  // its decays over half a step and a step, exp(-dt / (2 tau)), exp(-dt / tau)
  Vec act_u;         // the command reaching the sliders over the step (delayed)
  Vec act_f0;        // the lag's force at the step's start
  // Lane l's delay line: delay_length[l] commands (x, y, z each) in a ring at delay_line[l]
  // (the driver's storage), the next to leave at delay_next[l].
  double* delay_line[kMaxWidth];
  std::int64_t delay_length[kMaxWidth];
  std::int64_t delay_next[kMaxWidth];

  // Per-lane counts (whole numbers in doubles, exact below 2^53) and the stop.
  Row evaluations, saturated_evaluations, steps;
  Row peak_requested;
  int stops;  // lanes stopped since start() (each stops once): the loop finishes them
  int stop_code[kMaxWidth];
  int stop_limb[kMaxWidth];
  double stop_time[kMaxWidth];
  double stop_measure[kMaxWidth];
  double stop_position[3][kMaxWidth];

  // The law's reference model, kept for the last reference (Controller::reference_model).
  bool ref_valid;
  bool ref_with_velocity;
  double ref_q[3], ref_qd[3];
  Vec ref_M[3];  // rows of M at q_d: ref_M[i].c[j] = M(i, j)
  Vec ref_Gqd, ref_K;
  Row ref_unreachable;  // 1: the controller's model cannot reach q_d

  // The laws of Slotine and Li (sliding_mode.hpp, adaptive.hpp), per lane: Lambda, the
  // controller model's direction of gravity g / |g| (0 without gravity), and theta: the model's
  // base parameters (sliding mode) or the estimates theta_hat, the adaptive law's state.
  Vec lambda, g_hat;
  Row theta[kParams];
  Vec sm_k, sm_phi;  // sliding mode: k = rho + eta, the boundary layer phi
  // Adaptive: the gain P, the projection box, the dead zone, and theta_hat' of the last
  // evaluation.
  Row gain[kParams], lower[kParams], upper[kParams];
  Row dead_zone;
  Row theta_dot[kParams];
  // The loop's integration of theta_hat (Simulator::law_state_before / after), its schedule
  // shared by the lanes: RK4 over the stages (law_rk4) or Euler over each hold.
  bool law_rk4;
  int law_stage;             // RK4: the stage of the next evaluation after the first (0-3)
  bool law_pending;          // Euler: an update over the hold since law_tick_step is due
  std::int64_t law_step;     // the step now (the driver's)
  std::int64_t law_tick_step;
  double dt;
  Row law_k[kParams], law_x0[kParams], law_sum[kParams];
};

/// One kernel: a width and its two halves of a step (lane_kernel_impl.hpp).
struct Kernel {
  int width;
  /// Observe, control (at a tick) and apply at t = k h; false when no lane runs any more.
  bool (*begin_step)(Block& b, double t, bool tick, const Ref& ref);
  /// Advance by RK4 to (k + 1) h: with stages, the law at each (references at k h + h/2 and
  /// (k + 1) h), else the applied force held.
  void (*advance)(Block& b, std::int64_t k, double h, bool stages, const Ref& mid, const Ref& end);
};

/// The kernels compiled for each instruction set (nullptr when not built).
const Kernel* kernel_scalar();
const Kernel* kernel_avx2();
const Kernel* kernel_avx512();

}  // namespace cpmsim::lanes
