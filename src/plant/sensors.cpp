#include "cpmsim/plant/sensors.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

const char* velocity_sensing_name(VelocitySensing v) {
  switch (v) {
    case VelocitySensing::exact:
      return "exact";
    case VelocitySensing::difference:
      return "difference";
  }
  return "unknown";
}

void validate(const SensorParams& p, double control_rate) {
  const auto non_negative = [](double v, const char* key, const char* unit) {
    if (!std::isfinite(v) || v < 0.0) {
      throw InputError(fmt::format("{} = {}: must be a finite number >= 0 {}", key, v, unit), key);
    }
  };
  non_negative(p.position_resolution, "sensors.position_resolution", "[m] (0: none)");
  non_negative(p.position_noise, "sensors.position_noise", "[m] (0: none)");
  non_negative(p.velocity_cutoff, "sensors.velocity_cutoff", "[Hz] (0: no filter)");
  if (p.velocity_cutoff > 0.0 && p.velocity != VelocitySensing::difference) {
    throw InputError(fmt::format("sensors.velocity_cutoff = {} Hz: filters the velocity estimated "
                                 "by difference; it needs sensors.velocity = \"difference\"",
                                 p.velocity_cutoff),
                     "sensors.velocity_cutoff");
  }
  const bool exact = p.exact();
  if (!exact && !(control_rate > 0.0)) {
    const char* key = p.position_resolution != 0.0 ? "sensors.position_resolution"
                      : p.position_noise != 0.0    ? "sensors.position_noise"
                                                   : "sensors.velocity";
    throw InputError(fmt::format("{}: sensors act on a sampled controller; set "
                                 "simulation.control_rate > 0 [Hz] (the control is continuous "
                                 "now)",
                                 key),
                     key);
  }
  if (p.velocity_cutoff > 0.0 && !(p.velocity_cutoff < 0.5 * control_rate)) {
    throw InputError(fmt::format("sensors.velocity_cutoff = {} Hz: must be below the Nyquist "
                                 "frequency of the control, simulation.control_rate / 2 = {} Hz",
                                 p.velocity_cutoff, 0.5 * control_rate),
                     "sensors.velocity_cutoff");
  }
}

Sensors::Sensors(const SensorParams& params, double control_period)
    : params_(params), period_(control_period) {
  if (params_.velocity_cutoff > 0.0 && period_ > 0.0) {
    alpha_ = -std::expm1(-2.0 * M_PI * params_.velocity_cutoff * period_);
  }
}

void Sensors::reset(const Eigen::Vector3d& qd0) {
  rng_.seed(params_.seed);
  normal_.reset();
  first_ = true;
  qd0_ = qd0;
}

void Sensors::measure(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) {
  Eigen::Vector3d s = q;
  if (params_.position_noise > 0.0) {
    for (int i = 0; i < 3; ++i) s[i] += params_.position_noise * normal_(rng_);
  }
  if (params_.position_resolution > 0.0) {
    const double r = params_.position_resolution;
    for (int i = 0; i < 3; ++i) s[i] = r * std::round(s[i] / r);
  }
  q_ = s;
  if (params_.velocity == VelocitySensing::exact) {
    qd_ = qd;
  } else if (first_) {
    qd_ = qd0_;
  } else {
    const Eigen::Vector3d v = (s - previous_) / period_;
    if (params_.velocity_cutoff > 0.0) {
      qd_ += alpha_ * (v - qd_);
    } else {
      qd_ = v;
    }
  }
  previous_ = s;
  first_ = false;
}

}  // namespace cpmsim
