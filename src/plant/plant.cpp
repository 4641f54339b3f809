#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/simulation.hpp"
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

std::unique_ptr<Plant> make_plant(const PlantSpec& spec, const Model& model,
                                  const Eigen::Vector3d& q0, const SimulationOptions& options,
                                  const ActuatorParams& actuators) {
  validate(spec);
  if (spec.kind == PlantKind::analytic) return std::make_unique<AnalyticPlant>(model);
#if defined(CPMSIM_WITH_MUJOCO)
  MjcfOptions mo;
  mo.link2 = spec.link2;
  mo.timestep = options.dt;
  mo.max_force = actuators.max_force;
  return std::make_unique<MujocoPlant>(model, q0, mo);
#else
  (void)q0;
  (void)options;
  (void)actuators;
  return nullptr;  // validate() has thrown
#endif
}

}  // namespace cpmsim
