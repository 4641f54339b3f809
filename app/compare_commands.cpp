#include "compare_commands.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "commands.hpp"
#include "cpmsim/cpmsim.hpp"
#include "cpmsim/study/compare.hpp"
#include "cpmsim/study/journal.hpp"
#include "study_commands.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

namespace {

std::atomic<bool> g_compare_cancel{false};

volatile std::sig_atomic_t g_compare_signal = 0;

extern "C" void on_compare_interrupt(int sig) {
  g_compare_signal = sig;
  g_compare_cancel.store(true);
}

}  // namespace

int run_compare(const CompareArgs& args) {
  std::signal(SIGINT, on_compare_interrupt);
  std::signal(SIGTERM, on_compare_interrupt);
  std::vector<Override> fixed;
  std::vector<LawOverride> per_law;
  for (const std::string& a : args.set) {
    if (std::optional<LawOverride> o = parse_law_override(a)) {
      per_law.push_back(std::move(*o));
    } else {
      fixed.push_back(parse_override(a));
    }
  }
  for (const std::string* out : {&args.csv, &args.json, &args.report}) {
    if (!out->empty()) check_output_path(*out);
  }
  const std::filesystem::path assets =
      args.report.empty() ? std::filesystem::path() : report_assets_dir(args.report_assets);
  if (!args.report.empty()) check_report_assets(assets);
  const ComparePlan plan =
      plan_compare(read_scenario_text(args.scenario), args.scenario, std::move(fixed),
                   parse_compare_controllers(args.controllers), args.runs, args.seed,
                   args.anfis_model, per_law);
  const Scenario& sc = plan.nominal.front().base;
  for (const std::string& n : sc.notes) std::fprintf(stderr, "cpmsim: note: %s\n", n.c_str());
  for (const std::string& n : plan.notes) std::fprintf(stderr, "cpmsim: note: %s\n", n.c_str());

  // The journal: each finished run by its job, read instead of simulated again by --resume
  // after a kill. Its identity: every plan's (the version, the scenario's text, the fixed, the
  // law's and the per-law overrides, the runs and the seed) and the ANFIS model's bytes.
  Fingerprint f;
  f.part(version());
  f.part("compare");
  for (const StudyPlan& p : plan.nominal) f.part(study_fingerprint(p));
  for (const StudyPlan& p : plan.montecarlo) f.part(study_fingerprint(p));
  for (const StudyPlan& p : plan.nominal) {
    if (p.base.controller.type == ControllerType::anfis_pd) {
      std::ifstream in(p.base.controller.anfis_model, std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      f.part(bytes.str());
    }
  }
  const std::filesystem::path journal_path =
      command_journal({args.json, args.csv, args.report}, args.resume, "compare");
  std::unique_ptr<RunJournal> journal;
  if (!journal_path.empty()) {
    journal = std::make_unique<RunJournal>("compare", f.hex(), sc.source, journal_path,
                                           !args.resume.empty());
  }
  std::atomic<std::size_t> found{0};
  CompareJournalHooks hooks;
  if (journal) {
    hooks.find = [&](std::size_t job, CompareRun& run) {
      const std::string key = std::to_string(job);
      const nlohmann::json* j = journal->find(key);
      if (j == nullptr) return false;
      run = compare_run_from_journal(*j, journal->where(key));
      found.fetch_add(1);
      return true;
    };
    hooks.record = [&](std::size_t job, const CompareRun& run) {
      journal->record(std::to_string(job), compare_run_to_journal(run));
    };
  }

  BatchOptions batch;
  batch.threads = args.threads;
  batch.progress = true;
  batch.cancel = &g_compare_cancel;
  const std::size_t jobs = compare_jobs(plan);
  fmt::print(summary(), "compare {}: {} laws{}; {} runs on {} threads\n", args.scenario,
             plan.entries.size(),
             args.runs > 0 ? fmt::format(", each on the scenario and {} drawn robots (seed {})",
                                         args.runs, args.seed)
                           : std::string(),
             jobs, batch_threads(batch));
  std::fflush(summary());
  Progress progress(stderr);
  progress.begin(jobs, "compare");
  batch.overall = &progress;
  batch.job_label = [&](std::size_t i) {
    const std::size_t n = plan.entries.size();
    return i < n ? fmt::format("compare: {}", plan.entries[i].label())
                 : fmt::format("compare: {} run {}", plan.entries[(i - n) / args.runs].label(),
                               (i - n) % args.runs);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const CompareResult result = cpmsim::run_compare(plan, batch, !args.report.empty(), hooks);
  progress.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (journal) journal->sync();
  if (found.load() > 0) {
    fmt::print(stderr, "cpmsim: note: {} runs read from the journal {}\n", found.load(),
               journal->path().string());
  }
  const bool complete = result.ran == jobs;

  fmt::print(summary(), "\n{:<22} {:>11} {:>11} | {:>8} {:>8} {:>6} {:>10} | {}\n", "controller",
             "pos RSME", "max|e|>set", "peak |F|", "RMS |F|", "sat %", "chatter", "status");
  fmt::print(summary(), "{:-<100}\n", "");
  for (std::size_t e = 0; e < plan.entries.size(); ++e) {
    const CompareRun& r = result.nominal[e];
    if (!r.outcome.ran) continue;
    const Metrics& m = r.outcome.metrics;
    fmt::print(summary(), "{:<22} {:>11.4e} {:>11.3e} | {:>8.2f} {:>8.2f} {:>6.2f} {:>10.1f} | {}\n",
               plan.entries[e].label(), m.position_rsme, m.max_position_error_after_settle,
               m.peak_force, r.rms_force, 100.0 * m.saturated_fraction, r.chattering,
               r.outcome.status);
  }
  fmt::print(summary(), "(m, N; peak |F|: the max over the actuators; RMS |F|: of the norm over "
                        "the actuators; chatter: total variation of the force per second after {} "
                        "s, N/s; +fc: with friction compensation)\n",
             sc.simulation.settle_time);
  // Each actuator's sizing figures (docs/sizing.md).
  fmt::print(summary(), "\n{:<22} {:>3} {:>9} {:>8} {:>11} {:>9} {:>10} {:>9} {:>9}\n", "controller",
             "act", "peak |F|", "RMS F", "peak|F_req|", "peak |v|", "peak |Fv|", "W+", "W net");
  fmt::print(summary(), "{:-<100}\n", "");
  for (std::size_t e = 0; e < plan.entries.size(); ++e) {
    const CompareRun& r = result.nominal[e];
    if (!r.outcome.ran || r.outcome.status == "invalid" || r.outcome.status == "error") continue;
    for (std::size_t i = 0; i < 3; ++i) {
      const ActuatorSizing& a = r.outcome.metrics.actuators[i];
      fmt::print(summary(), "{:<22} {:>3} {:>9.2f} {:>8.2f} {:>11.2f} {:>9.4f} {:>10.2f} {:>9.4g} {:>9.4g}\n",
                 i == 0 ? plan.entries[e].label() : std::string(), std::string(1, "xyz"[i]),
                 a.peak_force, a.rms_force, a.peak_requested_force, a.peak_speed, a.peak_power,
                 a.positive_work, a.net_work);
    }
  }
  fmt::print(summary(), "(per actuator over the samples: N, m/s, W; W+ positive and W net work "
                        "over the run, J)\n");
  nlohmann::json j = compare_json(plan, result);
  if (!complete) {
    // A part: it says so, and how much of the whole it is.
    j["complete"] = false;
    j["jobs_finished"] = result.ran;
    j["jobs_planned"] = jobs;
  }
  if (args.runs > 0) {
    fmt::print(summary(), "\nover {} drawn robots (runs ended ok): max|e|>set p50, p95 [m]; pos RSME "
                          "p50; stopped, invalid\n",
               args.runs);
    for (const nlohmann::json& r : j["results"]) {
      const nlohmann::json& s = r["montecarlo"];
      if (s.is_null()) {
        fmt::print(summary(), "{:<22} not started (interrupted)\n", r["controller"].get<std::string>());
        continue;
      }
      const nlohmann::json& me = s["metrics"]["max_position_error_after_settle"];
      const nlohmann::json& pr = s["metrics"]["position_rsme"];
      if (me["n"].get<std::size_t>() == 0) {
        fmt::print(summary(), "{:<22} no run ended ok\n", r["controller"].get<std::string>());
        continue;
      }
      fmt::print(summary(), "{:<22} {:>11.3e} {:>11.3e} {:>11.4e}   {:>5.1f}% {:>5.1f}%\n",
                 r["controller"].get<std::string>(), me["p50"].get<double>(),
                 me["p95"].get<double>(), pr["p50"].get<double>(),
                 100.0 * s["stopped"].get<double>(), 100.0 * s["invalid"].get<double>());
    }
  }
  if (complete) {
    fmt::print(summary(), "\n{} runs in {:.2f} s\n", result.ran, seconds);
  } else {
    fmt::print(summary(), "\n{} of {} runs in {:.2f} s (interrupted)\n", result.ran, jobs, seconds);
  }

  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.json.empty()) files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  if (!args.csv.empty()) files.emplace_back(args.csv, compare_csv(plan, result));
  if (!args.report.empty()) {
    const Model model(sc.robot);
    ReportInput report;
    report.command = recorded_command();
    report.title = complete ? fmt::format("cpmsim compare: {} laws on {}", plan.entries.size(), sc.source)
                            : fmt::format("cpmsim compare, interrupted: {} of {} runs of {} laws on {}",
                                          result.ran, jobs, plan.entries.size(), sc.source);
    report.description = fmt::format("{}; +fc: with friction compensation", describe(sc.plant, sc.simulation.dt));
    report.model = &model;
    report.trajectory = sc.trajectory;
    report.options = sc.simulation;
    for (std::size_t e = 0; e < plan.entries.size(); ++e) {
      if (!result.nominal[e].outcome.ran || result.nominal_results[e].trace.size() == 0) continue;
      const Scenario& es = plan.nominal[e].base;
      ReportRun run{plan.entries[e].label(), es.controller, &result.nominal_results[e],
                    std::nullopt, es.actuators, std::nullopt};
      // The plant's true parameters for the estimates plot: the lumped model's A, B, C, E of
      // the plant's robot and its friction (exact for the analytic plant only).
      if (es.plant.kind == PlantKind::analytic) {
        run.true_parameters =
            base_parameters(Model(es.plant.robot_for(es.robot)), es.plant.friction);
      }
      report.runs.push_back(std::move(run));
    }
    if (plan.runs > 0) {
      // The Monte Carlo runs that ended ok, by law, for the histograms.
      const std::vector<std::string> shown = {"position_rsme", "max_position_error_after_settle",
                                              "rms_force", "chattering"};
      nlohmann::json laws = nlohmann::json::array();
      for (std::size_t e = 0; e < plan.entries.size(); ++e) {
        nlohmann::json values = nlohmann::json::object();
        for (const std::string& m : shown) values[m] = nlohmann::json::array();
        // The drawn values of the same runs, for the scatter of each metric against each key.
        const std::vector<std::string> keys = study_draw_keys(plan.montecarlo[e], 0);
        nlohmann::json drawn = nlohmann::json::object();
        for (const std::string& key : keys) drawn[key] = nlohmann::json::array();
        for (std::size_t k = 0; k < plan.runs; ++k) {
          const CompareRun& r = result.montecarlo[e * plan.runs + k];
          if (!r.outcome.ran || r.outcome.status != "ok") continue;
          std::vector<double> draws;
          study_job_overrides(plan.montecarlo[e], k, &draws);
          for (std::size_t i = 0; i < keys.size(); ++i) drawn[keys[i]].push_back(draws[i]);
          const Metrics& m = r.outcome.metrics;
          values["position_rsme"].push_back(m.position_rsme);
          values["max_position_error_after_settle"].push_back(m.max_position_error_after_settle);
          values["rms_force"].push_back(r.rms_force);
          values["chattering"].push_back(r.chattering);
        }
        const nlohmann::json* summary = nullptr;
        for (const nlohmann::json& row : j["results"]) {
          if (row["controller"] == plan.entries[e].label()) summary = &row["montecarlo"];
        }
        laws.push_back({{"label", plan.entries[e].label()},
                        {"summary", summary != nullptr ? *summary : nlohmann::json(nullptr)},
                        {"values", values},
                        {"draws", drawn}});
      }
      report.compare = {{"runs", plan.runs}, {"metrics", shown}, {"laws", laws}};
    }
    files.emplace_back(args.report, render_report(report, assets));
  }
  write_files_atomic(files);
  if (!complete) {
    fmt::print(stderr, "cpmsim: compare cancelled after {} of {} runs; the runs finished are "
                       "written{}\n",
               result.ran, jobs,
               journal ? fmt::format("; the journal {} keeps them: the same command with --resume "
                                     "{} goes on from them",
                                     journal->path().string(), journal->path().string())
                       : std::string());
    return g_compare_signal == SIGTERM ? kTerminated : kCancelled;
  }
  if (journal) journal->remove();  // the outputs hold every run now
  return kOk;
}

}  // namespace cpmsim::cli
