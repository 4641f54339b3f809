#pragma once
/// \file plant_spec.hpp
/// A description of the plant of a run, as a scenario's [plant] section or the CLI's --plant
/// give it, and the factory that builds the Plant it describes. The plant integrates its own
/// robot: the scenario's [plant] keys over its [robot] (the controller's model), and its sliders'
/// friction ([plant.friction]).

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/plant/plant.hpp"

namespace cpmsim {


enum class PlantKind {
  analytic,  ///< the paper's Lagrangian model, RK4 ("model" in scenarios and on the CLI)
  mujoco,    ///< MuJoCo's closed chain (needs a build with MuJoCo)
};

/// "model" or "mujoco".
const char* plant_kind_name(PlantKind kind);
/// Inverse of plant_kind_name; std::nullopt for an unknown name.
std::optional<PlantKind> plant_kind_from_name(std::string_view name);
/// Whether this build can make plants of that kind (MuJoCo: CPMSIM_WITH_MUJOCO).
bool plant_available(PlantKind kind);

struct PlantSpec {
  PlantKind kind = PlantKind::analytic;
  /// Link 2 of the MuJoCo plant: the paper's lumped masses or a uniform rod. The analytic plant
  /// is the lumped model only.
  Link2Mass link2 = Link2Mass::lumped;
  /// The plant's own robot (the real one), when it differs from the controller's model; unset:
  /// the controller's model. Its posture is always the model's (the robot is assembled once).
  std::optional<RobotParams> robot;
  /// Friction of the sliders (none by default).
  FrictionParams friction;

  /// The robot the plant integrates for a controller designed on `model`: `robot` if set, else
  /// `model`, with the model's posture.
  RobotParams robot_for(const RobotParams& model) const {
    RobotParams r = robot ? *robot : model;
    r.posture = model.posture;
    return r;
  }
};

/// Throws InputError (key "plant.type", "plant.link2", "plant.<robot key>" or
/// "plant.friction.<key>") for a rod link 2 on the analytic plant, a MuJoCo plant in a build
/// without MuJoCo, an invalid robot or friction, or friction the MuJoCo plant cannot represent
/// (LuGre, a Stribeck peak).
void validate(const PlantSpec& spec);

/// A one-line description, e.g. "MuJoCo 2.2.2, link 2 rod; the controller held over each
/// 0.0001 s MuJoCo step" or "the paper's Lagrangian model, RK4".
std::string describe(const PlantSpec& spec, double dt);

/// What a build without MuJoCo says to a request for the MuJoCo plant (how to get one).
extern const char* const kNoMujocoBuild;

/// The plant of a command: the scenario's [plant] with a choice on top, `plant` ("model" or
/// "mujoco") and `link2` ("lumped" or "rod"), each when not empty. Throws InputError naming the
/// options --plant and --link2 for an unknown name, a rod link 2 on the model plant, or mujoco
/// in a build without MuJoCo.
PlantSpec resolve_plant(const PlantSpec& scenario_plant, std::string_view plant,
                        std::string_view link2);

/// Builds the plant for a controller designed on `model` (the plant's robot is
/// spec.robot_for(model.params())) for a run with step dt [s] (MuJoCo: its timestep, motors
/// limited to actuators.max_force, qpos0 at q0). Throws InputError if the spec is invalid or
/// MuJoCo refuses the model.
std::unique_ptr<Plant> make_plant(const PlantSpec& spec, const Model& model,
                                  const Eigen::Vector3d& q0, double dt,
                                  const ActuatorParams& actuators);

}  // namespace cpmsim
