// Example: use the cpmsim library directly. Tracks the paper's circle with computed torque,
// then with PD on a slower circle, and prints the error metrics.
#include <cstdio>

#include <cpmsim/cpmsim.hpp>

int main() {
  const cpmsim::Model model;  // the paper's robot (Tables 1-2), posture (+1, -1, -1)

  // Inverse kinematics at the start point of the circle.
  cpmsim::KinematicsData kin;
  const Eigen::Vector3d p1(0.6, 0.425, 0.3);
  if (cpmsim::inverse_kinematics(model, p1, kin) != cpmsim::KinematicsStatus::ok) return 1;
  const cpmsim::PassiveAngles angles = cpmsim::passive_angles(kin);
  std::printf("th_11 = %.4f, th_21 = %.4f, th_31 = %.4f rad\n", angles.theta1[0],
              angles.theta1[1], angles.theta1[2]);

  cpmsim::CircleTrajectory circle;  // r = 0.175 m, w = pi/2 rad/s, 4 s
  cpmsim::ControllerParams ct;      // computed torque, Kp = 2550.25, Kd = 101, 120 N
  cpmsim::SimulationOptions options;
  cpmsim::Simulator sim(model, circle, ct, options);
  const cpmsim::SimulationResult& r = sim.run();
  std::printf("computed torque: position RSME %.4e m, velocity RSME %.4e m/s, peak %.1f N\n",
              r.metrics.position_rsme, r.metrics.velocity_rsme, r.metrics.peak_force);

  circle.omega = 0.5;
  circle.duration = 4.0;
  cpmsim::ControllerParams pd;
  pd.type = cpmsim::ControllerType::pd;
  pd.kp = Eigen::Vector3d::Constant(12691.0);
  pd.kd = Eigen::Vector3d::Constant(436.0);
  const cpmsim::SimulationResult slow = cpmsim::simulate(model, circle, pd, options);
  std::printf("PD, w = 0.5 rad/s: position RSME %.4e m, status %s\n", slow.metrics.position_rsme,
              cpmsim::status_name(slow.status.code));
  return slow.status.ok() && r.status.ok() ? 0 : 3;
}
