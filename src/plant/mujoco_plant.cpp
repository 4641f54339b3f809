#include "cpmsim/plant/mujoco_plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <utility>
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

// MuJoCo's errors. mju_error calls mju_user_error, which must not return (MuJoCo's code after
// the call goes on as if it had not); unset, MuJoCo prints the message, waits for Enter and
// exits, so one bad run would end a whole study. Inside a guarded call on this thread the
// handler keeps the message in thread-local storage and throws MujocoFailure, caught by the
// guard. The exception unwinds MuJoCo's frames: Debian's libmujoco 2.2.2 has unwind tables
// (.eh_frame) for its C code as for its C++ (test/validation/mujoco_test.cpp throws through
// mj_step's collision, solver and callback frames), and those frames hold nothing to release
// (MuJoCo's own XML compiler leaves them by a longjmp from a thread-local handler of its own);
// what they leave half done is in the mjData, which the plant resets. Unlike a longjmp, the
// exception also runs the destructors of our frames in between (the lock of the XML compiler).
struct MujocoFailure {};

thread_local int t_guards = 0;  // guarded calls in progress on this thread
thread_local MujocoErrorText t_error{};
void (*g_previous_error)(const char*) = nullptr;  // the handler installed before ours

void on_mujoco_error(const char* msg) {
  if (t_guards > 0) {
    std::snprintf(t_error.data(), t_error.size(), "MuJoCo error: %s", msg);
    throw MujocoFailure{};
  }
  // Outside a guarded call (a program's own MuJoCo calls): the handler it had, else MuJoCo's
  // own ending, without the wait for Enter.
  if (g_previous_error != nullptr) g_previous_error(msg);
  std::fprintf(stderr, "MuJoCo error: %s\n", msg);
  std::exit(EXIT_FAILURE);
}

void install_handlers() {
  static const bool done = [] {
    if (mju_user_warning == nullptr) mju_user_warning = silent_warning;
    if (mju_user_error != on_mujoco_error) {
      g_previous_error = mju_user_error;
      mju_user_error = on_mujoco_error;
    }
    return true;
  }();
  (void)done;
}

// mujoco_guarded for the plant's own calls: MuJoCo's message goes to `message`.
template <class F>
bool guarded(MujocoErrorText& message, F&& f) {
  return mujoco_guarded(std::forward<F>(f), message);
}

[[noreturn]] void throw_mujoco(const MujocoErrorText& message, const char* what) {
  throw InputError(fmt::format("{} ({})", message.data(), what));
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
  MujocoErrorText message{};
  const char* name = "cpm_3prrr.xml";
  int made = 0;
  if (!guarded(message, [&] {
        mj_defaultVFS(vfs.get());
        made = mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size()));
      })) {
    mj_deleteVFS(vfs.get());
    throw_mujoco(message, "creating the model file in MuJoCo's virtual file system");
  }
  if (made != 0) {
    mj_deleteVFS(vfs.get());
    throw InputError("MuJoCo: cannot create the model file in its virtual file system");
  }
  const int f = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[f], xml.data(), xml.size());
  char error[1024] = {0};
  mjModel* m = nullptr;
  const bool loaded = guarded(message, [&] {
    // MuJoCo's XML compiler keeps global state: one compilation at a time (studies build plants
    // on several threads; stepping separate models and data needs no lock).
    static std::mutex compile_mutex;
    const std::lock_guard<std::mutex> lock(compile_mutex);
    m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  });
  mj_deleteVFS(vfs.get());
  if (!loaded) throw_mujoco(message, "compiling the MJCF model");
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

bool mujoco_guarded_call(void (*f)(void*), void* context, MujocoErrorText& message) noexcept {
  install_handlers();
  ++t_guards;
  try {
    f(context);
    --t_guards;
    return true;
  } catch (const MujocoFailure&) {
    --t_guards;
    message = t_error;
  } catch (...) {
    // Not MuJoCo's error: another exception thrown out of f (or out of a callback MuJoCo
    // called). Still nothing may leave a guarded call.
    --t_guards;
    set_detail(message, "an exception escaped a MuJoCo call");
  }
  return false;
}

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
  MujocoErrorText error{};  // MuJoCo's message of the last call it ended, or empty
  // Slider friction: dof address of each slider, whether any slider has damping or
  // frictionloss, MuJoCo's warm start kept over friction()'s mj_forward, and whether that
  // mj_forward failed (the next advance() stops).
  std::array<int, 3> slider_dof{};
  bool has_damping = false;
  bool has_frictionloss = false;
  std::vector<mjtNum> warmstart;
  bool friction_failed = false;
};

MujocoPlant::MujocoPlant(const Model& model, const Eigen::Vector3d& q0,
                         const MjcfOptions& options)
    : impl_(std::make_unique<Impl>(model)) {
  Impl& s = *impl_;
  s.options = options;
  s.xml = export_mjcf(s.model, q0, options);
  s.closed = compile(s.xml);
  if (!guarded(s.error, [&] {
        s.open.reset(mj_copyModel(nullptr, s.closed.get()));
        s.open->opt.disableflags |= mjDSBL_CONSTRAINT;  // frictionloss too
        // The open tree's inverse dynamics is the rigid bodies' (eq. 39): no damping either.
        for (int j = 0; j < s.open->nv; ++j) s.open->dof_damping[j] = 0.0;
        s.dc.reset(mj_makeData(s.closed.get()));
        s.dopen.reset(mj_makeData(s.open.get()));
      })) {
    throw_mujoco(s.error, "making the model's data");
  }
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
  constexpr std::array<std::size_t, 3> first{0, 4, 7};
  for (std::size_t i = 0; i < 3; ++i) {
    const int dof = s.vadr[first[i]];
    s.slider_dof[i] = dof;
    s.has_damping = s.has_damping || m->dof_damping[dof] > 0.0;
    s.has_frictionloss = s.has_frictionloss || m->dof_frictionloss[dof] > 0.0;
  }
  s.warmstart.resize(static_cast<std::size_t>(m->nv));
  s.jac1.resize(3 * static_cast<std::size_t>(m->nv));
  s.jac2.resize(3 * static_cast<std::size_t>(m->nv));
  if (!reset()) throw_mujoco(s.error, "resetting the model's data");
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
  if (!guarded(s.error, [&] { mj_inverse(s.open.get(), d); })) {
    mj_resetData(s.open.get(), d);
    throw_mujoco(s.error, fmt::format("mj_inverse at q = ({:.6g}, {:.6g}, {:.6g}) m", q.x(),
                                      q.y(), q.z())
                              .c_str());
  }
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
    if (!guarded(s.error, [&] {
          mj_jac(m, d, s.jac1.data(), nullptr, p1.data(), m->eq_obj1id[eq]);
          mj_jac(m, d, s.jac2.data(), nullptr, p2.data(), m->eq_obj2id[eq]);
        })) {
      throw_mujoco(s.error, "mj_jac of a loop-closing point");
    }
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

bool MujocoPlant::reset() {
  Impl& s = *impl_;
  return guarded(s.error, [&] { mj_resetData(s.closed.get(), s.dc.get()); });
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

bool MujocoPlant::sense(Eigen::Vector3d& q, Eigen::Vector3d& qd) {
  Impl& s = *impl_;
  const mjModel* m = s.closed.get();
  mjData* d = s.dc.get();
  mjtNum v[6];
  if (!guarded(s.error, [&] {
        mj_kinematics(m, d);
        mj_comPos(m, d);
        mj_comVel(m, d);
        mj_objectVelocity(m, d, mjOBJ_SITE, s.site_p, v, 0);
      })) {
    mj_resetData(m, d);  // MuJoCo stopped mid-way: its stack is half used
    q.setConstant(std::numeric_limits<double>::quiet_NaN());
    qd.setConstant(std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  q = Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * s.site_p);
  qd = Eigen::Vector3d(v[3], v[4], v[5]);
  return true;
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
  s.error[0] = '\0';  // a failure below is MuJoCo's error only if it says so
  if (!guarded(s.error, [&] { mj_step(s.closed.get(), d); })) {
    // MuJoCo stopped mid-step: its stack and stages are half done.
    mj_resetData(s.closed.get(), d);
    return false;
  }
  if (warned(d)) return false;
  for (int j = 0; j < s.closed->nv; ++j) {
    if (!std::isfinite(d->qpos[j]) || !std::isfinite(d->qvel[j])) return false;
  }
  return true;
}

double MujocoPlant::time() const { return impl_->dc->time; }

const char* MujocoPlant::last_error() const { return impl_->error.data(); }

int MujocoPlant::solver_iterations() const { return impl_->dc->solver_iter; }

bool MujocoPlant::reset(const Eigen::Vector3d& q0, const Eigen::Vector3d& qd0) {
  clear_event();
  Impl& s = *impl_;
  s.stats = MujocoRunStats{};
  s.force.setZero();
  s.error[0] = '\0';
  s.friction_failed = false;
  if (!reset()) return fail(PlantEventCode::non_finite, 0.0, q0, -1, 0.0, s.error.data());
  return set_state(q0, qd0) == KinematicsStatus::ok;
}

bool MujocoPlant::observe(double t) {
  Impl& s = *impl_;
  const Eigen::Vector3d before = s.q;
  if (!sense(s.q, s.qd)) {
    s.q = before;  // where it was last seen
    return fail(PlantEventCode::non_finite, t, s.q, -1, 0.0, s.error.data());
  }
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

Eigen::Vector3d MujocoPlant::friction() const {
  Impl& s = *impl_;
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  if (!s.has_damping && !s.has_frictionloss) return f;
  const mjModel* m = s.closed.get();
  mjData* d = s.dc.get();
  for (std::size_t i = 0; i < 3; ++i) {
    const int dof = s.slider_dof[i];
    f[static_cast<Eigen::Index>(i)] = m->dof_damping[dof] * d->qvel[dof];
  }
  if (!s.has_frictionloss) return f;
  // The constraint force of the step from here: mj_forward with the applied force, MuJoCo's
  // warm start (which mj_fwdConstraint overwrites) put back for the step's own mj_forward.
  const int nv = m->nv;
  std::copy(d->qacc_warmstart, d->qacc_warmstart + nv, s.warmstart.begin());
  for (std::size_t i = 0; i < 3; ++i) d->ctrl[s.motor[i]] = s.force[static_cast<Eigen::Index>(i)];
  if (!guarded(s.error, [&] { mj_forward(m, d); })) {
    s.friction_failed = true;
    return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  std::copy(s.warmstart.begin(), s.warmstart.end(), d->qacc_warmstart);
  for (int r = 0; r < d->nefc; ++r) {
    if (d->efc_type[r] != mjCNSTR_FRICTION_DOF) continue;
    for (std::size_t i = 0; i < 3; ++i) {
      // The row's Jacobian is +1 on the dof: the force on the slider is efc_force.
      if (d->efc_id[r] == s.slider_dof[i]) f[static_cast<Eigen::Index>(i)] -= d->efc_force[r];
    }
  }
  return f;
}

bool MujocoPlant::apply(double /*t*/, const Eigen::Vector3d& force) {
  impl_->force = force;
  return true;
}

bool MujocoPlant::advance(std::int64_t k, double h, StageForce* /*stages*/) {
  Impl& s = *impl_;
  // MuJoCo holds its controls over a step: the applied force, whatever the loop's stages.
  if (s.friction_failed) {
    // friction()'s mj_forward met an error: MuJoCo's data are half done.
    s.friction_failed = false;
    mj_resetData(s.closed.get(), s.dc.get());
    return fail(PlantEventCode::non_finite, static_cast<double>(k) * h, s.q, -1, 0.0,
                s.error.data());
  }
  if (!step(s.force)) {
    // A warning (bad qacc, qpos, qvel) or an error, with MuJoCo's message.
    return fail(PlantEventCode::non_finite, static_cast<double>(k) * h + h, s.q, -1, 0.0,
                s.error.data());
  }
  s.stats.solver_iterations += solver_iterations();
  ++s.stats.steps;
  return true;
}

const MujocoRunStats& MujocoPlant::run_stats() const { return impl_->stats; }

}  // namespace cpmsim
