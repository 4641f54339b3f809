// Model, kinematics and dynamics for Python: Model(**robot keys) and the kernels on one state
// (shape (3,)) or many (shape (N, 3)), looping in C++ with the GIL released.
#include <cmath>
#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <pybind11/stl.h>

#include "common.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim::python {

namespace {

using Vec3Map = Eigen::Map<const Eigen::Vector3d>;

// Model(**kw): the keys of a scenario's [robot] table, read by the scenario reader itself, as
// overrides of the default scenario (the paper's), so that every key a file accepts is accepted
// here, with the file's checks, messages and InputError keys. Only the [robot] table is taken;
// the trajectory's reachability is not checked (a model is no experiment).
Model model_from_kwargs(const py::dict& kw) {
  std::vector<Override> overrides;
  for (const auto& item : kw) {
    const std::string name = item.first.cast<std::string>();
    const std::string key = "robot." + name;
    const std::string literal = toml_literal(item.second, key);
    overrides.push_back(make_override(key, literal, fmt::format("Model({}={})", name, literal)));
  }
  ScenarioChecks checks;
  checks.uncertainty = false;
  checks.reachability = false;
  return Model(parse_scenario("", "Model()", overrides, checks).robot);
}

// The [robot] keys that make `p` again through model_from_kwargs: the pickled state of a Model
// (floats round-trip exactly through their shortest TOML text).
py::dict robot_keys(const RobotParams& p) {
  const auto vec = [](const Eigen::Vector3d& v) { return py::make_tuple(v.x(), v.y(), v.z()); };
  py::dict d;
  d["L"] = p.L;
  d["L1"] = p.L1;
  d["L2"] = p.L2;
  d["D"] = p.D;
  if (p.base) {
    d["A"] = p.base->A;
    d["B"] = p.base->B;
    d["C"] = p.base->C;
    d["E"] = p.base->E;
  } else {
    d["m1"] = p.m1;
    d["m2"] = p.m2;
    d["m3"] = p.m3;
    d["m4"] = p.m4;
  }
  d["gravity"] = vec(p.gravity);
  d["posture"] = py::make_tuple(p.posture[0], p.posture[1], p.posture[2]);
  d["viscous"] = vec(p.viscous);
  d["coulomb"] = vec(p.coulomb);
  return d;
}

py::array_t<double> vector_copy(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_at(i) = v[i];
  return a;
}

// Input arrays of one kernel call: q and the others, each of shape (3,) or (N, 3), checked
// finite. A (3,) among (N, 3) ones is broadcast (the same state for every row), as numpy would.
struct States {
  std::size_t n = 0;
  bool single = false;
  std::vector<const double*> data;
  std::vector<std::size_t> stride;  ///< 3, or 0 for a broadcast (3,)
  const double* at(std::size_t i, std::size_t k) const { return data[i] + stride[i] * k; }
};

States states(std::initializer_list<std::pair<const DoubleArray*, const char*>> arrays) {
  States s;
  s.single = true;
  s.n = 1;
  std::string batch;  // the first (N, 3) argument, for messages
  for (const auto& [a, name] : arrays) {
    bool single = false;
    const std::size_t count = state_count(*a, name, single);
    if (single) continue;
    if (!s.single && count != s.n) {
      throw InputError(fmt::format("{}: {} states, expected (3,) or the {} states of {}", name,
                                   count, s.n, batch),
                       name);
    }
    s.single = false;
    s.n = count;
    if (batch.empty()) batch = name;
  }
  for (const auto& [a, name] : arrays) {
    bool single = false;
    const std::size_t count = state_count(*a, name, single);
    const double* p = a->data();
    for (std::size_t k = 0; k < 3 * count; ++k) {
      if (!std::isfinite(p[k])) {
        throw InputError(
            single ? fmt::format("{}[{}] = {}: must be finite", name, k, p[k])
                   : fmt::format("{}[{}, {}] = {}: must be finite", name, k / 3, k % 3, p[k]),
            name);
      }
    }
    s.data.push_back(p);
    s.stride.push_back(single ? 0 : 3);
  }
  return s;
}

// What a kernel does at a row outside the workspace: raise InputError (the default), or write
// NaN in that row's outputs and go on (on_error="nan", for scans over a grid).
bool nan_on_error(const std::string& on_error) {
  if (on_error == "raise") return false;
  if (on_error == "nan") return true;
  throw InputError(fmt::format("on_error = {}: expected \"raise\" or \"nan\"", on_error), "on_error");
}

void fill_nan(double* row, std::size_t count) {
  std::fill(row, row + count, std::numeric_limits<double>::quiet_NaN());
}

[[noreturn]] void unreachable(const Model& model, const States& s, std::size_t k, int limb) {
  const Eigen::Vector3d q = Vec3Map(s.at(0, k));
  throw InputError(fmt::format("{}: {}", s.single ? std::string("q") : fmt::format("q[{}]", k),
                               workspace_exit_message(model, q, limb)),
                   "q");
}

// Column i of a 3x3 matrix as row i of 9 doubles (limb i's joint, as in the CLI's JSON).
void write_transposed(const Eigen::Matrix3d& m, double* out) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[3 * i + j] = m(j, i);
}

void write_matrix(const Eigen::Matrix3d& m, double* out) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[3 * i + j] = m(i, j);
}

py::dict inverse_kinematics_py(const Model& model, const DoubleArray& q, const std::string& on_error) {
  const bool nan = nan_on_error(on_error);
  const States s = states({{&q, "q"}});
  DoubleArray theta1 = new_state_array(s.n, s.single), theta2 = new_state_array(s.n, s.single);
  DoubleArray measure = new_state_array(s.n, s.single);
  DoubleArray Gamma = new_state_array(s.n, s.single, true), A = new_state_array(s.n, s.single, true);
  DoubleArray M = new_state_array(s.n, s.single, true), B = new_state_array(s.n, s.single, true);
  double* t1 = theta1.mutable_data();
  double* t2 = theta2.mutable_data();
  double* sm = measure.mutable_data();
  double* G = Gamma.mutable_data();
  double* pa = A.mutable_data();
  double* pm = M.mutable_data();
  double* pb = B.mutable_data();
  {
    py::gil_scoped_release release;
    KinematicsData kin;
    for (std::size_t k = 0; k < s.n; ++k) {
      const Eigen::Vector3d qk = Vec3Map(s.at(0, k));
      if (inverse_kinematics(model, qk, kin) != KinematicsStatus::ok) {
        if (!nan) unreachable(model, s, k, kin.failed_limb);
        for (double* row : {t1 + 3 * k, t2 + 3 * k, sm + 3 * k}) fill_nan(row, 3);
        for (double* row : {G + 9 * k, pa + 9 * k, pm + 9 * k, pb + 9 * k}) fill_nan(row, 9);
        continue;
      }
      const PassiveAngles a = passive_angles(kin);
      const JointPositions j = joint_positions(model, qk, kin);
      for (int i = 0; i < 3; ++i) {
        t1[3 * k + i] = a.theta1[i];
        t2[3 * k + i] = a.theta2[i];
        sm[3 * k + i] = singularity_measure(kin, i);
      }
      write_matrix(kin.Gamma, G + 9 * k);
      write_transposed(j.A, pa + 9 * k);
      write_transposed(j.M, pm + 9 * k);
      write_transposed(j.B, pb + 9 * k);
    }
  }
  py::dict d;
  d["theta1"] = theta1;
  d["theta2"] = theta2;
  d["singularity_measure"] = measure;
  d["Gamma"] = Gamma;
  d["A"] = A;
  d["M"] = M;
  d["elbows"] = M;  // M_i, the elbow joints (not the mass matrix): the name to use
  d["B"] = B;
  return d;
}

DoubleArray inverse_dynamics_py(const Model& model, const DoubleArray& q, const DoubleArray& qd,
                                const DoubleArray& qdd, const std::string& on_error) {
  const bool nan = nan_on_error(on_error);
  const States s = states({{&q, "q"}, {&qd, "qd"}, {&qdd, "qdd"}});
  DoubleArray out = new_state_array(s.n, s.single);
  double* f = out.mutable_data();
  {
    py::gil_scoped_release release;
    DynamicsData data;
    Eigen::Vector3d force;
    for (std::size_t k = 0; k < s.n; ++k) {
      if (inverse_dynamics(model, Vec3Map(s.at(0, k)), Vec3Map(s.at(1, k)),
                           Vec3Map(s.at(2, k)), data, force) != KinematicsStatus::ok) {
        if (!nan) unreachable(model, s, k, data.kin.failed_limb);
        fill_nan(f + 3 * k, 3);
        continue;
      }
      Eigen::Map<Eigen::Vector3d>(f + 3 * k) = force;
    }
  }
  return out;
}

DoubleArray forward_dynamics_py(const Model& model, const DoubleArray& q, const DoubleArray& qd,
                                const DoubleArray& F, const std::string& on_error) {
  const bool nan = nan_on_error(on_error);
  const States s = states({{&q, "q"}, {&qd, "qd"}, {&F, "F"}});
  DoubleArray out = new_state_array(s.n, s.single);
  double* a = out.mutable_data();
  {
    py::gil_scoped_release release;
    DynamicsData data;
    Eigen::Vector3d qdd;
    for (std::size_t k = 0; k < s.n; ++k) {
      if (forward_dynamics(model, Vec3Map(s.at(0, k)), Vec3Map(s.at(1, k)),
                           Vec3Map(s.at(2, k)), data, qdd) != KinematicsStatus::ok) {
        if (!nan) unreachable(model, s, k, data.kin.failed_limb);
        fill_nan(a + 3 * k, 3);
        continue;
      }
      Eigen::Map<Eigen::Vector3d>(a + 3 * k) = qdd;
    }
  }
  return out;
}

// Y(q, q', q'') of the identification (regressor.hpp): Y theta = M q'' + G q' + K + f_v q' +
// F_C sign(q'), theta = (A, B, C, E, f_v x3, F_C x3); (3, 10) or (N, 3, 10).
// With qr_d: Slotine-Li's Y(q, q', q_r', q_r'') (qdd is q_r''), Y theta = M q_r'' + G q_r' + K +
// the friction at q', the adaptive and sliding-mode laws' regressor.
DoubleArray regressor_py(const Model& model, const DoubleArray& q, const DoubleArray& qd,
                         const DoubleArray& qdd, const std::string& on_error,
                         const std::optional<DoubleArray>& qr_d) {
  const bool nan = nan_on_error(on_error);
  const States s = qr_d ? states({{&q, "q"}, {&qd, "qd"}, {&qdd, "qdd"}, {&*qr_d, "qr_d"}})
                        : states({{&q, "q"}, {&qd, "qd"}, {&qdd, "qdd"}});
  const auto P = static_cast<py::ssize_t>(kNumBaseParameters);
  DoubleArray out = s.single ? DoubleArray({py::ssize_t{3}, P})
                             : DoubleArray({static_cast<py::ssize_t>(s.n), py::ssize_t{3}, P});
  double* y = out.mutable_data();
  {
    py::gil_scoped_release release;
    KinematicsData kin;
    Regressor Y;
    for (std::size_t k = 0; k < s.n; ++k) {
      const KinematicsStatus status =
          qr_d ? inverse_kinematics(model, Vec3Map(s.at(0, k)), kin)
               : compute_regressor(model, Vec3Map(s.at(0, k)), Vec3Map(s.at(1, k)),
                                   Vec3Map(s.at(2, k)), kin, Y);
      if (status != KinematicsStatus::ok) {
        if (!nan) unreachable(model, s, k, kin.failed_limb);
        fill_nan(y + 3 * k * kNumBaseParameters, 3 * kNumBaseParameters);
        continue;
      }
      if (qr_d) {
        slotine_li_regressor(model, kin, Vec3Map(s.at(1, k)), Vec3Map(s.at(3, k)),
                             Vec3Map(s.at(2, k)), Y);
      }
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < kNumBaseParameters; ++j) y[(3 * k + i) * kNumBaseParameters + j] = Y(i, j);
      }
    }
  }
  return out;
}

py::tuple dynamics_terms_py(const Model& model, const DoubleArray& q, const DoubleArray& qd,
                            const std::string& on_error) {
  const bool nan = nan_on_error(on_error);
  const States s = states({{&q, "q"}, {&qd, "qd"}});
  DoubleArray M = new_state_array(s.n, s.single, true);
  DoubleArray Gqd = new_state_array(s.n, s.single), K = new_state_array(s.n, s.single);
  double* pm = M.mutable_data();
  double* pg = Gqd.mutable_data();
  double* pk = K.mutable_data();
  {
    py::gil_scoped_release release;
    DynamicsData data;
    for (std::size_t k = 0; k < s.n; ++k) {
      if (compute_dynamics(model, Vec3Map(s.at(0, k)), Vec3Map(s.at(1, k)), data) !=
          KinematicsStatus::ok) {
        if (!nan) unreachable(model, s, k, data.kin.failed_limb);
        fill_nan(pm + 9 * k, 9);
        fill_nan(pg + 3 * k, 3);
        fill_nan(pk + 3 * k, 3);
        continue;
      }
      write_matrix(data.terms.M, pm + 9 * k);
      Eigen::Map<Eigen::Vector3d>(pg + 3 * k) = data.terms.Gqd;
      Eigen::Map<Eigen::Vector3d>(pk + 3 * k) = data.terms.K;
    }
  }
  return py::make_tuple(M, Gqd, K);
}

// Whether each q is in the workspace: every limb reaches (inverse kinematics succeeds).
py::object reachable_py(const Model& model, const DoubleArray& q) {
  const States s = states({{&q, "q"}});
  py::array_t<bool> out(static_cast<py::ssize_t>(s.n));
  bool* r = out.mutable_data();
  {
    py::gil_scoped_release release;
    KinematicsData kin;
    for (std::size_t k = 0; k < s.n; ++k) {
      r[k] = inverse_kinematics(model, Vec3Map(s.at(0, k)), kin) == KinematicsStatus::ok;
    }
  }
  if (s.single) return py::bool_(r[0]);
  return std::move(out);
}

// joint_forces(model, q, qd, qdd, F=None): F the sliders' net force (actuator less friction);
// None: the Lagrangian model's, inverse_dynamics at (q, qd, qdd).
py::dict joint_forces_py(const Model& model, const DoubleArray& q, const DoubleArray& qd,
                         const DoubleArray& qdd, const std::optional<DoubleArray>& F) {
  if (model.from_base_parameters()) {
    throw InputError(
        "joint_forces: the model is given by its base parameters A, B, C, E, which do not say its "
        "masses m1-m4; the forces at the passive joints need them",
        "model");
  }
  const States s = F ? states({{&q, "q"}, {&qd, "qd"}, {&qdd, "qdd"}, {&*F, "F"}})
                     : states({{&q, "q"}, {&qd, "qd"}, {&qdd, "qdd"}});
  DoubleArray A = new_state_array(s.n, s.single, true), M = new_state_array(s.n, s.single, true);
  DoubleArray B = new_state_array(s.n, s.single, true);
  double* pa = A.mutable_data();
  double* pm = M.mutable_data();
  double* pb = B.mutable_data();
  {
    py::gil_scoped_release release;
    DynamicsData data;
    JointForces jf;
    Eigen::Vector3d force;
    for (std::size_t k = 0; k < s.n; ++k) {
      const Eigen::Vector3d qk = Vec3Map(s.at(0, k));
      const Eigen::Vector3d qdk = Vec3Map(s.at(1, k));
      const Eigen::Vector3d qddk = Vec3Map(s.at(2, k));
      if (inverse_dynamics(model, qk, qdk, qddk, data, force) != KinematicsStatus::ok) {
        unreachable(model, s, k, data.kin.failed_limb);
      }
      if (F) force = Vec3Map(s.at(3, k));
      joint_forces_from_kinematics(model, data.kin, qdk, qddk, force, jf);
      write_transposed(jf.A, pa + 9 * k);
      write_transposed(jf.M, pm + 9 * k);
      write_transposed(jf.B, pb + 9 * k);
    }
  }
  py::dict d;
  d["A"] = A;
  d["M"] = M;
  d["B"] = B;
  return d;
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<Model>(m, "Model",
                    "The validated, immutable model of a CPM (Tables 1-2 by default). Keyword "
                    "arguments are the keys of a scenario's [robot] table, read by the scenario "
                    "reader: lengths L, L1, L2, D [m], masses m1-m4 [kg] or the base parameters "
                    "A [kg], B [kg m^2], C [N m], E [N] (not both), g (along +z) or gravity (a "
                    "vector) [m/s^2], posture (3 signs), the sliders' viscous [N s/m] and "
                    "coulomb [N] friction (a number or 3). Bad values raise InputError naming "
                    "the key, with the scenario file's message.")
      .def(py::init([](const py::kwargs& kw) { return model_from_kwargs(kw); }))
      .def_property_readonly("L", &Model::L, "half side of the moving platform [m]")
      .def_property_readonly("L1", &Model::L1, "link 1 of each limb [m]")
      .def_property_readonly("L2", &Model::L2, "link 2 of each limb [m]")
      .def_property_readonly("D", &Model::D, "offset of limb 3's guide along y [m]")
      .def_property_readonly("m1", [](const Model& md) { return md.params().m1; }, "[kg]")
      .def_property_readonly("m2", [](const Model& md) { return md.params().m2; }, "[kg]")
      .def_property_readonly("m3", [](const Model& md) { return md.params().m3; }, "[kg]")
      .def_property_readonly("m4", [](const Model& md) { return md.params().m4; }, "[kg]")
      .def_property_readonly("gravity", [](const Model& md) { return vector_copy(md.gravity()); },
                             "gravity in the base frame [m/s^2] (a copy)")
      .def_property_readonly("posture",
                             [](const Model& md) {
                               return py::make_tuple(md.posture()[0], md.posture()[1], md.posture()[2]);
                             },
                             "the elbow signs of limbs 1-3, each +1 or -1 (one of the 8 postures)")
      .def_property_readonly("A", &Model::A,
                             "(m1 + 2 m2 + m3 + m4) / 2 [kg] (eq. 20), or the A given")
      .def_property_readonly("B", &Model::B, "(m1/6 + m2/4) L1^2 [kg m^2] (eq. 20), or the B given")
      .def_property_readonly("C", &Model::C,
                             "(m1 + m2) |g| L1 / 2 [N m] (eq. 20 with |g|), or the C given")
      .def_property_readonly("E", &Model::E, "(m1 + 2 m2 + m3 + m4) |g| [N], or the E given")
      .def_property_readonly("from_base_parameters", &Model::from_base_parameters,
                             "whether the dynamics come from A, B, C, E rather than the masses")
      .def_property_readonly("viscous", [](const Model& md) { return vector_copy(md.viscous()); },
                             "the model's viscous friction of each slider [N s/m] (a copy)")
      .def_property_readonly("coulomb", [](const Model& md) { return vector_copy(md.coulomb()); },
                             "the model's Coulomb friction of each slider [N] (a copy)")
      .def_property_readonly("paper_C", &Model::paper_C, "C = (m1 + m2) g L1 / 2 (eq. 20)")
      .def_property_readonly("paper_E", &Model::paper_E, "E = (m1 + 2 m2 + m3 + m4) g (eq. 20)")
      .def_property_readonly("translational_mass", &Model::translational_mass, "2A [kg]")
      .def("__eq__", [](const Model& a, const Model& b) { return a.params() == b.params(); })
      .def("__copy__", [](const Model& md) { return md; })
      .def("__deepcopy__", [](const Model& md, const py::dict&) { return md; }, py::arg("memo"))
      .def(py::pickle([](const Model& md) { return robot_keys(md.params()); },
                      [](const py::dict& keys) { return model_from_kwargs(keys); }))
      .def("__repr__", [](const Model& md) {
        const RobotParams& p = md.params();
        const std::string dynamics =
            p.base ? fmt::format("A={}, B={}, C={}, E={}", p.base->A, p.base->B, p.base->C, p.base->E)
                   : fmt::format("m1={}, m2={}, m3={}, m4={}", p.m1, p.m2, p.m3, p.m4);
        std::string friction;
        if (!p.viscous.isZero() || !p.coulomb.isZero()) {
          friction = fmt::format(", viscous=[{}, {}, {}], coulomb=[{}, {}, {}]", p.viscous.x(),
                                 p.viscous.y(), p.viscous.z(), p.coulomb.x(), p.coulomb.y(),
                                 p.coulomb.z());
        }
        return fmt::format("cpmsim.Model(L={}, L1={}, L2={}, D={}, {}, gravity=[{}, {}, {}], "
                           "posture=[{}, {}, {}]{})",
                           p.L, p.L1, p.L2, p.D, dynamics, p.gravity.x(), p.gravity.y(),
                           p.gravity.z(), p.posture[0], p.posture[1], p.posture[2], friction);
      });

  m.def("inverse_kinematics", &inverse_kinematics_py, py::arg("model"), py::arg("q"),
        py::arg("on_error") = "raise",
        "Inverse kinematics (eq. 1-10, 30) at q, shape (3,) or (N, 3) [m]: a dict of theta1, "
        "theta2 [rad] and singularity_measure (per limb: (3,) or (N, 3)), Gamma (eq. 30, (3, 3) or "
        "(N, 3, 3)) and the joint positions A, M, B [m] (row i: limb i + 1, as in the CLI's JSON). "
        "A point outside the workspace raises InputError (key 'q'), or with on_error='nan' gets "
        "NaN in its rows.");
  m.def("reachable", &reachable_py, py::arg("model"), py::arg("q"),
        "Whether q [m], shape (3,) or (N, 3), is in the workspace (every limb reaches): a bool, "
        "or a bool array of shape (N,).");
  m.def("inverse_dynamics", &inverse_dynamics_py, py::arg("model"), py::arg("q"), py::arg("qd"),
        py::arg("qdd"), py::arg("on_error") = "raise",
        "Actuator forces F = M qdd + G qd + K (eq. 39) [N], each argument of shape (3,) or (N, 3) (a (3,) "
        "one among (N, 3) ones is the same for every row); on_error='nan': NaN rows outside the "
        "workspace instead of InputError.");
  m.def("joint_forces", &joint_forces_py, py::arg("model"), py::arg("q"), py::arg("qd"),
        py::arg("qdd"), py::arg("F") = py::none(),
        "Forces at the passive joints [N] (docs/joint-forces.md): a dict of A, M, B, each (3, 3) or "
        "(N, 3, 3), row i the force of limb i + 1's joint in the base frame, exerted by the inner "
        "body on the outer one (A: slider on link 1, M: link 1 on link 2, B: link 2 on the "
        "platform). F: the sliders' net force (actuator less friction), shape of q; default: the "
        "model's inverse dynamics at (q, qd, qdd). A model given by base parameters raises "
        "InputError.");
  m.def("forward_dynamics", &forward_dynamics_py, py::arg("model"), py::arg("q"), py::arg("qd"),
        py::arg("F"), py::arg("on_error") = "raise", "Accelerations qdd = M^-1 (F - G qd - K) [m/s^2], shapes (3,) or (N, 3), broadcast as "
        "inverse_dynamics'; on_error as there.");
  m.def("regressor", &regressor_py, py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("qdd"),
        py::arg("on_error") = "raise", py::arg("qr_d") = py::none(),
        "The identification's regressor Y(q, qd, qdd), shape (3, 10) or (N, 3, 10): Y @ theta is "
        "M qdd + G qd + K + f_v qd + F_C sign(qd) [N], theta = base_parameters(model) = (A [kg], "
        "B [kg m^2], C [N m], E [N], viscous x, y, z [N s/m], coulomb x, y, z [N]). With qr_d "
        "[m/s], Slotine-Li's form (the adaptive and sliding-mode laws'): qdd is the reference "
        "acceleration q_r'' and Y @ theta = M q_r'' + G(q, qd) q_r' + K + the friction at qd.");
  m.def("base_parameters", [](const Model& model) {
          const BaseParameters th = base_parameters(model);
          py::array_t<double> a(kNumBaseParameters);
          for (int j = 0; j < kNumBaseParameters; ++j) a.mutable_at(j) = th[j];
          return a;
        }, py::arg("model"),
        "theta of the model, shape (10,): A, B, C, E and its sliders' viscous and Coulomb friction "
        "(the regressor's order).");
  m.def("dynamics_terms", &dynamics_terms_py, py::arg("model"), py::arg("q"), py::arg("qd"),
        py::arg("on_error") = "raise",
        "The terms of eq. 39 at (q, qd): a tuple (M [kg], G qd [N], K [N]) of shapes (3, 3), (3,), "
        "(3,), or (N, 3, 3), (N, 3), (N, 3).");
}

}  // namespace cpmsim::python
