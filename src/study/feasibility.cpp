#include "cpmsim/study/feasibility.hpp"

#include <memory>

#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"

namespace cpmsim {

const char* force_robot_name(ForceRobot robot) {
  return robot == ForceRobot::model ? "model" : "plant";
}

Eigen::Vector3d robot_friction(const Scenario& sc, ForceRobot robot, const Eigen::Vector3d& v) {
  Eigen::Vector3d f;
  for (int i = 0; i < 3; ++i) {
    if (robot == ForceRobot::model) {
      f[i] = sc.robot.viscous[i] * v[i] +
             sc.robot.coulomb[i] * std::tanh(v[i] / sc.controller.friction_smoothing);
    } else {
      const FrictionParams& p = sc.plant.friction;
      f[i] = p.model == FrictionModel::lugre ? lugre_steady_force(p, i, v[i])
                                             : stribeck_force(p, i, v[i]);
    }
  }
  return f;
}

bool has_friction(const Scenario& sc, ForceRobot robot) {
  if (robot == ForceRobot::plant) return sc.plant.friction.any();
  return (sc.robot.viscous.array() != 0.0).any() || (sc.robot.coulomb.array() != 0.0).any();
}

RobotParams force_robot_params(const Scenario& sc, ForceRobot robot) {
  return robot == ForceRobot::plant ? sc.plant.robot_for(sc.robot) : sc.robot;
}

ForceRobot force_robot_from_name(const std::string& name, const std::string& option) {
  if (name == "plant") return ForceRobot::plant;
  if (name == "model") return ForceRobot::model;
  throw InputError(fmt::format("{} {}: expected plant (the robot simulated, with its friction) or "
                               "model (the controller's, with its own)",
                               option, name),
                   option);
}

FeasibilityReport analyse_feasibility(const Scenario& sc, const FeasibilityOptions& options) {
  if (!(options.margin >= 0.0) || !(options.margin < 1.0)) {
    throw InputError(fmt::format("--margin = {}: must be in [0, 1) (a share of max_force)",
                                 options.margin),
                     "margin");
  }
  const bool on_plant = options.robot == ForceRobot::plant;
  // The robot of the forces: the real one ([plant]'s parameters, each [robot]'s unless set), or
  // the controller's model.
  const Model model(force_robot_params(sc, options.robot));
  const FrictionParams& friction = sc.plant.friction;
  const Eigen::Vector3d& fv = sc.robot.viscous;
  const Eigen::Vector3d& fc = sc.robot.coulomb;
  const double eps = sc.controller.friction_smoothing;
  const bool with_friction = has_friction(sc, options.robot);
  // Per slider (robot_friction's, one axis at a time in the hot loop of the bisection).
  const auto friction_force = [&](int i, double v) {
    if (!on_plant) return fv[i] * v + fc[i] * std::tanh(v / eps);
    return friction.model == FrictionModel::lugre ? lugre_steady_force(friction, i, v)
                                                  : stribeck_force(friction, i, v);
  };
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  const double fmax = sc.actuators.max_force;
  const double limit = fmax * (1.0 - options.margin);
  const double inf = std::numeric_limits<double>::infinity();
  FeasibilityReport rep;
  rep.max_force = fmax;
  rep.margin = options.margin;
  rep.robot = options.robot;
  rep.with_friction = with_friction;
  DynamicsData data;
#if defined(CPMSIM_WITH_MUJOCO)
  // On the MuJoCo plant its own inverse dynamics (open tree, projected on the sliders): F at the
  // motion and K = F at rest at the same point (a rigid-body model, so the rest scales with s^2
  // exactly as for ours).
  validate(sc.plant);
  std::unique_ptr<MujocoPlant> mujoco;
  if (on_plant && sc.plant.kind == PlantKind::mujoco) {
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
  // Per examined time: the part of the force that scales with s^2 (M q'' + G q' q'), gravity,
  // the velocity (friction at s times it), and the time.
  std::vector<Eigen::Vector3d> D, Kv, V;
  std::vector<double> T;
  Eigen::Vector3d K;
  double lo2 = 0.0;
  bool gravity_alone = false;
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
    const double cond = mass_condition(data.terms.M);
    if (cond > rep.max_mass_condition) {
      rep.max_mass_condition = cond;
      rep.max_mass_condition_time = t;
    }
    for (int i = 0; i < 3; ++i) {
      const double m = singularity_measure(data.kin, i);
      if (m < rep.min_singularity_measure) {
        rep.min_singularity_measure = m;
        rep.min_singularity_limb = i;
        rep.min_singularity_time = t;
        rep.min_singularity_point = p.q;
      }
      // The slowest feasible speed (frictionless): |s^2 d + K| <= limit.
      const double d = F[i] - K[i];
      if (d == 0.0) {
        if (std::abs(K[i]) > limit) gravity_alone = true;
        continue;
      }
      double a = (-limit - K[i]) / d, b = (limit - K[i]) / d;
      if (a > b) std::swap(a, b);
      lo2 = std::max(lo2, a);
    }
    D.push_back(F - K);
    Kv.push_back(K);
    V.push_back(p.qd);
    T.push_back(t);
  }
  // The largest |F_i| / bound at speed factor s, and where.
  struct Worst {
    double ratio = 0.0;
    int actuator = -1;
    std::size_t index = 0;
  };
  const auto worst_at = [&](double s, double bound) {
    Worst w;
    for (std::size_t k = 0; k < D.size(); ++k) {
      for (int i = 0; i < 3; ++i) {
        const double f = s * s * D[k][i] + Kv[k][i] + (with_friction ? friction_force(i, s * V[k][i]) : 0.0);
        const double r = std::abs(f) / bound;
        if (r > w.ratio) {
          w = {r, i, k};
        }
      }
    }
    return w;
  };
  // The nominal speed: the peaks (friction included), the verdicts.
  for (std::size_t k = 0; k < D.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double f = std::abs(D[k][i] + Kv[k][i] + (with_friction ? friction_force(i, V[k][i]) : 0.0));
      if (f > rep.peak_force[i]) {
        rep.peak_force[i] = f;
        rep.peak_time[i] = T[k];
      }
    }
  }
  const double peak = rep.peak_force.maxCoeff();
  rep.feasible = peak <= fmax;
  rep.feasible_with_margin = peak <= limit;
  rep.headroom = std::isfinite(fmax) ? 1.0 - peak / fmax : 1.0;
  // The fastest uniform time scaling within the limit with its headroom: bisection on the same
  // force function (at s = 1 it is the peaks'), so the factor is >= 1 exactly when the nominal
  // speed is feasible with the margin.
  const auto ok = [&](double s) { return worst_at(s, limit).ratio <= 1.0; };
  if (!std::isfinite(limit) || D.empty()) {
    rep.max_speed_factor = inf;
  } else {
    double lo = 0.0, hi = 0.0;
    if (rep.feasible_with_margin) {
      lo = 1.0;
      hi = 2.0;
      while (hi <= 1e6 && ok(hi)) {
        lo = hi;
        hi *= 2.0;
      }
    } else {
      hi = 1.0;
      lo = 0.5;
      while (lo >= 1e-6 && !ok(lo)) {
        hi = lo;
        lo *= 0.5;
      }
    }
    if (hi > 1e6) {
      rep.max_speed_factor = inf;
    } else if (lo < 1e-6) {
      rep.max_speed_factor = 0.0;
    } else {
      for (int it = 0; it < 200 && hi - lo > 1e-9 * lo; ++it) {
        const double mid = 0.5 * (lo + hi);
        (ok(mid) ? lo : hi) = mid;
      }
      rep.max_speed_factor = lo;
      // The binding actuator just past the factor.
      const Worst w = worst_at(hi, limit);
      rep.limiting_actuator = w.actuator;
      rep.limiting_time = T[w.index];
    }
  }
  rep.min_speed_factor = gravity_alone || rep.max_speed_factor == 0.0 ? 0.0 : std::sqrt(lo2);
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
