#include "cpmsim/plant/actuators.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/numeric.hpp"

namespace cpmsim {

void validate(const ActuatorParams& params) {
  if (std::isnan(params.max_force) || !(params.max_force > 0.0)) {
    throw InputError(fmt::format("actuators.max_force = {}: must be > 0 [N] (inf disables the "
                                 "limit)",
                                 params.max_force),
                     "actuators.max_force");
  }
  if (!std::isfinite(params.time_constant) || params.time_constant < 0.0) {
    throw InputError(fmt::format("plant.actuators.time_constant = {}: must be a finite number "
                                 ">= 0 [s] (0: no lag)",
                                 params.time_constant),
                     "plant.actuators.time_constant");
  }
  if (!std::isfinite(params.delay) || params.delay < 0.0) {
    throw InputError(fmt::format("plant.actuators.delay = {}: must be a finite number >= 0 [s] "
                                 "(0: no delay)",
                                 params.delay),
                     "plant.actuators.delay");
  }
}

std::int64_t delay_steps(const ActuatorParams& params, double dt) {
  validate(params);
  if (params.delay == 0.0) return 0;
  const auto n = integer_ratio(params.delay, dt);
  if (!n || *n < 1) {
    throw InputError(fmt::format("plant.actuators.delay = {} s: must be a whole multiple of the "
                                 "step simulation.dt = {} s (the command is held over each "
                                 "step), e.g. {} s",
                                 params.delay, dt,
                                 std::max(1.0, std::round(params.delay / dt)) * dt),
                     "plant.actuators.delay");
  }
  // 1e7 steps (1000 s at dt = 1e-4 s) of delay line is 240 MB: beyond that, a mistake.
  if (*n > 10'000'000) {
    throw InputError(fmt::format("plant.actuators.delay = {} s: {} steps of dt = {} s is more "
                                 "than the 1e7 the delay line holds",
                                 params.delay, *n, dt),
                     "plant.actuators.delay");
  }
  return *n;
}

void ActuatorDynamics::configure(const ActuatorParams& params, double dt) {
  const std::int64_t n = delay_steps(params, dt);
  tau_ = params.time_constant;
  if (tau_ > 0.0) {
    e_half_ = std::exp(-0.5 * dt / tau_);
    e_full_ = std::exp(-dt / tau_);
    // (1/dt) int_0^dt e^{-s/tau} ds = (tau/dt) (1 - e^{-dt/tau})
    mean_decay_ = -std::expm1(-dt / tau_) * tau_ / dt;
  }
  delay_.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  reset();
}

void ActuatorDynamics::reset() {
  for (auto& c : delay_) c.setZero();
  next_ = 0;
  u_.setZero();
  f0_.setZero();
}

}  // namespace cpmsim
