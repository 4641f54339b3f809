#include "cpmsim/study/stability.hpp"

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

}  // namespace cpmsim
