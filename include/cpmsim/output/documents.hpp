#pragma once
/// \file documents.hpp
/// The JSON documents of the CLI's --json outputs (and of the Python bindings, which return the
/// same dicts): one builder per document or row, so that both front ends write the same keys.
/// The key conventions are json.hpp's.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/identification/identify.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/feasibility.hpp"
#include "cpmsim/study/health.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/retime.hpp"
#include "cpmsim/study/size.hpp"
#include "cpmsim/study/stability.hpp"
#include "cpmsim/study/tuning.hpp"
#include "cpmsim/study/design.hpp"
#include "cpmsim/study/excitation.hpp"
#include "cpmsim/study/workspace.hpp"

namespace cpmsim {

/// `simulate --json`: the scenario, the plant it ran on, status, metrics (with the actuators'
/// sizing figures), the moves and cycle time of a path that stops (measure_moves with
/// simulation.settle_band; [] and null without moves), counts, the final estimates of a law
/// with a state (adaptive) and the warnings.
/// With `health`, also "health": {"healthy", "violations" (names), "details"} (health.hpp).
/// With `joint_forces` (simulate --joint-forces), also "joint_forces": {"robot": "plant",
/// "convention", "peaks": joint_force_peaks_to_json} (docs/joint-forces.md).
nlohmann::json simulate_document(const Scenario& scenario, const PlantSpec& plant,
                                 const SimulationResult& result,
                                 const std::vector<std::string>& warnings,
                                 const Health* health = nullptr,
                                 const JointForcePeaks* joint_forces = nullptr);

/// A batch outcome: the metrics' keys, status, peak_requested_force, saturated_evaluations.
nlohmann::json outcome_to_json(const BatchOutcome& outcome);

/// {"healthy": bool, "violations": [...], "details": [...]}.
nlohmann::json health_to_json(const Health& health);

/// A row of `table3 --json`: the metrics, the paper's gains and values, the error spec and
/// whether it is met, status, counts and the run's warnings (run_warnings with `options`).
nlohmann::json table3_row(const Table3Result& row, const SimulationOptions& options);

/// A row of `tune --json`: the run's outcome, the gains found, the objective's name, the spec,
/// the search's message and count, and the run's warnings.
nlohmann::json tune_row(const TuneResult& result, const std::string& objective,
                        const SimulationOptions& options);

/// A row of `postures --json`: the run's outcome, the posture, its gains, the path's singularity
/// margin, mass-matrix condition and inverse-dynamics peak, the tuning message, the warnings.
nlohmann::json posture_row(const PostureResult& result, const SimulationOptions& options);

/// `feasibility --json` without its "warnings" and "plant" (the caller's).
nlohmann::json feasibility_document(const Scenario& scenario, const FeasibilityReport& report);

/// `retime --json` without its "warnings" and "plant" (the caller's): the durations (optimal,
/// written, uniform, original) and ratios, the limits, the bound that binds longest and the
/// shares, the check of the written trajectory, and the grid (s, t, s_dot, s_ddot, force,
/// bound).
nlohmann::json retime_document(const Scenario& scenario, const RetimeResult& result);

/// `size --json` without its "scenario" (the caller's): the spec, step, runs and quantile,
/// whether a limit was found, the limit, the probe at it and one step below, the speeds needed,
/// and every probe.
nlohmann::json size_document(const SizeResult& result);

/// `stability --json` without its "warnings" and "plant" (the caller's): the timing analysed,
/// the verdict, the margins (null: unbounded; delay_margin_capped: at least the value), the
/// worst point and one entry per analysed point (NaN entries as null).
nlohmann::json stability_document(const Scenario& scenario, const StabilityReport& report);

/// `workspace --json` without its "warnings" and "plant" (the caller's): the robot the figures are
/// of, the margin, grid and bounding box, the volume (estimate, lower, upper, error bound, and the
/// share of the box), the counts, the extent of the usable points, the extremes of the measures
/// with where they are, and how the task path lies in it ("path"). The points themselves are
/// the CSV's (workspace_csv).
nlohmann::json workspace_document(const Scenario& scenario, const WorkspaceResult& result,
                                  const WorkspacePathCheck& path, ForceRobot robot);

/// `workspace --csv`: one row per usable grid point, in grid order (x fastest): x, y, z [m],
/// min_measure, min_limb (1 to 3), mass_condition, K_x, K_y, K_z [N], force_capability [m/s^2]
/// ("inf" without a force limit); every number with 17 significant digits.
std::string workspace_csv(const WorkspaceResult& result);

/// `design --json` without its "warnings" (the caller's): the varied keys and their ranges, the
/// objectives and their sense, the search's settings and counts, the front (each member's
/// "design" {key: value}, "objectives" {name: value}, "feasible", "violation") and the
/// scenario's own design ("baseline", with "dominated_by" and "on_front").
nlohmann::json design_document(const Scenario& scenario, const DesignOptions& options,
                               const DesignResult& result);

/// `design --csv`: "member" (front_000, ..., then "scenario" for the scenario's design), the
/// varied keys, the objectives, "feasible" (1 or 0); 17 significant digits, NaN as "nan".
std::string design_csv(const DesignOptions& options, const DesignResult& result);

/// A regressor's condition as identify's and excite's JSON write it: condition_number ("inf"
/// when rank-deficient), rank, null_space (rank-deficient) or weakest_direction (the base
/// parameters' names), samples, rows.
nlohmann::json regressor_condition_json(const RegressorCondition& condition);

/// `excite --json` without its "warnings" (excitation_warnings, the caller's): the excitation's
/// frequency, harmonics, periods and duration, the condition of the optimised motion, of the
/// first feasible start and of the scenario's own trajectory (`own`), the search, the peak forces
/// and singularity measure, and the excitation as the scenario's "trajectory".
nlohmann::json excite_document(const Scenario& scenario, const ExcitationOptions& options,
                               const ExcitationResult& result, const TrajectoryCondition& own);

/// The "plant" key of a study's document, set only when the plant is not the default one.
void add_plant_if_not_default(nlohmann::json& document, const PlantSpec& plant);

/// {A, B, C, E, viscous [x, y, z], coulomb [x, y, z]}: ten base parameters by name.
nlohmann::json base_parameters_to_json(const BaseParameters& p);

/// `identify --json` (cpmsim-identify/1): the data's source, samples and period, the options,
/// the fit's sizes, the condition number, the WLS parameters with their std and relative std, the
/// OLS fit, the residual RMS, the cross-validation, how far WLS moved from OLS (in OLS std, and
/// the std ratio's range) and the warnings.
nlohmann::json identify_document(const Measurements& data, const IdentifyOptions& options,
                                 const IdentificationResult& result);

}  // namespace cpmsim
