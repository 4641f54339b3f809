#include "cpmsim/study/study.hpp"

#include "cpmsim/study/health.hpp"

#include <algorithm>
#include <atomic>
#include <optional>
#include <string>
#include <map>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/sim/lanes.hpp"
#include "cpmsim/study/progress.hpp"

namespace cpmsim {

namespace {

std::string number(double v) { return fmt::format("{}", v); }

std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the results file", path.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool looks_json(const std::string& text) {
  const std::size_t i = text.find_first_not_of(" \t\r\n");
  return i != std::string::npos && text[i] == '{';
}

// The metrics before the actuators' sizing figures in study_metric_names (each actuator's are
// the first kRunSizingFigures of sizing_names: those over the run).
constexpr std::size_t kBaseMetrics = 6;

double metric(const Metrics& m, double peak_requested, std::size_t i) {
  if (i >= kBaseMetrics) {
    const std::size_t j = i - kBaseMetrics;
    return sizing_value(m.actuators[j / kRunSizingFigures], j % kRunSizingFigures);
  }
  switch (i) {
    case 0: return m.position_rsme;
    case 1: return m.velocity_rsme;
    case 2: return m.max_position_error_after_settle;
    case 3: return m.peak_force;
    case 4: return m.saturated_fraction;
    default: return peak_requested;
  }
}

void set_sizing(ActuatorSizing& a, std::size_t k, double v) {
  double* fields[kRunSizingFigures] = {&a.peak_force,  &a.rms_force,  &a.peak_requested_force,
                                    &a.rms_requested_force, &a.peak_speed, &a.peak_power,
                                    &a.positive_work, &a.net_work};
  *fields[k] = v;
}

void set_metric(StudyOutcome& o, std::size_t i, double v) {
  if (i >= kBaseMetrics) {
    const std::size_t j = i - kBaseMetrics;
    set_sizing(o.metrics.actuators[j / kRunSizingFigures], j % kRunSizingFigures, v);
    return;
  }
  switch (i) {
    case 0: o.metrics.position_rsme = v; break;
    case 1: o.metrics.velocity_rsme = v; break;
    case 2: o.metrics.max_position_error_after_settle = v; break;
    case 3: o.metrics.peak_force = v; break;
    case 4: o.metrics.saturated_fraction = v; break;
    default: o.peak_requested_force = v; break;
  }
}

bool has_metrics(const StudyOutcome& o) { return o.status != "invalid" && o.status != "error"; }

double parse_double(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) {
    throw InputError(fmt::format("{}: '{}' is not a number", what, s));
  }
  return v;
}

std::size_t parse_index(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || s[0] == '-') {
    throw InputError(fmt::format("{}: job '{}' is not an index", what, s));
  }
  return static_cast<std::size_t>(v);
}

std::vector<std::size_t> point_indices(const StudyPlan& plan, std::size_t point) {
  std::vector<std::size_t> idx;
  for (const StudyDimension& d : plan.dimensions) {
    idx.push_back(point % d.values.size());
    point /= d.values.size();
  }
  return idx;
}

std::vector<Override> point_overrides(const StudyPlan& plan, std::size_t point) {
  std::vector<Override> o = plan.overrides;
  const std::vector<std::size_t> idx = point_indices(plan, point);
  for (std::size_t k = 0; k < plan.dimensions.size(); ++k) {
    const StudyDimension& d = plan.dimensions[k];
    const std::string& v = d.values[idx[k]];
    o.push_back(make_override(d.key, v, fmt::format("{} {}={}", d.flag, d.key, v)));
  }
  return o;
}

const Uncertainty& point_uncertainty(const StudyPlan& plan, std::size_t point, Uncertainty& buf) {
  if (!plan.draws_per_point) return plan.base.uncertainty;
  buf = parse_scenario(plan.text, plan.source, point_overrides(plan, point), false).uncertainty;
  return buf;
}

}  // namespace

const std::vector<std::string>& study_metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"position_rsme", "velocity_rsme",
                                  "max_position_error_after_settle", "peak_force",
                                  "saturated_fraction", "peak_requested_force"};
    for (const char* axis : {"x", "y", "z"}) {
      for (std::size_t k = 0; k < kRunSizingFigures; ++k) {
        n.push_back(std::string(axis) + "." + sizing_names()[k]);
      }
    }
    return n;
  }();
  return names;
}

nlohmann::json& study_row_value(nlohmann::json& row, const std::string& name) {
  const std::size_t dot = name.find('.');
  if (dot == std::string::npos) return row[name];
  return row["actuators"][name.substr(0, dot)][name.substr(dot + 1)];
}

const nlohmann::json& study_row_value(const nlohmann::json& row, const std::string& name) {
  const std::size_t dot = name.find('.');
  if (dot == std::string::npos) return row.at(name);
  return row.at("actuators").at(name.substr(0, dot)).at(name.substr(dot + 1));
}

StudyPlan plan_study(std::string text, std::string source, std::vector<Override> overrides,
                     std::vector<StudyDimension> dimensions, std::size_t runs, std::uint64_t seed) {
  StudyPlan plan;
  plan.text = std::move(text);
  plan.source = std::move(source);
  plan.overrides = std::move(overrides);
  plan.dimensions = std::move(dimensions);
  plan.runs = runs;
  plan.seed = seed;
  for (const StudyDimension& d : plan.dimensions) {
    if (d.values.empty()) throw InputError(fmt::format("{} {}: no values", d.flag, d.key));
    if (!d.key.empty() && d.key.rfind("uncertainty", 0) == 0) plan.draws_per_point = true;
  }
  // The base with every dimension at its first value, then each value in turn.
  plan.base = parse_scenario(plan.text, plan.source, point_overrides(plan, 0), true);
  for (std::size_t k = 0; k < plan.dimensions.size(); ++k) {
    // A value of a key that cannot move the reach differs from the base only in what reading
    // checks: its trajectory check would repeat the base's (800 values cost 1.8 s of a sweep's
    // start otherwise, on every MPI rank).
    ScenarioChecks checks;
    checks.uncertainty = plan.draws_per_point;
    checks.reachability = !key_keeps_reachability(plan.dimensions[k].key);
    for (std::size_t v = 1; v < plan.dimensions[k].values.size(); ++v) {
      std::size_t point = v;
      for (std::size_t j = 0; j < k; ++j) point *= plan.dimensions[j].values.size();
      // What the value changes beyond its key (a controller.type dropping the file's gains) is
      // said once, as for the base's.
      for (std::string& note :
           parse_scenario(plan.text, plan.source, point_overrides(plan, point), checks).notes) {
        if (std::find(plan.base.notes.begin(), plan.base.notes.end(), note) == plan.base.notes.end()) {
          plan.base.notes.push_back(std::move(note));
        }
      }
    }
  }
  bool keeps = !plan.draws_per_point;
  for (const StudyDimension& d : plan.dimensions) keeps = keeps && key_keeps_reachability(d.key);
  if (runs > 0) {
    for (const Distribution& u : plan.base.uncertainty.entries) {
      keeps = keeps && key_keeps_reachability(u.key);
    }
  }
  plan.check_reachability_per_job = !keeps;
  if (runs > 0 && plan.base.uncertainty.empty() && !plan.draws_per_point) {
    throw InputError(fmt::format("--runs {}: {} has no [uncertainty] section to draw from",
                                 runs, plan.source));
  }
  for (const Distribution& u : plan.base.uncertainty.entries) {
    for (const StudyDimension& d : plan.dimensions) {
      if (runs > 0 && parse_key_path(d.key, d.flag) == parse_key_path(u.key, u.origin)) {
        throw InputError(fmt::format("{} {}: the key is also drawn from [uncertainty] ({}); the "
                                     "draws would replace the swept values",
                                     d.flag, d.key, u.origin));
      }
    }
  }
  return plan;
}

std::size_t study_points(const StudyPlan& plan) {
  std::size_t n = 1;
  for (const StudyDimension& d : plan.dimensions) n *= d.values.size();
  return n;
}

std::size_t study_jobs(const StudyPlan& plan) {
  return study_points(plan) * std::max<std::size_t>(plan.runs, 1);
}

std::vector<std::string> study_draw_keys(const StudyPlan& plan, std::size_t job) {
  std::vector<std::string> keys;
  if (plan.runs == 0) return keys;
  Uncertainty buf;
  for (const Distribution& d : point_uncertainty(plan, job / plan.runs, buf).entries) keys.push_back(d.key);
  return keys;
}

std::vector<Override> study_job_overrides(const StudyPlan& plan, std::size_t job,
                                          std::vector<double>* draws) {
  const std::size_t runs = std::max<std::size_t>(plan.runs, 1);
  const std::size_t point = job / runs;
  std::vector<Override> o = point_overrides(plan, point);
  if (plan.runs == 0) return o;
  const std::size_t run = job % runs;
  Uncertainty buf;
  const Uncertainty& u = point_uncertainty(plan, point, buf);
  const std::vector<double> x = u.draw(plan.seed, run);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Distribution& d = u.entries[i];
    if (draws != nullptr) draws->push_back(x[i]);
    const std::string v = toml_float(x[i]);
    o.push_back(make_override(
        d.key, v, fmt::format("{} ([uncertainty] \"{}\", run {} drew {})", d.origin, d.key, run, v)));
  }
  return o;
}

namespace {

Scenario study_job_scenario(const StudyPlan& plan, std::size_t job) {
  ScenarioChecks checks;
  checks.uncertainty = false;
  checks.reachability = plan.check_reachability_per_job;
  return parse_scenario(plan.text, plan.source, study_job_overrides(plan, job), checks);
}

// What a study keeps of a run of the job's scenario sc.
void keep_run(const Scenario& sc, const SimulationResult& r, StudyOutcome& out) {
  out.status = status_name(r.status.code);
  if (!r.status.ok()) out.message = r.status.message();
  out.metrics = r.metrics;
  out.peak_requested_force = r.peak_requested_force;
  out.health = assess_health(sc, r).label();
}

// The job's outcome from its scenario, or from the exception its reading or its run threw.
template <class F>
StudyOutcome study_outcome(F&& f) {
  StudyOutcome out;
  out.ran = true;
  try {
    f(out);
  } catch (const InputError& e) {
    out.status = "invalid";
    out.message = e.what();
  } catch (const std::exception& e) {
    out.status = "error";
    out.message = e.what();
  }
  return out;
}

// Whether every job of the plan has the base's trajectory and step plan (no swept or drawn key
// of [trajectory], [simulation] or [sensors], no [uncertainty] of its own per point): the
// condition for its runs to share lanes.
bool jobs_share_plan(const StudyPlan& plan) {
  if (plan.draws_per_point) return false;
  const auto moves_plan = [](const std::string& key) {
    for (const char* table : {"trajectory", "simulation", "sensors"}) {
      const std::size_t n = std::char_traits<char>::length(table);
      if (key.compare(0, n, table) == 0 && (key.size() == n || key[n] == '.')) return true;
    }
    return false;
  };
  for (const StudyDimension& d : plan.dimensions) {
    if (moves_plan(d.key)) return false;
  }
  if (plan.runs > 0) {
    for (const Distribution& d : plan.base.uncertainty.entries) {
      if (moves_plan(d.key)) return false;
    }
  }
  return true;
}

}  // namespace

StudyOutcome run_study_job(const StudyPlan& plan, std::size_t job, SimulationResult* result) {
  return study_outcome([&](StudyOutcome& out) {
    const Scenario sc = study_job_scenario(plan, job);
    SimulationResult r = simulate(job_from_scenario(sc),
                                  result != nullptr ? Recording::trace : Recording::metrics);
    keep_run(sc, r, out);
    if (result != nullptr) *result = std::move(r);
  });
}

int study_lane_width(const StudyPlan& plan, const BatchOptions& options) {
  if (options.lanes == 1) return 1;
  if (options.lanes == 0) return jobs_share_plan(plan) ? lane_width_available() : 1;
  if (!lane_width_supported(options.lanes)) {
    throw InputError(fmt::format("--lanes {}: this machine runs lanes of {} (1 = one run at a "
                                 "time, 4 with AVX2, 8 with AVX-512F; 0 = the widest)",
                                 options.lanes, lane_width_available() >= 8 ? "1, 4 or 8"
                                 : lane_width_available() >= 4 ? "1 or 4" : "1"),
                     "--lanes");
  }
  return jobs_share_plan(plan) ? options.lanes : 1;
}

std::string study_job_lanes_unsupported(const StudyPlan& plan, std::size_t job) {
  try {
    return lanes_unsupported(job_from_scenario(study_job_scenario(plan, job)));
  } catch (const std::exception&) {
    return {};  // the job's run reports what is wrong with it
  }
}

std::size_t run_study(const StudyPlan& plan, const std::vector<std::size_t>& jobs,
                      std::vector<StudyOutcome>& outcomes, const BatchOptions& options,
                      const std::function<void(std::size_t)>& done) {
  outcomes.resize(study_jobs(plan));
  const int width = study_lane_width(plan, options);
  if (width <= 1) {
    return parallel_for(
        jobs.size(),
        [&](std::size_t i) {
          outcomes[jobs[i]] = run_study_job(plan, jobs[i]);
          if (done) done(jobs[i]);
        },
        options);
  }
  // Lanes: the jobs in consecutive groups of `width`, each group one task of the pool. In a
  // group, the jobs the lanes take (lanes_unsupported, and the law of the group's first,
  // lanes_incompatible) run together; the others, and all of a group whose lanes refuse to start
  // (an invalid run), one at a time as above. A lane's run is the scalar run's bits
  // (sim/lanes.hpp), so the outcomes are the same whatever the width.
  const std::size_t w = static_cast<std::size_t>(width);
  const std::size_t groups = (jobs.size() + w - 1) / w;
  // The bar counts jobs: the pool's tasks are groups, so it is advanced here.
  Progress own(stderr);
  Progress* bar = options.overall;
  if (bar == nullptr && options.progress && own.enabled()) {
    own.begin(jobs.size());
    bar = &own;
  }
  BatchOptions pool = options;
  pool.overall = nullptr;
  pool.progress = false;
  pool.job_label = nullptr;
  std::atomic<std::size_t> ran{0};
  const auto finished = [&](std::size_t job) {
    if (done) done(job);
    ran.fetch_add(1);
    if (bar != nullptr) bar->advance();
  };
  parallel_for(
      groups,
      [&](std::size_t g) {
        const std::size_t first = g * w;
        const std::size_t count = std::min(w, jobs.size() - first);
        std::vector<Scenario> scenarios;
        std::vector<BatchJob> lane_jobs;
        std::vector<std::size_t> lane_of;  // the study job of each lane
        nlohmann::json lane_plan;           // their trajectory, [simulation] and [sensors]
        scenarios.reserve(count);
        for (std::size_t i = first; i < first + count; ++i) {
          if (bar != nullptr && options.job_label && bar->enabled()) {
            bar->set_label(options.job_label(i));
          }
          const std::size_t job = jobs[i];
          bool in_lanes = false;
          outcomes[job] = study_outcome([&](StudyOutcome& out) {
            Scenario sc = study_job_scenario(plan, job);
            BatchJob j = job_from_scenario(sc);
            in_lanes = lanes_unsupported(j).empty();
            if (in_lanes) {
              // The reference and the step plan, as the scenario writes them out: the lanes'
              // (the plan's keys have told they are the base's; this holds each job to it).
              const nlohmann::json js = scenario_to_json(sc);
              nlohmann::json key = {js.value("trajectory", nlohmann::json()),
                                    js.value("simulation", nlohmann::json()),
                                    js.value("sensors", nlohmann::json())};
              if (lane_jobs.empty()) {
                lane_plan = std::move(key);
              } else {
                in_lanes = key == lane_plan &&
                           lanes_incompatible(lane_run_from(lane_jobs.front()), lane_run_from(j))
                               .empty();
              }
            }
            if (in_lanes) {
              scenarios.push_back(std::move(sc));
              lane_jobs.push_back(std::move(j));
              lane_of.push_back(job);
            } else {
              keep_run(sc, simulate(j), out);  // as run_study_job
            }
          });
          if (!in_lanes) finished(job);
        }
        if (lane_jobs.empty()) return;
        std::vector<LaneRun> runs;
        for (const BatchJob& j : lane_jobs) runs.push_back(lane_run_from(j));
        bool started = false;
        std::optional<LaneSimulator> sim;
        try {
          sim.emplace(lane_jobs.front().trajectory, lane_jobs.front().options, width);
          sim->set_recording(Recording::metrics);  // what keep_run reads
          sim->start(runs.data(), static_cast<int>(runs.size()));
          started = true;
        } catch (const std::exception&) {
          started = false;
        }
        for (std::size_t l = 0; l < lane_jobs.size(); ++l) {
          const std::size_t job = lane_of[l];
          if (!started) {
            outcomes[job] = run_study_job(plan, job);
          } else {
            if (l == 0) sim->run();
            outcomes[job] = study_outcome([&](StudyOutcome& out) {
              keep_run(scenarios[l], sim->result(static_cast<int>(l)), out);
            });
          }
          finished(job);
        }
      },
      pool);
  if (bar == &own) own.finish();
  return ran.load();
}

std::vector<std::size_t> study_shard(const StudyPlan& plan, std::size_t index, std::size_t count,
                                     const std::vector<StudyOutcome>& done) {
  std::vector<std::size_t> jobs;
  const std::size_t n = study_jobs(plan);
  for (std::size_t j = index; j < n; j += count) {
    if (j < done.size() && done[j].ran) continue;
    jobs.push_back(j);
  }
  return jobs;
}

namespace {

std::vector<std::string> csv_header(const StudyPlan& plan) {
  std::vector<std::string> h = {"job"};
  for (const StudyDimension& d : plan.dimensions) h.push_back(d.key);
  if (plan.runs > 0) {
    h.push_back("run");
    if (!plan.draws_per_point) {
      for (const Distribution& d : plan.base.uncertainty.entries) h.push_back(d.key);
    } else {
      h.push_back("draws");
    }
  }
  h.push_back("status");
  h.push_back("health");
  for (const std::string& m : study_metric_names()) h.push_back(m);
  h.push_back("message");
  return h;
}

std::string join_csv(const std::vector<std::string>& fields) {
  std::string s;
  for (std::size_t i = 0; i < fields.size(); ++i) s += (i > 0 ? "," : "") + csv_field(fields[i]);
  return s;
}

// The columns before status: job, values, [run, draws].
std::vector<std::string> csv_job_fields(const StudyPlan& plan, std::size_t job) {
  std::vector<std::string> f = {std::to_string(job)};
  const std::size_t runs = std::max<std::size_t>(plan.runs, 1);
  const std::vector<std::size_t> idx = point_indices(plan, job / runs);
  for (std::size_t k = 0; k < plan.dimensions.size(); ++k) f.push_back(plan.dimensions[k].values[idx[k]]);
  if (plan.runs > 0) {
    f.push_back(std::to_string(job % runs));
    std::vector<double> draws;
    study_job_overrides(plan, job, &draws);
    if (!plan.draws_per_point) {
      for (double d : draws) f.push_back(number(d));
    } else {
      std::string all;
      for (double d : draws) all += (all.empty() ? "" : " ") + number(d);
      f.push_back(all);
    }
  }
  return f;
}

nlohmann::json json_head(const StudyPlan& plan, const char* schema) {
  nlohmann::json j;
  j["schema"] = schema;
  j["scenario"] = plan.source;
  nlohmann::json o = nlohmann::json::array();
  for (const Override& x : plan.overrides) o.push_back(x.origin);
  j["overrides"] = o;
  nlohmann::json dims = nlohmann::json::array();
  for (const StudyDimension& d : plan.dimensions) {
    nlohmann::json values = nlohmann::json::array();
    for (const std::string& v : d.values) values.push_back(override_value_json(make_override(d.key, v, d.flag)));
    dims.push_back({{"key", d.key}, {"flag", d.flag}, {"values", values}});
  }
  j["dimensions"] = dims;
  j["order"] = "job = point x max(runs, 1) + run; the first dimension varies fastest";
  j["runs"] = plan.runs;
  j["seed"] = plan.seed;
  if (plan.runs > 0 && !plan.base.uncertainty.empty()) {
    j["uncertainty"] = scenario_to_json(plan.base)["uncertainty"];
  }
  j["jobs"] = study_jobs(plan);
  return j;
}

nlohmann::json json_row(const StudyPlan& plan, std::size_t job, const StudyOutcome& o) {
  nlohmann::json r;
  r["job"] = job;
  const std::size_t runs = std::max<std::size_t>(plan.runs, 1);
  const std::vector<std::size_t> idx = point_indices(plan, job / runs);
  nlohmann::json values = nlohmann::json::object();
  for (std::size_t k = 0; k < plan.dimensions.size(); ++k) {
    const StudyDimension& d = plan.dimensions[k];
    values[d.key] = override_value_json(make_override(d.key, d.values[idx[k]], d.flag));
  }
  r["values"] = values;
  if (plan.runs > 0) {
    r["run"] = job % runs;
    std::vector<double> draws;
    study_job_overrides(plan, job, &draws);
    const std::vector<std::string> keys = study_draw_keys(plan, job);
    nlohmann::json dj = nlohmann::json::object();
    for (std::size_t k = 0; k < keys.size(); ++k) dj[keys[k]] = draws[k];
    r["draws"] = dj;
  }
  r["status"] = o.status;
  r["health"] = o.health;
  r["message"] = o.message;
  const auto& names = study_metric_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    study_row_value(r, names[i]) =
        has_metrics(o) ? nlohmann::json(metric(o.metrics, o.peak_requested_force, i))
                       : nlohmann::json(nullptr);
  }
  return r;
}

}  // namespace

std::string study_csv_header(const StudyPlan& plan) { return join_csv(csv_header(plan)); }

std::string study_csv_row(const StudyPlan& plan, std::size_t job, const StudyOutcome& o) {
  const auto& names = study_metric_names();
  std::vector<std::string> f = csv_job_fields(plan, job);
  f.push_back(o.status);
  f.push_back(o.health);
  for (std::size_t i = 0; i < names.size(); ++i) {
    f.push_back(has_metrics(o) ? number(metric(o.metrics, o.peak_requested_force, i)) : "");
  }
  f.push_back(o.message);
  return join_csv(f);
}

std::string study_csv(const StudyPlan& plan, const std::vector<StudyOutcome>& outcomes) {
  std::string s = study_csv_header(plan) + "\n";
  for (std::size_t j = 0; j < outcomes.size(); ++j) {
    if (outcomes[j].ran) s += study_csv_row(plan, j, outcomes[j]) + "\n";
  }
  return s;
}

void read_study_csv_rows(const StudyPlan& plan, const std::vector<std::string>& lines,
                         std::size_t first, const std::string& what,
                         std::vector<StudyOutcome>& outcomes) {
  const std::size_t n = study_jobs(plan);
  outcomes.resize(n);
  const auto& names = study_metric_names();
  const std::size_t columns = csv_header(plan).size();
  for (std::size_t l = first; l < lines.size(); ++l) {
    const std::vector<std::string> f = csv_split(lines[l]);
    const std::string where = fmt::format("{}:{}", what, l + 1);
    if (f.size() != columns) throw InputError(fmt::format("{}: expected {} columns", where, columns));
    const std::size_t job = parse_index(f[0], where);
    if (job >= n) throw InputError(fmt::format("{}: job {} is not this study's ({} jobs)", where, job, n));
    const std::vector<std::string> expect = csv_job_fields(plan, job);
    if (!std::equal(expect.begin(), expect.end(), f.begin())) {
      throw InputError(fmt::format("{}: job {} has other values than this study's", where, job));
    }
    StudyOutcome o;
    o.ran = true;
    std::size_t c = expect.size();
    o.status = f[c++];
    o.health = f[c++];
    for (std::size_t i = 0; i < names.size(); ++i, ++c) {
      if (!f[c].empty()) set_metric(o, i, parse_double(f[c], where));
    }
    o.message = f[c];
    outcomes[job] = o;
  }
}

nlohmann::json study_json(const StudyPlan& plan, const std::vector<StudyOutcome>& outcomes,
                          const char* schema) {
  nlohmann::json j = json_head(plan, schema);
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    if (outcomes[k].ran) rows.push_back(json_row(plan, k, outcomes[k]));
  }
  j["results"] = rows;
  return j;
}

void read_study_results(const StudyPlan& plan, const std::filesystem::path& path,
                        std::vector<StudyOutcome>& outcomes) {
  const std::string text = read_text(path);
  const std::string what = path.string();
  const std::size_t n = study_jobs(plan);
  outcomes.resize(n);
  const auto& names = study_metric_names();
  if (looks_json(text)) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("{}: not a results file ({})", what, e.what()));
    }
    nlohmann::json head = json_head(plan, j.value("schema", "").c_str());
    for (auto& [k, v] : head.items()) {
      if (!j.contains(k) || j[k] != v) {
        throw InputError(fmt::format("{}: a results file of another study (its \"{}\" differs)", what, k));
      }
    }
    for (const nlohmann::json& r : j.at("results")) {
      const std::size_t job = r.at("job").get<std::size_t>();
      if (job >= n || json_row(plan, job, StudyOutcome{true, r.at("status"), "", {}, 0.0, ""})["values"] != r.at("values")) {
        throw InputError(fmt::format("{}: job {} is not this study's", what, job));
      }
      StudyOutcome o;
      o.ran = true;
      o.status = r.at("status").get<std::string>();
      o.health = r.at("health").get<std::string>();
      o.message = r.at("message").get<std::string>();
      for (std::size_t i = 0; i < names.size(); ++i) {
        const nlohmann::json& v = study_row_value(r, names[i]);
        if (!v.is_null()) set_metric(o, i, v.get<double>());
      }
      outcomes[job] = o;
    }
    return;
  }
  const std::vector<std::string> lines = split_lines(text);
  if (lines.empty() || lines[0] != study_csv_header(plan)) {
    throw InputError(fmt::format("{}: a results file of another study (its header is not '{}')",
                                 what, study_csv_header(plan)));
  }
  read_study_csv_rows(plan, lines, 1, what, outcomes);
}

std::string merge_study_files(const std::vector<std::filesystem::path>& paths,
                              std::vector<std::size_t>* missing) {
  if (paths.empty()) throw InputError("merge: no files");
  const std::string first = read_text(paths[0]);
  if (looks_json(first)) {
    nlohmann::json head;
    std::map<std::size_t, nlohmann::json> rows;
    for (const auto& p : paths) {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(read_text(p));
      } catch (const nlohmann::json::exception& e) {
        throw InputError(fmt::format("{}: not a JSON results file ({})", p.string(), e.what()));
      }
      if (!j.is_object() || !j.contains("results") || !j.contains("jobs")) {
        throw InputError(fmt::format("{}: not a results file of sweep or montecarlo", p.string()));
      }
      nlohmann::json h = j;
      h.erase("results");
      h.erase("summary");
      if (head.is_null()) {
        head = h;
      } else if (h != head) {
        throw InputError(fmt::format("{}: a results file of another study than {}", p.string(),
                                     paths[0].string()));
      }
      for (const nlohmann::json& r : j["results"]) {
        const std::size_t job = r.at("job").get<std::size_t>();
        auto [it, inserted] = rows.emplace(job, r);
        if (!inserted && it->second != r) {
          throw InputError(fmt::format("{}: job {} differs from the same job in another file", p.string(), job));
        }
      }
    }
    nlohmann::json out = head;
    nlohmann::json results = nlohmann::json::array();
    for (auto& [job, r] : rows) results.push_back(r);
    const std::size_t n = head["jobs"].get<std::size_t>();
    if (missing != nullptr) {
      for (std::size_t k = 0; k < n; ++k) if (rows.count(k) == 0) missing->push_back(k);
    }
    if (head.value("schema", "") == std::string(json_schema::montecarlo)) {
      // The summary of the merged rows, with the spec the shards used.
      nlohmann::json spec = nlohmann::json::parse(read_text(paths[0])).at("summary").at("spec");
      out["summary"] = summarize_study_rows(results, spec.is_null() ? std::nullopt
                                                                    : std::optional<double>(spec.get<double>()));
      // summary goes before results, as montecarlo writes it.
    }
    out["results"] = results;
    return out.dump(2) + "\n";
  }
  std::string header;
  std::map<std::size_t, std::string> rows;
  for (const auto& p : paths) {
    const std::vector<std::string> lines = split_lines(read_text(p));
    if (lines.empty()) throw InputError(fmt::format("{}: empty, not a results file", p.string()));
    if (header.empty()) {
      header = lines[0];
    } else if (lines[0] != header) {
      throw InputError(fmt::format("{}: a results file of another study than {} (other columns)",
                                   p.string(), paths[0].string()));
    }
    for (std::size_t l = 1; l < lines.size(); ++l) {
      const std::size_t job = parse_index(csv_split(lines[l])[0], fmt::format("{}:{}", p.string(), l + 1));
      auto [it, inserted] = rows.emplace(job, lines[l]);
      if (!inserted && it->second != lines[l]) {
        throw InputError(fmt::format("{}:{}: job {} differs from the same job in another file",
                                     p.string(), l + 1, job));
      }
    }
  }
  std::string out = header + "\n";
  std::size_t expect = 0;
  for (auto& [job, line] : rows) {
    if (missing != nullptr) for (; expect < job; ++expect) missing->push_back(expect);
    expect = job + 1;
    out += line + "\n";
  }
  return out;
}

nlohmann::json summarize_runs(const std::vector<std::string>& statuses,
                              const std::vector<std::vector<double>>& values,
                              const std::vector<std::string>& names) {
  const std::size_t total = statuses.size();
  std::size_t ok = 0, stopped = 0, invalid = 0;
  std::vector<std::vector<double>> by_metric(names.size());
  for (std::size_t r = 0; r < total; ++r) {
    const std::string& status = statuses[r];
    if (status == "ok") {
      ++ok;
      for (std::size_t i = 0; i < names.size(); ++i) by_metric[i].push_back(values[r][i]);
    } else if (status == "invalid" || status == "error") {
      ++invalid;
    } else {
      ++stopped;
    }
  }
  const auto share = [&](std::size_t k) {
    return total > 0 ? nlohmann::json(static_cast<double>(k) / static_cast<double>(total))
                     : nlohmann::json(nullptr);
  };
  nlohmann::json s;
  s["runs"] = total;
  s["ok"] = ok;
  s["stopped"] = share(stopped);
  s["invalid"] = share(invalid);
  nlohmann::json metrics = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<double>& v = by_metric[i];
    nlohmann::json m;
    m["n"] = v.size();
    if (v.empty()) {
      for (const char* k : {"mean", "sd", "p5", "p50", "p95", "min", "max"}) m[k] = nullptr;
    } else {
      double mean = 0.0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      double ss = 0.0;
      for (double x : v) ss += (x - mean) * (x - mean);
      std::sort(v.begin(), v.end());
      const auto pct = [&](double p) {
        const double h = (static_cast<double>(v.size()) - 1.0) * p;
        const std::size_t lo = static_cast<std::size_t>(std::floor(h));
        const std::size_t hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
      };
      m["mean"] = mean;
      m["sd"] = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
      m["p5"] = pct(0.05);
      m["p50"] = pct(0.5);
      m["p95"] = pct(0.95);
      m["min"] = v.front();
      m["max"] = v.back();
    }
    metrics[names[i]] = m;
  }
  s["metrics"] = metrics;
  return s;
}

double rank_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 3) return std::numeric_limits<double>::quiet_NaN();
  const auto ranks = [n](const std::vector<double>& v) {
    std::vector<std::size_t> idx(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    std::vector<double> r(n);
    for (std::size_t i = 0; i < n;) {
      std::size_t j = i;
      while (j + 1 < n && v[idx[j + 1]] == v[idx[i]]) ++j;
      const double mid = 0.5 * static_cast<double>(i + j) + 1.0;
      for (std::size_t k = i; k <= j; ++k) r[idx[k]] = mid;
      i = j + 1;
    }
    return r;
  };
  const std::vector<double> rx = ranks(x), ry = ranks(y);
  const double mean = 0.5 * static_cast<double>(n + 1);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  if (!(sxx > 0.0) || !(syy > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

nlohmann::json rank_correlation_table(const std::vector<std::string>& statuses,
                                      const std::vector<std::vector<double>>& values,
                                      const std::vector<std::string>& names,
                                      const std::vector<std::vector<double>>& draws,
                                      const std::vector<std::string>& keys) {
  nlohmann::json table = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size(); ++i) {
    nlohmann::json row = nlohmann::json::object();
    for (std::size_t k = 0; k < keys.size(); ++k) {
      std::vector<double> x, y;
      for (std::size_t r = 0; r < statuses.size(); ++r) {
        if (statuses[r] != "ok" || k >= draws[r].size()) continue;
        x.push_back(draws[r][k]);
        y.push_back(values[r][i]);
      }
      const double rho = rank_correlation(x, y);
      row[keys[k]] = std::isfinite(rho) ? nlohmann::json(rho) : nlohmann::json(nullptr);
    }
    table[names[i]] = row;
  }
  return table;
}

nlohmann::json summarize_study_rows(const nlohmann::json& rows, std::optional<double> spec) {
  const auto& names = study_metric_names();
  std::vector<std::string> statuses;
  std::vector<std::vector<double>> values;
  std::size_t meeting = 0, healthy = 0, unhealthy_meeting = 0;
  std::map<std::string, std::size_t> violations;
  // An invalid draw's key: of the row's drawn keys, the one its message names first (the
  // reader's message names the key it refused); "other" when it names none.
  std::map<std::string, std::size_t> invalid_keys;
  // The drawn values of each row, in the order of the first row's draws.
  std::vector<std::string> keys;
  std::vector<std::vector<double>> draws;
  for (const nlohmann::json& r : rows) {
    if (keys.empty() && r.contains("draws")) {
      for (const auto& [k, value] : r.at("draws").items()) {
        (void)value;
        keys.push_back(k);
      }
    }
    std::vector<double> d;
    for (const std::string& k : keys) {
      if (!r.contains("draws") || !r.at("draws").contains(k)) break;
      d.push_back(r.at("draws").at(k).get<double>());
    }
    draws.push_back(std::move(d));
    statuses.push_back(r.at("status").get<std::string>());
    if (statuses.back() == "invalid" && r.contains("draws")) {
      const std::string message = r.value("message", std::string());
      std::string key = "other";
      std::size_t first = std::string::npos;
      for (const auto& [k, value] : r.at("draws").items()) {
        (void)value;
        const std::size_t at = message.find(k);
        if (at < first) {
          first = at;
          key = k;
        }
      }
      ++invalid_keys[key];
    }
    const std::string health = r.value("health", std::string());
    const bool is_healthy = health == "healthy";
    if (is_healthy) ++healthy;
    if (!is_healthy && !health.empty()) {
      std::size_t from = 0;
      for (;;) {
        const std::size_t plus = health.find('+', from);
        ++violations[health.substr(from, plus == std::string::npos ? std::string::npos : plus - from)];
        if (plus == std::string::npos) break;
        from = plus + 1;
      }
    }
    std::vector<double> v;
    if (statuses.back() == "ok") {
      for (const std::string& n : names) v.push_back(study_row_value(r, n).get<double>());
      if (spec && r.at("max_position_error_after_settle").get<double>() < *spec) {
        // A run meets the spec only when it is healthy (health.hpp).
        (is_healthy ? meeting : unhealthy_meeting) += 1;
      }
    }
    values.push_back(std::move(v));
  }
  nlohmann::json s = summarize_runs(statuses, values, names);
  const std::size_t total = rows.size();
  const auto share = [&](std::size_t k) {
    return total > 0 ? nlohmann::json(static_cast<double>(k) / static_cast<double>(total))
                     : nlohmann::json(nullptr);
  };
  s["healthy"] = share(healthy);
  nlohmann::json v = nlohmann::json::object();
  for (const auto& [name, n] : violations) v[name] = share(n);
  s["unhealthy"] = v;
  nlohmann::json ik = nlohmann::json::object();
  for (const auto& [key, n] : invalid_keys) ik[key] = share(n);
  s["invalid_by_key"] = ik;
  if (!keys.empty()) s["rank_correlation"] = rank_correlation_table(statuses, values, names, draws, keys);
  s["spec"] = spec ? nlohmann::json(*spec) : nlohmann::json(nullptr);
  s["meeting_spec"] = spec ? share(meeting) : nlohmann::json(nullptr);
  s["unhealthy_within_spec"] = spec ? share(unhealthy_meeting) : nlohmann::json(nullptr);
  return s;
}

}  // namespace cpmsim
