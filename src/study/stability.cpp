#include "cpmsim/study/stability.hpp"

#include <fmt/format.h>

namespace cpmsim {

StabilityProblem stability_problem(const Scenario& sc) {
  StabilityProblem p;
  p.plant_robot = sc.plant.robot_for(sc.robot);
  p.plant_friction = sc.plant.friction;
  p.model = sc.robot;
  p.controller = sc.controller;
  p.trajectory = sc.trajectory;
  p.options = sc.simulation;
  p.actuators = sc.actuators;
  return p;
}

std::vector<std::string> stability_warnings(const Scenario& sc, const StabilityReport& r) {
  std::vector<std::string> warnings;
  if (sc.plant.kind == PlantKind::mujoco && sc.plant.link2 == Link2Mass::rod) {
    warnings.push_back("the plant's link 2 is a rod in MuJoCo; the analysis linearises the lumped "
                       "model of the same robot");
  }
  const FrictionParams& f = sc.plant.friction;
  if ((f.coulomb.array() != 0.0).any() || (f.breakaway.array() != 0.0).any()) {
    warnings.push_back("the plant's Coulomb and Stribeck friction are not in the linear analysis "
                       "(only its viscous part)");
  }
  const SensorParams& s = sc.simulation.sensors;
  if (s.position_resolution > 0.0 || s.position_noise > 0.0) {
    warnings.push_back("encoder quantisation and noise are not in the linear analysis");
  }
  if (r.margins && r.stable && r.gain_margin && *r.gain_margin < kLowGainMargin) {
    warnings.push_back(fmt::format("gain margin {:.3g} is below {}: a small error in the model or "
                                   "the gains can make the loop unstable",
                                   *r.gain_margin, kLowGainMargin));
  }
  return warnings;
}

}  // namespace cpmsim
