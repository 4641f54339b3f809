#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif

namespace cpmsim {

const char* plant_kind_name(PlantKind kind) {
  switch (kind) {
    case PlantKind::analytic:
      return "model";
    case PlantKind::mujoco:
      return "mujoco";
  }
  return "unknown";
}

std::optional<PlantKind> plant_kind_from_name(std::string_view name) {
  for (PlantKind k : {PlantKind::analytic, PlantKind::mujoco}) {
    if (name == plant_kind_name(k)) return k;
  }
  return std::nullopt;
}

bool plant_available(PlantKind kind) {
#if defined(CPMSIM_WITH_MUJOCO)
  (void)kind;
  return true;
#else
  return kind != PlantKind::mujoco;
#endif
}

void validate(const PlantSpec& spec) {
  if (spec.kind == PlantKind::analytic && spec.link2 != Link2Mass::lumped) {
    throw InputError(fmt::format("plant.link2 = {}: the model plant is the paper's (lumped link "
                                 "2); a rod needs the mujoco plant",
                                 link2_mass_name(spec.link2)),
                     "plant.link2");
  }
  if (spec.robot) {
    try {
      const Model check(*spec.robot);
    } catch (const InputError& e) {
      // The model names robot.<key>; here it is the plant's.
      std::string key = e.key();
      std::string what = e.what();
      if (key.rfind("robot.", 0) == 0) key = "plant." + key.substr(6);
      for (std::size_t at = what.find("robot."); at != std::string::npos;
           at = what.find("robot.", at)) {
        what.replace(at, 6, "plant.");
      }
      throw InputError(what, key);
    }
  }
  validate(spec.friction);
  if (spec.kind == PlantKind::mujoco && spec.friction.any()) {
    const FrictionParams& f = spec.friction;
    if (f.model == FrictionModel::lugre) {
      throw InputError("plant.friction.model = lugre: the mujoco plant has no bristle state "
                       "(MuJoCo's friction is a constraint: viscous as joint damping, Coulomb "
                       "as frictionloss); use the model plant for LuGre",
                       "plant.friction.model");
    }
    for (int i = 0; i < 3; ++i) {
      if (f.breakaway[i] != f.coulomb[i]) {
        const std::string key = fmt::format("plant.friction.breakaway[{}]", i);
        throw InputError(fmt::format("{} = {} N differs from plant.friction.coulomb[{}] = {} N: "
                                     "the mujoco plant has no Stribeck peak (its frictionloss is "
                                     "a constant Coulomb force); set breakaway = coulomb or use "
                                     "the model plant",
                                     key, f.breakaway[i], i, f.coulomb[i]),
                         key);
      }
    }
  }
  if (!plant_available(spec.kind)) {
    throw InputError(
        "plant.type = mujoco: this cpmsim was built without MuJoCo (CMake option "
        "CPMSIM_WITH_MUJOCO is off; on Debian: apt-get install libmujoco-dev libqhull-dev "
        "libgl-dev, then reconfigure)",
        "plant.type");
  }
}

std::string describe(const PlantSpec& spec, double dt) {
  if (spec.kind == PlantKind::analytic) return "the paper's Lagrangian model, RK4";
#if defined(CPMSIM_WITH_MUJOCO)
  const std::string version = mujoco_version();
#else
  const std::string version = "(not built)";
#endif
  return fmt::format("MuJoCo {}, link 2 {}; the controller held over each {} s MuJoCo step",
                     version, link2_mass_name(spec.link2), dt);
}

const char* const kNoMujocoBuild =
    "this cpmsim was built without MuJoCo (CMake option CPMSIM_WITH_MUJOCO is off; on Debian: "
    "apt-get install libmujoco-dev libqhull-dev libgl-dev, then reconfigure)";

PlantSpec resolve_plant(const PlantSpec& scenario_plant, std::string_view plant,
                        std::string_view link2) {
  PlantSpec spec = scenario_plant;
  if (!plant.empty()) {
    const auto kind = plant_kind_from_name(plant);
    if (!kind) throw InputError(fmt::format("--plant {}: expected model or mujoco", plant));
    spec.kind = *kind;
  }
  if (!link2.empty()) {
    const auto l = link2_mass_from_name(link2);
    if (!l) throw InputError(fmt::format("--link2 {}: expected lumped or rod", link2));
    spec.link2 = *l;
  }
  if (spec.kind == PlantKind::analytic && spec.link2 != Link2Mass::lumped) {
    throw InputError(fmt::format("--link2 {}: the model plant is the paper's (lumped link 2); "
                                 "use --plant mujoco",
                                 link2_mass_name(spec.link2)));
  }
  if (!plant_available(spec.kind)) {
    throw InputError(fmt::format("--plant mujoco: {}", kNoMujocoBuild));
  }
  return spec;
}

std::unique_ptr<Plant> make_plant(const PlantSpec& spec, const Model& model,
                                  const Eigen::Vector3d& q0, double dt,
                                  const ActuatorParams& actuators) {
  validate(spec);
  const Model robot = spec.robot ? Model(spec.robot_for(model.params())) : model;
  if (spec.kind == PlantKind::analytic) {
    return std::make_unique<AnalyticPlant>(robot, spec.friction);
  }
#if defined(CPMSIM_WITH_MUJOCO)
  MjcfOptions mo;
  mo.link2 = spec.link2;
  mo.timestep = dt;
  mo.max_force = actuators.max_force;
  set_slider_friction(spec.friction, mo);  // viscous: damping, Coulomb: frictionloss
  return std::make_unique<MujocoPlant>(robot, q0, mo);
#else
  (void)q0;
  (void)dt;
  (void)actuators;
  return nullptr;  // validate() has thrown
#endif
}

}  // namespace cpmsim
