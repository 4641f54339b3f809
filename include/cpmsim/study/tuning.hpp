#pragma once
/// \file tuning.hpp
/// Gain tuning. The paper's procedure (Sections 5.3-5.4): for the PD family, Kd is the largest
/// value that keeps the force at t = 0 within max_force and Kp the smallest that keeps the
/// position error below a spec for t >= settle_time; for computed torque, Kp = Kd^2 / 4 (critical
/// damping, eq. 46) with the largest Kd that keeps every actuator within max_force over the run.
/// Searches bracket, then narrow the bracket on the simulated criterion. Alternatively (and for
/// the adaptive and sliding-mode laws, which the paper does not tune), the gains that minimise
/// the position RSME with no actuator beyond max_force (NLopt, COBYLA).
///
/// Every search stays within stability margins of the loop that runs (analysis/stability.hpp:
/// the plant's robot, the sampling, the actuators' lag and delay, the sensed velocity): the
/// gains can grow by a factor min_gain_margin, and the actuators' delay by min_delay_margin
/// control periods (RK4 steps for continuous control), with the loop still stable at every
/// analysed point of the path (MarginChecker). The gains found are analysed again at 50 points
/// (TuneResult::gain_margin, delay_margin) and are ok only within those margins.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cpmsim/analysis/stability.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim {

/// What the checker adds to a margin requirement (MarginChecker).
inline constexpr double kMarginSlack = 0.005;

/// The stability margins a tuner keeps.
struct MarginRequirement {
  double gain = 2.0;           ///< every feedback gain x this still stable (6 dB)
  double delay_periods = 2.0;  ///< this many control periods (dt when continuous) of extra delay
  int points = 20;             ///< analysed times along the run, start and end included
};

/// Checks gains against a MarginRequirement on a scenario's loop: the plant is linearised once
/// at the requirement's points; each check linearises the law and analyses the loop with the
/// gains times `gain`, and with `delay_periods` added to the delay, both (1 + kMarginSlack)
/// times the requirement, so that the analysis's margins of the gains found (bisections that end
/// within 0.1% below the boundary) read at least the requirement. Throws InputError as
/// analyze_stability.
class MarginChecker {
 public:
  MarginChecker(const Scenario& scenario, const MarginRequirement& requirement);
  /// The largest signed distance to instability (analysis/stability.hpp's instability()) over
  /// the points and both checks: <= 0 when the law `controller` meets the requirement.
  double violation(const ControllerParams& controller) const;
  bool met(const ControllerParams& controller) const { return violation(controller) <= 0.0; }
  const MarginRequirement& requirement() const { return requirement_; }
  /// The period the delay requirement counts in [s]: the control period, or dt.
  double period() const { return period_; }

 private:
  MarginRequirement requirement_;
  Model model_;
  Trajectory trajectory_;
  LoopTiming timing_;
  LoopTiming delayed_;
  double period_ = 0.0;
  std::vector<double> times_;
  std::vector<LinearLoop> plants_;
};

enum class TuneObjective {
  paper,  ///< the paper's procedure
  rsme,   ///< minimise the position RSME subject to |F_i| <= max_force throughout
};

/// The force limit as the searches read it: a run meets it when its largest requested force is
/// at most max_force x (1 + kForceTolerance) (0.012 N at 120 N).
inline constexpr double kForceTolerance = 1e-4;

struct TuneOptions {
  /// Position-error bound for t >= settle_time [m]; default: the paper's for the controller
  /// (3e-3, 3e-4, 1e-5 m for pd, pd_gravity, pd_feedforward; none for the others). A result
  /// that does not meet it is not ok.
  std::optional<double> spec;
  MarginRequirement margins;  ///< the stability margins every search keeps
  double rel_tol = 1e-3;    ///< relative width at which a search stops
  bool round_gains = true;  ///< whole-number gains, rounded to the safe side, as in Table 3
  double kp_max = 1e8;      ///< a search gives up above this
  double kd_max = 1e6;
  BatchOptions batch;       ///< threads for the probes of a search (results do not depend on it)
};

struct TuneResult {
  ControllerType type = ControllerType::pd;
  TuneObjective objective = TuneObjective::paper;
  /// false: no gain meets the criterion, the spec, the force limit or the margins (see message)
  bool ok = false;
  /// The batch was cancelled (BatchOptions::cancel) before the search ended: no gains.
  bool cancelled = false;
  std::string message;   ///< how the gains were found, or why none could be
  /// The gains found. Adaptive and sliding mode: lambda [1/s] and kd [N s/m], kp = lambda kd
  /// (their equivalent position gain, as the scenario reader sets it).
  double kp = 0.0;
  double kd = 0.0;
  double lambda = 0.0;
  std::optional<double> spec;  ///< the spec used [m]
  BatchOutcome outcome;        ///< the full run with the tuned gains
  int simulations = 0;         ///< simulations the search took (the final run included)
  bool capped = false;         ///< a gain stopped at the margins' cap (see message)
  /// The margins of the gains found, at 50 points (analysis/stability.hpp); std::nullopt:
  /// above 1e6 (gain), unbounded (delay).
  std::optional<double> gain_margin;
  std::optional<double> delay_margin;  ///< [s]
  bool margins_ok = false;             ///< within TuneOptions::margins
};

/// The law `type` with the scenario's settings and these gains (adaptive and sliding mode:
/// lambda and kd, kp = lambda kd).
ControllerParams with_gains(const Scenario& scenario, ControllerType type, double kp, double kd,
                            double lambda = 0.0);

/// Tunes the controller `type` for the scenario (its robot, plant, trajectory, max_force and
/// simulation options). The scenario's gains are the rsme objective's starting point only when
/// its controller is `type`; otherwise the paper's Table 3 gains for `type` are (the defaults
/// of the adaptive and sliding-mode laws for those): gains of other kinds have other units.
/// The adaptive and sliding-mode laws are tuned by the rsme objective whatever `objective`
/// (the result says so). Throws InputError for a bad spec, tolerance or margin.
TuneResult tune(const Scenario& scenario, ControllerType type, TuneObjective objective,
                const TuneOptions& options = {});

/// The largest |F_i| the controller asks for at t = 0 from the scenario's initial state [N].
double force_at_start(const Scenario& scenario, ControllerType type, double kp, double kd);

}  // namespace cpmsim
