#pragma once
/// \file anfis_model.hpp
/// The ANFIS feedforward of anfis_pd (control/anfis.hpp) from measurements: training samples
/// (the same filtering and differentiation as identification/identify.hpp), the training of the
/// three networks, and the model file.
///
/// Model file (JSON, schema "cpmsim-anfis/1"), written by `cpmsim train-anfis`:
///   {"schema": "cpmsim-anfis/1", "inputs": "positions" | "joint", "cutoff_hz", "source", ...,
///    "joints": [ {"joint": "x", "inputs": [ {"name": "x", "offset", "scale",
///                 "centres": [...], "widths": [...]}, ... ],
///                 "consequents": [[p_r1, ..., p_rn, p_r0], ...],
///                 "training_rms", "validation_rms"}, x3 ] }
/// Input names: x, y, z (desired positions [m]), x_dot, y_dot, z_dot [m/s], x_ddot, y_ddot,
/// z_ddot [m/s^2]. centres and widths are in normalised units; an input whose arrays are empty is
/// consequent-only. Rules are numbered with the first premise input varying slowest; row r of
/// consequents holds the coefficients of the normalised inputs in the order of "inputs", then
/// the constant [N].

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "cpmsim/control/anfis.hpp"
#include "cpmsim/identification/identify.hpp"

namespace cpmsim {

/// Motion and force samples for training: positions low-passed (zero-phase, as identify does),
/// velocities and accelerations by 5-point central differences, forces low-passed alike; 6 / f_c
/// seconds dropped at either end, then every n-th sample kept, n = floor(1 / (10 f_c dt)).
struct AnfisSamples {
  Eigen::MatrixXd motion;  ///< rows: (x, y, z, x', y', z', x'', y'', z'')
  Eigen::MatrixXd force;   ///< rows: (F_x, F_y, F_z) [N]
};
AnfisSamples anfis_samples(const Measurements& data, double cutoff_hz);

struct AnfisFeedforwardOptions {
  AnfisInputs inputs = AnfisInputs::positions;
  int memberships = 2;   ///< per premise input, [1, 9]
  /// inputs = positions: memberships on q_i' too (0: q_i' in the consequents only), [0, 9]
  int velocity_memberships = 2;
  double holdout = 0.2;  ///< last fraction of the samples, for validation, [0, 0.9]
  AnfisTrainOptions train;
};

/// Throws InputError (key "membership", "velocity_membership", "holdout", "epochs", "ridge")
/// unless the options are in the ranges above and the ridge is finite and >= 0.
void validate(const AnfisFeedforwardOptions& options);

/// Trains the three networks on the samples' first 1 - holdout (validation on the rest).
/// Throws InputError as validate() for bad options.
AnfisFeedforward train_anfis_feedforward(const AnfisSamples& samples, double cutoff_hz,
                                         const std::string& source,
                                         const AnfisFeedforwardOptions& options = {});

/// The model file's JSON (schema cpmsim-anfis/1) and back. anfis_from_json throws InputError
/// "SOURCE: KEY: ..." naming the key that is missing or invalid.
nlohmann::json anfis_to_json(const AnfisFeedforward& model);
AnfisFeedforward anfis_from_json(const nlohmann::json& j, const std::string& source);
/// Reads a model file; InputError naming the file for an unreadable file or invalid JSON.
AnfisFeedforward read_anfis_model(const std::filesystem::path& path);

}  // namespace cpmsim
