#include "cpmsim/study/feasibility.hpp"

#include <memory>

#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"

namespace cpmsim {

FeasibilityReport analyse_feasibility(const Scenario& sc) {
  // The real robot: [plant]'s parameters (each [robot]'s unless set).
  const Model model(sc.plant.robot_for(sc.robot));
  const FrictionParams& friction = sc.plant.friction;
  const bool with_friction = friction.any();
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  const double fmax = sc.actuators.max_force;
  const double inf = std::numeric_limits<double>::infinity();
  FeasibilityReport rep;
  rep.max_force = fmax;
  rep.feasible = true;
  // Feasible s^2 in [lo2, hi2].
  double lo2 = 0.0, hi2 = inf;
  DynamicsData data;
#if defined(CPMSIM_WITH_MUJOCO)
  // On the MuJoCo plant its own inverse dynamics (open tree, projected on the sliders): F at the
  // motion and K = F at rest at the same point (a rigid-body model, so the rest scales with s^2
  // exactly as for ours).
  validate(sc.plant);
  std::unique_ptr<MujocoPlant> mujoco;
  if (sc.plant.kind == PlantKind::mujoco) {
    MjcfOptions mo;
    mo.link2 = sc.plant.link2;
    mo.timestep = sc.simulation.dt;
    mo.max_force = std::numeric_limits<double>::infinity();
    mujoco = std::make_unique<MujocoPlant>(model, sc.simulation.start_position(sc.trajectory), mo);
  }
#else
  validate(sc.plant);
#endif
  [[maybe_unused]] const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  Eigen::Vector3d K;
  for (std::int64_t k = 0; k <= plan.total_steps; ++k) {
    const double t = static_cast<double>(k) * sc.simulation.dt;
    const TrajectoryPoint p = sc.trajectory.at(t);
    Eigen::Vector3d F;
    if (inverse_dynamics(model, p.q, p.qd, p.qdd, data, F) != KinematicsStatus::ok) continue;
    K = data.terms.K;
#if defined(CPMSIM_WITH_MUJOCO)
    if (mujoco && (mujoco->inverse_dynamics(p.q, p.qd, p.qdd, F) != KinematicsStatus::ok ||
                   mujoco->inverse_dynamics(p.q, zero, zero, K) != KinematicsStatus::ok)) {
      continue;
    }
#endif
    ++rep.times;
    // Our model's M at q (a valid model's is symmetric positive definite: eigenvalues > 0).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(data.terms.M,
                                                              Eigen::EigenvaluesOnly);
    const double cond = eig.eigenvalues()(2) / eig.eigenvalues()(0);
    if (cond > rep.max_mass_condition) {
      rep.max_mass_condition = cond;
      rep.max_mass_condition_time = t;
    }
    const Eigen::Vector3d Dv = F - K;  // the part that scales with s^2
    if (with_friction) {
      // The sliders' friction at the nominal speed (LuGre: its steady state at that velocity).
      for (int i = 0; i < 3; ++i) {
        F[i] += friction.model == FrictionModel::lugre ? lugre_steady_force(friction, i, p.qd[i])
                                                       : stribeck_force(friction, i, p.qd[i]);
      }
    }
    for (int i = 0; i < 3; ++i) {
      const double m = singularity_measure(data.kin, i);
      if (m < rep.min_singularity_measure) {
        rep.min_singularity_measure = m;
        rep.min_singularity_limb = i;
        rep.min_singularity_time = t;
        rep.min_singularity_point = p.q;
      }
      if (std::abs(F[i]) > rep.peak_force[i]) {
        rep.peak_force[i] = std::abs(F[i]);
        rep.peak_time[i] = t;
      }
      if (std::abs(F[i]) > fmax) rep.feasible = false;
      // |s^2 D + K| <= fmax.
      const double d = Dv[i];
      if (d == 0.0) {
        if (std::abs(K[i]) > fmax) hi2 = -1.0;  // no speed helps
        continue;
      }
      double a = (-fmax - K[i]) / d;
      double b = (fmax - K[i]) / d;
      if (a > b) std::swap(a, b);
      lo2 = std::max(lo2, a);
      if (b < hi2) {
        hi2 = b;
        rep.limiting_actuator = i;
        rep.limiting_time = t;
      }
    }
  }
  if (hi2 < lo2 || hi2 < 0.0) {
    rep.max_speed_factor = 0.0;
    rep.min_speed_factor = 0.0;
  } else {
    rep.max_speed_factor = std::isinf(hi2) ? inf : std::sqrt(hi2);
    rep.min_speed_factor = std::sqrt(lo2);
  }
  return rep;
}

int best_posture(const std::array<PostureResult, 8>& rows, double max_force) {
  int best = -1;
  for (int k = 0; k < 8; ++k) {
    const PostureResult& r = rows[static_cast<std::size_t>(k)];
    if (!r.outcome.ran || !r.outcome.status.ok()) continue;
    if (r.peak_inverse_dynamics_force > max_force) continue;
    if (best < 0) {
      best = k;
      continue;
    }
    // Lexicographic (RSME, cond(M)); k > best, so an equal pair keeps the lower index.
    const PostureResult& b = rows[static_cast<std::size_t>(best)];
    const double e = r.outcome.metrics.position_rsme, eb = b.outcome.metrics.position_rsme;
    if (e < eb || (e == eb && r.max_mass_condition < b.max_mass_condition)) best = k;
  }
  return best;
}

PostureStudy study_postures(const Scenario& sc, const std::optional<TuneOptions>& tune_options,
                            const BatchOptions& batch) {
  PostureStudy study;
  std::vector<BatchJob> jobs(8);
  // The command's bar, if any: the 8 searches (when tuning, lengths estimated from those done)
  // and the 8 runs.
  Progress* progress = batch.overall;
  constexpr std::size_t kSearchEstimate = 35;
  if (progress != nullptr) progress->set_total(tune_options ? 8 * kSearchEstimate + 8 : 8);
  for (int k = 0; k < 8; ++k) {
    PostureResult& row = study.rows[static_cast<std::size_t>(k)];
    Scenario s = sc;
    s.robot.posture = posture_from_index(k);
    row.posture = s.robot.posture;
    const FeasibilityReport f = analyse_feasibility(s);
    row.min_singularity_measure = f.min_singularity_measure;
    row.max_mass_condition = f.max_mass_condition;
    row.peak_inverse_dynamics_force = f.peak_force.maxCoeff();
    row.kp = sc.controller.kp;
    row.kd = sc.controller.kd;
    if (tune_options) {
      TuneOptions opt = *tune_options;
      opt.batch = batch;
      if (progress != nullptr) {
        progress->set_label(
            fmt::format("posture {}/8: tuning {}", k + 1, controller_name(sc.controller.type)));
      }
      const TuneResult t = tune(s, sc.controller.type, TuneObjective::paper, opt);
      if (progress != nullptr) {
        const std::size_t done = progress->done();
        progress->set_total(done + static_cast<std::size_t>(7 - k) * done /
                                       static_cast<std::size_t>(k + 1) + 8);
      }
      if (t.cancelled) {
        study.cancelled = true;
        return study;
      }
      row.tuned = true;
      row.tune_message = t.message;
      row.kp = Eigen::Vector3d::Constant(t.kp);
      row.kd = Eigen::Vector3d::Constant(t.kd);
    }
    BatchJob& j = jobs[static_cast<std::size_t>(k)];
    j = job_from_scenario(s);
    j.controller.kp = row.kp;
    j.controller.kd = row.kd;
  }
  BatchOptions runs = batch;
  runs.job_label = [](std::size_t i) { return fmt::format("posture {}/8: run", i + 1); };
  const std::vector<BatchOutcome> out = run_batch(jobs, runs);
  for (const BatchOutcome& o : out) study.cancelled = study.cancelled || !o.ran;
  for (int k = 0; k < 8; ++k) study.rows[static_cast<std::size_t>(k)].outcome = out[static_cast<std::size_t>(k)];
  study.criterion = fmt::format(
      "lowest position RSME among postures whose run completes and whose path needs at most "
      "max_force = {} N (inverse dynamics); equal RSMEs to the lower max cond(M) along the path, "
      "then to the lower index (posture_from_index order)",
      sc.actuators.max_force);
  study.best = best_posture(study.rows, sc.actuators.max_force);
  return study;
}

}  // namespace cpmsim
