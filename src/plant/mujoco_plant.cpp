#include "cpmsim/plant/mujoco_plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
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
  mjModel* m = nullptr;
  {
    // MuJoCo's XML compiler keeps global state: one compilation at a time (studies build plants
    // on several threads; stepping separate models and data needs no lock).
    static std::mutex compile_mutex;
    const std::lock_guard<std::mutex> lock(compile_mutex);
    m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  }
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
  explicit Impl(const Model& m) : model(m) {}
  Model model;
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
  // The state observed last, as a Plant.
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd = Eigen::Vector3d::Zero();
  PassiveAngles angles;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  MujocoRunStats stats;
};

MujocoPlant::MujocoPlant(const Model& model, const Eigen::Vector3d& q0,
                         const MjcfOptions& options)
    : impl_(std::make_unique<Impl>(model)) {
  Impl& s = *impl_;
  s.options = options;
  s.xml = export_mjcf(s.model, q0, options);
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
  const KinematicsStatus st = tree_state(s.model, q, qd, qdd, s.kin, s.tree);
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
      tree_state(s.model, q, qd, Eigen::Vector3d::Zero(), s.kin, s.tree);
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

PassiveAngles MujocoPlant::sensed_angles() const {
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

bool MujocoPlant::reset(const Eigen::Vector3d& q0, const Eigen::Vector3d& qd0) {
  clear_event();
  Impl& s = *impl_;
  s.stats = MujocoRunStats{};
  s.force.setZero();
  reset();
  return set_state(q0, qd0) == KinematicsStatus::ok;
}

bool MujocoPlant::observe(double t) {
  Impl& s = *impl_;
  sense(s.q, s.qd);
  if (!s.q.allFinite() || !s.qd.allFinite()) return fail(PlantEventCode::non_finite, t, s.q);
  s.stats.max_loop_residual = std::max(s.stats.max_loop_residual, loop_residual());
  s.stats.max_slider_mismatch = std::max(s.stats.max_slider_mismatch, slider_mismatch());
  s.angles = sensed_angles();
  for (int i = 0; i < 3; ++i) {
    const double m = std::abs(std::sin(s.angles.theta1[i] - s.angles.theta2[i]));
    if (m < singularity_margin()) return fail(PlantEventCode::singular, t, s.q, i, m);
  }
  return true;
}

const Eigen::Vector3d& MujocoPlant::position() const { return impl_->q; }
const Eigen::Vector3d& MujocoPlant::velocity() const { return impl_->qd; }
PassiveAngles MujocoPlant::angles() const { return impl_->angles; }

bool MujocoPlant::apply(double /*t*/, const Eigen::Vector3d& force) {
  impl_->force = force;
  return true;
}

bool MujocoPlant::advance(std::int64_t k, double h, StageForce* /*stages*/) {
  Impl& s = *impl_;
  // MuJoCo holds its controls over a step: the applied force, whatever the loop's stages.
  if (!step(s.force)) {
    return fail(PlantEventCode::non_finite, static_cast<double>(k) * h + h, s.q);
  }
  s.stats.solver_iterations += solver_iterations();
  ++s.stats.steps;
  return true;
}

const MujocoRunStats& MujocoPlant::run_stats() const { return impl_->stats; }

}  // namespace cpmsim
