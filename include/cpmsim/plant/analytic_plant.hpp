#pragma once
/// \file analytic_plant.hpp
/// The analytic plant: the paper's Lagrangian model (eq. 39) of its own robot, integrated by
/// classical RK4 on y = (q, q_dot). At each of the four stages it evaluates the dynamics, checks
/// the state (finite, inside the workspace, clear of singularities) and, when the loop runs the
/// controller continuously, asks the loop for the stage's force. The sliders' friction
/// (dynamics/friction.hpp) opposes the applied force: M q'' + G q' + K = F - F_f(q'). Allocation-
/// and exception-free.

#include <cstdint>

#include <Eigen/Core>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/plant/plant.hpp"

namespace cpmsim {

class alignas(64) AnalyticPlant final : public Plant {
 public:
  /// The plant keeps its own copy of the model and of the friction (validated: throws
  /// InputError).
  explicit AnalyticPlant(const Model& model, const FrictionParams& friction = {});

  const FrictionParams& friction_params() const { return friction_; }
  /// LuGre's bristle deflections now [m] (zero for the static model).
  const Eigen::Vector3d& bristles() const { return z_; }

  const Model* model() const override { return &model_; }
  bool evaluates_stages() const override { return true; }
  bool reset(const Eigen::Vector3d& q0, const Eigen::Vector3d& qd0) override {
    clear_event();
    q_ = q0;
    qd_ = qd0;
    z_.setZero();
    return true;
  }
  bool observe(double t) override {
    if (!evaluate(t, q_, qd_)) return false;
    if (has_friction_) friction_force(qd_, 0.0, ff_);
    return true;
  }
  const Eigen::Vector3d& position() const override { return q_; }
  const Eigen::Vector3d& velocity() const override { return qd_; }
  PassiveAngles angles() const override { return passive_angles(data_.kin); }
  const DynamicsTerms* terms() const override { return &data_.terms; }
  Eigen::Vector3d friction() const override { return ff_; }
  const KinematicsData& kinematics() const { return data_.kin; }
  bool apply(double t, const Eigen::Vector3d& force) override {
    force_ = force;
    if (has_friction_) return accelerate(t, q_, force - ff_, k1v_);
    return accelerate(t, q_, force, k1v_);
  }
  bool advance(std::int64_t k, double h, StageForce* stages) override {
    return advance_with(k, h, stages);
  }

  /// advance() for a StageForce of a known (final) type: the loop's fast path, without
  /// virtual calls at the stages.
  template <class Stages>
  bool advance_with(std::int64_t k, double h, Stages* stages);

 private:
  // Dynamics at (q, qd) into data_, with the state checks; false (event set) to stop.
  bool evaluate(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd) {
    if (!q.allFinite() || !qd.allFinite()) return fail(PlantEventCode::non_finite, t, q);
    if (compute_dynamics(model_, q, qd, data_) != KinematicsStatus::ok) {
      return fail(PlantEventCode::left_workspace, t, q, data_.kin.failed_limb);
    }
    for (int i = 0; i < 3; ++i) {
      const double m = singularity_measure(data_.kin, i);
      if (m < singularity_margin()) return fail(PlantEventCode::singular, t, q, i, m);
    }
    return true;
  }
  // q_ddot from the terms just evaluated and the force; false (event set) if not finite.
  bool accelerate(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& force,
                  Eigen::Vector3d& qdd) {
    if (!forward_dynamics_from_terms(data_.terms, force, qdd) || !qdd.allFinite()) {
      return fail(PlantEventCode::non_finite, t, q);
    }
    return true;
  }
  // The friction force at velocity qd, s seconds into the step (LuGre: its bristles advanced
  // from the step's start with qd held).
  void friction_force(const Eigen::Vector3d& qd, double s, Eigen::Vector3d& ff) const {
    const FrictionParams& p = friction_;
    if (p.model == FrictionModel::stribeck) {
      stribeck_forces(p, qd, ff);
    } else {
      for (int i = 0; i < 3; ++i) {
        double zdot = 0.0;
        const double z = lugre_advance(p, i, z_[i], qd[i], s, zdot);
        ff[i] = lugre_force(p, i, z, zdot, qd[i]);
      }
    }
  }
  // One stage, s seconds into the step: evaluate, the stage's force (or the held one), friction,
  // q_ddot.
  template <class Stages>
  bool stage(Stages* stages, double t, double s, const Eigen::Vector3d& q,
             const Eigen::Vector3d& qd, Eigen::Vector3d& qdd) {
    if (!evaluate(t, q, qd)) return false;
    const Eigen::Vector3d* f = &force_;
    if (stages != nullptr) {
      if (!stages->stage_force(t, q, qd, &data_.terms, stage_force_)) {
        return fail(PlantEventCode::interrupted, t, q);
      }
      f = &stage_force_;
    }
    if (has_friction_) {
      Eigen::Vector3d ff;
      friction_force(qd, s, ff);
      return accelerate(t, q, *f - ff, qdd);
    }
    return accelerate(t, q, *f, qdd);
  }

  Model model_;
  FrictionParams friction_;
  bool has_friction_ = false;
  bool lugre_ = false;
  Eigen::Vector3d z_ = Eigen::Vector3d::Zero();   // LuGre's bristles at the step's start [m]
  Eigen::Vector3d ff_ = Eigen::Vector3d::Zero();  // friction at the observed state [N]
  DynamicsData data_;  // the last evaluation (stage 1 of a step after observe())
  Eigen::Vector3d q_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();        // applied (held over a step)
  Eigen::Vector3d stage_force_ = Eigen::Vector3d::Zero();  // from the loop at a stage
  Eigen::Vector3d k1v_ = Eigen::Vector3d::Zero();          // q_ddot at the step's start
};

template <class Stages>
bool AnalyticPlant::advance_with(std::int64_t k, double h, Stages* stages) {
  // Classical RK4 on y = (q, qd), y' = (qd, qdd); stage 1 is observe() + apply(). Stage times
  // (k + 1/2) h and (k + 1) h, computed as the loop computes them (it matches its references
  // by these values).
  const double t_mid = (static_cast<double>(k) + 0.5) * h;
  const double t_end = static_cast<double>(k + 1) * h;
  Eigen::Vector3d k2v, k3v, k4v;
  const Eigen::Vector3d k1q = qd_;
  Eigen::Vector3d q_stage = q_ + 0.5 * h * k1q;
  const Eigen::Vector3d k2q = qd_ + 0.5 * h * k1v_;
  if (!stage(stages, t_mid, 0.5 * h, q_stage, k2q, k2v)) return false;
  q_stage = q_ + 0.5 * h * k2q;
  const Eigen::Vector3d k3q = qd_ + 0.5 * h * k2v;
  if (!stage(stages, t_mid, 0.5 * h, q_stage, k3q, k3v)) return false;
  q_stage = q_ + h * k3q;
  const Eigen::Vector3d k4q = qd_ + h * k3v;
  if (!stage(stages, t_end, h, q_stage, k4q, k4v)) return false;
  const Eigen::Vector3d dq = (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  q_ += dq;
  qd_ += (h / 6.0) * (k1v_ + 2.0 * k2v + 2.0 * k3v + k4v);
  if (lugre_) {
    // The bristles over the whole step, with the step's mean velocity.
    for (int i = 0; i < 3; ++i) {
      double zdot = 0.0;
      z_[i] = lugre_advance(friction_, i, z_[i], dq[i] / h, h, zdot);
    }
  }
  return true;
}

}  // namespace cpmsim
