#include "cpmsim/control/controller.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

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
  }
  return "unknown";
}

std::optional<ControllerType> controller_from_name(std::string_view name) {
  for (ControllerType t : kAllControllers) {
    if (name == controller_name(t)) return t;
  }
  return std::nullopt;
}

void validate(const ControllerParams& params) {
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
  if (std::isnan(params.max_force) || !(params.max_force > 0.0)) {
    throw InputError(fmt::format("actuators.max_force = {}: must be > 0 [N] (inf disables the "
                                 "limit)",
                                 params.max_force),
                     "actuators.max_force");
  }
}

Controller::Controller(const Model& model, const ControllerParams& params)
    : model_(&model), params_(params) {
  validate(params_);
}

namespace {

inline bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// All fifteen inputs finite, in one test: x - x is 0 for a finite x and NaN otherwise, and a
// sum with a NaN is NaN.
inline bool inputs_finite(const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                          const Eigen::Vector3d& qd) {
  const Eigen::Vector3d z =
      (q - q) + (qd - qd) + (ref.q - ref.q) + (ref.qd - ref.qd) + (ref.qdd - ref.qdd);
  return z.x() == 0.0 && z.y() == 0.0 && z.z() == 0.0;
}

}  // namespace

bool Controller::reference_model(const TrajectoryPoint& ref, bool with_velocity) {
  // An RK4 step asks twice for the same reference (stages 2 and 3 at t + h/2; stage 4 and the
  // next step's stage 1 at t + h): the terms of the last one are kept.
  if (ref_valid_ && ref.q == ref_q_ && (!with_velocity || ref.qd == ref_qd_)) return true;
  ref_valid_ = false;
  if (with_velocity) {
    if (compute_dynamics(*model_, ref.q, ref.qd, ref_data_) != KinematicsStatus::ok) return false;
  } else {
    if (inverse_kinematics(*model_, ref.q, ref_data_.kin) != KinematicsStatus::ok) return false;
    ref_data_.terms.K = gravity_terms(*model_, ref_data_.kin);
  }
  ref_q_ = ref.q;
  ref_qd_ = ref.qd;
  ref_valid_ = true;
  return true;
}

const ControlOutput& Controller::compute(const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                                         const Eigen::Vector3d& qd,
                                         const DynamicsTerms* at_state) {
  ControlOutput& out = out_;
  out.status = ControlStatus::ok;
  if (!inputs_finite(ref, q, qd)) {
    out.status = ControlStatus::non_finite_input;
  } else {
    const Eigen::Vector3d e = ref.q - q;
    const Eigen::Vector3d edot = ref.qd - qd;
    const Eigen::Vector3d pd = params_.kp.cwiseProduct(e) + params_.kd.cwiseProduct(edot);
    switch (params_.type) {
      case ControllerType::pd:
        out.requested = pd;
        break;
      case ControllerType::pd_gravity:
        if (!reference_model(ref, false)) {
          out.status = ControlStatus::model_unreachable;
        } else {
          out.requested = pd + ref_data_.terms.K;
        }
        break;
      case ControllerType::pd_feedforward:
        if (!reference_model(ref, true)) {
          out.status = ControlStatus::model_unreachable;
        } else {
          const DynamicsTerms& d = ref_data_.terms;
          out.requested.noalias() = d.M * ref.qdd;
          out.requested += d.Gqd + d.K + pd;
        }
        break;
      case ControllerType::computed_torque: {
        const DynamicsTerms* d = at_state;
        if (d == nullptr) {
          if (compute_dynamics(*model_, q, qd, state_data_) != KinematicsStatus::ok) {
            out.status = ControlStatus::model_unreachable;
            break;
          }
          d = &state_data_.terms;
        }
        const Eigen::Vector3d v = ref.qdd + params_.kd.cwiseProduct(edot) +
                                  params_.kp.cwiseProduct(e);
        out.requested.noalias() = d->M * v;
        out.requested += d->Gqd + d->K;
        break;
      }
    }
    if (out.status == ControlStatus::ok && !finite(out.requested)) {
      out.status = ControlStatus::non_finite_output;
    }
  }
  if (out.status != ControlStatus::ok) {
    // Safe command: no force. The caller decides whether to stop.
    out.requested.setZero();
    out.force.setZero();
    out.saturated = {false, false, false};
    return out;
  }
  const double fmax = params_.max_force;
  for (int i = 0; i < 3; ++i) {
    const double f = out.requested[i];
    const bool sat = f > fmax || f < -fmax;
    out.saturated[static_cast<std::size_t>(i)] = sat;
    out.force[i] = sat ? (f > 0.0 ? fmax : -fmax) : f;
  }
  return out;
}

}  // namespace cpmsim
