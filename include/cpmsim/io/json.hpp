#pragma once
/// \file json.hpp
/// The JSON forms shared by every output of the CLI (and the Python bindings): vectors, metrics,
/// statuses, runs, batch outcomes and plants, under the same keys everywhere.
///
/// Conventions of every JSON output: a "schema" key names its form and version
/// (json_schema below); a list of runs is "results"; limbs and actuators are numbered as in the
/// paper, 1 to 3 (the library's 0-based index + 1, see limb_number); SI units and radians.

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/moves.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// The "schema" of each JSON output: "cpmsim-<form>/<version>" (as the report's embedded data,
/// "cpmsim-report/2"). The version goes up when a key is renamed or removed or changes meaning;
/// a new key leaves it. Outputs without a "schema" key predate these forms.
namespace json_schema {
inline constexpr const char* table3 = "cpmsim-table3/2";
inline constexpr const char* simulate = "cpmsim-simulate/2";
inline constexpr const char* tune = "cpmsim-tune/2";
inline constexpr const char* postures = "cpmsim-postures/2";
inline constexpr const char* feasibility = "cpmsim-feasibility/2";
inline constexpr const char* kinematics = "cpmsim-kinematics/1";
inline constexpr const char* validate = "cpmsim-validate/2";
inline constexpr const char* sweep = "cpmsim-sweep/1";
inline constexpr const char* montecarlo = "cpmsim-montecarlo/1";
inline constexpr const char* identify = "cpmsim-identify/1";
inline constexpr const char* excite = "cpmsim-excite/2";
inline constexpr const char* compare = "cpmsim-compare/2";
inline constexpr const char* stability = "cpmsim-stability/1";
inline constexpr const char* retime = "cpmsim-retime/1";
inline constexpr const char* size = "cpmsim-size/1";
inline constexpr const char* keys = "cpmsim-keys/1";
inline constexpr const char* workspace = "cpmsim-workspace/1";
inline constexpr const char* design = "cpmsim-design/1";
}  // namespace json_schema

/// [x, y, z]
nlohmann::json vec_to_json(const Eigen::Vector3d& v);

/// A limb or actuator as JSON: the library's 0-based index (SimulationStatus::limb,
/// KinematicsData::failed_limb, FeasibilityReport::limiting_actuator, ...) as the paper's number
/// 1-3, index + 1; null for -1 (none). Actuator i drives limb i's slider.
nlohmann::json limb_number(int index);

/// A finite number as itself, anything else as null (JSON has no inf or NaN).
nlohmann::json finite_or_null(double v);

/// Metrics under the keys used in every JSON output, with "actuators": {"x": {...}, "y", "z"},
/// each actuator's sizing figures under sizing_names() (the per-period works null when the
/// trace covers no whole period), "period" (null: not periodic) and "periods".
nlohmann::json metrics_to_json(const Metrics& metrics);

/// The passive joints' peak forces (docs/joint-forces.md): {"A1": {"peak": N, "time": s}, "A2",
/// "A3", "M1", ..., "B3"}, joint and limb number as in the CSV's columns (FA1_x, ...).
nlohmann::json joint_force_peaks_to_json(const JointForcePeaks& peaks);

/// The keys of an actuator's sizing figures (ActuatorSizing), in its order: peak_force,
/// rms_force, peak_requested_force, rms_requested_force, peak_speed, peak_power,
/// positive_work, net_work, positive_work_per_period, net_work_per_period.
const std::vector<std::string>& sizing_names();
/// How many of sizing_names() come first and are figures over the whole run; the rest are per
/// period.
inline constexpr std::size_t kRunSizingFigures = 8;
/// Figure i of sizing_names() of an actuator.
double sizing_value(const ActuatorSizing& actuator, std::size_t i);
/// {"x": {...}, "y": {...}, "z": {...}} as in metrics_to_json.
nlohmann::json sizing_to_json(const Metrics& metrics);
/// CSV: a header (actuator, sizing_names()) and one line per actuator x, y, z; the per-period
/// works empty when the trace covers no whole period.
std::string sizing_to_csv(const Metrics& metrics);

/// One object per move (moves.hpp): "move" (1-based), "departure", "arrival", "rest_end" (null:
/// the run's end), "arrival_error", "settling_time" (null: not settled), "settled",
/// "max_error_moving", "max_error_at_rest" (null where the trace does not reach).
nlohmann::json moves_to_json(const MoveReport& report);
/// CSV: a header and one line per move, the keys of moves_to_json but "settled" (an empty
/// field for null).
std::string moves_to_csv(const MoveReport& report);

/// Status as JSON. A run that reached its end: {"code": "ok", "message": "completed"} alone
/// (its end time and final position are the trace's last sample). A stop: also "time" [s] and
/// "position" [m] of the stop and "limb", the paper's number of the limb that caused it
/// (limb_number), null if none.
nlohmann::json status_to_json(const SimulationStatus& status);

/// A run: the metrics' keys, status, saturated_evaluations, controller_evaluations.
nlohmann::json run_to_json(const SimulationResult& result);

/// The plant of a run: {"plant": "model" | "mujoco", "link2": ..., "mujoco": version or null,
/// and for MuJoCo a "note" on how the controller drives it}.
nlohmann::json plant_to_json(const PlantSpec& plant);

}  // namespace cpmsim
