#include "cpmsim/io/json.hpp"

#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif

namespace cpmsim {

nlohmann::json vec_to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json metrics_to_json(const Metrics& m) {
  return {{"position_rsme", m.position_rsme},
          {"velocity_rsme", m.velocity_rsme},
          {"max_position_error_after_settle", m.max_position_error_after_settle},
          {"peak_force", m.peak_force},
          {"saturated_fraction", m.saturated_fraction},
          {"saturated_fraction_after_settle", m.saturated_fraction_after_settle},
          {"force_step_after_settle", m.force_step_after_settle},
          {"samples", m.samples}};
}

nlohmann::json limb_number(int index) {
  return index >= 0 ? nlohmann::json(index + 1) : nlohmann::json(nullptr);
}

nlohmann::json status_to_json(const SimulationStatus& s) {
  nlohmann::json j = {{"code", status_name(s.code)}, {"message", s.message()}};
  if (s.ok()) return j;  // SimulationStatus leaves time and position at 0 for a complete run
  j["time"] = s.time;
  j["position"] = vec_to_json(s.position);
  j["limb"] = limb_number(s.limb);
  return j;
}

nlohmann::json outcome_to_json(const BatchOutcome& o) {
  nlohmann::json j = metrics_to_json(o.metrics);
  j["status"] = status_to_json(o.status);
  j["peak_requested_force"] = o.peak_requested_force;
  j["saturated_evaluations"] = o.saturated_evaluations;
  return j;
}

nlohmann::json run_to_json(const SimulationResult& r) {
  nlohmann::json j = metrics_to_json(r.metrics);
  j["status"] = status_to_json(r.status);
  j["saturated_evaluations"] = r.saturated_evaluations;
  j["controller_evaluations"] = r.controller_evaluations;
  return j;
}

nlohmann::json plant_to_json(const PlantSpec& plant) {
  const bool mujoco = plant.kind == PlantKind::mujoco;
  nlohmann::json j;
  j["plant"] = plant_kind_name(plant.kind);
  j["link2"] = link2_mass_name(plant.link2);
#if defined(CPMSIM_WITH_MUJOCO)
  j["mujoco"] = mujoco ? nlohmann::json(mujoco_version()) : nlohmann::json();
#else
  j["mujoco"] = nullptr;
#endif
  if (mujoco) {
    j["note"] = "controller held over each MuJoCo step (zero-order hold at 1/dt unless "
                "simulation.control_rate is set); MuJoCo RK4, loops closed by connect equalities";
  }
  return j;
}

}  // namespace cpmsim
