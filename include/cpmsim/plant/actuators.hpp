#pragma once
/// \file actuators.hpp
/// The actuators between a control law and the plant. The law's request is limited to
/// +-max_force per slider (the paper's 120 N, Section 5.3): the command. The command reaches the
/// slider after a transport delay and through a first-order lag (the real actuators of
/// [plant.actuators]; both 0 by default: the command is the applied force):
///   u(t) = command(t - delay),   tau F'(t) = u(t) - F(t).
/// The closed loop records what the law requested and the force applied.
///
/// With a lag or a delay the command is held over each simulation step dt (the law is evaluated
/// at every step when the control is continuous, not at the integrator's stages: 10 kHz at the
/// default dt) and the lag is solved exactly for it: within a step, F(s) = u + (F0 - u) e^{-s/tau},
/// so that a step response is exact at every sample. Before t = 0 the actuators were commanded
/// nothing: for the first delay seconds, u = 0.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace cpmsim {

struct ActuatorParams {
  double max_force = 120.0;  ///< [N] per actuator; +inf disables saturation
  double time_constant = 0.0;  ///< tau of the first-order lag [s]; 0: none
  double delay = 0.0;          ///< transport delay [s], a whole number of steps dt; 0: none
  /// Each slider's speed limit [m/s], +inf where none: a design limit, which the simulated
  /// actuators do not enforce; `retime` keeps the motion within it.
  Eigen::Vector3d max_speed = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());

  /// Whether the command reaches the sliders through a lag or a delay.
  bool dynamic() const { return time_constant > 0.0 || delay > 0.0; }
};

/// Throws InputError (key actuators.max_force, plant.actuators.time_constant or
/// plant.actuators.delay) unless max_force > 0 (inf allowed), time_constant and delay are finite
/// and >= 0.
void validate(const ActuatorParams& params);

/// The delay in steps of dt. Throws InputError (key plant.actuators.delay) unless the delay is a
/// whole multiple of dt (within 1e-9 relative).
std::int64_t delay_steps(const ActuatorParams& params, double dt);

/// One evaluation of the actuator stage.
struct ActuatorOutput {
  Eigen::Vector3d requested = Eigen::Vector3d::Zero();  ///< what the law asked for [N]
  Eigen::Vector3d commanded = Eigen::Vector3d::Zero();  ///< saturated, |F_i| <= max_force [N]
  /// Applied to the sliders now [N]: the command, or the output of the lag and delay.
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  std::array<bool, 3> saturated{false, false, false};

  bool any_saturated() const { return saturated[0] || saturated[1] || saturated[2]; }
};

/// Applies the limit to out.requested, filling out.commanded, out.force (= commanded) and
/// out.saturated. Never throws.
inline void saturate(const ActuatorParams& params, ActuatorOutput& out) {
  const double fmax = params.max_force;
  for (int i = 0; i < 3; ++i) {
    const double f = out.requested[i];
    const bool sat = f > fmax || f < -fmax;
    out.saturated[static_cast<std::size_t>(i)] = sat;
    out.commanded[i] = sat ? (f > 0.0 ? fmax : -fmax) : f;
  }
  out.force = out.commanded;
}

/// The lag and the delay of the actuators, stepped by the loop: begin(command) at each step's
/// start, force_at(s) within it, end() at its end. The delay line is allocated by configure();
/// the rest neither allocates nor throws.
class ActuatorDynamics {
 public:
  /// For steps of dt [s] (throws InputError as validate() and delay_steps()).
  void configure(const ActuatorParams& params, double dt);
  /// Nothing commanded before t = 0, the lag at rest (F = 0).
  void reset();

  /// The command held over the step now starting. Returns the force applied at its start.
  const Eigen::Vector3d& begin(const Eigen::Vector3d& command) {
    if (delay_.empty()) {
      u_ = command;
    } else {
      u_ = delay_[next_];
      delay_[next_] = command;
      next_ = next_ + 1 == delay_.size() ? 0 : next_ + 1;
    }
    if (tau_ <= 0.0) f0_ = u_;
    return f0_;
  }
  /// The force applied s seconds into the step, 0 <= s <= dt.
  Eigen::Vector3d force_at(double s) const {
    if (tau_ <= 0.0) return u_;
    return u_ + (f0_ - u_) * std::exp(-s / tau_);
  }
  /// force_at(dt / 2) and force_at(dt), with their exponentials computed once.
  Eigen::Vector3d force_half() const { return tau_ <= 0.0 ? u_ : u_ + (f0_ - u_) * e_half_; }
  Eigen::Vector3d force_end() const { return tau_ <= 0.0 ? u_ : u_ + (f0_ - u_) * e_full_; }
  /// The mean force over the step (its impulse / dt), for a plant that holds one force a step.
  Eigen::Vector3d mean_force() const {
    if (tau_ <= 0.0) return u_;
    return u_ + (f0_ - u_) * mean_decay_;
  }
  /// Ends the step: the lag's state at its end.
  void end() {
    if (tau_ > 0.0) f0_ = u_ + (f0_ - u_) * e_full_;
  }
  const Eigen::Vector3d& applied() const { return f0_; }
  /// The lag's decays over half a step and a whole step, e^{-dt/(2 tau)} and e^{-dt/tau}
  /// (0 without a lag), and the delay line's length in steps.
  double decay_half() const { return e_half_; }
  double decay_step() const { return e_full_; }
  std::size_t delay_length() const { return delay_.size(); }

 private:
  double tau_ = 0.0;
  double e_half_ = 0.0, e_full_ = 0.0, mean_decay_ = 0.0;
  std::vector<Eigen::Vector3d> delay_;  // the commands of the last delay steps, a ring
  std::size_t next_ = 0;
  Eigen::Vector3d u_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f0_ = Eigen::Vector3d::Zero();
};

}  // namespace cpmsim
