#include "anfis_commands.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/anfis_training.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

int run_train_anfis(const TrainAnfisArgs& args) {
  AnfisFeedforwardOptions opt;
  const auto inputs = anfis_inputs_from_name(args.inputs);
  if (!inputs) {
    throw InputError(fmt::format("--inputs = {}: expected positions or joint", args.inputs), "inputs");
  }
  opt.inputs = *inputs;
  opt.memberships = args.membership;
  opt.velocity_memberships = args.velocity_membership;
  opt.train.ridge = args.ridge;
  opt.holdout = args.holdout;
  opt.train.epochs = args.epochs;
  // Check the options before the (long) reading and training.
  validate(opt);
  std::vector<Scenario> scenarios;
  for (const std::string& s : args.evaluate) scenarios.push_back(load_scenario_with(s, {}));

  const Measurements data = read_measurements_csv(args.data);
  const AnfisTraining training = train_anfis_model(data, args.cutoff, opt);
  const AnfisFeedforward& model = training.model;
  write_file_atomic(args.output, anfis_to_json(model).dump(1) + "\n");

  std::FILE* out = summary();
  const auto& net = model.joint[0];
  fmt::print(out, "{}: {} samples at {} Hz; cut-off {} Hz; {} samples kept, the last {} held out\n",
             data.source, data.t.size(), 1.0 / data.dt, args.cutoff, training.samples,
             static_cast<long>(std::floor(opt.holdout * static_cast<double>(training.samples))));
  std::string names;
  for (int s : net.signal) names += (names.empty() ? "" : ", ") + std::string(anfis_signal_name(s));
  fmt::print(out, "inputs per joint ({}): {} (joint x shown); {} rules, {} consequent parameters "
                  "per joint\n",
             anfis_inputs_name(model.inputs), names, net.rules(), net.consequents.size());
  fmt::print(out, "{:<6} {:>14} {:>16} {:>10} {:>7}\n", "joint", "train RMS [N]",
             "validation [N]", "best epoch", "epochs");
  for (int i = 0; i < 3; ++i) {
    fmt::print(out, "{:<6} {:>14.4g} {:>16.4g} {:>10} {:>7}\n", anfis_signal_name(i),
               model.training_rms[i], model.validation_rms[i], model.best_epoch[static_cast<std::size_t>(i)],
               model.epochs_run[static_cast<std::size_t>(i)]);
  }
  fmt::print(out, "model written to {}\n", args.output);

  std::vector<AnfisEvaluation> evaluations;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const AnfisEvaluation e = evaluate_anfis(model, scenarios[k], args.evaluate[k]);
    fmt::print(out, "feedforward error along {} ({}, {} s, {} samples) against its plant's inverse "
                    "dynamics and friction:\n",
               e.scenario, e.trajectory, e.duration, e.anfis.samples);
    fmt::print(out, "  {:<32} {:>9} {:>9} {:>9}\n", "RMS [N]", "x", "y", "z");
    fmt::print(out, "  {:<32} {:>9.4g} {:>9.4g} {:>9.4g}\n", "plant force", e.anfis.rms_force[0],
               e.anfis.rms_force[1], e.anfis.rms_force[2]);
    fmt::print(out, "  {:<32} {:>9.4g} {:>9.4g} {:>9.4g}\n", "ANFIS - plant", e.anfis.rms_error[0],
               e.anfis.rms_error[1], e.anfis.rms_error[2]);
    fmt::print(out, "  {:<32} {:>9.4g} {:>9.4g} {:>9.4g}\n", "nominal model (eq. 42) - plant",
               e.nominal.rms_error[0], e.nominal.rms_error[1], e.nominal.rms_error[2]);
    evaluations.push_back(e);
  }

  if (!args.json.empty()) {
    write_file_atomic(args.json,
                      stamped(train_anfis_document(training, args.output, evaluations)).dump(2) + "\n");
  }
  return kOk;
}

}  // namespace cpmsim::cli
