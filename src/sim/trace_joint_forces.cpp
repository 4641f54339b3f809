#include "cpmsim/sim/trace_joint_forces.hpp"

#include <limits>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"

namespace cpmsim {

TraceJointForces trace_joint_forces(const Model& plant_model, const Trace& trace) {
  if (plant_model.from_base_parameters()) {
    throw InputError(
        "joint forces: the robot is given by its base parameters A, B, C, E, which do not say "
        "its masses m1-m4; the forces at the passive joints need them");
  }
  TraceJointForces out;
  out.samples.resize(trace.size());
  DynamicsData data;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < trace.size(); ++k) {
    JointForces& f = out.samples[k];
    const Eigen::Vector3d slider_force = trace.force[k] - trace.friction[k];
    Eigen::Vector3d qdd;
    if (forward_dynamics(plant_model, trace.q[k], trace.qd[k], slider_force, data, qdd) !=
            KinematicsStatus::ok ||
        !qdd.allFinite()) {
      f.A.setConstant(nan);
      f.M.setConstant(nan);
      f.B.setConstant(nan);
      continue;
    }
    joint_forces_from_kinematics(plant_model, data.kin, trace.qd[k], qdd, slider_force, f);
    out.peaks.add(trace.t[k], f);
  }
  return out;
}

}  // namespace cpmsim
