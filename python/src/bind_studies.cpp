// The studies for Python: tune, postures, feasibility, retime, size and stability, each returning the document of the
// CLI's --json (app/study_commands.cpp) as a dict, with the GIL released and threads= honoured.
#include <algorithm>
#include <array>
#include <cstdint>
#include <chrono>
#include <filesystem>
#include <iterator>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "cpmsim/cpmsim.hpp"
#include "simulation_types.hpp"

namespace cpmsim::python {

namespace {

void add_warnings(std::vector<std::string>& all, const std::vector<std::string>& more,
                  const std::string& prefix = {}) {
  for (const std::string& w : more) all.push_back(prefix + w);
}


py::dict tune_py(const PyScenario& s, const std::string& controller, const std::string& objective_name,
                   std::optional<double> spec, double tolerance, bool round_gains, unsigned threads,
                   double min_gain_margin, double min_delay_margin) {
  const Scenario& sc = s.scenario;
  std::vector<ControllerType> types;
  if (controller == "all") {
    types.assign(kAllControllers.begin(), kAllControllers.end());
  } else if (const auto t = controller_from_name(controller)) {
    types.push_back(*t);
  } else {
    throw InputError(fmt::format("controller = {}: expected all (the paper's four), pd, "
                                 "pd_gravity, pd_feedforward, computed_torque, adaptive or "
                                 "sliding_mode",
                                 controller),
                     "controller");
  }
  TuneObjective objective;
  if (objective_name == "paper") {
    objective = TuneObjective::paper;
  } else if (objective_name == "rsme") {
    objective = TuneObjective::rsme;
  } else {
    throw InputError(fmt::format("objective = {}: expected paper or rsme", objective_name), "objective");
  }
  TuneOptions opt;
  opt.spec = spec;
  opt.rel_tol = tolerance;
  opt.round_gains = round_gains;
  opt.margins.gain = min_gain_margin;
  opt.margins.delay_periods = min_delay_margin;
  opt.batch.threads = threads;
  std::vector<TuneResult> results;
  double wall = 0.0;
  {
    py::gil_scoped_release release;
    const auto start = std::chrono::steady_clock::now();
    for (ControllerType t : types) results.push_back(tune(sc, t, objective, opt));
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  nlohmann::json rows = nlohmann::json::array();
  int total = 0;
  std::vector<std::string> warnings = trajectory_warnings(sc.trajectory);
  add_warnings(warnings, simulation_warnings(sc.simulation, sc.trajectory));
  for (const TuneResult& r : results) {
    total += r.simulations;
    nlohmann::json j = tune_row(r, objective_name, sc.simulation);
    add_warnings(warnings, j["warnings"].get<std::vector<std::string>>(),
                 std::string(controller_name(r.type)) + ": ");
    rows.push_back(j);
  }
  nlohmann::json j = {{"schema", json_schema::tune},
                      {"scenario", scenario_to_json(sc)},
                      {"results", rows},
                      {"simulations", total},
                      {"wall_time", wall},
                      {"warnings", warnings}};
  add_plant_if_not_default(j, sc.plant);
  return json_to_python(j);
}

py::dict feasibility_py(const PyScenario& s) {
  const Scenario& sc = s.scenario;
  FeasibilityReport f;
  {
    py::gil_scoped_release release;
    f = analyse_feasibility(sc);
  }
  nlohmann::json j = feasibility_document(sc, f);
  j["warnings"] = trajectory_warnings(sc.trajectory);
  add_plant_if_not_default(j, sc.plant);
  return json_to_python(j);
}

py::dict stability_py(const PyScenario& s, int points, bool margins) {
  const Scenario& sc = s.scenario;
  StabilityOptions options;
  options.points = points;
  options.margins = margins;
  StabilityReport r;
  {
    py::gil_scoped_release release;
    r = analyze_stability(sc, options);
  }
  nlohmann::json j = stability_document(sc, r);
  j["warnings"] = stability_warnings(sc, r);
  add_plant_if_not_default(j, sc.plant);
  return json_to_python(j);
}

py::dict retime_py(const PyScenario& s, double margin, int grid, const std::string& robot) {
  const Scenario& sc = s.scenario;
  RetimeOptions options;
  options.margin = margin;
  options.grid = grid;
  options.robot = force_robot_from_name(robot, "robot");
  RetimeResult r;
  {
    py::gil_scoped_release release;
    r = retime(sc, options);
  }
  nlohmann::json j = retime_document(sc, r);
  j["warnings"] = trajectory_warnings(sc.trajectory);
  add_plant_if_not_default(j, sc.plant);
  py::dict d(json_to_python(j));
  // The scenario with the retimed trajectory, ready for simulate().
  const std::string toml = scenario_to_toml(with_trajectory(sc, r.trajectory));
  d["retimed_scenario"] = make_scenario(toml, "<retimed " + s.source + ">");
  return d;
}

py::dict size_py(const PyScenario& s, std::optional<double> spec, double step, std::size_t runs,
                   double quantile, std::uint64_t seed, unsigned threads) {
  SizeOptions options;
  options.spec = spec;
  options.step = step;
  options.runs = runs;
  options.quantile = quantile;
  options.seed = seed;
  options.batch.threads = threads;
  SizeResult r;
  {
    py::gil_scoped_release release;
    // The scenario as it stands (Scenario.set changes it, not its text).
    r = size_actuators(scenario_to_toml(s.scenario), s.source, {}, options);
  }
  nlohmann::json j = size_document(r);
  j["scenario"] = scenario_to_json(s.scenario);
  return json_to_python(j);
}

py::dict postures_py(const PyScenario& s, bool tune_gains, unsigned threads) {
  const Scenario& sc = s.scenario;
  std::optional<TuneOptions> tune_opt;
  if (tune_gains) {
    tune_opt = TuneOptions{};
    tune_opt->batch.threads = threads;
  }
  BatchOptions batch;
  batch.threads = threads;
  PostureStudy st;
  {
    py::gil_scoped_release release;
    st = study_postures(sc, tune_opt, batch);
  }
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::string> warnings = tune_gains ? trajectory_warnings(sc.trajectory) : scenario_warnings(sc);
  if (tune_gains) add_warnings(warnings, simulation_warnings(sc.simulation, sc.trajectory));
  for (const PostureResult& r : st.rows) {
    nlohmann::json j = posture_row(r, sc.simulation);
    add_warnings(warnings, j["warnings"].get<std::vector<std::string>>(),
                 fmt::format("({:+d},{:+d},{:+d}): ", r.posture[0], r.posture[1], r.posture[2]));
    rows.push_back(j);
  }
  nlohmann::json j;
  j["schema"] = json_schema::postures;
  j["scenario"] = scenario_to_json(sc);
  j["results"] = rows;
  j["warnings"] = warnings;
  j["best"] = st.best >= 0 ? nlohmann::json(rows[static_cast<std::size_t>(st.best)]["posture"])
                           : nlohmann::json(nullptr);
  j["criterion"] = st.criterion;
  add_plant_if_not_default(j, sc.plant);
  return json_to_python(j);
}

// The measurements of identify(): a CSV file's path, a SimulationResult (its trace: t, q, the
// applied force) or a dict of arrays t (N,), q (N, 3) and F (N, 3). Arrays are written as the
// CLI's CSV (shortest round-trip numbers) and read by its parser: the same checks and messages,
// and from a run the same bytes as `identify` on that run's `simulate --csv`.
Measurements measurements_of(const py::object& data) {
  if (py::isinstance<py::str>(data) || py::hasattr(data, "__fspath__")) {
    return read_measurements_csv(data.cast<std::filesystem::path>());
  }
  py::object t, q, f;
  std::string source = "<arrays>";
  if (py::isinstance<Run>(data)) {
    const py::dict trace = data.attr("trace");
    t = trace["t"];
    q = trace["q"];
    f = trace["force"];
    source = "<SimulationResult>";
  } else if (py::isinstance<py::dict>(data)) {
    const py::dict d = data.cast<py::dict>();
    for (const char* k : {"t", "q", "F"}) {
      if (!d.contains(k)) {
        throw InputError(fmt::format("data: the dict has no '{}'; expected t (N,) [s], q (N, 3) [m] "
                                     "and F (N, 3) [N]", k), "data");
      }
    }
    t = d["t"];
    q = d["q"];
    f = d["F"];
  } else {
    throw InputError(fmt::format("data = {}: expected a CSV path, a SimulationResult or a dict of t, "
                                 "q and F arrays", py::str(py::repr(data)).cast<std::string>()),
                     "data");
  }
  const DoubleArray ta = DoubleArray::ensure(t), qa = DoubleArray::ensure(q), fa = DoubleArray::ensure(f);
  if (!ta || !qa || !fa || ta.ndim() != 1 || qa.ndim() != 2 || fa.ndim() != 2 || qa.shape(1) != 3 ||
      fa.shape(1) != 3 || qa.shape(0) != ta.shape(0) || fa.shape(0) != ta.shape(0)) {
    PyErr_Clear();
    throw InputError("data: expected t of shape (N,), q and F of shape (N, 3)", "data");
  }
  std::string csv = "t,x,y,z,F_x,F_y,F_z\n";
  auto out = std::back_inserter(csv);
  for (py::ssize_t k = 0; k < ta.shape(0); ++k) {
    fmt::format_to(out, "{},{},{},{},{},{},{}\n", ta.at(k), qa.at(k, 0), qa.at(k, 1), qa.at(k, 2),
                   fa.at(k, 0), fa.at(k, 1), fa.at(k, 2));
  }
  return parse_measurements_csv(csv, source);
}

py::dict identify_py(const py::object& data, const py::object& scenario, double cutoff,
                     double holdout, double min_speed, bool zoh) {
  const Measurements m = measurements_of(data);
  RobotParams robot;
  if (!scenario.is_none()) {
    robot = (py::isinstance<PyScenario>(scenario)
                 ? scenario.cast<const PyScenario&>().scenario
                 : load_scenario(scenario.cast<std::filesystem::path>()))
                .robot;
  }
  IdentifyOptions opt;
  opt.cutoff_hz = cutoff;
  opt.holdout = holdout;
  opt.min_speed = min_speed;
  opt.zoh_forces = zoh;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    const IdentificationResult r = identify(Model(robot), m, opt);
    j = identify_document(m, opt, r);
  }
  return json_to_python(j);
}

// An (n, 3) float64 array of the rows, or (n,) of the scalars, copied (the GIL held).
py::array_t<double> rows_copy(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t n = 0; n < v.size(); ++n) {
    for (int i = 0; i < 3; ++i) m(static_cast<py::ssize_t>(n), i) = v[n][i];
  }
  return a;
}
template <typename T>
py::array_t<T> column_copy(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// `cpmsim workspace --json` as a dict, with the usable points' columns (as --csv's) as numpy
// arrays under "points" (points=False: none) and the task path's samples under "path_samples".
py::dict workspace_py(const PyScenario& s, double resolution, std::optional<double> margin,
                      int refine, const std::string& robot, unsigned threads, bool points,
                      std::size_t path_samples) {
  const Scenario& sc = s.scenario;
  WorkspaceOptions options;
  options.resolution = resolution;
  options.margin = margin;
  options.refine = refine;
  options.threads = threads;
  options.keep_points = points;
  const ForceRobot which = force_robot_from_name(robot, "robot");
  WorkspaceResult w;
  WorkspacePathCheck path;
  {
    py::gil_scoped_release release;
    w = analyse_workspace(sc, options, which);
    path = check_workspace_path(sc, w.margin, path_samples, which);
  }
  nlohmann::json j = workspace_document(sc, w, path, which);
  j["warnings"] = trajectory_warnings(sc.trajectory);
  add_plant_if_not_default(j, sc.plant);
  py::dict d(json_to_python(j));
  if (points) {
    const WorkspacePoints& p = w.points;
    std::vector<std::int64_t> limb(p.min_limb.begin(), p.min_limb.end());
    for (std::int64_t& l : limb) ++l;  // numbered as the paper's limbs, 1 to 3
    py::dict cols;
    cols["q"] = rows_copy(p.q);
    cols["min_measure"] = column_copy(p.min_measure);
    cols["min_limb"] = column_copy(limb);
    cols["mass_condition"] = column_copy(p.mass_condition);
    cols["holding_force"] = rows_copy(p.holding_force);
    cols["force_capability"] = column_copy(p.force_capability);
    d["points"] = cols;
  }
  d["path_samples"] = rows_copy(path.samples);
  return d;
}

// `cpmsim design --json` as a dict; vary: {key: (min, max)}, objectives: a list of names or one
// comma-separated string. "front_scenarios" holds each front member's Scenario.
py::dict design_py(const PyScenario& s, const std::map<std::string, std::pair<double, double>>& vary,
                   const py::object& objectives, unsigned generations, unsigned population,
                   std::uint64_t seed, unsigned threads, double resolution, int refine,
                   std::optional<double> margin, std::optional<double> link1_density,
                   std::optional<double> link2_density, std::optional<std::filesystem::path> resume) {
  const Scenario& sc = s.scenario;
  DesignOptions o;
  for (const auto& [key, range] : vary) {
    o.vary.push_back(parse_design_variable(fmt::format("{}={:.17g}:{:.17g}", key, range.first, range.second)));
  }
  if (py::isinstance<py::str>(objectives)) {
    o.objectives = parse_design_objectives(objectives.cast<std::string>(), "objectives");
  } else {
    for (const std::string& n : objectives.cast<std::vector<std::string>>()) {
      o.objectives.push_back(design_objective_from_name(n, "objectives"));
    }
  }
  o.generations = generations;
  o.population = population;
  o.seed = seed;
  o.threads = threads;
  o.resolution = resolution;
  o.refine = refine;
  o.margin = margin;
  o.link1_density = link1_density;
  o.link2_density = link2_density;
  // The journal (design_journal.hpp) at `resume`: what it holds is read, the rest appended; it
  // stays after the search (the returned dict is the only other copy), so that the same call
  // returns at once. Checked first, so that a bad option leaves no file.
  std::unique_ptr<DesignJournal> journal;
  if (resume) {
    check_design_options(sc, o);
    journal = std::make_unique<DesignJournal>(sc, o, *resume, true);
    o.journal = journal.get();
  }
  DesignResult r;
  {
    py::gil_scoped_release release;
    r = optimise_design(sc, o);
  }
  nlohmann::json j = design_document(sc, o, r);
  j["warnings"] = trajectory_warnings(sc.trajectory);
  py::dict d(json_to_python(j));
  if (journal) d["resumed_evaluations"] = r.resumed_evaluations;
  py::list scenarios;
  for (std::size_t i = 0; i < r.front.size(); ++i) {
    scenarios.append(make_scenario(scenario_to_toml(design_scenario(sc, o, r.front[i].x)),
                                   fmt::format("<design front {} of {}>", i, s.source)));
  }
  d["front_scenarios"] = scenarios;
  return d;
}

// `cpmsim excite --json` as a dict, with the scenario that runs the excitation ("scenario": the
// input's text with its [trajectory] replaced, as -o writes it) for simulate() and identify().
py::dict excite_py(const PyScenario& s, double duration, int harmonics, double base_frequency,
                   int restarts, int max_evaluations, double max_time, double force_margin,
                   double min_speed) {
  const Scenario& sc = s.scenario;
  ExcitationOptions opt;
  opt.duration = duration;
  opt.harmonics = harmonics;
  opt.base_frequency = base_frequency;
  opt.restarts = restarts;
  opt.max_evaluations = max_evaluations;
  opt.max_time = max_time;
  opt.force_margin = force_margin;
  opt.min_speed = min_speed;
  ExcitationResult r;
  TrajectoryCondition own;
  {
    py::gil_scoped_release release;
    r = optimise_excitation(sc, opt);
    own = scenario_trajectory_condition(sc, opt, r);
  }
  nlohmann::json j = excite_document(sc, opt, r, own);
  j["warnings"] = excitation_warnings(sc, opt, r);
  py::dict d(json_to_python(j));
  const std::string header = fmt::format(
      "# Made by: cpmsim.excite({}, duration={}, harmonics={}, base_frequency={})\n"
      "# The [trajectory] is a Fourier excitation whose coefficients minimise the condition "
      "number\n# of the stacked regressor ({:.4g}; columns scaled to unit norm); the rest is "
      "the input's.\n",
      s.source, duration, harmonics, r.trajectory.base_frequency(), r.condition.condition_number);
  d["scenario"] = make_scenario(replace_trajectory(s.text, s.source, r.trajectory, header),
                                "<excitation of " + s.source + ">");
  return d;
}

// cpmsim export-mjcf's text: the scenario's robot at its start in its posture, with the same
// options and defaults as the command's.
std::string export_mjcf_py(const PyScenario& s, const std::string& link2, const std::string& integrator,
                           const std::optional<std::array<double, 2>>& solref,
                           const std::optional<std::array<double, 5>>& solimp) {
  const Scenario& sc = s.scenario;
  MjcfOptions o;
  const auto l2 = link2_mass_from_name(link2);
  if (!l2) throw InputError(fmt::format("link2 = {}: expected lumped or rod", link2), "link2");
  o.link2 = *l2;
  if (integrator == "RK4") {
    o.integrator = MjcfIntegrator::rk4;
  } else if (integrator == "Euler") {
    o.integrator = MjcfIntegrator::euler;
  } else if (integrator == "implicit") {
    o.integrator = MjcfIntegrator::implicit;
  } else {
    throw InputError(fmt::format("integrator = {}: expected RK4, Euler or implicit", integrator),
                     "integrator");
  }
  o.timestep = sc.simulation.dt;
  o.max_force = sc.actuators.max_force;
  if (solref) o.solref = *solref;
  if (solimp) o.solimp = *solimp;
  return export_mjcf(Model(sc.robot), sc.simulation.start_position(sc.trajectory), o);
}

// `cpmsim train-anfis --json` as a dict: the measurements as identify() takes them, the model
// file written to `output` (as -o), the options and their checks the CLI's, and the
// feedforward's error along each scenario of `evaluate` (Scenario objects or paths).
py::dict train_anfis_py(const py::object& data, const std::filesystem::path& output, const std::string& inputs,
                        int membership, int velocity_membership, double ridge, int epochs,
                        double cutoff, double holdout, const py::list& evaluate) {
  AnfisFeedforwardOptions opt;
  const auto in = anfis_inputs_from_name(inputs);
  if (!in) throw InputError(fmt::format("inputs = {}: expected positions or joint", inputs), "inputs");
  opt.inputs = *in;
  opt.memberships = membership;
  opt.velocity_memberships = velocity_membership;
  opt.train.ridge = ridge;
  opt.train.epochs = epochs;
  opt.holdout = holdout;
  validate(opt);
  if (output.empty()) throw InputError("output: the model file's path is needed", "output");
  check_output_path(output);
  std::vector<std::pair<Scenario, std::string>> scenarios;
  for (const py::handle& e : evaluate) {
    if (py::isinstance<PyScenario>(e)) {
      const PyScenario& ps = e.cast<const PyScenario&>();
      scenarios.emplace_back(ps.scenario, ps.source);
    } else {
      const auto path = e.cast<std::filesystem::path>();
      scenarios.emplace_back(load_scenario(path), path.string());
    }
  }
  const Measurements m = measurements_of(data);
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    const AnfisTraining training = train_anfis_model(m, cutoff, opt);
    write_file_atomic(output, anfis_to_json(training.model).dump(1) + "\n");
    std::vector<AnfisEvaluation> evaluations;
    for (const auto& [sc, name] : scenarios) evaluations.push_back(evaluate_anfis(training.model, sc, name));
    j = train_anfis_document(training, output.string(), evaluations);
  }
  return json_to_python(j);
}

// `cpmsim validate --json` as a dict (builds with MuJoCo only).
py::dict validate_py(const PyScenario& s, const std::string& controller) {
#if defined(CPMSIM_WITH_MUJOCO)
  ValidationControllers which;
  if (controller == "all") {
    which = ValidationControllers::all;
  } else if (controller == "scenario") {
    which = ValidationControllers::scenario;
  } else {
    throw InputError(fmt::format("controller = {}: expected all or scenario", controller), "controller");
  }
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = validation_document(s.scenario, validate_against_mujoco(s.scenario, which));
  }
  return json_to_python(j);
#else
  (void)s;
  (void)controller;
  throw InputError("validate: this cpmsim was built without MuJoCo (CPMSIM_WITH_MUJOCO=OFF)");
#endif
}

}  // namespace

void bind_studies(py::module_& m) {
  m.def("excite", &excite_py, py::arg("scenario"), py::arg("duration"), py::arg("harmonics") = 5,
        py::arg("base_frequency") = 0.0, py::arg("restarts") = 2, py::arg("max_evaluations") = 4000,
        py::arg("max_time") = 60.0, py::arg("force_margin") = 0.1, py::arg("min_speed") = 0.01,
        "A Fourier trajectory for identification, as `cpmsim excite --json` "
        "(docs/identification.md): duration [s] (required), harmonics per axis (>= 2), "
        "base_frequency [Hz] (0: the nearest 0.2 Hz with whole periods), the search's restarts, "
        "max_evaluations per start and max_time [s], force_margin (a share of max_force), "
        "min_speed [m/s]. 'scenario' is the input with the excitation as its trajectory (a "
        "Scenario, as -o writes it).");
  m.def("design", &design_py, py::arg("scenario"), py::arg("vary"), py::arg("objectives"),
        py::arg("generations") = 50, py::arg("population") = 48, py::arg("seed") = 1,
        py::arg("threads") = 0, py::arg("resolution") = 0.04, py::arg("refine") = 2,
        py::arg("margin") = py::none(), py::arg("link1_density") = py::none(),
        py::arg("link2_density") = py::none(), py::arg("resume") = py::none(),
        "Multi-objective design of the robot for the scenario's task, as `cpmsim design --json` "
        "(docs/design.md): vary {key: (min, max)} over robot.L, L1, L2, D, m1-m4; objectives "
        "names (workspace_volume, peak_force, min_singularity, mass_condition, joint_force) as a "
        "list or a comma-separated string. 'front' holds the non-dominated designs, 'baseline' "
        "the scenario's own with 'dominated_by'; 'front_scenarios' each front design's Scenario. "
        "link1_density, link2_density [kg/m]: m1 = link1_density L1, m2 = link2_density L2. "
        "resume: the path of the search's journal (the CLI's design journal): the evaluations it "
        "holds are read, not computed, every other one is appended, so that a call killed "
        "part-way is completed by the same call to the same result; the file stays afterwards "
        "(delete it when done), 'resumed_evaluations' says how many were read. A journal of "
        "another search raises InputError.");
  m.def("workspace", &workspace_py, py::arg("scenario"), py::arg("resolution") = 0.02,
        py::arg("margin") = py::none(), py::arg("refine") = 3, py::arg("robot") = "plant",
        py::arg("threads") = 0, py::arg("points") = true, py::arg("path_samples") = 400,
        "The usable workspace of the scenario's robot, as `cpmsim workspace --json` "
        "(docs/workspace.md): volume [m^3] with volume_lower, volume_upper and "
        "volume_error_bound, the bounding box, the extremes of the measures and 'path' (whether "
        "the task path lies inside). 'points' holds the usable grid points as numpy arrays, as "
        "--csv's columns: q (N, 3) [m], min_measure, min_limb (1-3), mass_condition, "
        "holding_force (N, 3) [N], force_capability [m/s^2]; 'path_samples' (path_samples, 3) "
        "the task path at evenly spaced times. margin: default robot.design_margin, else "
        "simulation.singularity_margin; robot: 'plant' or 'model'.");
  m.def("export_mjcf", &export_mjcf_py, py::arg("scenario"), py::arg("link2") = "lumped",
        py::arg("integrator") = "RK4", py::arg("solref") = py::none(), py::arg("solimp") = py::none(),
        "The MJCF text (MuJoCo's model) of the scenario's robot at its start in its posture, as "
        "`cpmsim export-mjcf` writes it: link2 'lumped' or 'rod', integrator 'RK4', 'Euler' or "
        "'implicit', the loops' solref (time constant [s], damping ratio) and solimp (5 numbers); "
        "timestep = simulation.dt, motor limit = actuators.max_force.");
  m.def("identify", &identify_py, py::arg("data"), py::arg("scenario") = py::none(),
        py::arg("cutoff") = 20.0, py::arg("holdout") = 0.2, py::arg("min_speed") = 0.01,
        py::arg("zoh") = false,
        "The base parameters A, B, C, E and the sliders' friction from measured positions and "
        "forces, as `cpmsim identify --json`: data is a CSV path (t, x, y, z, F_x, F_y, F_z), a "
        "SimulationResult or a dict of t (N,) [s], q (N, 3) [m] and F (N, 3) [N]; scenario gives "
        "the robot's geometry, posture and gravity (default: Tables 1-2). cutoff [Hz], holdout "
        "(the fraction kept at the end for cross-validation), min_speed [m/s], zoh (forces held "
        "between samples) as the CLI's options. GIL released.");
  m.def("train_anfis", &train_anfis_py, py::arg("data"), py::arg("output"),
        py::arg("inputs") = "positions", py::arg("membership") = 2,
        py::arg("velocity_membership") = 2, py::arg("ridge") = 1e-3, py::arg("epochs") = 100,
        py::arg("cutoff") = 20.0, py::arg("holdout") = 0.2, py::arg("evaluate") = py::list(),
        "The ANFIS feedforward of controller.type = 'anfis_pd', trained on measurements, as "
        "`cpmsim train-anfis --json` (docs/control.md): data as identify() takes it (a CSV path, "
        "a SimulationResult or a dict of t, q, F); the model file (cpmsim-anfis/1) is written "
        "to output, for controller.anfis_model. inputs 'positions' or 'joint', membership "
        "Gaussians per premise input (1-9), velocity_membership (0-9), ridge (>= 0), epochs, "
        "cutoff [Hz], holdout (the fraction at the end kept for validation). evaluate: "
        "scenarios (or paths) whose trajectory the feedforward is checked along against their "
        "plant ('evaluations', RMS and max errors [N]). GIL released.");
  m.def("validate", &validate_py, py::arg("scenario"), py::arg("controller") = "all",
        "Cross-validation against MuJoCo, as `cpmsim validate --json` (docs/mujoco-validation.md): "
        "'inverse_dynamics' (lumped and rod link 2), 'forward' runs of the four laws "
        "(controller='all') or the scenario's ('scenario'), 'sensitivity' to MuJoCo's settings, "
        "'friction' with [plant.friction], and the verdict 'agree'. GIL released.");
  m.def("tune", &tune_py, py::arg("scenario"), py::arg("controller") = "all",
        py::arg("objective") = "paper", py::arg("spec") = py::none(), py::arg("tolerance") = 1e-3,
        py::arg("round_gains") = true, py::arg("threads") = 0u, py::arg("min_gain_margin") = 2.0,
        py::arg("min_delay_margin") = 2.0,
        "Gain tuning (study/tuning.hpp), as `cpmsim tune --json`: a dict with the same keys "
        "(wall_time is this call's), each result with its gain_margin and delay_margin [s]. Every "
        "search keeps the gains x min_gain_margin and min_delay_margin control periods of added "
        "delay stable. GIL released; threads: 0 = one per hardware thread.");
  m.def("postures", &postures_py, py::arg("scenario"), py::arg("tune") = false, py::arg("threads") = 0u,
        "The scenario's controller on the 8 postures, as `cpmsim postures --json` (tune: gains "
        "tuned per posture, --tune).");
  m.def("feasibility", &feasibility_py, py::arg("scenario"),
        "Inverse dynamics along the trajectory under the force limit, as `cpmsim feasibility --json`.");
  m.def("retime", &retime_py, py::arg("scenario"), py::arg("margin") = 0.1, py::arg("grid") = 200,
        py::arg("robot") = "plant",
        "The time-optimal timing of the scenario's path within max_force x (1 - margin) and "
        "[actuators] max_speed, as `cpmsim retime --json` (docs/retime.md): optimal_duration, "
        "written_duration, uniform_duration [s], limiting_actuator, the check and the grid; "
        "'retimed_scenario' is the scenario with the retimed trajectory (a Scenario for "
        "simulate()). robot: 'plant' (the robot simulated, with its friction) or 'model'.");
  m.def("size", &size_py, py::arg("scenario"), py::arg("spec") = py::none(), py::arg("step") = 0.5,
        py::arg("runs") = 0, py::arg("quantile") = 0.95, py::arg("seed") = 1, py::arg("threads") = 0u,
        "The smallest max_force [N] (on a grid of `step` N) with which the scenario meets its "
        "error spec [m] with a healthy run, or in a share `quantile` of `runs` robots drawn from "
        "[uncertainty], as `cpmsim size --json`: 'max_force', 'at' and 'below' (the runs at it "
        "and one step lower), 'needed_speed' [m/s], every probe. GIL released.");
  m.def("stability", &stability_py, py::arg("scenario"), py::arg("points") = 50,
        py::arg("margins") = true,
        "Frozen-time linear stability of the closed loop at `points` times along the trajectory, "
        "as `cpmsim stability --json`: 'stable', 'gain_margin' (a factor on every feedback "
        "gain; None above 1e6), 'delay_margin' [s] (None: unbounded), 'worst' and 'results' "
        "(one dict a point: time [s], spectral_radius or max_real_part [1/s], "
        "rk4_amplification, margins). margins=False skips the margins.");
}

}  // namespace cpmsim::python
