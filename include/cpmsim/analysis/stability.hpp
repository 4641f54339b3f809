#pragma once
/// \file stability.hpp
/// Frozen-time linear stability of the closed loop along a trajectory: at chosen times the plant
/// and the law are linearised about the reference state q_d(t), q_d'(t), and the linear loop
/// that the simulator runs there (sim/simulation.hpp) is analysed with its timing: the law at
/// every RK4 stage (continuous), held over each step dt (continuous control with an actuator lag
/// or delay), or sampled at control_rate with a zero-order hold; the actuators' first-order lag
/// and transport delay (plant/actuators.hpp); the velocity the law reads (exact, a backward
/// difference, low-passed; plant/sensors.hpp).
///
/// The linearisation, with e = q_d - q as in the laws, in deviations dq = q - q_d, dv = q' - q_d':
///   plant:  dq'' = A_q dq + A_v dv + M(q_d)^-1 dF,
///           A_q = -M^-1 d/dq [M(q) q_d'' + G(q, q_d') q_d' + K(q)],
///           A_v = -M^-1 d/dq' [G(q_d, q') q' + f_v q']      (M, G, K and f_v of the plant's robot)
///   law:    dF = L_q dq_m + L_v dv_m   (the law's own derivatives at the reference, its
///           internal state frozen: the adaptive law at its initial estimates)
/// The plant's gradients come from central differences of its inverse dynamics at fixed q_d''
/// (about 1e-9 relative), the law's from central differences of ControlLaw::compute with the
/// reference held (steps 1e-6 m and 1e-6 m/s: sliding mode stays inside its boundary layer).
/// Coulomb and Stribeck friction are left out: they are not differentiable at a reversal (their
/// slope at v = 0 is F_C / v_C, a matter of the smoothing chosen) and dissipate on average;
/// viscous friction is in A_v. Encoder quantisation and noise are left out (not linear).
///
/// Sampled and held loops: the plant and lag are discretised exactly over the hold (matrix
/// exponential); a delay D = m T + f (0 <= f < T) holds the command of m + 1 periods ago over
/// [0, f) of each period and that of m periods ago over [f, T), so fractional delays are exact.
/// The loop is stable when the spectral radius of its one-period map is < 1. Continuous loops:
/// stable when every eigenvalue lambda of the linear system has Re < 0 and RK4 at dt keeps it,
/// |1 + z + z^2/2 + z^3/6 + z^4/24| < 1 for z = lambda dt.
///
/// Margins, at each point and as the smallest over the points:
/// - gain margin: the largest factor k by which every feedback gain (Kp and Kd; lambda and kd of
///   the adaptive and sliding-mode laws) can be multiplied with the loop still stable (bisection
///   to gain_tolerance relative; std::nullopt above max_gain). Below 1 when the loop is unstable
///   with its own gains (the largest stable factor under 1, or 0 when none is above 1e-6).
/// - delay margin: the largest transport delay [s] that can be added to the actuators' own with
///   the loop still stable (0 when it is unstable already). Adding a delay to a continuous law
///   makes the simulator hold it over each step: that held loop is what is analysed. Sampled: by
///   bisection to delay_tolerance relative; held at dt: from the frequency where the
///   loop's return ratio has an eigenvalue of modulus 1, to one dt, then checked (below).
///
/// Nothing here is on the simulation's hot path: it allocates and may throw InputError.

#include <complex>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/plant/sensors.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// How the simulator applies the law (sim/simulation.hpp).
enum class LoopTimingKind {
  continuous,  ///< at every RK4 stage (control_rate = 0, no actuator lag or delay)
  held,        ///< evaluated at every step dt and held over it (continuous control with a lag or delay)
  sampled,     ///< at control_rate, held over each control period
};

/// "continuous", "held" or "sampled".
const char* loop_timing_name(LoopTimingKind kind);

/// The timing of the loop at one point: what the simulator does between the law and the plant.
struct LoopTiming {
  LoopTimingKind kind = LoopTimingKind::continuous;
  double dt = 1e-4;            ///< RK4 step [s]
  double period = 0.0;         ///< hold [s]: dt (held), 1 / control_rate (sampled)
  double time_constant = 0.0;  ///< actuators' lag [s]
  double delay = 0.0;          ///< actuators' transport delay [s]
  VelocitySensing velocity = VelocitySensing::exact;
  double velocity_cutoff = 0.0;  ///< low-pass of the difference [Hz]; 0: none
};

/// The timing the simulator uses for these options and actuators.
LoopTiming loop_timing(const SimulationOptions& options, const ActuatorParams& actuators);

/// The linearised loop at one point (above): plant dq'' = A_q dq + A_v dv + M_inv dF, law
/// dF = L_q dq_m + L_v dv_m.
struct LinearLoop {
  Eigen::Matrix3d M_inv = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d A_q = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d A_v = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d L_q = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d L_v = Eigen::Matrix3d::Zero();
};

/// Stability of one linear loop.
struct LoopStability {
  bool stable = false;
  /// Sampled and held: the spectral radius of the one-period map; continuous: NaN.
  double spectral_radius = 0.0;
  /// Continuous: the largest real part of the eigenvalues [1/s]; else NaN.
  double max_real_part = 0.0;
  /// Continuous: the largest |R(lambda dt)| of RK4 over the eigenvalues; else NaN.
  double rk4_amplification = 0.0;
  int states = 0;  ///< size of the analysed state (plant, lag, sensing, delay line)
};

/// Largest delay line the exact analysis builds, in held commands (3 states each); a held loop
/// with a longer one is judged from its return ratio (loop_margins' crossing test) and its
/// spectral_radius is NaN.
inline constexpr int kMaxDelayCommands = 100;

/// The stability of `loop` with `timing` (above).
LoopStability analyze_loop(const LinearLoop& loop, const LoopTiming& timing);

/// |R(z)| of RK4, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
double rk4_amplification(std::complex<double> z);

/// Law derivatives at a gain factor k: fills L_q and L_v of the law with its gains times k.
using LawJacobian = std::function<void(double k, Eigen::Matrix3d& L_q, Eigen::Matrix3d& L_v)>;

struct StabilityOptions {
  int points = 50;                 ///< analysed times, evenly spaced, start and end included
  bool margins = true;             ///< compute the gain and delay margins
  double gain_tolerance = 1e-3;    ///< relative, of the gain margin's bisection
  double max_gain = 1e6;           ///< a gain margin above this is reported as std::nullopt
  double delay_tolerance = 1e-3;   ///< relative, of a sampled loop's delay margin
};

/// The margins of one point's loop (above). `jacobian` gives the law's derivatives at a gain
/// factor; `loop` holds the plant part (its L_q, L_v are ignored).
struct LoopMargins {
  std::optional<double> gain_margin;
  double delay_margin = 0.0;  ///< [s]
  bool delay_margin_capped = false;  ///< the search stopped at kMaxDelayCommands holds: at least this
};
LoopMargins loop_margins(const LinearLoop& loop, const LawJacobian& jacobian,
                         const LoopTiming& timing, const StabilityOptions& options);

/// One analysed point of a trajectory.
struct StabilityPoint {
  double time = 0.0;  ///< [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< q_d(t) [m]
  LoopStability loop;
  LoopMargins margins;  ///< when options.margins
};

/// The analysis of a trajectory.
struct StabilityReport {
  LoopTiming timing;
  bool margins = true;                ///< whether the margins were computed (options.margins)
  bool stable = false;                ///< stable at every point with the law's own gains
  std::optional<double> gain_margin;  ///< the smallest over the points (nullopt: all above max_gain)
  double delay_margin = 0.0;          ///< the smallest over the points [s]
  bool delay_margin_capped = false;
  std::size_t worst = 0;  ///< the point with the largest spectral radius (or real part, amplification)
  std::size_t gain_limiting = 0;   ///< the point giving gain_margin
  std::size_t delay_limiting = 0;  ///< the point giving delay_margin
  std::vector<StabilityPoint> results;
};

/// What the analysis of a run needs: the plant's robot and friction (its viscous part), the
/// controller's model and law, the trajectory, the run's options and the plant's actuators.
struct StabilityProblem {
  RobotParams plant_robot;
  FrictionParams plant_friction;
  RobotParams model;
  ControllerParams controller;
  Trajectory trajectory;
  SimulationOptions options;
  ActuatorParams actuators;
};

/// The controller with every feedback gain multiplied by k (the PD family, computed torque and
/// anfis_pd: kp and kd; adaptive and sliding mode: lambda and kd, and kp = lambda kd with them).
ControllerParams scale_gains(const ControllerParams& controller, double k);

/// The linearisation of the plant of `problem` at time t (L_q, L_v zero), and the law's
/// derivatives there at gain factor k. Throws InputError if q_d(t) is unreachable.
LinearLoop linearize_plant(const StabilityProblem& problem, double t);
void linearize_law(const StabilityProblem& problem, double t, double k, Eigen::Matrix3d& L_q,
                   Eigen::Matrix3d& L_v);
/// The same for the law `controller` on `model` about trajectory(t).
void linearize_law(const Model& model, const ControllerParams& controller,
                   const Trajectory& trajectory, double t, double k, Eigen::Matrix3d& L_q,
                   Eigen::Matrix3d& L_v);

/// A signed distance to instability of one loop: < 0 when stable. Sampled and held: spectral
/// radius - 1; continuous: max(max Re(lambda) dt, RK4 amplification - 1); a held loop judged by
/// its crossing (spectral radius NaN): -1e-3 when stable, 1 when not. Continuous in the gains
/// (for an optimiser's constraint).
double instability(const LoopStability& stability, const LoopTiming& timing);

/// The analysis at options.points times over the run's duration. Throws InputError for invalid
/// options, an unreachable point or a law that cannot be evaluated there.
StabilityReport analyze_stability(const StabilityProblem& problem,
                                  const StabilityOptions& options = {});

}  // namespace cpmsim
