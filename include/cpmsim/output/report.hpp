#pragma once
/// \file report.hpp
/// Self-contained HTML reports of simulation runs: plots of the path, errors and forces, the
/// desired forces from inverse dynamics, the metrics (with the paper's values where given) and an
/// animated 3D view of the CPM. Everything the page needs is inlined: the run data, the
/// page's own script and style (compiled into the library) and the npm libraries uPlot and
/// three.js, read from an assets folder (a node_modules folder made by `npm ci` in web/). The
/// numeric columns are stored compactly (see report_data): the paper's four runs make a page of
/// about 1.6 MB. A workspace report (render_workspace_report) shows a usable workspace instead:
/// its figures, slices of its grid and a 3D view of its points; a design report
/// (render_design_report) the Pareto front of a design search, in scatter plots drawn by the
/// page itself (it inlines no library).
/// Writing a report is separate from simulating: it reads finished results.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/sim/trace_joint_forces.hpp"
#include "cpmsim/study/design.hpp"
#include "cpmsim/study/workspace.hpp"
#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim {

/// One run shown in a report.
struct ReportRun {
  std::string label;            ///< name shown for the run, e.g. its controller ("pd")
  ControllerParams controller;  ///< type and gains of the run
  const SimulationResult* result = nullptr;  ///< status, trace, metrics; must outlive the call
  std::optional<PaperTable3Row> paper;       ///< the paper's values for this run, if any
  ActuatorParams actuators;                  ///< the force limit of the run
  /// The plant's true base parameters (A, B, C, E, viscous, coulomb: regressor.hpp's order),
  /// drawn as lines on the plot of a law's estimates (the adaptive law's A_hat ... FC_z_hat);
  /// unset: no lines (e.g. a plant the lumped model does not describe exactly).
  std::optional<BaseParameters> true_parameters;
  /// The forces at the passive joints at the trace's samples (simulate --joint-forces), shown as
  /// their peaks and |F| against time; null: not shown. Must outlive the call.
  const TraceJointForces* joint_forces = nullptr;
};

/// What a report is about: the runs share one robot, trajectory and simulation settings.
struct ReportInput {
  std::string title;        ///< page heading
  std::string description;  ///< one line under the heading
  /// The command that made the page (the CLI's recorded command), shown with the tool's
  /// version; empty: none shown.
  std::string command;
  const Model* model = nullptr;  ///< must outlive the call
  Trajectory trajectory;
  SimulationOptions options;
  std::vector<ReportRun> runs;
  /// Optional (null: none): a study's summary and the values of its runs, shown as histograms:
  /// {"summary": {...}, "values": {"<metric>": [numbers]}} (see montecarlo in the CLI).
  nlohmann::json study;
  /// Optional (null: none): compare's Monte Carlo runs by law, shown as one histogram per metric
  /// with one series per law: {"runs": N, "metrics": ["<metric>", ...], "laws": [{"label",
  /// "summary" (summarize_runs of study.hpp), "values": {"<metric>": [numbers of the runs that
  /// ended ok]}}]} (see compare in the CLI).
  nlohmann::json compare;
};

/// Files read from the assets folder, relative to it (three.js, its OrbitControls, uPlot).
const std::vector<std::string>& report_asset_files();

/// Assets folder: `override_dir` when not empty, else the environment variable
/// CPMSIM_REPORT_ASSETS when set and not empty, else the installed copy beside the running
/// executable (<prefix>/bin/../share/cpmsim/report-assets) when that folder exists, else the
/// default configured at build time (the source tree's web/node_modules).
std::filesystem::path report_assets_dir(const std::filesystem::path& override_dir = {});

/// Throws InputError naming the first file of report_asset_files() missing under dir, and how
/// to install it.
void check_report_assets(const std::filesystem::path& dir);

/// The report as one HTML document. Throws InputError for a missing asset, no runs or a run
/// without a result.
std::string render_report(const ReportInput& input, const std::filesystem::path& assets_dir);

/// The data embedded in the page (schema "cpmsim-report/2"): model geometry, trajectory,
/// settings, the desired motion q_d and forces F_d(t) from inverse dynamics at the sample times,
/// and per run its gains, status, metrics (with the actuators' sizing figures), the moves of a
/// path that stops ("moves", "settle_band", "cycle_time": moves_to_json of json.hpp), paper
/// values and trace columns (the speeds vx, vy, vz among them; named as in
/// trace_to_csv; "sat" is a bit mask, bit i for actuator i); a run whose law has a state (the
/// adaptive law's estimates) also has "state_names", a trace column of each, and with
/// ReportRun::true_parameters "true_state" {"<state name>": the plant's value}; a run with
/// ReportRun::joint_forces has "joint_forces": {"peaks": joint_force_peaks_to_json (io/json.hpp),
/// "norm": {"A1": column of |F_A1|, ..., "B3"}} [N].
/// Every column is an object {"type", "n" (samples), "base64"}, which the page decodes into a
/// plain array of numbers in window.cpmsimReport.data:
///  - "float64": the times t [s], exactly, as n little-endian IEEE doubles;
///  - "float32-delta2": every other column, each value rounded to the nearest float32 (relative
///    error <= 2^-24, about 6e-8; a value that is not finite or beyond +-3.4e38 is stored as NaN
///    and read as null). Each float32 f maps to an order-preserving key, its bits b if f >= +0
///    and ~(b & 0x7fffffff) if negative; the stream holds, for k = 0..n-1, the second
///    difference key[k] - 2 key[k-1] + key[k-2] modulo 2^32 (keys before the first are 0),
///    zigzag-mapped (d << 1) ^ -(d >> 31) and written as an unsigned LEB128 varint.
nlohmann::json report_data(const ReportInput& input);

/// What a workspace report is about: one robot's usable workspace and, optionally, the task path
/// in it.
struct WorkspaceReportInput {
  std::string title;        ///< page heading
  std::string description;  ///< one line under the heading
  std::string command;      ///< as ReportInput's
  /// Which robot was measured, in words (e.g. "the plant's robot"); empty: not said.
  std::string robot_label;
  const Model* model = nullptr;  ///< the robot measured (drawn in 3D); must outlive the call
  /// Computed with WorkspaceOptions::keep_points and not cancelled; must outlive the call.
  const WorkspaceResult* workspace = nullptr;
  /// The task path against the workspace (its samples drawn on the slices and in 3D); null: none.
  const WorkspacePathCheck* path = nullptr;
};

/// The data embedded in a workspace report (schema "cpmsim-workspace-report/1"): "model" and
/// "robot" as report_data's; "workspace": the figures of workspace --json (grid, volume and its
/// enclosure, extremes); "points": the usable grid points, n of them in grid order, as columns
/// (the layout of report_data) named as the CSV's (workspace_csv): their positions as "runs" of
/// consecutive usable cubes along x, {"i", "j", "k"} the grid index of a run's first cube and
/// "n" its length (the page rebuilds x = box_min.x + h i + h / 2 and so on, the doubles of
/// compute_workspace), then "min_measure", "min_limb" (1-based), "mass_condition", "K_x",
/// "K_y", "K_z" and "force_capability" (null where infinite), each stored in the order that
/// codes it shortest, named in "order": {"<column>": "x" (grid order), "y" (the points sorted y
/// fastest, then z, then x) or "z" (z, then x, then y)}; "path": null, or the path check with
/// its samples as columns "x", "y", "z". Throws InputError without a model or a workspace,
/// for a cancelled workspace, one without its points or points off its grid.
nlohmann::json workspace_report_data(const WorkspaceReportInput& input);

/// The workspace report as one HTML document: the headline figures, slices of the grid coloured
/// by a measure and the workspace in 3D. Throws InputError for a missing asset and as
/// workspace_report_data.
std::string render_workspace_report(const WorkspaceReportInput& input,
                                    const std::filesystem::path& assets_dir);

/// What a design report is about: a finished design search (optimise_design, not cancelled) and
/// its scenario.
struct DesignReportInput {
  std::string title;        ///< page heading
  std::string description;  ///< one line under the heading
  std::string command;      ///< as ReportInput's
  const Scenario* scenario = nullptr;     ///< must outlive the call
  const DesignOptions* options = nullptr; ///< the search's options; must outlive the call
  const DesignResult* result = nullptr;   ///< must outlive the call
  std::vector<std::string> warnings;      ///< as design --json's "warnings"
  /// The front member whose workspace the page shows (an index of result->front); unset: none.
  std::optional<std::size_t> chosen;
  /// How it was chosen, in words (e.g. "the knee: ..." or "--choose 3"); shown on the page.
  std::string chosen_rule;
  /// The chosen member's robot (drawn from), its usable workspace (with its points) and its task
  /// path against it, as workspace_report_data takes them; required with `chosen`.
  const Model* chosen_model = nullptr;
  const WorkspaceResult* chosen_workspace = nullptr;
  const WorkspacePathCheck* chosen_path = nullptr;
};

/// The data embedded in a design report (schema "cpmsim-design-report/1"): "design", the
/// document of design --json (design_document, with "warnings"; its numbers the same doubles),
/// "units": {"<varied key or objective name>": "m", "kg", "m^3", "N" or "" (a ratio)}, and
/// "chosen": null, or the chosen member {"member" (index of the front), "label" ("front_003"),
/// "rule", "design" and "objectives" (as the front's), "workspace": {"robot_label", "model",
/// "robot", "workspace", "points", "path"}, the keys of workspace_report_data with the same
/// content}. Throws InputError without a scenario, options or result, for a cancelled search, a
/// chosen member off the front or without its workspace, and as workspace_report_data.
nlohmann::json design_report_data(const DesignReportInput& input);

/// The design report as one HTML document: the search's settings, the front in a table (each
/// member's design and objectives, the scenario's own design last) and one scatter plot per
/// pair of objectives (one per varied key with a single objective), the scenario's design
/// marked, and the chosen member's usable workspace: its figures and its slices coloured by a
/// measure with the task path, drawn by the workspace report's code (no 3D view). Its plots are
/// SVG and canvas drawn by the page's script: no assets folder is read. Throws as
/// design_report_data.
std::string render_design_report(const DesignReportInput& input);

}  // namespace cpmsim
