#pragma once
/// \file anfis_training.hpp
/// `cpmsim train-anfis` as a library call (the CLI and Python's cpmsim.train_anfis): the ANFIS
/// feedforward of anfis_pd trained on measurements (control/anfis_model.hpp), and its error
/// along scenarios' trajectories against their plants' inverse dynamics and friction, beside the
/// nominal model's (eq. 42).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cpmsim/control/anfis.hpp"
#include "cpmsim/control/anfis_model.hpp"
#include "cpmsim/identification/identify.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim {

/// The feedforward's error along one scenario's trajectory (its duration, sampled every 1 ms)
/// against the scenario's plant (its robot and friction), and the nominal model's ([robot],
/// eq. 42) against the same.
struct AnfisEvaluation {
  std::string scenario;    ///< how the scenario was named (its path, for the CLI)
  std::string trajectory;  ///< its trajectory's type
  double duration = 0.0;   ///< [s]
  FeedforwardError anfis;
  FeedforwardError nominal;
};

/// Throws InputError when the trajectory leaves the plant's workspace.
AnfisEvaluation evaluate_anfis(const AnfisFeedforward& model, const Scenario& scenario,
                               const std::string& name);

/// A trained feedforward and what it was trained on.
struct AnfisTraining {
  std::string source;   ///< the measurements (Measurements::source)
  std::size_t measured_samples = 0;  ///< rows of the measurements
  double dt = 0.0;      ///< their sampling period [s]
  double cutoff_hz = 20.0;
  AnfisFeedforwardOptions options;
  std::size_t samples = 0;  ///< training samples kept (AnfisSamples), the held-out ones included
  AnfisFeedforward model;
};

/// Validates the options (validate(AnfisFeedforwardOptions)), then filters and trains.
AnfisTraining train_anfis_model(const Measurements& data, double cutoff_hz,
                                const AnfisFeedforwardOptions& options);

/// `train-anfis --json` (schema cpmsim-train-anfis/1) without the provenance stamp; `model_path`
/// is where the model file was written.
nlohmann::json train_anfis_document(const AnfisTraining& training, const std::string& model_path,
                                    const std::vector<AnfisEvaluation>& evaluations);

}  // namespace cpmsim
