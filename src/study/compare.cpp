#include "cpmsim/study/compare.hpp"

#include <map>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/sim/chattering.hpp"

namespace cpmsim {

bool compared_with_friction_compensation(ControllerType type) {
  return is_paper_controller(type);
}

double force_chattering(const Trace& trace, double settle_time) {
  return chattering(trace, settle_time).sum();
}

double force_rms(const Trace& trace) {
  if (trace.size() == 0) return 0.0;
  double sum = 0.0;
  for (const Eigen::Vector3d& f : trace.force) sum += f.squaredNorm();
  return std::sqrt(sum / static_cast<double>(trace.size()));
}

CompareSelection parse_compare_controllers(const std::string& list) {
  std::vector<std::string> known;
  for (ControllerType t : kComparedControllers) known.emplace_back(controller_name(t));
  CompareSelection out;
  if (list == "all") {
    out.types = known;
    out.all = true;
    return out;
  }
  // The tables' name of a compensated entry, "computed_torque+fc", selects that entry alone.
  auto base_of = [](const std::string& name) {
    const bool fc = name.size() > 3 && name.compare(name.size() - 3, 3, "+fc") == 0;
    return fc ? name.substr(0, name.size() - 3) : name;
  };
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t comma = list.find(',', begin);
    const std::string name =
        list.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const std::string base = base_of(name);
    const std::optional<ControllerType> base_type = controller_from_name(base);
    const bool known_name =
        std::find(known.begin(), known.end(), base) != known.end() &&
        (base == name || (base_type && compared_with_friction_compensation(*base_type)));
    if (!known_name) {
      std::string names;
      for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
      throw InputError(fmt::format("--controllers {}: '{}' is not a compared law; expected all or "
                                   "names separated by commas among: {} (pd, pd_gravity, "
                                   "pd_feedforward and computed_torque run without and with "
                                   "friction compensation; NAME+fc: that entry alone)",
                                   list, name, names),
                       "--controllers");
    }
    if (std::find(out.types.begin(), out.types.end(), name) != out.types.end()) {
      throw InputError(fmt::format("--controllers {}: '{}' is given twice", list, name),
                       "--controllers");
    }
    // "pd" already runs "pd+fc": both named is one entry twice.
    for (const std::string& t : out.types) {
      if (t != name && (t == base || base_of(t) == name)) {
        throw InputError(fmt::format("--controllers {}: '{}' and '{}': {} already runs {}+fc",
                                     list, t, name, base, base),
                         "--controllers");
      }
    }
    out.types.push_back(name);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return out;
}

namespace {

// Whether the scenario, with the fixed overrides, names an ANFIS model itself
// (controller.anfis_model in the file or set by an override).
bool scenario_names_anfis_model(const std::string& text, const std::vector<Override>& overrides) {
  bool named = false;
  try {
    const toml::table root = toml::parse(text);
    named = root.at_path("controller.anfis_model").is_string();
  } catch (const toml::parse_error&) {
    // Not TOML: parse_scenario reports it with its location.
  }
  for (const Override& o : overrides) {
    if (o.path.size() == 2 && o.path[0] == "controller" && o.path[1] == "anfis_model") named = true;
  }
  return named;
}

}  // namespace

std::optional<LawOverride> parse_law_override(const std::string& argument) {
  const std::size_t eq = argument.find('=');
  const std::size_t colon = argument.find(':');
  if (colon == std::string::npos || (eq != std::string::npos && colon > eq)) return std::nullopt;
  std::string law = argument.substr(0, colon);
  const std::string type = law.size() > 3 && law.compare(law.size() - 3, 3, "+fc") == 0
                               ? law.substr(0, law.size() - 3)
                               : law;
  if (!controller_from_name(type)) return std::nullopt;
  LawOverride o{law, parse_override(argument.substr(colon + 1))};
  o.override.origin = "--set " + argument;
  return o;
}

ComparePlan plan_compare(std::string text, std::string source, std::vector<Override> overrides,
                         const CompareSelection& controllers, std::size_t runs,
                         std::uint64_t seed, const std::string& anfis_model,
                         const std::vector<LawOverride>& per_law) {
  if (controllers.types.empty()) {
    throw InputError("compare: no controller to compare", "--controllers");
  }
  ComparePlan plan;
  plan.runs = runs;
  plan.seed = seed;
  const bool has_model = !anfis_model.empty() || scenario_names_anfis_model(text, overrides);
  const std::string anfis = controller_name(ControllerType::anfis_pd);
  for (const std::string& name : controllers.types) {
    // "computed_torque+fc": the compensated entry alone (parse_compare_controllers).
    const bool fc_only = name.size() > 3 && name.compare(name.size() - 3, 3, "+fc") == 0;
    const std::string t = fc_only ? name.substr(0, name.size() - 3) : name;
    const std::optional<ControllerType> type = controller_from_name(t);
    const Override set_type =
        make_override("controller.type", nlohmann::json(t).dump(), "compare: controller.type=" + t);
    if (type && compared_with_friction_compensation(*type)) {
      for (bool fc : {false, true}) {
        if (fc_only && !fc) continue;
        plan.entries.push_back(
            {t, fc,
             {set_type, make_override("controller.friction_compensation", fc ? "true" : "false",
                                      fmt::format("compare: controller.friction_compensation={}", fc))}});
      }
      continue;
    }
    if (t == anfis && !has_model) {
      const std::string how =
          "give --anfis-model FILE (a model written by cpmsim train-anfis) or set "
          "controller.anfis_model in the scenario";
      if (controllers.all) {
        plan.notes.push_back(fmt::format("anfis_pd left out: it needs an ANFIS model; {}", how));
        continue;
      }
      throw InputError(fmt::format("--controllers: anfis_pd needs an ANFIS model and {} names "
                                   "none; {}",
                                   source, how),
                       "--anfis-model");
    }
    CompareEntry entry{t, false, {set_type}};
    if (t == anfis && !anfis_model.empty()) {
      // A path as given on the command line: from the working directory (the scenario's own
      // key is relative to the scenario file).
      std::error_code ec;
      std::filesystem::path p = std::filesystem::absolute(anfis_model, ec);
      if (ec) p = anfis_model;
      entry.overrides.push_back(make_override("controller.anfis_model",
                                              nlohmann::json(p.lexically_normal().string()).dump(),
                                              "--anfis-model " + anfis_model));
    }
    plan.entries.push_back(std::move(entry));
  }
  if (plan.entries.empty()) throw InputError("compare: no controller to compare", "--controllers");
  for (const LawOverride& lo : per_law) {
    bool any = false;
    for (CompareEntry& e : plan.entries) {
      if (e.type == lo.law || e.label() == lo.law) {
        e.overrides.push_back(lo.override);
        any = true;
      }
    }
    if (!any) {
      std::string laws;
      for (const CompareEntry& e : plan.entries) laws += (laws.empty() ? "" : ", ") + e.label();
      throw InputError(fmt::format("{}: {} is not one of the compared laws ({})",
                                   lo.override.origin, lo.law, laws),
                       "--set");
    }
  }
  for (const CompareEntry& e : plan.entries) {
    std::vector<Override> o = overrides;
    o.insert(o.end(), e.overrides.begin(), e.overrides.end());
    plan.nominal.push_back(plan_study(text, source, o, {}, 0, seed));
    if (runs > 0) plan.montecarlo.push_back(plan_study(text, source, std::move(o), {}, runs, seed));
  }
  return plan;
}

std::size_t compare_jobs(const ComparePlan& plan) {
  return plan.entries.size() * (1 + plan.runs);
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
                          bool keep_nominal_results, const CompareJournalHooks& journal) {
  CompareResult out;
  const std::size_t n_nominal = plan.entries.size();
  const std::size_t n_mc = plan.runs > 0 ? n_nominal * plan.runs : 0;
  out.nominal.resize(n_nominal);
  out.montecarlo.resize(n_mc);
  if (keep_nominal_results) out.nominal_results.resize(n_nominal);
  // Nominal jobs first, then the draws (entry e's run k is job n_nominal + e runs + k); each
  // writes only its own slot.
  out.ran = parallel_for(
      n_nominal + n_mc,
      [&](std::size_t i) {
        CompareRun& run = i < n_nominal ? out.nominal[i] : out.montecarlo[i - n_nominal];
        const bool trace = i < n_nominal && keep_nominal_results;
        if (!trace && journal.find && journal.find(i, run)) return;
        if (i < n_nominal) {
          run = compare_run(plan.nominal[i], 0, trace ? &out.nominal_results[i] : nullptr);
        } else {
          const std::size_t j = i - n_nominal;
          run = compare_run(plan.montecarlo[j / plan.runs], j % plan.runs, nullptr);
        }
        if (journal.record) journal.record(i, run);
      },
      options);
  return out;
}

namespace {

// compare_metric_names before the actuators' figures, and the figures of each actuator there.
constexpr std::size_t kBaseCompareMetrics = 8;

}  // namespace

const std::vector<std::string>& compare_metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"position_rsme",      "velocity_rsme",
                                  "max_position_error_after_settle", "peak_force",
                                  "rms_force",          "saturated_fraction",
                                  "chattering",         "peak_requested_force"};
    for (const char* axis : {"x", "y", "z"}) {
      for (std::size_t k = 0; k < kRunSizingFigures; ++k) {
        n.push_back(std::string(axis) + "." + sizing_names()[k]);
      }
    }
    return n;
  }();
  return names;
}

namespace {

std::vector<double> metric_values(const CompareRun& r) {
  const Metrics& m = r.outcome.metrics;
  std::vector<double> v = {m.position_rsme,      m.velocity_rsme,
                           m.max_position_error_after_settle, m.peak_force,
                           r.rms_force,          m.saturated_fraction,
                           r.chattering,         r.outcome.peak_requested_force};
  for (const ActuatorSizing& a : m.actuators) {
    for (std::size_t k = 0; k < kRunSizingFigures; ++k) v.push_back(sizing_value(a, k));
  }
  return v;
}

// summarize_runs (study.hpp) of the runs that ran, with the rank correlation of each metric
// with each drawn key (draws[r]: run r's values of keys).
nlohmann::json summarize(const std::vector<const CompareRun*>& runs,
                         const std::vector<std::vector<double>>& draws,
                         const std::vector<std::string>& keys) {
  std::vector<std::string> statuses;
  std::vector<std::vector<double>> values, ran_draws;
  std::size_t healthy = 0, total = 0;
  std::map<std::string, std::size_t> violations;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const CompareRun* r = runs[k];
    if (!r->outcome.ran) continue;
    ++total;
    statuses.push_back(r->outcome.status);
    values.push_back(metric_values(*r));
    ran_draws.push_back(draws[k]);
    const std::string& h = r->outcome.health;
    if (h == "healthy") {
      ++healthy;
    } else if (!h.empty()) {
      std::size_t from = 0;
      for (;;) {
        const std::size_t plus = h.find('+', from);
        ++violations[h.substr(from, plus == std::string::npos ? std::string::npos : plus - from)];
        if (plus == std::string::npos) break;
        from = plus + 1;
      }
    }
  }
  nlohmann::json s = summarize_runs(statuses, values, compare_metric_names());
  const auto share = [&](std::size_t k) {
    return total > 0 ? nlohmann::json(static_cast<double>(k) / static_cast<double>(total))
                     : nlohmann::json(nullptr);
  };
  // Healthy robots apart from the others (health.hpp).
  s["healthy"] = share(healthy);
  nlohmann::json v = nlohmann::json::object();
  for (const auto& [name, n] : violations) v[name] = share(n);
  s["unhealthy"] = v;
  s["rank_correlation"] =
      rank_correlation_table(statuses, values, compare_metric_names(), ran_draws, keys);
  return s;
}

}  // namespace

nlohmann::json compare_json(const ComparePlan& plan, const CompareResult& result) {
  nlohmann::json j;
  j["schema"] = json_schema::compare;
  j["scenario"] = plan.nominal.empty() ? nlohmann::json(nullptr) : scenario_to_json(plan.nominal[0].base);
  nlohmann::json laws = nlohmann::json::array();
  for (const CompareEntry& e : plan.entries) {
    if (laws.empty() || laws.back() != e.type) laws.push_back(e.type);
  }
  j["controllers"] = laws;
  j["runs"] = plan.runs;
  j["seed"] = plan.runs > 0 ? nlohmann::json(plan.seed) : nlohmann::json(nullptr);
  j["chattering_definition"] = "total variation of the applied force per second after settle_time, summed "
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
    const ControllerParams& c = plan.nominal[e].base.controller;
    r["kp"] = vec_to_json(c.kp);
    r["kd"] = vec_to_json(c.kd);
    if (c.type == ControllerType::adaptive || c.type == ControllerType::sliding_mode) {
      r["lambda"] = vec_to_json(c.lambda);
    }
    r["status"] = run.outcome.status;
    r["health"] = run.outcome.health;
    r["message"] = run.outcome.message;
    const std::vector<double> v = metric_values(run);
    for (std::size_t i = 0; i < kBaseCompareMetrics; ++i) r[names[i]] = v[i];
    // Each actuator's figures, the per-period works with them (sizing_to_json).
    r["actuators"] = sizing_to_json(run.outcome.metrics);
    r["period"] = run.outcome.metrics.period > 0.0 ? nlohmann::json(run.outcome.metrics.period)
                                                   : nlohmann::json(nullptr);
    r["periods"] = run.outcome.metrics.periods;
    if (plan.runs > 0) {
      std::vector<const CompareRun*> runs;
      std::vector<std::vector<double>> draws;
      for (std::size_t k = 0; k < plan.runs; ++k) {
        const CompareRun& m = result.montecarlo[e * plan.runs + k];
        if (!m.outcome.ran) continue;
        runs.push_back(&m);
        draws.emplace_back();
        study_job_overrides(plan.montecarlo[e], k, &draws.back());
      }
      // No summary of draws that never ran (an interrupted compare).
      r["montecarlo"] = runs.empty() ? nlohmann::json(nullptr)
                                     : summarize(runs, draws, study_draw_keys(plan.montecarlo[e], 0));
    }
    rows.push_back(r);
  }
  j["results"] = rows;
  return j;
}

std::string compare_csv(const ComparePlan& plan, const CompareResult& result) {
  std::string out = "controller,type,friction_compensation,run,status,health";
  for (const std::string& m : compare_metric_names()) out += "," + m;
  out += ",message\n";
  const auto line = [&](const CompareEntry& entry, const std::string& run, const CompareRun& r) {
    if (!r.outcome.ran) return;
    out += fmt::format("{},{},{},{},{},{}", entry.label(), entry.type,
                       entry.friction_compensation ? "true" : "false", run, r.outcome.status,
                       r.outcome.health);
    for (double v : metric_values(r)) out += fmt::format(",{}", v);
    out += "," + csv_field(r.outcome.message) + "\n";
  };
  for (std::size_t e = 0; e < plan.entries.size(); ++e) line(plan.entries[e], "", result.nominal[e]);
  for (std::size_t e = 0; e < plan.entries.size(); ++e) {
    for (std::size_t k = 0; k < plan.runs; ++k) {
      line(plan.entries[e], std::to_string(k), result.montecarlo[e * plan.runs + k]);
    }
  }
  return out;
}

}  // namespace cpmsim
