#pragma once
/// \file trace_joint_forces.hpp
/// The forces at the passive joints along a run of the analytic plant (dynamics/joint_forces.hpp,
/// docs/joint-forces.md): at each sample of its trace, from the recorded state and the force
/// the plant integrated at that instant.

#include <vector>

#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// The joint forces at every sample of a trace, and their peaks.
struct TraceJointForces {
  std::vector<JointForces> samples;  ///< one per trace sample
  JointForcePeaks peaks;             ///< max |F| of each joint over the samples, and when
};

/// For a trace of the analytic plant of `plant_model` (the plant's robot, [plant], not the
/// controller's model): at each sample, q'' = M^-1 (F - F_f - G q' - K) from the plant's
/// Lagrangian model at the recorded (q, q') with the applied force F and the friction F_f of the
/// sample (what the plant integrates at that instant), then joint_forces with slider force
/// F - F_f. A sample whose state is not reachable (which a trace of the analytic plant never
/// holds) gets NaN entries, which the peaks skip. Throws InputError for a model given by base
/// parameters (the masses, which the joint forces need, are unknown). Allocates the samples.
TraceJointForces trace_joint_forces(const Model& plant_model, const Trace& trace);

}  // namespace cpmsim
