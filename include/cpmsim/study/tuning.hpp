#pragma once
/// \file tuning.hpp
/// Gain tuning. The paper's procedure (Sections 5.3-5.4): for the PD family, Kd is the largest
/// value that keeps the force at t = 0 within max_force and Kp the smallest that keeps the
/// position error below a spec for t >= settle_time; for computed torque, Kp = Kd^2 / 4 (critical
/// damping, eq. 46) with the largest Kd that keeps every actuator within max_force over the run.
/// Searches bracket, then narrow the bracket on the simulated criterion. Alternatively, the
/// gains that minimise the position RSME with no actuator beyond max_force (NLopt, COBYLA).

#include <optional>
#include <string>

#include "cpmsim/study/batch.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim {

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
};

/// Tunes the controller `type` for the scenario (its robot, trajectory, max_force and
/// simulation options; its gains are the starting point of the rsme objective). Throws
/// InputError for a bad spec or tolerance.
TuneResult tune(const Scenario& scenario, ControllerType type, TuneObjective objective,
                const TuneOptions& options = {});

/// The largest |F_i| the controller asks for at t = 0 from the scenario's initial state [N].
double force_at_start(const Scenario& scenario, ControllerType type, double kp, double kd);

}  // namespace cpmsim
