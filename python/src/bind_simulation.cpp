// Scenarios, runs and Table 3 for Python. A run's trace is handed out as numpy views of the
// C++ trace (no copy), each holding the run alive; a Python control law runs through
// PythonLaw, a ControlLaw that calls the function with the GIL held.
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "cpmsim/cpmsim.hpp"
#include "scenario_text.hpp"
#include "simulation_types.hpp"

namespace cpmsim::python {

// A Python value as a TOML value: bool, int, float (shortest text that reads back), str, a
// sequence of these (an array) or a dict of them (an inline table, e.g. {"normal": [0.3, 0.05]}).
std::string toml_literal(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v) || (py::hasattr(v, "__index__") && !py::hasattr(v, "__len__"))) {
    return py::str(py::int_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
  }
  if (py::isinstance<py::float_>(v) || (py::hasattr(v, "__float__") && !py::hasattr(v, "__len__"))) {
    const double x = v.cast<double>();
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    std::string s = fmt::format("{}", x);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  if (py::isinstance<py::str>(v)) {
    std::string out = "\"";
    for (const char c : v.cast<std::string>()) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (u < 0x20 || u == 0x7F) {
        out += fmt::format("\\u{:04X}", u);
      } else {
        out += c;
      }
    }
    return out + "\"";
  }
  if (py::isinstance<py::dict>(v)) {
    std::string out = "{";
    for (const auto& [k, e] : py::reinterpret_borrow<py::dict>(v)) {
      const std::string name = py::str(k).cast<std::string>();
      const bool bare = !name.empty() && name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                                "abcdefghijklmnopqrstuvwxyz0123456789_-") ==
                                             std::string::npos;
      out += (out.size() > 1 ? ", " : "") + (bare ? name : toml_literal(py::str(name), key)) + " = " +
             toml_literal(e, key);
    }
    return out + "}";
  }
  if (py::isinstance<py::iterable>(v)) {
    std::string out = "[";
    for (const py::handle e : py::reinterpret_borrow<py::iterable>(v)) {
      out += (out.size() > 1 ? ", " : "") + toml_literal(e, key);
    }
    return out + "]";
  }
  throw InputError(fmt::format("{} = {}: expected a number, a string or a list of them", key,
                               py::str(py::repr(v)).cast<std::string>()),
                   key);
}

namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A read-only numpy view of `count` rows of `cols` values of type T, `stride` bytes apart,
// starting at `data`; its base keeps `owner` (the run) alive.
template <class T>
py::array view(const std::shared_ptr<Run>& owner, const T* data, std::size_t count,
               py::ssize_t stride, py::ssize_t cols) {
  static const T empty{};
  if (data == nullptr || count == 0) data = &empty;
  py::capsule base(new std::shared_ptr<Run>(owner),
                   [](void* p) { delete static_cast<std::shared_ptr<Run>*>(p); });
  const auto n = static_cast<py::ssize_t>(count);
  py::array a = cols == 0 ? py::array(py::dtype::of<T>(), {n}, {stride}, data, base)
                          : py::array(py::dtype::of<T>(), {n, cols},
                                      {stride, static_cast<py::ssize_t>(sizeof(T))}, data, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// The trace as numpy views: the CSV's columns (trace_to_csv) and the C++ fields as (N, 3).
py::dict trace_views(const std::shared_ptr<Run>& run) {
  const Trace& tr = run->result.trace;
  const std::size_t n = tr.size();
  py::dict d;
  d["t"] = view(run, tr.t.data(), n, sizeof(double), 0);
  const auto v3 = [&](const std::vector<Eigen::Vector3d>& v, const char* field,
                      std::array<const char*, 3> columns) {
    const double* p = v.empty() ? nullptr : v.front().data();
    d[field] = view(run, p, n, sizeof(Eigen::Vector3d), 3);
    for (int i = 0; i < 3; ++i) {
      d[columns[static_cast<std::size_t>(i)]] =
          view(run, p == nullptr ? nullptr : p + i, n, sizeof(Eigen::Vector3d), 0);
    }
  };
  v3(tr.q, "q", {"x", "y", "z"});
  v3(tr.qd, "qd", {"vx", "vy", "vz"});
  v3(tr.q_des, "q_des", {"x_d", "y_d", "z_d"});
  v3(tr.qd_des, "qd_des", {"vx_d", "vy_d", "vz_d"});
  v3(tr.e, "e", {"e_x", "e_y", "e_z"});
  v3(tr.edot, "edot", {"edot_x", "edot_y", "edot_z"});
  v3(tr.force, "force", {"F_x", "F_y", "F_z"});
  v3(tr.requested, "requested", {"F_req_x", "F_req_y", "F_req_z"});
  v3(tr.friction, "friction", {"F_fric_x", "F_fric_y", "F_fric_z"});
  v3(tr.qdd_des, "qdd_des", {"ax_d", "ay_d", "az_d"});
  v3(tr.q_sensed, "q_sensed", {"x_s", "y_s", "z_s"});
  v3(tr.qd_sensed, "qd_sensed", {"vx_s", "vy_s", "vz_s"});
  static_assert(sizeof(PassiveAngles) == 2 * sizeof(Eigen::Vector3d), "PassiveAngles layout");
  const double* th = tr.angles.empty() ? nullptr : tr.angles.front().theta1.data();
  d["theta1"] = view(run, th, n, sizeof(PassiveAngles), 3);
  d["theta2"] = view(run, th == nullptr ? nullptr : th + 3, n, sizeof(PassiveAngles), 3);
  for (int i = 0; i < 3; ++i) {
    d[py::str(fmt::format("th{}1", i + 1))] =
        view(run, th == nullptr ? nullptr : th + i, n, sizeof(PassiveAngles), 0);
    d[py::str(fmt::format("th{}2", i + 1))] =
        view(run, th == nullptr ? nullptr : th + 3 + i, n, sizeof(PassiveAngles), 0);
  }
  static_assert(sizeof(std::array<bool, 3>) == 3, "saturated layout");
  const bool* sat = tr.saturated.empty() ? nullptr : tr.saturated.front().data();
  d["saturated"] = view(run, sat, n, 3, 3);
  const char* sat_names[3] = {"sat_x", "sat_y", "sat_z"};
  for (int i = 0; i < 3; ++i) d[sat_names[i]] = view(run, sat == nullptr ? nullptr : sat + i, n, 3, 0);
  // The law's internal state at each sample (the adaptive estimates: A_hat, ..., FC_z_hat), as the
  // CSV's columns, and all of it as "law_state" (N, state size).
  const std::size_t m = tr.state_names.size();
  if (m > 0) {
    const double* x = tr.state.empty() ? nullptr : tr.state.data();
    for (std::size_t i = 0; i < m; ++i) {
      d[py::str(tr.state_names[i])] =
          view(run, x == nullptr ? nullptr : x + i, n, m * sizeof(double), 0);
    }
    const auto rows = static_cast<py::ssize_t>(n);
    const auto cols = static_cast<py::ssize_t>(m);
    py::object base = d["t"].attr("base");
    py::array all(py::dtype::of<double>(), {rows, cols},
                  {static_cast<py::ssize_t>(m * sizeof(double)), static_cast<py::ssize_t>(sizeof(double))},
                  x, base);
    py::detail::array_proxy(all.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    d["law_state"] = all;
  }
  return d;
}

void add_warnings(std::vector<std::string>& all, const std::vector<std::string>& more) {
  all.insert(all.end(), more.begin(), more.end());
}


// A control law written in Python: F = f(t, q, qd, q_d, qd_d, qdd_d). Slow (a Python call, with
// the GIL, and six small arrays at every evaluation). An exception in f ends the run (status
// non_finite, as for a law's failure) and is kept to be raised to the caller.
class PythonLaw final : public ControlLaw {
 public:
  explicit PythonLaw(py::object f) : f_(std::move(f)) {}
  ~PythonLaw() override {
    py::gil_scoped_acquire gil;
    f_ = py::object();
    error_.reset();
  }

  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* /*model_terms*/,
                        Eigen::Vector3d& requested) override {
    py::gil_scoped_acquire gil;
    try {
      const py::object out = f_(t, vec(q), vec(qd), vec(ref.q), vec(ref.qd), vec(ref.qdd));
      const DoubleArray F = DoubleArray::ensure(out);
      if (!F || F.ndim() != 1 || F.shape(0) != 3) {
        PyErr_Clear();
        throw py::value_error(fmt::format("the controller returned {}: expected 3 forces [N] "
                                          "(a sequence or an array of shape (3,))",
                                          py::str(py::repr(out)).cast<std::string>()));
      }
      requested = Eigen::Map<const Eigen::Vector3d>(F.data());
      return requested.allFinite() ? ControlStatus::ok : ControlStatus::non_finite_output;
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
    } catch (const py::builtin_exception& e) {
      e.set_error();
      error_.emplace();
    } catch (const std::exception& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
      error_.emplace();
    }
    return ControlStatus::non_finite_output;
  }

  std::optional<py::error_already_set>& error() { return error_; }

 private:
  static py::array_t<double> vec(const Eigen::Vector3d& v) {
    py::array_t<double> a(3);
    std::copy(v.data(), v.data() + 3, a.mutable_data());
    return a;
  }
  py::object f_;
  std::optional<py::error_already_set> error_;
};

std::shared_ptr<Run> simulate_py(const PyScenario& s, const py::object& controller) {
  auto run = std::make_shared<Run>();
  run->scenario = s.scenario;
  const Scenario& sc = run->scenario;
  const BatchJob job = job_from_scenario(sc);
  run->plant = job.plant;
  std::vector<std::string> warnings;
  if (controller.is_none()) {
    {
      py::gil_scoped_release release;
      run->result = simulate(job);
    }
    warnings = scenario_warnings(sc);
  } else {
    if (!PyCallable_Check(controller.ptr())) {
      throw InputError(fmt::format("controller = {}: expected None or a callable "
                                   "f(t, q, qd, q_d, qd_d, qdd_d) -> F",
                                   py::str(py::repr(controller)).cast<std::string>()),
                       "controller");
    }
    PythonLaw law(controller);
    {
      py::gil_scoped_release release;
      validate_scenario(sc);
      const Model model(sc.robot);
      const std::unique_ptr<Plant> plant = make_plant(job.plant, model, sc.simulation.start_position(sc.trajectory),
                                                      sc.simulation.dt, sc.actuators);
      run->result = simulate(*plant, law, sc.trajectory, sc.simulation, sc.actuators);
    }
    // The scenario's gains are not this law's: only the trajectory's and the sampling's rules.
    warnings = trajectory_warnings(sc.trajectory);
    add_warnings(warnings, simulation_warnings(sc.simulation, sc.trajectory));
    if (law.error()) {
      // The run ended at the failing call; the caller gets the exception, with the partial
      // run as its attribute cpmsim_result.
      py::error_already_set e = std::move(*law.error());
      law.error().reset();
      run->json = simulate_document(sc, run->plant, run->result, warnings);
      try {
        e.value().attr("cpmsim_result") = py::cast(run);
      } catch (py::error_already_set&) {
        PyErr_Clear();  // an exception without attributes: raised as it is
      }
      throw e;
    }
  }
  add_warnings(warnings, run_warnings(run->result, sc.simulation));
  // A Python law is not the scenario's: its stability is not analysed.
  Health health;
  if (controller.is_none()) {
    health = assess_health(sc, run->result);
  } else {
    std::vector<double> state;
    health = assess_health(sc, run->result.status, run->result.metrics, state);
  }
  for (const std::string& d : health.details) warnings.push_back("not healthy: " + d);
  run->json = simulate_document(sc, run->plant, run->result, warnings, &health);
  return run;
}

// A law whose force the caller sets (Simulator(scenario, controller="external")): held until
// set again, returned at every evaluation.
class ExternalLaw final : public ControlLaw {
 public:
  ControlStatus compute(double /*t*/, const TrajectoryPoint& /*ref*/, const Eigen::Vector3d& /*q*/,
                        const Eigen::Vector3d& /*qd*/, const DynamicsTerms* /*model_terms*/,
                        Eigen::Vector3d& requested) override {
    requested = force;
    return ControlStatus::ok;
  }
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

// cpmsim.Simulator: the closed loop of a scenario, stepped from Python. The plant and the law are
// built as simulate() builds them (the same numbers, bit for bit).
class PySimulator {
 public:
  PySimulator(const PyScenario& s, py::object controller) : scenario_(s.scenario) {
    if (py::isinstance<py::str>(controller)) {
      if (controller.cast<std::string>() != "external") {
        throw InputError(fmt::format("controller = {}: expected None (the scenario's law), "
                                     "\"external\" (set_force) or a callable f(t, q, qd, q_d, "
                                     "qd_d, qdd_d) -> F",
                                     py::str(py::repr(controller)).cast<std::string>()),
                         "controller");
      }
      external_ = std::make_unique<ExternalLaw>();
    } else if (!controller.is_none()) {
      if (!PyCallable_Check(controller.ptr())) {
        throw InputError(fmt::format("controller = {}: expected None, \"external\" or a callable",
                                     py::str(py::repr(controller)).cast<std::string>()),
                         "controller");
      }
      python_ = std::make_unique<PythonLaw>(controller);
    }
    build();
  }

  // Back to the start; a new initial position or velocity rebuilds the loop there (validated as
  // simulation.initial_position and initial_velocity are).
  void reset(const py::object& q0, const py::object& qd0) {
    if (!q0.is_none() || !qd0.is_none()) {
      const auto vec = [](const py::object& v, const char* name) {
        const DoubleArray a = DoubleArray::ensure(v);
        if (!a || a.ndim() != 1 || a.shape(0) != 3) {
          PyErr_Clear();
          throw InputError(fmt::format("{}: expected 3 numbers (x, y, z)", name), name);
        }
        return Eigen::Vector3d(a.at(0), a.at(1), a.at(2));
      };
      if (!q0.is_none()) scenario_.simulation.initial_position = vec(q0, "q0");
      if (!qd0.is_none()) scenario_.simulation.initial_velocity = vec(qd0, "qd0");
      build();
      return;
    }
    sim_->reset();
    done_ = false;
  }

  // Up to n steps; false once the run has ended (its end or a safety stop).
  bool step(std::int64_t n) {
    if (n < 1) throw InputError(fmt::format("n = {}: expected a number of steps >= 1", n), "n");
    bool going = true;
    if (python_) {
      for (std::int64_t i = 0; i < n && going; ++i) going = sim_->step();
    } else {
      py::gil_scoped_release release;
      for (std::int64_t i = 0; i < n && going; ++i) going = sim_->step();
    }
    done_ = !going;
    if (python_ && python_->error()) {
      py::error_already_set e = std::move(*python_->error());
      python_->error().reset();
      throw e;
    }
    return going;
  }

  void set_force(const DoubleArray& f) {
    if (!external_) {
      throw InputError("set_force: this simulator runs the scenario's law or a Python one; "
                       "build it with controller=\"external\"",
                       "controller");
    }
    if (f.ndim() != 1 || f.shape(0) != 3 || !std::isfinite(f.at(0)) || !std::isfinite(f.at(1)) ||
        !std::isfinite(f.at(2))) {
      throw InputError("set_force: expected 3 finite forces [N] (x, y, z)", "F");
    }
    external_->force = Eigen::Vector3d(f.at(0), f.at(1), f.at(2));
  }

  py::dict state() const {
    const auto vec = [](const Eigen::Vector3d& v) {
      py::array_t<double> a(3);
      std::copy(v.data(), v.data() + 3, a.mutable_data());
      return a;
    };
    py::dict d;
    d["t"] = sim_->time();
    d["q"] = vec(sim_->position());
    d["qd"] = vec(sim_->velocity());
    d["force"] = vec(sim_->actuators().force);
    d["requested"] = vec(sim_->actuators().requested);
    ControlLaw& law = sim_->law();
    py::dict law_state;
    if (law.state_size() > 0) {
      LawState x = LawState::Zero();
      law.get_state(x);
      for (int i = 0; i < law.state_size(); ++i) law_state[law.state_name(i)] = x[i];
    }
    d["law"] = law_state;
    return d;
  }

  bool done() const { return done_; }

  std::shared_ptr<Run> result() const {
    auto run = std::make_shared<Run>();
    run->scenario = scenario_;
    run->plant = job_.plant;
    run->result = sim_->result();
    std::vector<std::string> warnings;
    add_warnings(warnings, run_warnings(run->result, scenario_.simulation));
    run->json = simulate_document(scenario_, run->plant, run->result, warnings);
    return run;
  }

  double dt() const { return scenario_.simulation.dt; }

 private:
  void build() {
    sim_.reset();
    plant_.reset();
    law_.reset();
    job_ = job_from_scenario(scenario_);
    validate_scenario(scenario_);
    const Model model(job_.robot);
    const bool own = !external_ && !python_ && job_.plant.kind == PlantKind::analytic &&
                     !job_.plant.robot && !job_.plant.friction.any();
    if (own) {  // as simulate(job): the simulator owns the model's plant and the paper's law
      sim_ = std::make_unique<Simulator>(model, job_.trajectory, job_.controller, job_.options,
                                         job_.actuators);
    } else {
      plant_ = make_plant(job_.plant, model, job_.options.start_position(job_.trajectory),
                          job_.options.dt, job_.actuators);
      ControlLaw* law = external_ ? static_cast<ControlLaw*>(external_.get())
                        : python_ ? static_cast<ControlLaw*>(python_.get())
                                  : (law_ = make_control_law(model, job_.controller)).get();
      sim_ = std::make_unique<Simulator>(*plant_, *law, job_.trajectory, job_.options,
                                         job_.actuators);
    }
    sim_->reset();
    done_ = false;
  }

  Scenario scenario_;
  BatchJob job_;
  std::unique_ptr<ExternalLaw> external_;
  std::unique_ptr<PythonLaw> python_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<ControlLaw> law_;
  std::unique_ptr<Simulator> sim_;
  bool done_ = false;
};

PlantSpec plant_from(const std::string& plant, const std::string& link2) {
  PlantSpec spec;
  const auto kind = plant_kind_from_name(plant);
  if (!kind) throw InputError(fmt::format("plant = {}: expected model or mujoco", plant), "plant.type");
  spec.kind = *kind;
  const auto l2 = link2_mass_from_name(link2);
  if (!l2) throw InputError(fmt::format("link2 = {}: expected lumped or rod", link2), "plant.link2");
  spec.link2 = *l2;
  validate(spec);
  return spec;
}

// Table 3's rows under the keys of `cpmsim table3 --json` (app/commands.cpp), each with its run.
std::vector<std::shared_ptr<Run>> table3_runs(unsigned threads, double dt, double sample_rate,
                                              const std::string& plant_name, const std::string& link2) {
  SimulationOptions opt;
  opt.dt = dt;
  opt.sample_rate = sample_rate;
  Scenario base = paper_scenario();
  base.simulation = opt;
  validate_scenario(base);
  const PlantSpec plant = plant_from(plant_name, link2);
  std::vector<Table3Result> rows;
  {
    py::gil_scoped_release release;
    rows = run_table3(opt, threads, plant);
  }
  std::vector<std::shared_ptr<Run>> out;
  for (Table3Result& r : rows) {
    const PaperTable3Row& p = r.paper;
    auto run = std::make_shared<Run>();
    run->scenario = paper_scenario(p.type);
    run->scenario.simulation = opt;
    run->scenario.plant = plant;
    run->plant = plant;
    run->json = table3_row(r, opt);
    run->result = std::move(r.result);
    out.push_back(std::move(run));
  }
  return out;
}

double simulate_seconds(const PyScenario& s) {
  const BatchJob job = job_from_scenario(s.scenario);
  py::gil_scoped_release release;
  const auto start = std::chrono::steady_clock::now();
  const SimulationResult r = simulate(job);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  volatile double sink = r.metrics.position_rsme;
  (void)sink;
  return seconds;
}

}  // namespace

PyScenario make_scenario(std::string text, std::string source) {
  PyScenario s;
  s.scenario = parse_scenario(text, source);
  s.text = std::move(text);
  s.source = std::move(source);
  return s;
}

void bind_simulation(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "A scenario's desired motion q_d(t) (its [trajectory]): at(t) evaluates "
                         "it at one time or an array of times.")
      .def_property_readonly("type", [](const Trajectory& t) { return std::string(t.type_name()); },
                             "'circle', 'line', 'waypoints', 'spline', 'fourier' or 'retimed'.")
      .def_property_readonly("duration", &Trajectory::duration, "Length of the motion [s].")
      .def_property_readonly("period", &Trajectory::period,
                             "The time after which the motion repeats exactly [s] (a Fourier "
                             "series); 0 for the others.")
      .def(
          "at",
          [](const Trajectory& tr, const py::array_t<double, py::array::c_style | py::array::forcecast>& t) {
            // A scalar time gives (3,) rows, an array of N times (N, 3) ones.
            const bool scalar = t.ndim() == 0;
            if (t.ndim() > 1) {
              throw InputError(fmt::format("t: expected a time or a 1-D array of times, got {} "
                                           "dimensions",
                                           t.ndim()),
                               "t");
            }
            const py::ssize_t n = scalar ? 1 : t.shape(0);
            const double* times = t.data();
            for (py::ssize_t k = 0; k < n; ++k) {
              if (!std::isfinite(times[k])) {
                throw InputError(fmt::format("t[{}] = {}: times must be finite [s]", k, times[k]), "t");
              }
            }
            std::vector<py::ssize_t> shape = scalar ? std::vector<py::ssize_t>{3}
                                                    : std::vector<py::ssize_t>{n, 3};
            py::array_t<double> q(shape), qd(shape), qdd(shape);
            double* pq = q.mutable_data();
            double* pqd = qd.mutable_data();
            double* pqdd = qdd.mutable_data();
            for (py::ssize_t k = 0; k < n; ++k) {
              const TrajectoryPoint p = tr.at(times[k]);
              for (int i = 0; i < 3; ++i) {
                pq[3 * k + i] = p.q[i];
                pqd[3 * k + i] = p.qd[i];
                pqdd[3 * k + i] = p.qdd[i];
              }
            }
            py::dict d;
            d["q"] = q;
            d["qd"] = qd;
            d["qdd"] = qdd;
            return d;
          },
          py::arg("t"),
          "q_d, q_d' and q_d'' at t [s] (a number or a 1-D array): a dict of 'q' [m], 'qd' [m/s] "
          "and 'qdd' [m/s^2], (3,) for a number, (N, 3) for N times.")
      .def("__repr__", [](const Trajectory& t) {
        return fmt::format("<cpmsim.Trajectory {}, {} s>", t.type_name(), t.duration());
      });

  py::class_<PyScenario>(m, "Scenario",
                         "A validated scenario: its TOML text (text), where it came from (source) "
                         "and what it means. set(key, value) changes one key of the text and "
                         "validates the result as a file would be; to_dict() is the scenario as "
                         "understood, the 'scenario' of the CLI's JSON.")
      .def(py::init([](const std::string& text, const std::string& source) {
             return make_scenario(text, source);
           }),
           py::arg("text") = "", py::arg("source") = "<defaults>")
      .def_property_readonly("text", [](const PyScenario& s) { return s.text; },
                             "the scenario's TOML text, as set() leaves it")
      .def_property_readonly("source", [](const PyScenario& s) { return s.source; },
                             "where the text came from (a file's path, or a name), as messages cite it")
      .def_property_readonly("trajectory", [](const PyScenario& s) { return s.scenario.trajectory; },
                             "The desired motion, a Trajectory (a copy: it does not follow set()).")
      .def_property_readonly("model", [](const PyScenario& s) { return Model(s.scenario.robot); },
                             "the Model of [robot] (the controller's model and the plant's)")
      .def(
          "set",
          [](PyScenario& s, const std::string& key, const py::object& value) -> PyScenario& {
            std::string text = set_scenario_key(s.text, s.source, key, toml_literal(value, key));
            std::vector<std::string> notes;
            if (parse_key_path(key, "set") == std::vector<std::string>{"controller", "type"}) {
              text = drop_for_type_change(s.text, text, s.source, notes);
            }
            // The scenario was valid: a key that cannot move the reach (masses, friction, the
            // controller, ...) leaves the trajectory check as it was, so it is not repeated (as a
            // study's jobs skip it: key_keeps_reachability); every other check runs.
            ScenarioChecks checks;
            checks.reachability = !key_keeps_reachability(key);
            Scenario parsed = parse_scenario(text, s.source, {}, checks);
            s.text = text;
            s.scenario = std::move(parsed);
            for (const std::string& note : notes) {
              if (PyErr_WarnEx(PyExc_UserWarning, note.c_str(), 1) != 0) throw py::error_already_set();
            }
            return s;
          },
          py::arg("key"), py::arg("value"), py::return_value_policy::reference_internal,
          "Sets the dotted key ('robot.m4', 'controller.kp', 'simulation.dt', ...) to value (a "
          "number, string or list) in place and validates the scenario; on InputError (whose .key "
          "names the key) the scenario is unchanged. Returns the scenario, for chaining. A new "
          "controller.type drops what belongs to the old law, as --set does on the command line: "
          "its gains kp, kd, lambda (in its units; the new law takes its defaults) and the keys "
          "the new law does not take, with a UserWarning naming them.")
      .def(
          "with_",
          [](const PyScenario& s, const std::string& key, const py::object& value) {
            PyScenario copy = s;
            py::cast(&copy, py::return_value_policy::reference).attr("set")(key, value);
            return copy;
          },
          py::arg("key"), py::arg("value"),
          "A new scenario with the dotted key set to value, as set() would (the same checks, "
          "messages and warnings); this one is unchanged.")
      .def(
          "with_",
          [](const PyScenario& s, const py::dict& changes) {
            PyScenario copy = s;
            py::object handle = py::cast(&copy, py::return_value_policy::reference);
            for (const auto& item : changes) handle.attr("set")(item.first, item.second);
            return copy;
          },
          py::arg("changes"),
          "A new scenario with each key of the dict set to its value, in the dict's order; this "
          "one is unchanged.")
      .def("__eq__",
           [](const PyScenario& a, const PyScenario& b) {
             nlohmann::json ja = scenario_to_json(a.scenario), jb = scenario_to_json(b.scenario);
             ja.erase("source");
             jb.erase("source");
             return ja == jb;
           },
           "Equal when the two mean the same scenario (to_dict() but the source), whatever their "
           "texts' comments and order.")
      .def(py::pickle([](const PyScenario& s) { return py::make_tuple(s.text, s.source); },
                      [](const py::tuple& state) {
                        if (state.size() != 2) throw std::runtime_error("cpmsim.Scenario: bad pickle state");
                        return make_scenario(state[0].cast<std::string>(), state[1].cast<std::string>());
                      }))
      .def("copy", [](const PyScenario& s) { return s; }, "An independent copy (set() on it leaves this one).")
      .def("__copy__", [](const PyScenario& s) { return s; })
      .def("__deepcopy__", [](const PyScenario& s, const py::dict&) { return s; }, py::arg("memo"))
      .def("to_dict", [](const PyScenario& s) { return py::dict(json_to_python(scenario_to_json(s.scenario))); },
           "The scenario as understood, every default filled in: the \"scenario\" of the CLI's JSON.")
      .def("__repr__", [](const PyScenario& s) {
        return fmt::format("<cpmsim.Scenario from {}: {} controller, {} trajectory>", s.source,
                           controller_name(s.scenario.controller.type), s.scenario.trajectory.type_name());
      });

  m.def("parse_scenario", &make_scenario, py::arg("text"), py::arg("source") = "<string>",
        "Parses and validates scenario TOML text; source names it in messages. Raises InputError.");
  m.def(
      "load_scenario",
      [](const std::filesystem::path& path) {
        load_scenario(path);  // the CLI's checks and messages for the file itself
        return make_scenario(read_text(path), path.string());
      },
      py::arg("path"), "Reads and validates a scenario file (TOML). Raises InputError.");
  m.def(
      "paper_scenario",
      [](const std::string& controller) {
        const auto type = controller_from_name(controller);
        if (!type || *type == ControllerType::anfis_pd) {
          throw InputError(fmt::format("controller = {}: expected pd, pd_gravity, pd_feedforward, "
                                       "computed_torque, adaptive or sliding_mode{}",
                                       controller,
                                       type ? " (anfis_pd needs its model file: set "
                                              "controller.anfis_model on a scenario)"
                                            : ""),
                           "controller.type");
        }
        if (!is_paper_controller(*type)) {  // adaptive, sliding_mode: their documented defaults
          return make_scenario(fmt::format("[controller]\ntype = \"{}\"\n", controller_name(*type)),
                               fmt::format("<paper, {}>", controller_name(*type)));
        }
        const PaperTable3Row& p = paper_table3_row(*type);
        const std::string text = fmt::format("[controller]\ntype = \"{}\"\nkp = {}\nkd = {}\n",
                                             controller_name(*type), toml_literal(py::float_(p.kp), "kp"),
                                             toml_literal(py::float_(p.kd), "kd"));
        return make_scenario(text, fmt::format("<paper, {}>", controller_name(*type)));
      },
      py::arg("controller") = "computed_torque",
      "The paper's Section 5 scenario with the controller's Table 3 gains (adaptive and "
      "sliding_mode: with their documented defaults, docs/control.md).");

  py::class_<Run, std::shared_ptr<Run>>(m, "SimulationResult",
                                        "One run: status, metrics and trace (numpy views of the "
                                        "C++ trace, read-only, valid as long as any of them lives).")
      .def_property_readonly("status", [](const Run& r) { return py::dict(json_to_python(status_to_json(r.result.status))); },
                             "the JSON's status: code, message (and time, position, limb for a stop)")
      .def_property_readonly("ok", [](const Run& r) { return r.result.status.ok(); },
                             "whether the run reached its end (status code \"ok\")")
      .def_property_readonly("complete", [](const Run& r) { return r.result.trace.complete; },
                             "whether the trace covers the whole planned run (false after a stop)")
      .def_property_readonly("metrics", [](const Run& r) { return py::dict(json_to_python(metrics_to_json(r.result.metrics))); },
                             "the metrics of eq. 48-49 and the run's figures, as simulate --json's \"metrics\" (SI units)")
      .def_property_readonly("moves", [](const Run& r) {
        return py::list(json_to_python(moves_to_json(measure_moves(
            r.result.trace, r.scenario.trajectory, r.scenario.simulation.settle_band))));
      }, "the pick-and-place figures, one dict per move, as simulate --json's \"moves\" "
         "(empty for a path without moves)")
      .def_property_readonly("cycle_time", [](const Run& r) {
        const MoveReport m = measure_moves(r.result.trace, r.scenario.trajectory,
                                           r.scenario.simulation.settle_band);
        return json_to_python(m.cycle_time ? nlohmann::json(*m.cycle_time) : nlohmann::json(nullptr));
      }, "from the first departure until the last move settled [s]; None without moves or "
         "when it did not settle")
      .def_property_readonly("steps", [](const Run& r) { return r.result.steps; }, "integrator steps taken")
      .def_property_readonly("controller_evaluations", [](const Run& r) { return r.result.controller_evaluations; },
                             "times the law was evaluated")
      .def_property_readonly("saturated_evaluations", [](const Run& r) { return r.result.saturated_evaluations; },
                             "evaluations with an actuator at max_force")
      .def_property_readonly("peak_requested_force", [](const Run& r) { return r.result.peak_requested_force; },
                             "the largest force the law asked of an actuator, before saturation [N]")
      .def_property_readonly("json", [](const Run& r) { return py::dict(json_to_python(r.json)); },
                             "the CLI's JSON of this run: simulate --json, or a row of table3 --json")
      .def_property_readonly("warnings", [](const Run& r) { return py::list(json_to_python(r.json.value("warnings", nlohmann::json::array()))); },
                             "the run's warnings, sentences (simulate --json's \"warnings\")")
      .def_property_readonly("scenario", [](const Run& r) { return py::dict(json_to_python(scenario_to_json(r.scenario))); },
                             "the scenario as understood, every default filled in (simulate --json's \"scenario\")")
      .def_property_readonly("trace", [](const std::shared_ptr<Run>& r) { return trace_views(r); },
                             "The trace as a dict of numpy views (read-only): the CSV's columns (t, x, ..., F_fric_z, "
                             "ax_d, ..., vz_s, and the adaptive law's A_hat ... FC_z_hat) as (N,), "
                             "law_state (N, its size) and the fields q [m], qd [m/s], q_des, "
                             "qd_des, qdd_des [m/s^2], e, edot, force, requested, friction [N], "
                             "q_sensed, qd_sensed (what the law read), theta1, theta2 [rad], "
                             "saturated as (N, 3)")
      .def("__repr__", [](const Run& r) {
        return fmt::format("<cpmsim.SimulationResult {}: {} samples, position RSME {:.6e} m>",
                           status_name(r.result.status.code), r.result.metrics.samples,
                           r.result.metrics.position_rsme);
      });

  m.def("simulate", &simulate_py, py::arg("scenario"), py::arg("controller") = py::none(),
        "Runs the scenario's closed loop (GIL released). controller: None for the scenario's law, "
        "or a Python callable f(t, q, qd, q_d, qd_d, qdd_d) -> F [N] (slow: one Python call per "
        "evaluation; an exception in it ends the run and is raised, with the partial "
        "SimulationResult as its attribute cpmsim_result).");
  py::class_<PySimulator>(m, "Simulator",
                          "The scenario's closed loop, stepped from Python (as mj_step): the "
                          "plant and the law built as simulate() builds them, so that stepping a "
                          "whole run gives simulate()'s trace bit for bit. controller: None (the "
                          "scenario's law), \"external\" (the force set by set_force, held), or "
                          "a callable f(t, q, qd, q_d, qd_d, qdd_d) -> F [N].")
      .def(py::init<const PyScenario&, py::object>(), py::arg("scenario"),
           py::arg("controller") = py::none())
      .def("reset", &PySimulator::reset, py::arg("q0") = py::none(), py::arg("qd0") = py::none(),
           "Back to t = 0 with an empty trace; q0 [m] and qd0 [m/s] start the run elsewhere "
           "(checked as simulation.initial_position and initial_velocity are).")
      .def("step", &PySimulator::step, py::arg("n") = 1,
           "Advances up to n steps of dt (GIL released unless the law is Python's), recording the "
           "samples due. Returns False once the run has ended (at its end or on a safety stop: "
           "result().status says which); no step is taken then.")
      .def("set_force", &PySimulator::set_force, py::arg("F"),
           "The force [N] of the actuators x, y, z (controller=\"external\"), held until set "
           "again; saturated at max_force and delayed by the plant's actuators as a law's.")
      .def_property_readonly("state", &PySimulator::state,
                             "The state now, a dict of t [s], q [m], qd [m/s], force (applied) and "
                             "requested [N], and law (the law's internal state by name, e.g. the "
                             "adaptive estimates).")
      .def_property_readonly("done", &PySimulator::done,
                             "Whether the run has ended (its end reached or a safety stop)")
      .def_property_readonly("dt", &PySimulator::dt, "the step [s]")
      .def("result", &PySimulator::result,
           "The run so far as a SimulationResult (a copy): the trace up to now, and after the "
           "end the metrics and status as simulate() gives them.");
  m.def("run_table3", &table3_runs, py::arg("threads") = 0u, py::arg("dt") = 1e-4,
        py::arg("sample_rate") = 1000.0, py::arg("plant") = "model", py::arg("link2") = "lumped",
        "The four runs of Table 3 (GIL released, on `threads` threads, 0: one per hardware "
        "thread); each result's json is its row of `cpmsim table3 --json`.");
  m.def("_simulate_seconds", &simulate_seconds, py::arg("scenario"),
        "Benchmark helper: seconds the C++ run of the scenario takes (timed in C++).");
}

}  // namespace cpmsim::python
