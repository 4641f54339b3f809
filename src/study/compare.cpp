#include "cpmsim/study/compare.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"

namespace cpmsim {

double force_chattering(const Trace& trace, double settle_time) {
  double variation = 0.0;
  double first = 0.0, last = 0.0;
  bool started = false;
  for (std::size_t k = 0; k + 1 < trace.size(); ++k) {
    if (trace.t[k] < settle_time) continue;
    if (!started) first = trace.t[k];
    started = true;
    variation += (trace.force[k + 1] - trace.force[k]).cwiseAbs().sum();
    last = trace.t[k + 1];
  }
  return started && last > first ? variation / (last - first) : 0.0;
}

double force_rms(const Trace& trace) {
  if (trace.size() == 0) return 0.0;
  double sum = 0.0;
  for (const Eigen::Vector3d& f : trace.force) sum += f.squaredNorm();
  return std::sqrt(sum / static_cast<double>(trace.size()));
}

std::vector<std::string> parse_compare_controllers(const std::string& list) {
  std::vector<std::string> known;
  for (ControllerType t : kComparedControllers) known.emplace_back(controller_name(t));
  if (list == "all") return known;
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t comma = list.find(',', begin);
    const std::string name =
        list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string names;
      for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
      throw InputError(fmt::format("--controllers {}: '{}' is not a compared law; expected all or "
                                   "names separated by commas among: {}",
                                   list, name, names),
                       "--controllers");
    }
    if (std::find(out.begin(), out.end(), name) != out.end()) {
      throw InputError(fmt::format("--controllers {}: '{}' is given twice", list, name),
                       "--controllers");
    }
    out.push_back(name);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return out;
}

ComparePlan plan_compare(std::string text, std::string source, std::vector<Override> overrides,
                         const std::vector<std::string>& types, std::size_t runs,
                         std::uint64_t seed) {
  if (types.empty()) throw InputError("compare: no controller to compare", "--controllers");
  ComparePlan plan;
  // Dimensions: friction compensation varies fastest, so that job 2 i + c is law i without
  // (c = 0) and with (c = 1) compensation.
  StudyDimension fc{"controller.friction_compensation", {"false", "true"}, "compare"};
  StudyDimension type{"controller.type", {}, "compare"};
  for (const std::string& t : types) {
    type.values.push_back(nlohmann::json(t).dump());
    plan.entries.push_back({t, false});
    plan.entries.push_back({t, true});
  }
  plan.nominal = plan_study(text, source, overrides, {fc, type}, 0, seed);
  if (runs > 0) {
    plan.montecarlo = plan_study(std::move(text), std::move(source), std::move(overrides),
                                 {fc, type}, runs, seed);
  }
  return plan;
}

namespace {

CompareRun compare_run(const StudyPlan& plan, std::size_t job, SimulationResult* keep) {
  SimulationResult r;
  CompareRun run;
  run.outcome = run_study_job(plan, job, &r);
  if (run.outcome.status != "invalid" && run.outcome.status != "error") {
    run.rms_force = force_rms(r.trace);
    run.chattering = force_chattering(r.trace, plan.base.simulation.settle_time);
  }
  if (keep != nullptr) *keep = std::move(r);
  return run;
}

}  // namespace

CompareResult run_compare(const ComparePlan& plan, const BatchOptions& options,
                          bool keep_nominal_results) {
  CompareResult out;
  const std::size_t n_nominal = study_jobs(plan.nominal);
  const std::size_t n_mc = plan.montecarlo.runs > 0 ? study_jobs(plan.montecarlo) : 0;
  out.nominal.resize(n_nominal);
  out.montecarlo.resize(n_mc);
  if (keep_nominal_results) out.nominal_results.resize(n_nominal);
  // Nominal jobs first, then the draws; each writes only its own slot.
  out.ran = parallel_for(
      n_nominal + n_mc,
      [&](std::size_t i) {
        if (i < n_nominal) {
          out.nominal[i] = compare_run(plan.nominal, i,
                                       keep_nominal_results ? &out.nominal_results[i] : nullptr);
        } else {
          out.montecarlo[i - n_nominal] = compare_run(plan.montecarlo, i - n_nominal, nullptr);
        }
      },
      options);
  return out;
}

const std::vector<std::string>& compare_metric_names() {
  static const std::vector<std::string> names = {
      "position_rsme", "velocity_rsme", "max_position_error_after_settle", "peak_force",
      "rms_force",     "saturated_fraction", "chattering", "peak_requested_force"};
  return names;
}

namespace {

std::vector<double> metric_values(const CompareRun& r) {
  const Metrics& m = r.outcome.metrics;
  return {m.position_rsme, m.velocity_rsme, m.max_position_error_after_settle, m.peak_force,
          r.rms_force,     m.saturated_fraction, r.chattering, r.outcome.peak_requested_force};
}

// Mean, sd (n - 1), 5/50/95th percentiles (linear between order statistics, as
// summarize_study_rows), min and max over the runs that ended ok; shares stopped and invalid.
nlohmann::json summarize(const std::vector<const CompareRun*>& runs) {
  const auto& names = compare_metric_names();
  std::vector<std::vector<double>> values(names.size());
  std::size_t stopped = 0, invalid = 0;
  for (const CompareRun* r : runs) {
    if (!r->outcome.ran) continue;
    if (r->outcome.status == "ok") {
      const std::vector<double> v = metric_values(*r);
      for (std::size_t i = 0; i < names.size(); ++i) values[i].push_back(v[i]);
    } else if (r->outcome.status == "invalid" || r->outcome.status == "error") {
      ++invalid;
    } else {
      ++stopped;
    }
  }
  const double total = static_cast<double>(runs.size());
  nlohmann::json s;
  s["runs"] = runs.size();
  s["ok"] = values[0].size();
  s["stopped"] = runs.empty() ? nlohmann::json(nullptr) : nlohmann::json(stopped / total);
  s["invalid"] = runs.empty() ? nlohmann::json(nullptr) : nlohmann::json(invalid / total);
  nlohmann::json metrics = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<double>& v = values[i];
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

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + '"';
}

}  // namespace

nlohmann::json compare_json(const ComparePlan& plan, const CompareResult& result) {
  nlohmann::json j;
  j["schema"] = json_schema::compare;
  j["scenario"] = scenario_to_json(plan.nominal.base);
  nlohmann::json laws = nlohmann::json::array();
  for (std::size_t e = 0; e < plan.entries.size(); e += 2) laws.push_back(plan.entries[e].type);
  j["controllers"] = laws;
  j["runs"] = plan.montecarlo.runs;
  j["seed"] = plan.montecarlo.runs > 0 ? nlohmann::json(plan.montecarlo.seed) : nlohmann::json(nullptr);
  j["chattering"] = "total variation of the applied force per second after settle_time, summed "
                    "over the actuators [N/s]";
  nlohmann::json rows = nlohmann::json::array();
  const auto& names = compare_metric_names();
  for (std::size_t e = 0; e < plan.entries.size(); ++e) {
    const CompareEntry& entry = plan.entries[e];
    nlohmann::json r;
    r["controller"] = entry.label();
    r["type"] = entry.type;
    r["friction_compensation"] = entry.friction_compensation;
    const CompareRun& run = result.nominal[e];
    if (!run.outcome.ran) continue;
    try {
      const Scenario sc = parse_scenario(plan.nominal.text, plan.nominal.source,
                                         study_job_overrides(plan.nominal, e), false);
      r["kp"] = vec_to_json(sc.controller.kp);
      r["kd"] = vec_to_json(sc.controller.kd);
    } catch (const InputError&) {
      r["kp"] = nullptr;
      r["kd"] = nullptr;
    }
    r["status"] = run.outcome.status;
    r["message"] = run.outcome.message;
    const std::vector<double> v = metric_values(run);
    for (std::size_t i = 0; i < names.size(); ++i) r[names[i]] = v[i];
    if (plan.montecarlo.runs > 0) {
      std::vector<const CompareRun*> runs;
      for (std::size_t k = 0; k < plan.montecarlo.runs; ++k) {
        const CompareRun& m = result.montecarlo[e * plan.montecarlo.runs + k];
        if (m.outcome.ran) runs.push_back(&m);
      }
      r["montecarlo"] = summarize(runs);
    }
    rows.push_back(r);
  }
  j["results"] = rows;
  return j;
}

std::string compare_csv(const ComparePlan& plan, const CompareResult& result) {
  std::string out = "controller,type,friction_compensation,run,status";
  for (const std::string& m : compare_metric_names()) out += "," + m;
  out += ",message\n";
  const auto line = [&](const CompareEntry& entry, const std::string& run, const CompareRun& r) {
    if (!r.outcome.ran) return;
    out += fmt::format("{},{},{},{},{}", entry.label(), entry.type,
                       entry.friction_compensation ? "true" : "false", run, r.outcome.status);
    for (double v : metric_values(r)) out += fmt::format(",{}", v);
    out += "," + csv_field(r.outcome.message) + "\n";
  };
  for (std::size_t e = 0; e < plan.entries.size(); ++e) line(plan.entries[e], "", result.nominal[e]);
  for (std::size_t e = 0; e < plan.entries.size(); ++e) {
    for (std::size_t k = 0; k < plan.montecarlo.runs; ++k) {
      line(plan.entries[e], std::to_string(k), result.montecarlo[e * plan.montecarlo.runs + k]);
    }
  }
  return out;
}

}  // namespace cpmsim
