#include "cpmsim/control/sliding_mode.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/error.hpp"
#include "slotine_li.hpp"
#include "law_inputs.hpp"

namespace cpmsim {

namespace {

void check_axes(const Eigen::Vector3d& v, const char* key, bool positive, const char* unit) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || (positive ? !(v[i] > 0.0) : v[i] < 0.0)) {
      throw InputError(fmt::format("controller.{}[{}] = {}: must be a finite number {} {}", key, i,
                                   v[i], positive ? "> 0" : ">= 0", unit),
                       fmt::format("controller.{}[{}]", key, i));
    }
  }
}

}  // namespace

void validate_sliding_mode(const ControllerParams& params) {
  check_axes(params.lambda, "lambda", true, "[1/s]");
  const SlidingModeParams& p = params.sliding_mode;
  if (p.rho) check_axes(*p.rho, "rho", false, "[N]");
  check_axes(p.eta, "eta", false, "[N]");
  check_axes(p.phi, "phi", false, "[m/s] (0: sign(s))");
}

SlidingModeSettings sliding_mode_settings(const Model& model, const ControllerParams& params) {
  validate_sliding_mode(params);
  SlidingModeSettings s;
  s.lambda = params.lambda;
  s.kd = params.kd;
  s.rho = params.sliding_mode.rho
              ? *params.sliding_mode.rho
              : Eigen::Vector3d::Constant(0.5 * adaptive_parameter_scales(model)[kParamE]);
  s.eta = params.sliding_mode.eta;
  s.phi = params.sliding_mode.phi;
  return s;
}

SlidingModeController::SlidingModeController(const Model& model, const ControllerParams& params)
    : model_(model) {
  validate(params);
  settings_ = sliding_mode_settings(model_, params);
  theta_ = base_parameters(model_);  // with [robot]'s slider friction, as the adaptive law's
  k_ = settings_.rho + settings_.eta;
}

ControlStatus SlidingModeController::compute(double /*t*/, const TrajectoryPoint& ref,
                                             const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                             const DynamicsTerms* /*model_terms*/,
                                             Eigen::Vector3d& requested) {
  if (!detail::inputs_finite(ref, q, qd)) return ControlStatus::non_finite_input;
  const SlidingModeSettings& p = settings_;
  if (!detail::slotine_li_reference(model_, ref, q, qd, p.lambda, kin_, s_, Y_)) {
    return ControlStatus::model_unreachable;
  }
  requested.noalias() = Y_ * theta_;
  for (int i = 0; i < 3; ++i) {
    double sat;
    if (p.phi[i] > 0.0) {
      const double x = s_[i] / p.phi[i];
      sat = x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x);
    } else {
      sat = s_[i] > 0.0 ? 1.0 : (s_[i] < 0.0 ? -1.0 : 0.0);
    }
    requested[i] += p.kd[i] * s_[i] + k_[i] * sat;
  }
  return requested.allFinite() ? ControlStatus::ok : ControlStatus::non_finite_output;
}

}  // namespace cpmsim
