#include "anfis_commands.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "cpmsim/control/anfis_model.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/io/scenario.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

int run_train_anfis(const TrainAnfisArgs& args) {
  AnfisFeedforwardOptions opt;
  if (args.inputs == "positions") {
    opt.inputs = AnfisInputs::positions;
  } else if (args.inputs == "joint") {
    opt.inputs = AnfisInputs::joint;
  } else {
    throw InputError(fmt::format("--inputs = {}: expected positions or joint", args.inputs), "inputs");
  }
  opt.memberships = args.membership;
  opt.velocity_memberships = args.velocity_membership;
  opt.train.ridge = args.ridge;
  if (!(args.ridge >= 0.0) || !std::isfinite(args.ridge)) {
    throw InputError(fmt::format("--ridge = {}: must be a finite number >= 0", args.ridge), "ridge");
  }
  opt.holdout = args.holdout;
  opt.train.epochs = args.epochs;
  // Check the options before the (long) reading and training.
  if (opt.memberships < 1 || opt.memberships > 9) {
    throw InputError(fmt::format("--membership = {}: expected 1 to 9 memberships per premise input",
                                 opt.memberships), "membership");
  }
  if (opt.train.epochs < 0) throw InputError(fmt::format("--epochs = {}: must be >= 0", opt.train.epochs), "epochs");
  std::vector<Scenario> scenarios;
  for (const std::string& s : args.evaluate) scenarios.push_back(load_scenario_with(s, {}));

  const Measurements data = read_measurements_csv(args.data);
  const AnfisSamples samples = anfis_samples(data, args.cutoff);
  const AnfisFeedforward model = train_anfis_feedforward(samples, args.cutoff, data.source, opt);
  write_file_atomic(args.output, anfis_to_json(model).dump(1) + "\n");

  std::FILE* out = summary();
  const auto& net = model.joint[0];
  fmt::print(out, "{}: {} samples at {} Hz; cut-off {} Hz; {} samples kept, the last {} held out\n",
             data.source, data.t.size(), 1.0 / data.dt, args.cutoff, samples.motion.rows(),
             static_cast<long>(std::floor(opt.holdout * static_cast<double>(samples.motion.rows()))));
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

  nlohmann::json evaluations = nlohmann::json::array();
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const Scenario& sc = scenarios[k];
    const Model plant(sc.plant.robot_for(sc.robot));
    const Model nominal(sc.robot);
    AnfisPdLaw law(std::make_shared<const AnfisFeedforward>(model), Eigen::Vector3d::Zero(),
                   Eigen::Vector3d::Zero());
    const double duration = sc.simulation.duration.value_or(sc.trajectory.duration());
    const FeedforwardError ea = feedforward_error(
        [&law](const TrajectoryPoint& p, Eigen::Vector3d& f) {
          f = law.feedforward(p);
          return true;
        },
        plant, sc.plant.friction, sc.trajectory, duration, 1e-3);
    DynamicsData d;
    const FeedforwardError em = feedforward_error(
        [&](const TrajectoryPoint& p, Eigen::Vector3d& f) {
          return inverse_dynamics(nominal, p.q, p.qd, p.qdd, d, f) == KinematicsStatus::ok;
        },
        plant, sc.plant.friction, sc.trajectory, duration, 1e-3);
    fmt::print(out, "feedforward error along {} ({}, {} s, {} samples) against its plant's inverse "
                    "dynamics and friction:\n",
               args.evaluate[k], sc.trajectory.type_name(), duration, ea.samples);
    fmt::print(out, "  {:<32} {:>9} {:>9} {:>9}\n", "RMS [N]", "x", "y", "z");
    fmt::print(out, "  {:<32} {:>9.4g} {:>9.4g} {:>9.4g}\n", "plant force", ea.rms_force[0],
               ea.rms_force[1], ea.rms_force[2]);
    fmt::print(out, "  {:<32} {:>9.4g} {:>9.4g} {:>9.4g}\n", "ANFIS - plant", ea.rms_error[0],
               ea.rms_error[1], ea.rms_error[2]);
    fmt::print(out, "  {:<32} {:>9.4g} {:>9.4g} {:>9.4g}\n", "nominal model (eq. 42) - plant",
               em.rms_error[0], em.rms_error[1], em.rms_error[2]);
    evaluations.push_back({{"scenario", args.evaluate[k]},
                           {"trajectory", sc.trajectory.type_name()},
                           {"samples", ea.samples},
                           {"plant_force_rms", vec_to_json(ea.rms_force)},
                           {"anfis_error_rms", vec_to_json(ea.rms_error)},
                           {"anfis_error_max", vec_to_json(ea.max_error)},
                           {"nominal_error_rms", vec_to_json(em.rms_error)}});
  }

  if (!args.json.empty()) {
    nlohmann::json j;
    j["schema"] = "cpmsim-train-anfis/1";
    j["source"] = data.source;
    j["model"] = args.output;
    j["inputs"] = anfis_inputs_name(model.inputs);
    j["memberships"] = model.memberships;
    j["velocity_memberships"] = model.velocity_memberships;
    j["ridge"] = opt.train.ridge;
    j["rules"] = net.rules();
    j["cutoff_hz"] = args.cutoff;
    j["holdout"] = opt.holdout;
    j["samples"] = samples.motion.rows();
    j["training_rms"] = vec_to_json(model.training_rms);
    j["validation_rms"] = vec_to_json(model.validation_rms);
    j["best_epoch"] = model.best_epoch;
    j["epochs_run"] = model.epochs_run;
    j["evaluations"] = evaluations;
    write_file_atomic(args.json, stamped(j).dump(2) + "\n");
  }
  return kOk;
}

}  // namespace cpmsim::cli
