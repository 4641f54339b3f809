#pragma once
/// \file tuning.hpp
/// Gain tuning. The paper's procedure (Sections 5.3-5.4): for the PD family, Kd is the largest
/// value that keeps the force at t = 0 within max_force and Kp the smallest that keeps the
/// position error below a spec for t >= settle_time; for computed torque, Kp = Kd^2 / 4 (critical
/// damping, eq. 46) with the largest Kd that keeps every actuator within max_force over the run.
/// Searches bracket, then narrow the bracket on the simulated criterion. Alternatively, the
/// gains that minimise the position RSME with no actuator beyond max_force (NLopt, COBYLA).
/// With a sampled controller (simulation.control_rate > 0) every search stays within
/// kSampledLoopGainFraction of the sampled loop's stability limits (sampled_loop_limit).

#include <limits>
#include <optional>
#include <string>

#include "cpmsim/study/batch.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim {

/// The share of the sampled loop's stability limits that tuning may use: the tuned gains can grow
/// by a factor of 2 (6 dB of gain margin) before a pole of the sampled loop reaches the unit circle.
inline constexpr double kSampledLoopGainFraction = 0.5;

/// Stability limits of the loop of a sampled controller: the force computed at each tick from the
/// sampled error and held over the period T (zero-order hold). Between ticks the error obeys
/// m e'' = -(Kp e_k + Kd e_dot_k): for computed torque on an exact model with m = 1 (its gains act
/// on accelerations), for the PD family along each eigenvector of M with m its eigenvalue (the
/// smallest, the fastest mode, binds). Discretised with the hold, with a = Kd T / m and
/// b = Kp T^2 / m, the poles solve z^2 - (2 - a - b/2) z + (1 - a + b/2) = 0 and lie inside the
/// unit circle iff b > 0, a < 2 (a pole reaches z = -1 at a = 2) and b < 2a (the complex pair
/// reaches |z| = 1 at b = 2a). So Kd < 2 m / T and Kp < 2 Kd / T; with Kp = Kd^2 / 4 (computed
/// torque) only Kd < 2 / T binds. The loop's other terms (gravity, feedforward, G q_dot) do not
/// move the poles of this linearisation.
struct SampledLoopLimit {
  bool sampled = false;  ///< false: continuous control, no limit (the limits are +inf)
  double period = 0.0;   ///< T [s]
  /// m [kg]: the smallest eigenvalue of M(q_d(t)) over the control ticks of the run (at least
  /// 2A, eq. 39); 1 for computed torque.
  double mass = 1.0;
  double mass_time = 0.0;  ///< the tick where that eigenvalue is smallest [s]
  /// Kd at which a pole reaches z = -1: 2 m / T [N s/m, or 1/s for computed torque].
  double kd_limit = std::numeric_limits<double>::infinity();
  /// kSampledLoopGainFraction * kd_limit.
  double kd_cap = std::numeric_limits<double>::infinity();
  /// Kp at which the complex poles reach |z| = 1 for this Kd: 2 Kd / T [N/m, or 1/s^2].
  double kp_limit(double kd) const {
    return sampled ? 2.0 * kd / period : std::numeric_limits<double>::infinity();
  }
  /// kSampledLoopGainFraction * kp_limit(kd).
  double kp_cap(double kd) const { return kSampledLoopGainFraction * kp_limit(kd); }
};

/// The stability limits of the scenario's sampled loop for the law `type` (continuous control:
/// sampled = false). Throws InputError for invalid simulation options.
SampledLoopLimit sampled_loop_limit(const Scenario& scenario, ControllerType type);

enum class TuneObjective {
  paper,  ///< the paper's procedure
  rsme,   ///< minimise the position RSME subject to |F_i| <= max_force throughout
};

struct TuneOptions {
  /// Position-error bound for t >= settle_time [m]; default: the paper's for the controller
  /// (3e-3, 3e-4, 1e-5 m for pd, pd_gravity, pd_feedforward). Unused by computed torque.
  std::optional<double> spec;
  double rel_tol = 1e-3;    ///< relative width at which a search stops
  bool round_gains = true;  ///< whole-number gains, rounded to the safe side, as in Table 3
  double kp_max = 1e8;      ///< a search gives up above this
  double kd_max = 1e6;
  BatchOptions batch;       ///< threads for the probes of a search (results do not depend on it)
};

struct TuneResult {
  ControllerType type = ControllerType::pd;
  TuneObjective objective = TuneObjective::paper;
  bool ok = false;       ///< false: no gain meets the criterion (see message)
  /// The batch was cancelled (BatchOptions::cancel) before the search ended: no gains.
  bool cancelled = false;
  std::string message;   ///< how the gains were found, or why none could be
  double kp = 0.0;
  double kd = 0.0;
  std::optional<double> spec;  ///< the spec used [m]
  BatchOutcome outcome;        ///< the full run with the tuned gains
  int simulations = 0;         ///< simulations the search took (the final run included)
  SampledLoopLimit limit;      ///< the sampled loop's stability limits (continuous: none)
  bool capped = false;         ///< a gain stopped at the stability cap (see message)
};

/// Tunes the controller `type` for the scenario (its robot, trajectory, max_force and
/// simulation options). The scenario's gains are the starting point (of the rsme objective, and
/// Kd of the PD family when the force at t = 0 does not bound it) only when its controller is
/// `type`; otherwise the paper's Table 3 gains for `type` are (gains of other kinds have other
/// units). Throws InputError for a bad spec or tolerance.
TuneResult tune(const Scenario& scenario, ControllerType type, TuneObjective objective,
                const TuneOptions& options = {});

/// The largest |F_i| the controller asks for at t = 0 from the scenario's initial state [N].
double force_at_start(const Scenario& scenario, ControllerType type, double kp, double kd);

}  // namespace cpmsim
