#include "cpmsim/study/anfis_training.hpp"

#include <memory>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

AnfisEvaluation evaluate_anfis(const AnfisFeedforward& model, const Scenario& sc,
                               const std::string& name) {
  const Model plant(sc.plant.robot_for(sc.robot));
  const Model nominal(sc.robot);
  AnfisPdLaw law(std::make_shared<const AnfisFeedforward>(model), Eigen::Vector3d::Zero(),
                 Eigen::Vector3d::Zero());
  AnfisEvaluation e;
  e.scenario = name;
  e.trajectory = sc.trajectory.type_name();
  e.duration = sc.simulation.duration.value_or(sc.trajectory.duration());
  e.anfis = feedforward_error(
      [&law](const TrajectoryPoint& p, Eigen::Vector3d& f) {
        f = law.feedforward(p);
        return true;
      },
      plant, sc.plant.friction, sc.trajectory, e.duration, 1e-3);
  DynamicsData d;
  e.nominal = feedforward_error(
      [&](const TrajectoryPoint& p, Eigen::Vector3d& f) {
        return inverse_dynamics(nominal, p.q, p.qd, p.qdd, d, f) == KinematicsStatus::ok;
      },
      plant, sc.plant.friction, sc.trajectory, e.duration, 1e-3);
  return e;
}

AnfisTraining train_anfis_model(const Measurements& data, double cutoff_hz,
                                const AnfisFeedforwardOptions& options) {
  validate(options);
  AnfisTraining t;
  t.source = data.source;
  t.measured_samples = data.t.size();
  t.dt = data.dt;
  t.cutoff_hz = cutoff_hz;
  t.options = options;
  const AnfisSamples samples = anfis_samples(data, cutoff_hz);
  t.samples = static_cast<std::size_t>(samples.motion.rows());
  t.model = train_anfis_feedforward(samples, cutoff_hz, data.source, options);
  return t;
}

nlohmann::json train_anfis_document(const AnfisTraining& t, const std::string& model_path,
                                    const std::vector<AnfisEvaluation>& evaluations) {
  nlohmann::json ev = nlohmann::json::array();
  for (const AnfisEvaluation& e : evaluations) {
    ev.push_back({{"scenario", e.scenario},
                  {"trajectory", e.trajectory},
                  {"samples", e.anfis.samples},
                  {"plant_force_rms", vec_to_json(e.anfis.rms_force)},
                  {"anfis_error_rms", vec_to_json(e.anfis.rms_error)},
                  {"anfis_error_max", vec_to_json(e.anfis.max_error)},
                  {"nominal_error_rms", vec_to_json(e.nominal.rms_error)}});
  }
  const AnfisFeedforward& model = t.model;
  nlohmann::json j;
  j["schema"] = "cpmsim-train-anfis/1";
  j["source"] = t.source;
  j["model"] = model_path;
  j["inputs"] = anfis_inputs_name(model.inputs);
  j["memberships"] = model.memberships;
  j["velocity_memberships"] = model.velocity_memberships;
  j["ridge"] = t.options.train.ridge;
  j["rules"] = model.joint[0].rules();
  j["cutoff_hz"] = t.cutoff_hz;
  j["holdout"] = t.options.holdout;
  j["samples"] = t.samples;
  j["training_rms"] = vec_to_json(model.training_rms);
  j["validation_rms"] = vec_to_json(model.validation_rms);
  j["best_epoch"] = model.best_epoch;
  j["epochs_run"] = model.epochs_run;
  j["evaluations"] = ev;
  return j;
}

}  // namespace cpmsim
