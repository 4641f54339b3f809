#pragma once
/// \file excitation.hpp
/// Exciting trajectories for identification: the coefficients of a FourierTrajectory chosen to
/// minimise the condition number of the stacked regressor (regressor.hpp), within the workspace
/// and the actuators' force limit (Swevers et al. 1997).
///
/// The stacked regressor is built as identify() builds it, without the filter: Y(q, q', q'')
/// at evenly spaced samples of the motion, the row of actuator i left out where |q_i'| <
/// min_speed (identify leaves such rows out: Coulomb friction is undefined near rest), each
/// column then scaled to unit Euclidean norm (a zero column is left at zero). Its condition
/// number is sigma_max / sigma_min of that matrix (inf when rank deficient); its rank counts the
/// singular values above 1e-10 sigma_max, identify's threshold for rejecting data.
///
/// Optimisation (optimise_excitation): the start conditions of FourierTrajectory (sum_l a_il = 0,
/// sum_l l b_il = 0) are solved for a_iN and b_iN, which leaves the centre and 2 (N - 1)
/// coefficients per axis free (3 + 6 (N - 1) variables). The cost is log10 of the condition
/// number over one period (the motion is periodic: more periods scale Y^T Y, not its condition).
/// Constraints are penalties: a sample outside the workspace of the model or of the plant or
/// outside a slider's stroke (robot.stroke: the excess relative to the stroke's length), a
/// limb's |sin(th_i1 - th_i2)| below simulation.singularity_margin + singularity_margin_extra,
/// or |F_i| above (1 - force_margin) actuators.max_force, where F = Y_plant theta_plant is the
/// inverse dynamics of the plant's robot with its viscous and Coulomb friction, turns the cost
/// into 1000 + the summed relative violations (the search starts feasible and is pushed back).
/// NLopt's Sbplx (derivative-free, deterministic) runs from a deterministic start and from
/// `restarts` seeded ones, each to max_evaluations; the best result is kept. The result depends
/// on the evaluations only (same bytes twice), unless the safety cap max_time stops a search.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// Condition of a stacked regressor (see the file comment).
struct RegressorCondition {
  double condition_number = 0.0;  ///< inf when rank deficient
  int rank = 0;                   ///< singular values > 1e-10 sigma_max
  /// The parameters (indices into theta) with a component > 0.1 in the null space (rank < 10),
  /// or, at full rank, > 0.3 in the weakest direction (the right singular vector of sigma_min).
  std::vector<int> weakest;
  std::size_t samples = 0;  ///< motion samples
  std::size_t rows = 0;     ///< actuator rows used (at most 3 per sample)
};

/// The stacked regressor of the trajectory at `samples` times t0 + k (t1 - t0) / samples,
/// k = 0..samples-1, for the model's geometry and gravity, and its condition. Throws InputError
/// naming the time if a sample is outside the workspace, or if samples < 1.
RegressorCondition regressor_condition(const Model& model, const Trajectory& trajectory,
                                       double t0, double t1, std::size_t samples,
                                       double min_speed);

struct ExcitationOptions {
  double duration = 0.0;        ///< of the experiment [s], > 0 (required)
  int harmonics = 5;            ///< N >= 2
  /// f_f [Hz]; 0: the frequency nearest 0.2 Hz with a whole number of periods in duration.
  /// Otherwise duration * f_f must be a whole number (to 1e-9).
  double base_frequency = 0.0;
  int samples_per_period = 0;   ///< of the cost; 0: max(200, 40 N)
  double min_speed = 0.01;      ///< rows slower than this are left out, as identify does [m/s]
  double force_margin = 0.1;    ///< |F_i| <= (1 - force_margin) max_force
  double singularity_margin_extra = 0.2;  ///< added to simulation.singularity_margin
  int restarts = 2;             ///< seeded starts after the deterministic one
  int max_evaluations = 4000;   ///< of the cost, per start
  double max_time = 60.0;       ///< safety cap on the whole search [s] (wall clock)
};

struct ExcitationResult {
  FourierTrajectory trajectory;  ///< the optimised motion, duration = options.duration
  RegressorCondition condition;  ///< of the optimised motion, over one period
  RegressorCondition initial;    ///< of the first feasible start (shrunk to feasibility)
  /// Peak |F_i| by inverse dynamics of the plant with its friction, on a grid 10 times finer
  /// than the cost's [N]; the limit applied, (1 - force_margin) max_force (inf: none).
  Eigen::Vector3d peak_force = Eigen::Vector3d::Zero();
  double force_limit = 0.0;
  /// Smallest |sin(th_i1 - th_i2)| of the model and the plant on that grid; the bound applied.
  double min_singularity_measure = 0.0;
  double singularity_bound = 0.0;
  int evaluations = 0;
  int starts = 0;
  int best_start = 0;            ///< 0: the deterministic start
  bool hit_time_limit = false;   ///< max_time stopped a search: the result depends on timing
  double base_frequency = 0.0;   ///< f_f used [Hz]
  int periods = 0;
};

/// Chooses the Fourier coefficients for sc's robot, plant and limits (see the file comment).
/// Throws InputError (key "duration", "harmonics", "base_frequency", ...) for bad options, or if
/// no feasible start is found (the centre of sc's trajectory outside the workspace).
ExcitationResult optimise_excitation(const Scenario& sc, const ExcitationOptions& options);

/// How the scenario's own trajectory excites the regressor, to set beside an excitation: over its
/// duration at the excitation's density of samples (at least 10, at most 1e5), with the rows
/// slower than options.min_speed left out (`own`) and with every row (`every_row`).
struct TrajectoryCondition {
  RegressorCondition own;
  RegressorCondition every_row;
};
TrajectoryCondition scenario_trajectory_condition(const Scenario& sc, const ExcitationOptions& options,
                                                  const ExcitationResult& result);

/// The warnings of an excitation of sc: a search stopped by max_time (the result then depends on
/// the machine), a simulation.duration or initial_position that the excitation does not follow.
std::vector<std::string> excitation_warnings(const Scenario& sc, const ExcitationOptions& options,
                                             const ExcitationResult& result);

/// The text of a scenario file: `text` (a scenario's TOML, from `source`) with its [trajectory]
/// table replaced by `trajectory` (comments and everything else kept; the table appended when
/// absent), and `header` (comment lines) at the top. Throws InputError if the file's
/// trajectory is not a [trajectory] table (an inline table or dotted keys).
std::string replace_trajectory(std::string_view text, const std::string& source,
                               const FourierTrajectory& trajectory, const std::string& header);

/// The [trajectory] table of a Fourier trajectory as TOML (shortest round-trip numbers).
std::string fourier_trajectory_toml(const FourierTrajectory& trajectory);

}  // namespace cpmsim
