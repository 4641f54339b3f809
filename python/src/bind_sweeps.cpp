// The studies at scale for Python: sweep, montecarlo and merge, each returning the document of
// the CLI's --json (app/sweep_commands.cpp) as a dict. The study is the library's (plan_study,
// run_study, study_json, summarize_study_rows); the runs go with the GIL released, on `threads`
// threads, and Ctrl-C (KeyboardInterrupt) stops them between jobs.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <future>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "common.hpp"
#include "cpmsim/cpmsim.hpp"
#include "cpmsim/study/compare.hpp"
#include "simulation_types.hpp"

namespace cpmsim::python {

namespace {

// The base scenario's text and the name the CLI's JSON gives it: a Scenario's text and source,
// or a file's (path as given, as the CLI's argument).
std::pair<std::string, std::string> study_source(const py::handle& scenario) {
  if (py::isinstance<PyScenario>(scenario)) {
    const PyScenario& s = scenario.cast<const PyScenario&>();
    return {s.text, s.source};
  }
  std::filesystem::path path;
  try {
    path = scenario.cast<std::filesystem::path>();
  } catch (const py::cast_error&) {
    throw InputError(fmt::format("scenario = {}: expected a cpmsim.Scenario or the path of a "
                                 "scenario file",
                                 py::str(py::repr(scenario)).cast<std::string>()),
                     "scenario");
  }
  try {
    return {read_scenario_text(path), path.string()};
  } catch (const InputError& e) {
    throw InputError(e.what(), e.key().empty() ? "scenario" : e.key());
  }
}

void check_key(const std::string& key, const std::string& what) {
  try {
    parse_key_path(key, what);
  } catch (const InputError& e) {
    throw InputError(e.what(), key);
  }
}

// A Python value as an override's text: a str as the CLI takes it (a bare word is a string)
// when the TOML reader reads it as that same string, else quoted; anything else as TOML.
std::string value_text(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::str>(v)) {
    const std::string raw = v.cast<std::string>();
    try {
      if (!raw.empty() && override_value_json(make_override(key, raw, key)) == nlohmann::json(raw)) return raw;
    } catch (const InputError&) {
    }
  }
  return toml_literal(v, key);
}

// The values of one key: a list, tuple, array or other iterable of values; a str or a scalar is
// one value.
std::vector<std::string> values_of(const std::string& key, const py::handle& v) {
  std::vector<std::string> out;
  if (py::isinstance<py::str>(v) || py::isinstance<py::dict>(v) || !py::isinstance<py::iterable>(v)) {
    out.push_back(value_text(key, v));
  } else {
    for (const py::handle e : py::reinterpret_borrow<py::iterable>(v)) out.push_back(value_text(key, e));
  }
  if (out.empty()) throw InputError(fmt::format("set: {}: no values", key), key);
  return out;
}

std::string number_text(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) throw InputError(fmt::format("ranges: {}: a boolean is no number", key), key);
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  try {
    return fmt::format("{}", v.cast<double>());
  } catch (const py::cast_error&) {
    throw InputError(fmt::format("ranges: {} = {}: expected \"START:STOP:N\" or (start, stop, n)", key,
                                 py::str(py::repr(v)).cast<std::string>()),
                     key);
  }
}

// The dimensions of a sweep: set's keys (each "--set KEY=V1,V2,..."), then ranges' ("--range
// KEY=START:STOP:N", from the text or a (start, stop, n) sequence), in their order.
std::vector<StudyDimension> dimensions_of(const py::object& set, const py::object& ranges) {
  std::vector<StudyDimension> dims;
  if (!set.is_none()) {
    for (const auto& [k, v] : set.cast<py::dict>()) {
      StudyDimension d;
      d.key = py::str(k).cast<std::string>();
      d.flag = "--set";
      check_key(d.key, fmt::format("--set {}", d.key));
      d.values = values_of(d.key, v);
      dims.push_back(std::move(d));
    }
  }
  if (!ranges.is_none()) {
    for (const auto& [k, v] : ranges.cast<py::dict>()) {
      StudyDimension d;
      d.key = py::str(k).cast<std::string>();
      d.flag = "--range";
      std::string spec;
      if (py::isinstance<py::str>(v)) {
        spec = v.cast<std::string>();
      } else if (py::isinstance<py::sequence>(v) && py::len(v) == 3) {
        const py::sequence s = py::reinterpret_borrow<py::sequence>(v);
        spec = fmt::format("{}:{}:{}", number_text(s[0], d.key), number_text(s[1], d.key),
                           number_text(s[2], d.key));
      } else {
        throw InputError(fmt::format("ranges: {} = {}: expected \"START:STOP:N\" or (start, stop, n)",
                                     d.key, py::str(py::repr(v)).cast<std::string>()),
                         d.key);
      }
      const std::string what = fmt::format("--range {}={}", d.key, spec);
      check_key(d.key, what);
      try {
        d.values = range_values(spec, what);
      } catch (const InputError& e) {
        throw InputError(e.what(), d.key);
      }
      dims.push_back(std::move(d));
    }
  }
  return dims;
}

// The fixed overrides of montecarlo (the CLI's --set KEY=VALUE), each one value.
std::vector<Override> overrides_of(const py::object& set) {
  std::vector<Override> out;
  if (set.is_none()) return out;
  for (const auto& [k, v] : set.cast<py::dict>()) {
    const std::string key = py::str(k).cast<std::string>();
    check_key(key, fmt::format("--set {}", key));
    const std::string value = value_text(key, v);
    out.push_back(make_override(key, value, fmt::format("--set {}={}", key, value)));
  }
  return out;
}

std::size_t runs_of(const py::object& runs) {
  if (runs.is_none()) return 0;
  if (py::isinstance<py::bool_>(runs) || !py::isinstance<py::int_>(runs) || runs.cast<long long>() < 0) {
    throw InputError(fmt::format("runs = {}: expected a whole number >= 0 (Monte Carlo runs per "
                                 "point), or None",
                                 py::str(py::repr(runs)).cast<std::string>()),
                     "runs");
  }
  return runs.cast<std::size_t>();
}

// plan_study, its errors carrying the key at fault (the swept key they name, or "runs").
StudyPlan plan(std::string text, std::string source, std::vector<Override> fixed,
               std::vector<StudyDimension> dims, std::size_t runs, std::uint64_t seed) {
  const std::vector<StudyDimension> named = dims;
  try {
    py::gil_scoped_release release;
    return plan_study(std::move(text), std::move(source), std::move(fixed), std::move(dims), runs, seed);
  } catch (const InputError& e) {
    if (!e.key().empty()) throw;
    const std::string message = e.what();
    for (const StudyDimension& d : named) {
      if (message.rfind(d.flag + " " + d.key, 0) == 0) throw InputError(message, d.key);
    }
    if (message.rfind("--runs", 0) == 0) throw InputError(message, "runs");
    throw;
  }
}

// The scenario's notes (an override of controller.type dropping the file's gains), as the
// CLI's "cpmsim: note:" lines, as Python warnings.
void warn_notes(const StudyPlan& p) {
  for (const std::string& n : p.base.notes) {
    if (PyErr_WarnEx(PyExc_UserWarning, ("cpmsim: note: " + n).c_str(), 2) != 0) throw py::error_already_set();
  }
}

// Every job of the plan, GIL released, on `threads` threads. The calling thread waits and looks
// for signals every 0.1 s: on KeyboardInterrupt no new job starts, the running ones finish, and
// the exception is raised.
std::vector<StudyOutcome> run_all(const StudyPlan& p, unsigned threads, int lanes) {
  std::vector<StudyOutcome> outcomes(study_jobs(p));
  const std::vector<std::size_t> jobs = study_shard(p, 0, 1, outcomes);
  std::atomic<bool> cancel{false};
  BatchOptions batch;
  batch.threads = threads;
  batch.cancel = &cancel;
  batch.lanes = lanes;
  study_lane_width(p, batch);  // a width this machine cannot run: InputError, before any job
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::future<std::size_t> done =
        std::async(std::launch::async, [&] { return run_study(p, jobs, outcomes, batch); });
    while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        cancel.store(true);
        break;
      }
    }
    done.get();
  }
  if (interrupted) throw py::error_already_set();
  return outcomes;
}

py::dict sweep_py(const py::object& scenario, const py::object& set, const py::object& ranges,
                    const py::object& runs, std::uint64_t seed, unsigned threads, int lanes) {
  auto [text, source] = study_source(scenario);
  std::vector<StudyDimension> dims = dimensions_of(set, ranges);
  if (dims.empty()) {
    throw InputError("sweep: nothing to sweep; give set={KEY: [V1, V2, ...]} or "
                     "ranges={KEY: (START, STOP, N)}",
                     "set");
  }
  const StudyPlan p = plan(std::move(text), std::move(source), {}, std::move(dims), runs_of(runs), seed);
  warn_notes(p);
  const std::vector<StudyOutcome> outcomes = run_all(p, threads, lanes);
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = study_json(p, outcomes, json_schema::sweep);
  }
  return json_to_python(j);
}

py::dict montecarlo_py(const py::object& scenario, const py::object& runs_arg, std::uint64_t seed,
                         unsigned threads, std::optional<double> spec, const py::object& set,
                         int lanes) {
  const std::size_t runs = runs_of(runs_arg);
  if (runs == 0) throw InputError("montecarlo: --runs N (N >= 1) is required", "runs");
  auto [text, source] = study_source(scenario);
  const StudyPlan p = plan(std::move(text), std::move(source), overrides_of(set), {}, runs, seed);
  warn_notes(p);
  const std::vector<StudyOutcome> outcomes = run_all(p, threads, lanes);
  // As the CLI: without spec, the paper's for the law (none for computed torque).
  if (!spec) spec = paper_table3_row(p.base.controller.type).error_spec;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = study_json(p, outcomes, json_schema::montecarlo);
    j["summary"] = summarize_study_rows(j["results"], spec);
  }
  return json_to_python(j);
}

// cpmsim compare: every law on the scenario's plant (the overrides as the CLI's --set, with
// "LAW:KEY" for one law), GIL released; Ctrl-C as for the studies above.
py::dict compare_py(const py::object& scenario, const std::string& controllers, std::size_t runs,
                    std::uint64_t seed, unsigned threads, const py::object& set,
                    const std::string& anfis_model) {
  auto [text, source] = study_source(scenario);
  std::vector<Override> fixed;
  std::vector<LawOverride> per_law;
  if (!set.is_none()) {
    if (!py::isinstance<py::dict>(set)) {
      throw InputError("set: expected a dict {KEY: value} (KEY may be \"LAW:KEY\" for one law)", "set");
    }
    for (const auto& item : set.cast<py::dict>()) {
      const std::string key = py::str(item.first).cast<std::string>();
      const std::string argument = key + "=" + toml_literal(item.second, key);
      if (std::optional<LawOverride> o = parse_law_override(argument)) {
        per_law.push_back(std::move(*o));
      } else {
        fixed.push_back(parse_override(argument));
      }
    }
  }
  ComparePlan plan;
  {
    py::gil_scoped_release release;
    plan = plan_compare(std::move(text), std::move(source), std::move(fixed),
                        parse_compare_controllers(controllers), runs, seed, anfis_model, per_law);
  }
  for (const std::string& n : plan.notes) {
    if (PyErr_WarnEx(PyExc_UserWarning, ("cpmsim: note: " + n).c_str(), 1) != 0) throw py::error_already_set();
  }
  std::atomic<bool> cancel{false};
  BatchOptions batch;
  batch.threads = threads;
  batch.cancel = &cancel;
  bool interrupted = false;
  CompareResult result;
  {
    py::gil_scoped_release release;
    std::future<CompareResult> done =
        std::async(std::launch::async, [&] { return run_compare(plan, batch); });
    while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        cancel.store(true);
        break;
      }
    }
    result = done.get();
  }
  if (interrupted) throw py::error_already_set();
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = compare_json(plan, result);
  }
  return json_to_python(j);
}

py::object merge_py(const std::vector<std::filesystem::path>& files) {
  if (files.empty()) throw InputError("merge: give the results files to join", "files");
  std::vector<std::size_t> missing;
  std::string merged;
  {
    py::gil_scoped_release release;
    merged = merge_study_files(files, &missing);
  }
  if (!missing.empty()) {
    const std::string w = fmt::format("cpmsim: warning: merge: {} jobs are in none of the files (the "
                                      "first: {}); the study is incomplete",
                                      missing.size(), missing.front());
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  }
  const std::size_t first = merged.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && merged[first] == '{') return json_to_python(nlohmann::json::parse(merged));
  return py::str(merged);
}

}  // namespace

void bind_sweeps(py::module_& m) {
  m.def("compare", &compare_py, py::arg("scenario"), py::arg("controllers") = "all",
        py::arg("runs") = 0, py::arg("seed") = 1, py::arg("threads") = 0u, py::arg("set") = py::none(),
        py::arg("anfis_model") = "",
        "Every control law on the scenario's plant, as `cpmsim compare --json`: the paper's four "
        "without and with friction compensation, adaptive, sliding_mode and anfis_pd (controllers: "
        "'all', or a list as --controllers takes it, e.g. 'pd,computed_torque+fc'); with runs, "
        "each also on `runs` robots drawn from [uncertainty] (seed). set: {KEY: value} overrides, "
        "'LAW:KEY' for one law. scenario: a Scenario or a file's path. GIL released.");
  m.def("sweep", &sweep_py, py::arg("scenario"), py::arg("set") = py::none(),
        py::arg("ranges") = py::none(), py::arg("runs") = py::none(), py::arg("seed") = 1u,
        py::arg("threads") = 0u, py::arg("lanes") = 0,
        "The cartesian product of scenario keys, as `cpmsim sweep SCENARIO --set KEY=V1,V2,... "
        "--range KEY=START:STOP:N [--runs N --seed S] --json`: a dict with the same keys and "
        "numbers. scenario: a Scenario or a file's path. set: {key: [values]} (each value a "
        "number, string, list or dict, as Scenario.set takes it); ranges: {key: (start, stop, n)} "
        "or {key: 'START:STOP:N'}. The dimensions are set's keys, then ranges', in their order; "
        "the first varies fastest. runs: Monte Carlo draws from [uncertainty] per point. GIL "
        "released; threads: 0 = one per hardware thread; lanes: runs per batch of SIMD lanes, as the "
        "CLI's --lanes (0: the widest this CPU runs, 1: one at a time; the results do not depend "
        "on threads or lanes).");
  m.def("montecarlo", &montecarlo_py, py::arg("scenario"), py::arg("runs"), py::arg("seed") = 1u,
        py::arg("threads") = 0u, py::arg("spec") = py::none(), py::arg("set") = py::none(),
        py::arg("lanes") = 0,
        "Monte Carlo runs drawing the scenario's [uncertainty], as `cpmsim montecarlo SCENARIO "
        "--runs N --seed S [--spec M] [--set KEY=VALUE ...] --json`: a dict with the rows and the "
        "summary. spec: bound on max |e| after settle [m] (default: the paper's for the law); "
        "set: {key: value}, fixed overrides. GIL released; threads and lanes as in sweep.");
  m.def("merge", &merge_py, py::arg("files"),
        "Joins results files of one sweep or montecarlo (shards, resumed runs), as `cpmsim merge "
        "FILES -o OUT`: the merged JSON document as a dict, or the merged CSV text as a str.");
}

}  // namespace cpmsim::python
