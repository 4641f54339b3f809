#include "cpmsim/control/adaptive.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "slotine_li.hpp"
#include "law_inputs.hpp"

namespace cpmsim {

namespace {

// |g| of the model, or 9.81 m/s^2 for a model without gravity (the scales of C and E).
double reference_gravity(const Model& model) {
  const double g = model.gravity().norm();
  return g > 0.0 ? g : 9.81;
}

void check_vector(const BaseParameters& v, const char* key, bool non_negative) {
  for (int j = 0; j < kNumBaseParameters; ++j) {
    if (!std::isfinite(v[j]) || (non_negative && v[j] < 0.0)) {
      throw InputError(fmt::format("controller.{}[{}] = {} ({}): must be a finite number{}", key,
                                   j, v[j], base_parameter_name(j), non_negative ? " >= 0" : ""),
                       fmt::format("controller.{}[{}]", key, j));
    }
  }
}

}  // namespace

const char* estimate_name(int j) {
  static const char* const names[kNumBaseParameters] = {
      "A_hat",    "B_hat",    "C_hat",    "E_hat",    "fv_x_hat",
      "fv_y_hat", "fv_z_hat", "FC_x_hat", "FC_y_hat", "FC_z_hat"};
  return j >= 0 && j < kNumBaseParameters ? names[j] : "?";
}

BaseParameters adaptive_parameter_scales(const Model& model) {
  const double g = reference_gravity(model);
  const double a = model.A();
  BaseParameters sigma;
  sigma << a, model.B(), model.link_moment() * g, 2.0 * a * g, 2.0 * a * 5.0, 2.0 * a * 5.0,
      2.0 * a * 5.0, 0.2 * a * g, 0.2 * a * g, 0.2 * a * g;
  return sigma;
}

void validate_adaptive(const ControllerParams& params) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(params.lambda[i]) || !(params.lambda[i] > 0.0)) {
      throw InputError(fmt::format("controller.lambda[{}] = {}: must be a finite number > 0 [1/s]",
                                   i, params.lambda[i]),
                       fmt::format("controller.lambda[{}]", i));
    }
  }
  const AdaptiveParams& a = params.adaptive;
  if (a.gain) check_vector(*a.gain, "gain", true);
  if (a.initial) check_vector(*a.initial, "initial_estimates", false);
  if (a.lower) check_vector(*a.lower, "lower_bounds", false);
  if (a.upper) check_vector(*a.upper, "upper_bounds", false);
  if (!std::isfinite(a.dead_zone) || a.dead_zone < 0.0) {
    throw InputError(fmt::format("controller.dead_zone = {}: must be a finite number >= 0 [m/s]",
                                 a.dead_zone),
                     "controller.dead_zone");
  }
}

AdaptiveSettings adaptive_settings(const Model& model, const ControllerParams& params) {
  validate_adaptive(params);
  const AdaptiveParams& a = params.adaptive;
  const BaseParameters sigma = adaptive_parameter_scales(model);
  AdaptiveSettings s;
  s.lambda = params.lambda;
  s.kd = params.kd;
  s.dead_zone = a.dead_zone;
  BaseParameters gain = sigma.cwiseProduct(sigma) / kAdaptationEnergy;
  gain.head<2>() = sigma.head<2>().cwiseProduct(sigma.head<2>()) / kInertiaAdaptationEnergy;
  s.gain = a.gain ? *a.gain : gain;
  s.initial = a.initial ? *a.initial : base_parameters(model);  // with [robot]'s friction
  BaseParameters lower;
  BaseParameters upper;
  lower << 0.1 * sigma[kParamA], 0.1 * sigma[kParamB], -10.0 * sigma[kParamC],
      -10.0 * sigma[kParamE], 0, 0, 0, 0, 0, 0;
  upper << 10.0 * sigma[kParamA], 10.0 * sigma[kParamB], 10.0 * sigma[kParamC],
      10.0 * sigma[kParamE], 100.0 * sigma.tail<6>();
  s.lower = a.lower ? *a.lower : lower;
  s.upper = a.upper ? *a.upper : upper;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const std::string lkey = fmt::format("controller.lower_bounds[{}]", j);
    if ((j == kParamA || j == kParamB) && !(s.lower[j] > 0.0)) {
      throw InputError(fmt::format("{} = {} ({}): must be > 0 (the inertia M = 2A I + 2B Gamma^T "
                                   "Gamma must stay positive definite)",
                                   lkey, s.lower[j], base_parameter_name(j)),
                       lkey);
    }
    if (j >= kParamViscous && s.lower[j] < 0.0) {
      throw InputError(fmt::format("{} = {} ({}): must be >= 0 (friction dissipates)", lkey,
                                   s.lower[j], base_parameter_name(j)),
                       lkey);
    }
    if (!(s.lower[j] <= s.upper[j])) {
      const std::string ukey = fmt::format("controller.upper_bounds[{}]", j);
      throw InputError(fmt::format("{} = {} ({}): must be >= controller.lower_bounds[{}] = {}",
                                   ukey, s.upper[j], base_parameter_name(j), j, s.lower[j]),
                       ukey);
    }
    if (!(s.initial[j] >= s.lower[j] && s.initial[j] <= s.upper[j])) {
      const std::string ikey = fmt::format("controller.initial_estimates[{}]", j);
      throw InputError(fmt::format("{} = {} ({}): must lie within the projection bounds [{}, {}] "
                                   "(controller.lower_bounds, controller.upper_bounds)",
                                   ikey, s.initial[j], base_parameter_name(j), s.lower[j],
                                   s.upper[j]),
                       ikey);
    }
  }
  return s;
}

AdaptiveController::AdaptiveController(const Model& model, const ControllerParams& params)
    : model_(model) {
  validate(params);
  settings_ = adaptive_settings(model_, params);
  reset();
}

void AdaptiveController::reset() {
  theta_ = settings_.initial;
  theta_dot_.setZero();
  s_.setZero();
}

void AdaptiveController::set_state(const LawState& x) {
  // max/min rather than std::clamp: a NaN stays a NaN (the next compute() reports it).
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double v = x[j];
    theta_[j] = v < settings_.lower[j] ? settings_.lower[j]
                                       : (v > settings_.upper[j] ? settings_.upper[j] : v);
  }
}

ControlStatus AdaptiveController::compute(double /*t*/, const TrajectoryPoint& ref,
                                          const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                          const DynamicsTerms* /*model_terms*/,
                                          Eigen::Vector3d& requested) {
  if (!detail::inputs_finite(ref, q, qd)) return ControlStatus::non_finite_input;
  const AdaptiveSettings& p = settings_;
  if (!detail::slotine_li_reference(model_, ref, q, qd, p.lambda, kin_, s_, Y_)) {
    return ControlStatus::model_unreachable;
  }
  requested.noalias() = Y_ * theta_;
  requested += p.kd.cwiseProduct(s_);
  double w = 1.0;
  if (p.dead_zone > 0.0) {
    const double n = s_.norm();
    w = n > p.dead_zone ? 1.0 - p.dead_zone / n : 0.0;
  }
  theta_dot_.noalias() = Y_.transpose() * s_;
  theta_dot_ = (w * p.gain.array() * theta_dot_.array()).matrix();
  for (int j = 0; j < kNumBaseParameters; ++j) {
    if ((theta_[j] <= p.lower[j] && theta_dot_[j] < 0.0) ||
        (theta_[j] >= p.upper[j] && theta_dot_[j] > 0.0)) {
      theta_dot_[j] = 0.0;
    }
  }
  if (!requested.allFinite() || !theta_dot_.allFinite() || !theta_.allFinite()) {
    return ControlStatus::non_finite_output;
  }
  return ControlStatus::ok;
}

}  // namespace cpmsim
