#pragma once
/// \file analytic_plant.hpp
/// The analytic plant: the paper's Lagrangian model (eq. 39) of its own robot, integrated by
/// classical RK4 on y = (q, q_dot). At each of the four stages it evaluates the dynamics, checks
/// the state (finite, inside the workspace, clear of singularities) and, when the loop runs the
/// controller continuously, asks the loop for the stage's force. Allocation- and exception-free.

#include <cstdint>

#include <Eigen/Core>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/plant/plant.hpp"

namespace cpmsim {

class alignas(64) AnalyticPlant final : public Plant {
 public:
  /// The plant keeps its own copy of the model.
  explicit AnalyticPlant(const Model& model) : model_(model) {}

  const Model* model() const override { return &model_; }
  bool evaluates_stages() const override { return true; }
  bool reset(const Eigen::Vector3d& q0, const Eigen::Vector3d& qd0) override {
    clear_event();
    q_ = q0;
    qd_ = qd0;
    return true;
  }
  bool observe(double t) override { return evaluate(t, q_, qd_); }
  const Eigen::Vector3d& position() const override { return q_; }
  const Eigen::Vector3d& velocity() const override { return qd_; }
  PassiveAngles angles() const override { return passive_angles(data_.kin); }
  const DynamicsTerms* terms() const override { return &data_.terms; }
  const KinematicsData& kinematics() const { return data_.kin; }
  bool apply(double t, const Eigen::Vector3d& force) override {
    force_ = force;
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
  // One stage: evaluate, the stage's force (or the held one), q_ddot.
  template <class Stages>
  bool stage(Stages* stages, double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
             Eigen::Vector3d& qdd) {
    if (!evaluate(t, q, qd)) return false;
    if (stages != nullptr) {
      if (!stages->stage_force(t, q, qd, &data_.terms, stage_force_)) {
        return fail(PlantEventCode::interrupted, t, q);
      }
      return accelerate(t, q, stage_force_, qdd);
    }
    return accelerate(t, q, force_, qdd);
  }

  Model model_;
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
  if (!stage(stages, t_mid, q_stage, k2q, k2v)) return false;
  q_stage = q_ + 0.5 * h * k2q;
  const Eigen::Vector3d k3q = qd_ + 0.5 * h * k2v;
  if (!stage(stages, t_mid, q_stage, k3q, k3v)) return false;
  q_stage = q_ + h * k3q;
  const Eigen::Vector3d k4q = qd_ + h * k3v;
  if (!stage(stages, t_end, q_stage, k4q, k4v)) return false;
  q_ += (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  qd_ += (h / 6.0) * (k1v_ + 2.0 * k2v + 2.0 * k3v + k4v);
  return true;
}

}  // namespace cpmsim
