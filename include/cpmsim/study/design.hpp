#pragma once
/// \file design.hpp
/// Multi-objective design of the robot for the scenario's task: which lengths (robot.L, L1, L2,
/// D) and masses give the largest usable workspace, the smallest actuator force, the widest
/// singularity margin... for this path. NSGA-II (pagmo) searches the box of the varied keys;
/// every candidate is the scenario with its [robot] (and so the plant's robot, which inherits
/// it) changed, scored by:
///   workspace_volume  the usable workspace's volume (compute_workspace at the design margin,
///                     strokes included) [m^3], maximised;
///   peak_force        max_i |F_i| of the plant's inverse dynamics with its friction along the
///                     path, at the trace's sample times (as `cpmsim inverse-dynamics`) [N],
///                     minimised;
///   min_singularity   the path's least |sin(th_i1 - th_i2)| at those times, maximised;
///   mass_condition    the path's largest cond(M(q)) at those times, minimised;
///   joint_force       the largest |F| any passive joint carries along the path at those times
///                     (joint_forces, as `inverse-dynamics --joint-forces`) [N], minimised.
/// The constraint: the path lies inside the usable workspace (every RK4 step time, as
/// check_workspace_path). NSGA-II has no constraint handling of its own, so a design that
/// violates it scores 1e9 + its violation (the share of the steps outside, in (0, 1]) on every
/// objective: any feasible design dominates it, and a smaller violation dominates a larger one.
/// The search is deterministic for a seed and does not depend on the thread count (the
/// candidates of a generation are scored in parallel, each by itself).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cpmsim/io/scenario.hpp"

namespace cpmsim {

class DesignJournal;  // design_journal.hpp

enum class DesignObjective { workspace_volume, peak_force, min_singularity, mass_condition, joint_force };

/// "workspace_volume", "peak_force", ...: the names of the CLI and the JSON.
const char* design_objective_name(DesignObjective objective);
/// The objective of a name; throws InputError (key `option`) naming the valid ones otherwise.
DesignObjective design_objective_from_name(const std::string& name, const std::string& option);
/// A comma-separated list of names ("workspace_volume,peak_force"; empty items skipped) into
/// objectives, each by design_objective_from_name (key `option`).
std::vector<DesignObjective> parse_design_objectives(const std::string& list, const std::string& option);
/// True for the objectives that are maximised (workspace_volume, min_singularity).
bool design_objective_maximised(DesignObjective objective);
/// The objective's unit as plain text: "m^3", "N", or "" for the ratios (min_singularity,
/// mass_condition).
const char* design_objective_unit(DesignObjective objective);
/// A design key's unit: "kg" for the masses robot.m1 ... m4, "m" for the lengths.
const char* design_key_unit(const std::string& key);

/// One varied key and its range: robot.L, robot.L1, robot.L2, robot.D [m] or robot.m1 ... m4 [kg].
struct DesignVariable {
  std::string key;
  double min = 0.0;
  double max = 0.0;
};

/// "KEY=MIN:MAX" (the CLI's --vary) into a variable; throws InputError (key "--vary") for an
/// unknown key, a malformed range or min >= max.
DesignVariable parse_design_variable(const std::string& text);

struct DesignOptions {
  std::vector<DesignVariable> vary;          ///< at least one, distinct keys
  std::vector<DesignObjective> objectives;   ///< at least one, distinct
  unsigned generations = 50;
  unsigned population = 48;   ///< NSGA-II: a multiple of 4, >= 8
  std::uint64_t seed = 1;
  unsigned threads = 0;       ///< 0: one per hardware thread
  double resolution = 0.04;   ///< of the workspace volume [m]
  int refine = 2;             ///< of the workspace volume
  /// The singularity measure of the usable workspace: unset, the scenario's (workspace_margin).
  std::optional<double> margin;
  /// Links whose mass follows their length [kg/m]: m1 = link1_density L1, m2 = link2_density L2
  /// for every design (the scenario's own too); unset: the masses are the scenario's or varied.
  std::optional<double> link1_density;
  std::optional<double> link2_density;
  const std::atomic<bool>* cancel = nullptr;  ///< stops between generations
  /// The search's journal (design_journal.hpp): every evaluation it holds is read instead of
  /// computed, every other one appended to it; null: none. Must outlive the search.
  DesignJournal* journal = nullptr;
  bool progress = false;      ///< a progress bar on stderr (a terminal only)
};

/// One design and its scores.
struct DesignEvaluation {
  std::vector<double> x;           ///< the varied keys' values, in DesignOptions::vary's order
  bool feasible = false;           ///< the path lies inside the usable workspace
  double violation = 0.0;          ///< share of the path's RK4 step times outside it
  std::vector<double> objectives;  ///< in DesignOptions::objectives' order, natural sense; NaN when infeasible
};

struct DesignResult {
  std::vector<DesignEvaluation> front;  ///< the non-dominated feasible designs, by the first objective
  DesignEvaluation baseline;            ///< the scenario's own design
  /// Front members that dominate the baseline (0: it is on the front, or beyond it).
  std::size_t baseline_dominated_by = 0;
  double margin = 0.0;                  ///< the workspace's singularity measure used
  std::uint64_t evaluations = 0;
  std::uint64_t resumed_evaluations = 0;  ///< of them, read from DesignOptions::journal
  unsigned generations = 0;             ///< run (fewer than asked when cancelled)
  bool cancelled = false;
};

/// The scenario with the design x (values of options.vary's keys) applied to its [robot], and
/// the links' masses from their densities when given (the plant's robot inherits [robot]; a
/// [plant] with robot keys of its own is refused by optimise_design). Does not validate.
Scenario design_scenario(const Scenario& scenario, const DesignOptions& options,
                         const std::vector<double>& x);

/// Scores one design (as the search does). Never throws for a design outside the workspace: it
/// is infeasible.
DesignEvaluation evaluate_design(const Scenario& scenario, const DesignOptions& options,
                                 const std::vector<double>& x);

/// True when a is at least as good as b on every objective and better on one (natural sense).
bool design_dominates(const std::vector<DesignObjective>& objectives, const std::vector<double>& a,
                      const std::vector<double>& b);

/// The front member a report shows by default: the knee, the member nearest the ideal point
/// once each objective is normalised over the front, u_k = (best_k - v_k) / (best_k - worst_k)
/// in [0, 1] (best and worst over the front's members in the objective's sense; u_k = 0 where all
/// members agree), by the Euclidean norm of u; of equal norms, the lowest index. Unset when the
/// front is empty.
std::optional<std::size_t> design_knee(const DesignOptions& options, const DesignResult& result);

/// Checks the options against the scenario as optimise_design does first, without searching.
/// Throws InputError as optimise_design.
void check_design_options(const Scenario& scenario, const DesignOptions& options);

/// The search. Throws InputError for bad options (key "--vary", "--objectives",
/// "--population", "--generations", "--resolution", "--margin") or a scenario it cannot vary.
DesignResult optimise_design(const Scenario& scenario, const DesignOptions& options);

}  // namespace cpmsim
