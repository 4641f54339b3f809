#include "cpmsim/io/json.hpp"

#include <cmath>

#include <fmt/format.h>

#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif

namespace cpmsim {

nlohmann::json vec_to_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

const std::vector<std::string>& sizing_names() {
  static const std::vector<std::string> names = {
      "peak_force", "rms_force",     "peak_requested_force", "rms_requested_force",
      "peak_speed", "peak_power",    "positive_work",        "net_work",
      "positive_work_per_period",    "net_work_per_period"};
  return names;
}

double sizing_value(const ActuatorSizing& a, std::size_t i) {
  switch (i) {
    case 0: return a.peak_force;
    case 1: return a.rms_force;
    case 2: return a.peak_requested_force;
    case 3: return a.rms_requested_force;
    case 4: return a.peak_speed;
    case 5: return a.peak_power;
    case 6: return a.positive_work;
    case 7: return a.net_work;
    case 8: return a.positive_work_per_period;
    default: return a.net_work_per_period;
  }
}

nlohmann::json sizing_to_json(const Metrics& m) {
  nlohmann::json j = nlohmann::json::object();
  const auto& names = sizing_names();
  for (std::size_t i = 0; i < 3; ++i) {
    nlohmann::json a = nlohmann::json::object();
    for (std::size_t k = 0; k < names.size(); ++k) {
      const bool per_period = k >= kRunSizingFigures;
      a[names[k]] = per_period && m.periods == 0 ? nlohmann::json(nullptr)
                                                 : nlohmann::json(sizing_value(m.actuators[i], k));
    }
    j[std::string(1, "xyz"[i])] = a;
  }
  return j;
}

nlohmann::json joint_force_peaks_to_json(const JointForcePeaks& peaks) {
  nlohmann::json j = nlohmann::json::object();
  const auto put = [&j](char joint, const std::array<JointForcePeak, 3>& p) {
    for (std::size_t i = 0; i < 3; ++i) {
      j[std::string(1, joint) + std::to_string(i + 1)] = {{"peak", p[i].peak}, {"time", p[i].time}};
    }
  };
  put('A', peaks.A);
  put('M', peaks.M);
  put('B', peaks.B);
  return j;
}

nlohmann::json metrics_to_json(const Metrics& m) {
  return {{"position_rsme", m.position_rsme},
          {"velocity_rsme", m.velocity_rsme},
          {"max_position_error_after_settle", m.max_position_error_after_settle},
          {"peak_force", m.peak_force},
          {"saturated_fraction", m.saturated_fraction},
          {"saturated_fraction_after_settle", m.saturated_fraction_after_settle},
          {"force_step_after_settle", m.force_step_after_settle},
          {"chattering", m.chattering},
          {"samples", m.samples},
          {"actuators", sizing_to_json(m)},
          {"period", m.period > 0.0 ? nlohmann::json(m.period) : nlohmann::json(nullptr)},
          {"periods", m.periods}};
}

namespace {

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json moves_to_json(const MoveReport& r) {
  nlohmann::json moves = nlohmann::json::array();
  for (std::size_t k = 0; k < r.moves.size(); ++k) {
    const MoveMetrics& m = r.moves[k];
    moves.push_back({{"move", k + 1},
                     {"departure", m.move.departure},
                     {"arrival", m.move.arrival},
                     {"rest_end", std::isinf(m.move.rest_end) ? nlohmann::json(nullptr)
                                                              : nlohmann::json(m.move.rest_end)},
                     {"arrival_error", optional_json(m.arrival_error)},
                     {"settling_time", optional_json(m.settling_time)},
                     {"settled", m.settling_time.has_value()},
                     {"max_error_moving", optional_json(m.max_error_moving)},
                     {"max_error_at_rest", optional_json(m.max_error_at_rest)}});
  }
  return moves;
}

std::string moves_to_csv(const MoveReport& r) {
  std::string s =
      "move,departure,arrival,rest_end,arrival_error,settling_time,max_error_moving,"
      "max_error_at_rest\n";
  const auto v = [](const std::optional<double>& x) {
    return x ? fmt::format("{}", *x) : std::string();
  };
  for (std::size_t k = 0; k < r.moves.size(); ++k) {
    const MoveMetrics& m = r.moves[k];
    s += fmt::format("{},{},{},{},{},{},{},{}\n", k + 1, m.move.departure, m.move.arrival,
                     std::isinf(m.move.rest_end) ? std::string() : fmt::format("{}", m.move.rest_end),
                     v(m.arrival_error), v(m.settling_time), v(m.max_error_moving),
                     v(m.max_error_at_rest));
  }
  return s;
}

std::string sizing_to_csv(const Metrics& m) {
  std::string s = "actuator";
  for (const std::string& n : sizing_names()) s += "," + n;
  s += "\n";
  for (std::size_t i = 0; i < 3; ++i) {
    s += std::string(1, "xyz"[i]);
    for (std::size_t k = 0; k < sizing_names().size(); ++k) {
      if (k >= 8 && m.periods == 0) {
        s += ",";
      } else {
        s += fmt::format(",{}", sizing_value(m.actuators[i], k));
      }
    }
    s += "\n";
  }
  return s;
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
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
  j["type"] = plant_kind_name(plant.kind);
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
