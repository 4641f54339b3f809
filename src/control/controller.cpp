#include "cpmsim/control/controller.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/control/anfis.hpp"
#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/control/sliding_mode.hpp"
#include "cpmsim/error.hpp"
#include "law_inputs.hpp"

namespace cpmsim {

const char* controller_name(ControllerType type) {
  switch (type) {
    case ControllerType::pd:
      return "pd";
    case ControllerType::pd_gravity:
      return "pd_gravity";
    case ControllerType::pd_feedforward:
      return "pd_feedforward";
    case ControllerType::computed_torque:
      return "computed_torque";
    case ControllerType::anfis_pd:
      return "anfis_pd";
    case ControllerType::adaptive:
      return "adaptive";
    case ControllerType::sliding_mode:
      return "sliding_mode";
  }
  return "unknown";
}

bool is_paper_controller(ControllerType type) {
  for (ControllerType t : kAllControllers) {
    if (t == type) return true;
  }
  return false;
}

std::optional<ControllerType> controller_from_name(std::string_view name) {
  for (ControllerType t : kAllControllers) {
    if (name == controller_name(t)) return t;
  }
  for (ControllerType t : {ControllerType::adaptive, ControllerType::sliding_mode}) {
    if (name == controller_name(t)) return t;
  }
  if (name == controller_name(ControllerType::anfis_pd)) return ControllerType::anfis_pd;
  return std::nullopt;
}

const std::vector<std::string_view>& controller_keys(ControllerType type) {
  static const std::vector<std::string_view> paper{"type", "kp", "kd", "friction_compensation",
                                                   "friction_velocity", "friction_smoothing",
                                                   "anfis_model"};
  static const std::vector<std::string_view> adaptive{
      "type", "lambda", "kd", "gain", "initial_estimates", "lower_bounds", "upper_bounds",
      "dead_zone"};
  static const std::vector<std::string_view> sliding_mode{"type", "lambda", "kd", "rho", "eta", "phi"};
  switch (type) {
    case ControllerType::adaptive:
      return adaptive;
    case ControllerType::sliding_mode:
      return sliding_mode;
    default:
      return paper;
  }
}

bool is_controller_gain_key(std::string_view key) {
  return key == "kp" || key == "kd" || key == "lambda";
}

const char* friction_velocity_name(FrictionVelocity v) {
  return v == FrictionVelocity::measured ? "measured" : "desired";
}

std::optional<FrictionVelocity> friction_velocity_from_name(std::string_view name) {
  if (name == "desired") return FrictionVelocity::desired;
  if (name == "measured") return FrictionVelocity::measured;
  return std::nullopt;
}

void validate(const ControllerParams& params) {
  if (!std::isfinite(params.friction_smoothing) || !(params.friction_smoothing > 0.0)) {
    throw InputError(fmt::format("controller.friction_smoothing = {}: must be a finite number > 0 "
                                 "[m/s] (v_eps of tanh(v / v_eps))",
                                 params.friction_smoothing),
                     "controller.friction_smoothing");
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(params.kp[i]) || params.kp[i] < 0.0) {
      throw InputError(fmt::format("controller.kp[{}] = {}: must be a finite number >= 0", i,
                                   params.kp[i]),
                       fmt::format("controller.kp[{}]", i));
    }
    if (!std::isfinite(params.kd[i]) || params.kd[i] < 0.0) {
      throw InputError(fmt::format("controller.kd[{}] = {}: must be a finite number >= 0", i,
                                   params.kd[i]),
                       fmt::format("controller.kd[{}]", i));
    }
  }
  if (params.type == ControllerType::anfis_pd && !params.anfis) {
    throw InputError(fmt::format("controller.anfis_model = \"{}\": anfis_pd needs the networks of a "
                                 "model file written by cpmsim train-anfis",
                                 params.anfis_model),
                     "controller.anfis_model");
  }
  if (params.type == ControllerType::adaptive) validate_adaptive(params);
  if (params.type == ControllerType::sliding_mode) validate_sliding_mode(params);
}

Controller::Controller(const Model& model, const ControllerParams& params)
    : model_(model), params_(params) {
  validate(params_);
  if (!is_paper_controller(params_.type)) {
    throw InputError(fmt::format("controller.type = {}: Controller runs the paper's four laws; "
                                 "build this one with make_control_law",
                                 controller_name(params_.type)),
                     "controller.type");
  }
}

void Controller::add_friction(const TrajectoryPoint& ref, const Eigen::Vector3d& qd,
                              Eigen::Vector3d& requested) const {
  const Eigen::Vector3d& v = params_.friction_velocity == FrictionVelocity::measured ? qd : ref.qd;
  const Eigen::Vector3d& fv = model_.viscous();
  const Eigen::Vector3d& fc = model_.coulomb();
  for (int i = 0; i < 3; ++i) {
    requested[i] += fv[i] * v[i] + fc[i] * std::tanh(v[i] / params_.friction_smoothing);
  }
}

namespace {

inline bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

bool Controller::reference_model(const TrajectoryPoint& ref, bool with_velocity) {
  // An RK4 step asks twice for the same reference (stages 2 and 3 at t + h/2; stage 4 and the
  // next step's stage 1 at t + h): the terms of the last one are kept.
  if (ref_valid_ && ref.q == ref_q_ && (!with_velocity || ref.qd == ref_qd_)) return true;
  ref_valid_ = false;
  if (with_velocity) {
    if (compute_dynamics(model_, ref.q, ref.qd, ref_data_) != KinematicsStatus::ok) return false;
  } else {
    if (inverse_kinematics(model_, ref.q, ref_data_.kin) != KinematicsStatus::ok) return false;
    ref_data_.terms.K = gravity_terms(model_, ref_data_.kin);
  }
  ref_q_ = ref.q;
  ref_qd_ = ref.qd;
  ref_valid_ = true;
  return true;
}

ControlStatus Controller::compute(double /*t*/, const TrajectoryPoint& ref,
                                  const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                  const DynamicsTerms* model_terms, Eigen::Vector3d& requested) {
  if (!detail::inputs_finite(ref, q, qd)) return ControlStatus::non_finite_input;
  const Eigen::Vector3d e = ref.q - q;
  const Eigen::Vector3d edot = ref.qd - qd;
  const Eigen::Vector3d pd = params_.kp.cwiseProduct(e) + params_.kd.cwiseProduct(edot);
  switch (params_.type) {
    case ControllerType::pd:
      requested = pd;
      break;
    case ControllerType::pd_gravity:
      if (!reference_model(ref, false)) return ControlStatus::model_unreachable;
      requested = pd + ref_data_.terms.K;
      break;
    case ControllerType::pd_feedforward: {
      if (!reference_model(ref, true)) return ControlStatus::model_unreachable;
      const DynamicsTerms& d = ref_data_.terms;
      requested.noalias() = d.M * ref.qdd;
      requested += d.Gqd + d.K + pd;
      break;
    }
    case ControllerType::computed_torque: {
      const DynamicsTerms* d = model_terms;
      if (d == nullptr) {
        if (compute_dynamics(model_, q, qd, state_data_) != KinematicsStatus::ok) {
          return ControlStatus::model_unreachable;
        }
        d = &state_data_.terms;
      }
      const Eigen::Vector3d v = ref.qdd + params_.kd.cwiseProduct(edot) +
                                params_.kp.cwiseProduct(e);
      requested.noalias() = d->M * v;
      requested += d->Gqd + d->K;
      break;
    }
    case ControllerType::anfis_pd:  // an AnfisPdLaw (make_control_law), not a Controller
    case ControllerType::adaptive:  // refused by the constructor, as sliding_mode
    case ControllerType::sliding_mode:
      return ControlStatus::model_unreachable;
  }
  if (params_.friction_compensation) add_friction(ref, qd, requested);
  return finite(requested) ? ControlStatus::ok : ControlStatus::non_finite_output;
}

std::unique_ptr<ControlLaw> make_control_law(const Model& model, const ControllerParams& params) {
  switch (params.type) {
    case ControllerType::pd:
    case ControllerType::pd_gravity:
    case ControllerType::pd_feedforward:
    case ControllerType::computed_torque:
      return std::make_unique<Controller>(model, params);
    case ControllerType::anfis_pd:
      validate(params);
      return std::make_unique<AnfisPdLaw>(params.anfis, params.kp, params.kd);
    case ControllerType::adaptive:
      return std::make_unique<AdaptiveController>(model, params);
    case ControllerType::sliding_mode:
      return std::make_unique<SlidingModeController>(model, params);
  }
  throw InputError(fmt::format("controller.type = {}: unknown", static_cast<int>(params.type)),
                   "controller.type");
}

}  // namespace cpmsim
