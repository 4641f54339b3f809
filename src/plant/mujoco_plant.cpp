#include "cpmsim/plant/mujoco_plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"

namespace cpmsim {

namespace {

// MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the working folder; the plant
// reads the warning counters of mjData instead, so warnings are silenced.
void silent_warning(const char*) {}

void install_handlers() {
  static const bool done = [] {
    if (mju_user_warning == nullptr) mju_user_warning = silent_warning;
    return true;
  }();
  (void)done;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

ModelPtr compile(const std::string& xml) {
  install_handlers();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "cpm_3prrr.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(vfs.get());
    throw InputError("MuJoCo: cannot create the model file in its virtual file system");
  }
  const int f = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[f], xml.data(), xml.size());
  char error[1024] = {0};
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw InputError(fmt::format("MuJoCo refused the MJCF model: {}", error));
  return ModelPtr(m);
}

double wrap_angle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

bool warned(const mjData* d) {
  return d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQPOS].number > 0 ||
         d->warning[mjWARN_BADQVEL].number > 0 || d->warning[mjWARN_BADCTRL].number > 0;
}

// World position of a connect equality's point on body1 (side 0) or body2 (side 1).
Eigen::Vector3d connect_point(const mjModel* m, const mjData* d, int eq, int side) {
  const int body = side == 0 ? m->eq_obj1id[eq] : m->eq_obj2id[eq];
  const mjtNum* local = m->eq_data + mjNEQDATA * eq + 3 * side;
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * body);
  return R * Eigen::Map<const Eigen::Vector3d>(local) +
         Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body);
}

}  // namespace

std::string mujoco_version() { return mj_versionString(); }

struct MujocoPlant::Impl {
  const Model* model = nullptr;
  MjcfOptions options;
  std::string xml;
  ModelPtr closed;  // loops closed by the equalities
  ModelPtr open;    // the same with the constraint solver disabled
  DataPtr dc;
  DataPtr dopen;
  std::array<int, kTreeJoints> qadr{};  // qpos address of each tree joint
  std::array<int, kTreeJoints> vadr{};  // dof address
  std::array<int, 3> motor{};
  int site_p = -1;
  std::array<int, 4> connects{};
  KinematicsData kin;
  TreeState tree;
  Eigen::Vector3d q_last = Eigen::Vector3d::Zero();
  std::vector<mjtNum> jac1, jac2;  // 3 x nv point Jacobians
};

MujocoPlant::MujocoPlant(const Model& model, const Eigen::Vector3d& q0,
                         const MjcfOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.model = &model;
  s.options = options;
  s.xml = export_mjcf(model, q0, options);
  s.closed = compile(s.xml);
  s.open.reset(mj_copyModel(nullptr, s.closed.get()));
  s.open->opt.disableflags |= mjDSBL_CONSTRAINT;
  s.dc.reset(mj_makeData(s.closed.get()));
  s.dopen.reset(mj_makeData(s.open.get()));
  const mjModel* m = s.closed.get();
  if (m->nv != kTreeJoints || m->nq != kTreeJoints || m->nu != 3 || m->neq != 4) {
    throw InputError(fmt::format("MuJoCo model has nq = {}, nv = {}, nu = {}, neq = {}; expected "
                                 "10, 10, 3, 4",
                                 m->nq, m->nv, m->nu, m->neq));
  }
  for (int j = 0; j < kTreeJoints; ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, tree_joint_names()[static_cast<std::size_t>(j)]);
    if (id < 0) throw InputError("MuJoCo model lacks a joint of the CPM's tree");
    s.qadr[static_cast<std::size_t>(j)] = m->jnt_qposadr[id];
    s.vadr[static_cast<std::size_t>(j)] = m->jnt_dofadr[id];
  }
  for (int i = 0; i < 3; ++i) {
    s.motor[static_cast<std::size_t>(i)] =
        mj_name2id(m, mjOBJ_ACTUATOR, motor_names()[static_cast<std::size_t>(i)]);
  }
  s.site_p = mj_name2id(m, mjOBJ_SITE, "P");
  const std::array<const char*, 4> eq_names{"close2a", "close2b", "close3a", "close3b"};
  for (std::size_t k = 0; k < 4; ++k) s.connects[k] = mj_name2id(m, mjOBJ_EQUALITY, eq_names[k]);
  const bool named = s.site_p >= 0 &&
                     std::all_of(s.motor.begin(), s.motor.end(), [](int id) { return id >= 0; }) &&
                     std::all_of(s.connects.begin(), s.connects.end(), [](int id) { return id >= 0; });
  if (!named) throw InputError("MuJoCo model lacks a motor, the site P or a loop equality");
  s.jac1.resize(3 * static_cast<std::size_t>(m->nv));
  s.jac2.resize(3 * static_cast<std::size_t>(m->nv));
  reset();
}

MujocoPlant::~MujocoPlant() = default;

const std::string& MujocoPlant::xml() const { return impl_->xml; }
const MjcfOptions& MujocoPlant::options() const { return impl_->options; }

KinematicsStatus MujocoPlant::inverse_dynamics(const Eigen::Vector3d& q,
                                               const Eigen::Vector3d& qd,
                                               const Eigen::Vector3d& qdd,
                                               Eigen::Vector3d& force) {
  Impl& s = *impl_;
  const KinematicsStatus st = tree_state(*s.model, q, qd, qdd, s.kin, s.tree);
  if (st != KinematicsStatus::ok) return st;
  mjData* d = s.dopen.get();
  for (std::size_t j = 0; j < kTreeJoints; ++j) {
    d->qpos[s.qadr[j]] = s.tree.qpos[static_cast<Eigen::Index>(j)];
    d->qvel[s.vadr[j]] = s.tree.qvel[static_cast<Eigen::Index>(j)];
    d->qacc[s.vadr[j]] = s.tree.qacc[static_cast<Eigen::Index>(j)];
  }
  mj_inverse(s.open.get(), d);
  TreeVector tau;
  for (std::size_t j = 0; j < kTreeJoints; ++j) {
    tau[static_cast<Eigen::Index>(j)] = d->qfrc_inverse[s.vadr[j]];
  }
  force.noalias() = s.tree.A.transpose() * tau;
  s.q_last = q;
  return st;
}

double MujocoPlant::open_tree_position_closure() const {
  const Impl& s = *impl_;
  const mjModel* m = s.open.get();
  const mjData* d = s.dopen.get();
  double r = (Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * s.site_p) - s.q_last).norm();
  for (int eq : s.connects) {
    r = std::max(r, (connect_point(m, d, eq, 0) - connect_point(m, d, eq, 1)).norm());
  }
  return r;
}

double MujocoPlant::open_tree_velocity_closure() const {
  Impl& s = *impl_;
  const mjModel* m = s.open.get();
  const mjData* d = s.dopen.get();
  const int nv = m->nv;
  double r = 0.0;
  for (int eq : s.connects) {
    const Eigen::Vector3d p1 = connect_point(m, d, eq, 0);
    const Eigen::Vector3d p2 = connect_point(m, d, eq, 1);
    mj_jac(m, d, s.jac1.data(), nullptr, p1.data(), m->eq_obj1id[eq]);
    mj_jac(m, d, s.jac2.data(), nullptr, p2.data(), m->eq_obj2id[eq]);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int r3 = 0; r3 < 3; ++r3) {
      for (int c = 0; c < nv; ++c) {
        const std::size_t k = static_cast<std::size_t>(r3 * nv + c);
        v[r3] += (s.jac1[k] - s.jac2[k]) * d->qvel[c];
      }
    }
    r = std::max(r, v.norm());
  }
  return r;
}

void MujocoPlant::reset() {
  mj_resetData(impl_->closed.get(), impl_->dc.get());
}

KinematicsStatus MujocoPlant::set_state(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) {
  Impl& s = *impl_;
  const KinematicsStatus st =
      tree_state(*s.model, q, qd, Eigen::Vector3d::Zero(), s.kin, s.tree);
  if (st != KinematicsStatus::ok) return st;
  mjData* d = s.dc.get();
  for (std::size_t j = 0; j < kTreeJoints; ++j) {
    d->qpos[s.qadr[j]] = s.tree.qpos[static_cast<Eigen::Index>(j)];
    d->qvel[s.vadr[j]] = s.tree.qvel[static_cast<Eigen::Index>(j)];
  }
  return st;
}

void MujocoPlant::sense(Eigen::Vector3d& q, Eigen::Vector3d& qd) {
  Impl& s = *impl_;
  const mjModel* m = s.closed.get();
  mjData* d = s.dc.get();
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  q = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * s.site_p);
  mjtNum v[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, s.site_p, v, 0);
  qd = Eigen::Vector3d(v[3], v[4], v[5]);
}

double MujocoPlant::loop_residual() const {
  const Impl& s = *impl_;
  double r = 0.0;
  for (int eq : s.connects) {
    r = std::max(r, (connect_point(s.closed.get(), s.dc.get(), eq, 0) -
                     connect_point(s.closed.get(), s.dc.get(), eq, 1))
                        .norm());
  }
  return r;
}

double MujocoPlant::slider_mismatch() const {
  const Impl& s = *impl_;
  const mjData* d = s.dc.get();
  const double* P = d->site_xpos + 3 * s.site_p;
  return std::max(std::abs(d->qpos[s.qadr[4]] - P[1]), std::abs(d->qpos[s.qadr[7]] - P[2]));
}

PassiveAngles MujocoPlant::angles() const {
  const Impl& s = *impl_;
  const mjData* d = s.dc.get();
  PassiveAngles a;
  constexpr std::array<int, 3> first{0, 4, 7};
  for (std::size_t i = 0; i < 3; ++i) {
    const double th1 = d->qpos[s.qadr[static_cast<std::size_t>(first[i] + 1)]];
    const double rel = d->qpos[s.qadr[static_cast<std::size_t>(first[i] + 2)]];
    a.theta1[static_cast<Eigen::Index>(i)] = wrap_angle(th1);
    a.theta2[static_cast<Eigen::Index>(i)] = wrap_angle(th1 + rel);
  }
  return a;
}

bool MujocoPlant::step(const Eigen::Vector3d& force) {
  Impl& s = *impl_;
  mjData* d = s.dc.get();
  for (std::size_t i = 0; i < 3; ++i) d->ctrl[s.motor[i]] = force[static_cast<Eigen::Index>(i)];
  mj_step(s.closed.get(), d);
  if (warned(d)) return false;
  for (int j = 0; j < s.closed->nv; ++j) {
    if (!std::isfinite(d->qpos[j]) || !std::isfinite(d->qvel[j])) return false;
  }
  return true;
}

double MujocoPlant::time() const { return impl_->dc->time; }

int MujocoPlant::solver_iterations() const { return impl_->dc->solver_iter; }

InverseDynamicsComparison compare_inverse_dynamics(const Model& model,
                                                   const Trajectory& trajectory, double duration,
                                                   double dt, Link2Mass link2) {
  if (!(dt > 0.0) || !(duration >= 0.0) || !std::isfinite(duration) || !std::isfinite(dt)) {
    throw InputError(fmt::format("inverse-dynamics comparison: duration = {} s, dt = {} s: "
                                 "need duration >= 0 and dt > 0",
                                 duration, dt));
  }
  MjcfOptions mo;
  mo.link2 = link2;
  mo.max_force = std::numeric_limits<double>::infinity();
  MujocoPlant plant(model, trajectory.at(0.0).q, mo);
  InverseDynamicsComparison c;
  c.link2 = link2;
  const auto n = static_cast<std::size_t>(std::floor(duration / dt * (1.0 + 1e-12))) + 1;
  c.samples = n;
  std::vector<TrajectoryPoint> points(n);
  for (std::size_t k = 0; k < n; ++k) points[k] = trajectory.at(static_cast<double>(k) * dt);
  std::vector<Eigen::Vector3d> ours(n), theirs(n);
  DynamicsData data;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    if (inverse_dynamics(model, points[k].q, points[k].qd, points[k].qdd, data, ours[k]) !=
        KinematicsStatus::ok) {
      throw InputError(fmt::format("inverse-dynamics comparison: q_d(t = {} s) is outside the "
                                   "workspace",
                                   static_cast<double>(k) * dt));
    }
  }
  const auto t1 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    plant.inverse_dynamics(points[k].q, points[k].qd, points[k].qdd, theirs[k]);
  }
  const auto t2 = Clock::now();
  c.seconds_ours = std::chrono::duration<double>(t1 - t0).count();
  c.seconds_mujoco = std::chrono::duration<double>(t2 - t1).count();

  KinematicsData kin;
  TreeState lo, hi;
  const double h = 1e-4;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Eigen::Vector3d diff = theirs[k] - ours[k];
    Eigen::Index imax = 0;
    const double dmax = diff.cwiseAbs().maxCoeff(&imax);
    c.peak_force = std::max(c.peak_force, ours[k].cwiseAbs().maxCoeff());
    c.max_abs_per_actuator = c.max_abs_per_actuator.cwiseMax(diff.cwiseAbs());
    c.peak_per_actuator = c.peak_per_actuator.cwiseMax(ours[k].cwiseAbs());
    if (dmax > c.max_abs_difference) {
      c.max_abs_difference = dmax;
      c.time_of_max = t;
      c.actuator_of_max = static_cast<int>(imax);
    }
    c.max_pointwise_relative =
        std::max(c.max_pointwise_relative, dmax / std::max(ours[k].cwiseAbs().maxCoeff(), 1.0));
    Eigen::Vector3d F;
    plant.inverse_dynamics(points[k].q, points[k].qd, points[k].qdd, F);
    c.max_position_closure = std::max(c.max_position_closure, plant.open_tree_position_closure());
    c.max_velocity_closure = std::max(c.max_velocity_closure, plant.open_tree_velocity_closure());
    // qacc against central differences of qvel along the motion (error O(h^2)).
    const TrajectoryPoint a = trajectory.at(t - h);
    const TrajectoryPoint b = trajectory.at(t + h);
    TreeState mid;
    if (tree_state(model, a.q, a.qd, a.qdd, kin, lo) == KinematicsStatus::ok &&
        tree_state(model, b.q, b.qd, b.qdd, kin, hi) == KinematicsStatus::ok &&
        tree_state(model, points[k].q, points[k].qd, points[k].qdd, kin, mid) ==
            KinematicsStatus::ok) {
      const TreeVector fd = (hi.qvel - lo.qvel) / (2.0 * h);
      c.max_acceleration_consistency =
          std::max(c.max_acceleration_consistency, (fd - mid.qacc).cwiseAbs().maxCoeff());
    }
  }
  c.max_relative_difference = c.peak_force > 0.0 ? c.max_abs_difference / c.peak_force : 0.0;
  return c;
}

MujocoRun simulate_mujoco(const Model& model, const Trajectory& trajectory,
                          const ControllerParams& controller, const SimulationOptions& options,
                          const MjcfOptions& mjcf) {
  const SimulationPlan plan = plan_simulation(options, trajectory.duration());
  const TrajectoryPoint start = trajectory.at(0.0);
  const Eigen::Vector3d q0 = options.initial_position ? *options.initial_position : start.q;
  const Eigen::Vector3d v0 =
      options.initial_velocity ? *options.initial_velocity : Eigen::Vector3d::Zero();
  MjcfOptions mo = mjcf;
  mo.timestep = options.dt;
  mo.max_force = controller.max_force;
  MujocoPlant plant(model, q0, mo);
  Controller ctl(model, controller);
  MujocoRun run;
  SimulationResult& res = run.result;
  res.trace.reserve(plan.samples);
  if (plant.set_state(q0, v0) != KinematicsStatus::ok) {
    throw InputError("simulation.initial_position: outside the workspace");
  }
  const std::int64_t per_control = plan.steps_per_control > 0 ? plan.steps_per_control : 1;
  const double h = options.dt;
  ControlOutput applied;
  TrajectoryPoint ref;
  Eigen::Vector3d q, qd;
  double iterations = 0.0;
  const auto stop = [&](SimulationStatusCode code, double t, int limb, double measure) {
    res.status.code = code;
    res.status.time = t;
    res.status.limb = limb;
    res.status.position = q;
    res.status.singularity_measure = measure;
  };
  const auto t_start = std::chrono::steady_clock::now();
  for (std::int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * h;
    plant.sense(q, qd);
    if (!q.allFinite() || !qd.allFinite()) {
      stop(SimulationStatusCode::non_finite, t, -1, 0.0);
      break;
    }
    run.max_loop_residual = std::max(run.max_loop_residual, plant.loop_residual());
    run.max_slider_mismatch = std::max(run.max_slider_mismatch, plant.slider_mismatch());
    const PassiveAngles ang = plant.angles();
    int singular = -1;
    double measure = 1.0;
    for (int i = 0; i < 3; ++i) {
      const double m = std::abs(std::sin(ang.theta1[i] - ang.theta2[i]));
      if (m < options.singularity_margin && singular < 0) {
        singular = i;
        measure = m;
      }
    }
    if (singular >= 0) {
      stop(SimulationStatusCode::singular, t, singular, measure);
      break;
    }
    ref = trajectory.at(t);
    if (k % per_control == 0) {
      applied = ctl.compute(ref, q, qd);
      ++res.controller_evaluations;
      if (applied.any_saturated()) ++res.saturated_evaluations;
      res.peak_requested_force =
          std::max(res.peak_requested_force, applied.requested.cwiseAbs().maxCoeff());
      if (applied.status != ControlStatus::ok) {
        stop(applied.status == ControlStatus::model_unreachable
                 ? SimulationStatusCode::left_workspace
                 : SimulationStatusCode::non_finite,
             t, -1, 0.0);
        break;
      }
      if (options.stop_on_saturation && applied.any_saturated()) {
        stop(SimulationStatusCode::stopped_early, t, -1, 0.0);
        break;
      }
    }
    if (k % plan.steps_per_sample == 0) {
      Trace& tr = res.trace;
      tr.t.push_back(t);
      tr.q.push_back(q);
      tr.qd.push_back(qd);
      tr.q_des.push_back(ref.q);
      tr.qd_des.push_back(ref.qd);
      tr.e.push_back(ref.q - q);
      tr.edot.push_back(ref.qd - qd);
      tr.force.push_back(applied.force);
      tr.angles.push_back(ang);
      tr.saturated.push_back(applied.saturated);
      if (options.stop_if_error_after_settle_exceeds && t >= options.settle_time - 1e-12 &&
          tr.e.back().norm() >= *options.stop_if_error_after_settle_exceeds) {
        stop(SimulationStatusCode::stopped_early, t, -1, 0.0);
        break;
      }
    }
    if (k == plan.total_steps) break;
    if (!plant.step(applied.force)) {
      stop(SimulationStatusCode::non_finite, t + h, -1, 0.0);
      break;
    }
    iterations += plant.solver_iterations();
    ++res.steps;
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  run.mean_solver_iterations = res.steps > 0 ? iterations / static_cast<double>(res.steps) : 0.0;
  res.trace.complete = res.status.ok();
  res.metrics = compute_metrics(res.trace, options.settle_time);
  return run;
}

ForwardComparison compare_forward(const Model& model, const Trajectory& trajectory,
                                  const ControllerParams& controller,
                                  const SimulationOptions& options, const MjcfOptions& mjcf) {
  SimulationOptions matched = options;
  if (matched.control_rate == 0.0) matched.control_rate = 1.0 / options.dt;
  ForwardComparison c;
  const auto t0 = std::chrono::steady_clock::now();
  c.ours = simulate(model, trajectory, controller, matched);
  c.seconds_ours = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.mujoco = simulate_mujoco(model, trajectory, controller, matched, mjcf);
  const Trace& a = c.ours.trace;
  const Trace& b = c.mujoco.result.trace;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    c.max_position_difference = std::max(c.max_position_difference, (a.q[k] - b.q[k]).norm());
    c.max_velocity_difference = std::max(c.max_velocity_difference, (a.qd[k] - b.qd[k]).norm());
  }
  return c;
}

double predicted_loop_residual(const Model& model, const Trajectory& trajectory, double duration,
                               double dt, const MjcfOptions& mjcf) {
  KinematicsData kin;
  TreeState s;
  double worst = 0.0;
  const auto n = static_cast<std::size_t>(std::floor(duration / dt * (1.0 + 1e-12))) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const TrajectoryPoint p = trajectory.at(static_cast<double>(k) * dt);
    if (tree_state(model, p.q, p.qd, p.qdd, kin, s) != KinematicsStatus::ok) continue;
    std::array<double, 3> centripetal{};
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Index j = i == 0 ? 0 : (i == 1 ? 4 : 7);
      const double th1d = s.qvel[j + 1];
      const double th2d = th1d + s.qvel[j + 2];
      centripetal[i] = model.L1() * th1d * th1d + model.L2() * th2d * th2d;
    }
    worst = std::max(worst, centripetal[0] + std::max(centripetal[1], centripetal[2]));
  }
  // MuJoCo raises the time constant to 2 timesteps (mjDSBL_REFSAFE not set).
  const double tau = std::max(mjcf.solref[0], 2.0 * mjcf.timestep);
  // aref = -b r_dot - k d r with k = 1 / (dmax tau zeta)^2 and impedance d near dmax.
  const double dmax = mjcf.solimp[1];
  const double zeta = mjcf.solref[1];
  return worst * dmax * tau * tau * zeta * zeta;
}

}  // namespace cpmsim
