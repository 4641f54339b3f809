// Example: plug your own control law into cpmsim's closed loop.
//
// The plant is the paper's robot with a tool 1 kg heavier than the controller's model believes.
// PD + gravity compensation on that model settles with a static offset; a PID law of our own
// (the same PD + gravity plus an integral term) removes it. The law derives from
// cpmsim::ControlLaw: compute() gets the time, the reference and the measured state and fills
// the requested force; the loop applies the actuators' limit after it, records requested and
// applied forces, and stops safely if the law returns a status other than ok. compute() runs in
// the loop's hot path: no allocation, no exception.
#include <cstdio>

#include <cpmsim/cpmsim.hpp>

namespace {

class PidWithGravity final : public cpmsim::ControlLaw {
 public:
  PidWithGravity(const cpmsim::Model& model, double kp, double ki, double kd)
      : model_(model), kp_(kp), ki_(ki), kd_(kd) {}

  cpmsim::ControlStatus compute(double t, const cpmsim::TrajectoryPoint& ref,
                                const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                const cpmsim::DynamicsTerms* /*model_terms*/,
                                Eigen::Vector3d& requested) override {
    const Eigen::Vector3d e = ref.q - q;
    // The loop calls a sampled law once per control tick, at increasing times; integrate
    // e over the time since the last call.
    if (t > last_t_) integral_ += (t - last_t_) * e;
    last_t_ = t;
    if (cpmsim::inverse_kinematics(model_, ref.q, kin_) != cpmsim::KinematicsStatus::ok) {
      return cpmsim::ControlStatus::model_unreachable;
    }
    requested = kp_ * e + ki_ * integral_ + kd_ * (ref.qd - qd) +
                cpmsim::gravity_terms(model_, kin_);
    return cpmsim::ControlStatus::ok;
  }
  const cpmsim::Model* model() const override { return &model_; }
  void reset() override {
    integral_.setZero();
    last_t_ = 0.0;
  }

 private:
  cpmsim::Model model_;
  double kp_, ki_, kd_;
  cpmsim::KinematicsData kin_;  // work data, allocated once
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  double last_t_ = 0.0;
};

}  // namespace

int main() {
  const cpmsim::Model nominal;  // what the controllers believe: the paper's robot
  cpmsim::RobotParams heavy_params;
  heavy_params.m4 += 1.0;        // the real tool is 1 kg heavier
  cpmsim::AnalyticPlant plant{cpmsim::Model(heavy_params)};

  cpmsim::LineTrajectory line;   // rest to rest from P1 to (0.425, 0.6, 0.3) in 1 s
  cpmsim::SimulationOptions options;
  options.duration = 3.0;
  options.control_rate = 1000.0;  // a sampled controller, held between ticks

  // The paper's PD + gravity (Table 3 gains), designed on the nominal model.
  cpmsim::ControllerParams pg;
  pg.type = cpmsim::ControllerType::pd_gravity;
  pg.kp = Eigen::Vector3d::Constant(8507.0);
  pg.kd = Eigen::Vector3d::Constant(436.0);
  cpmsim::Controller paper(nominal, pg);
  const cpmsim::SimulationResult a = cpmsim::simulate(plant, paper, line, options);

  PidWithGravity pid(nominal, 8507.0, 40000.0, 436.0);
  const cpmsim::SimulationResult b = cpmsim::simulate(plant, pid, line, options);

  for (const auto* r : {&a, &b}) {
    std::printf("%-16s status %-8s position RSME %.3e m, final |e| %.3e m, peak %.1f N\n",
                r == &a ? "PD + gravity" : "PID + gravity", cpmsim::status_name(r->status.code),
                r->metrics.position_rsme, r->trace.e.back().norm(), r->metrics.peak_force);
  }
  return a.status.ok() && b.status.ok() && b.trace.e.back().norm() < a.trace.e.back().norm() ? 0
                                                                                            : 1;
}
