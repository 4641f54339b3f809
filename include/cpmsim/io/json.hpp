#pragma once
/// \file json.hpp
/// The JSON forms shared by every output of the CLI (and the Python bindings): vectors, metrics,
/// statuses, runs, batch outcomes and plants, under the same keys everywhere.

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/batch.hpp"

namespace cpmsim {

/// [x, y, z]
nlohmann::json vec_to_json(const Eigen::Vector3d& v);

/// Metrics under the keys used in every JSON output.
nlohmann::json metrics_to_json(const Metrics& metrics);

/// Status as JSON: code, message, time, limb (1-based, null if none), position.
nlohmann::json status_to_json(const SimulationStatus& status);

/// A batch outcome: the metrics' keys, status, peak_requested_force, saturated_evaluations.
nlohmann::json outcome_to_json(const BatchOutcome& outcome);

/// A run: the metrics' keys, status, saturated_evaluations, controller_evaluations.
nlohmann::json run_to_json(const SimulationResult& result);

/// The plant of a run: {"plant": "model" | "mujoco", "link2": ..., "mujoco": version or null,
/// and for MuJoCo a "note" on how the controller drives it}.
nlohmann::json plant_to_json(const PlantSpec& plant);

}  // namespace cpmsim
