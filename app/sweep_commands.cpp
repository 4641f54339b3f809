#include "sweep_commands.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "cpmsim/cpmsim.hpp"
#include "cpmsim/study/journal.hpp"
#include "mpi_study.hpp"
#include "study_commands.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

namespace {

std::atomic<bool> g_cancel{false};
volatile std::sig_atomic_t g_signal = 0;  // the signal that cancelled the study
extern "C" void on_study_interrupt(int sig) {
  g_signal = sig;
  g_cancel.store(true);
}

// The exit code of a cancelled study: 130 for SIGINT (Ctrl-C), 143 for SIGTERM (kill, Slurm's
// scancel and time limit).
int cancelled_code() { return g_signal == SIGTERM ? kTerminated : kCancelled; }

std::vector<StudyDimension> parse_dimensions(
    const std::vector<std::pair<std::string, std::string>>& args) {
  std::vector<StudyDimension> dims;
  for (const auto& [flag, arg] : args) {
    const std::string what = fmt::format("{} {}", flag, arg);
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos) {
      throw InputError(fmt::format("{}: expected {}", what,
                                   flag == "--range" ? "KEY=START:STOP:N" : "KEY=V1,V2,..."));
    }
    StudyDimension d;
    d.key = arg.substr(0, eq);
    d.flag = flag;
    parse_key_path(d.key, what);
    const std::string rhs = arg.substr(eq + 1);
    d.values = flag == "--range" ? range_values(rhs, what) : split_values(rhs, what);
    for (std::string& v : d.values) {
      const std::size_t b = v.find_first_not_of(' ');
      const std::size_t e = v.find_last_not_of(' ');
      v = v.substr(b, e - b + 1);
    }
    dims.push_back(std::move(d));
  }
  return dims;
}

std::pair<std::size_t, std::size_t> parse_shard(const std::string& s) {
  if (s.empty()) return {0, 1};
  const std::size_t slash = s.find('/');
  char* end = nullptr;
  const auto whole = [&](const std::string& t) -> long {
    end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    return t.empty() || end != t.c_str() + t.size() ? -1 : v;
  };
  const long i = slash == std::string::npos ? -1 : whole(s.substr(0, slash));
  const long n = slash == std::string::npos ? -1 : whole(s.substr(slash + 1));
  if (i < 0 || n < 1 || i >= n) {
    throw InputError(fmt::format("--shard {}: expected I/N with 0 <= I < N, e.g. 0/4 (the jobs "
                                 "whose index mod N is I)",
                                 s));
  }
  return {static_cast<std::size_t>(i), static_cast<std::size_t>(n)};
}

struct StudyRun {
  StudyPlan plan;
  std::vector<StudyOutcome> outcomes;
  std::unique_ptr<StudyJournal> journal;  // beside the first output (rank 0), until it is written
  std::size_t resumed = 0;
  std::string resumed_from;  // the files the resumed rows came from
  std::size_t to_run = 0;
  std::size_t ran = 0;  // of to_run, finished by this process before the end or a cancel
  bool cancelled = false;
  double seconds = 0.0;
};

// Plans, resumes, runs (threads or MPI ranks); prints what it does on the summary stream.
StudyRun run_study_command(const SweepArgs& args, std::vector<StudyDimension> dims,
                           std::vector<Override> fixed, std::size_t runs, const char* name) {
  StudyRun s;
  // Ctrl-C from the start: planning reads every job's scenario (seconds for 10^4 jobs), and a
  // process started in the background of a script ignores SIGINT until it sets a handler.
  std::signal(SIGINT, on_study_interrupt);
  std::signal(SIGTERM, on_study_interrupt);
  s.plan = plan_study(read_scenario_text(args.scenario), args.scenario, std::move(fixed),
                      std::move(dims), runs, args.seed);
  for (const std::string& n : s.plan.base.notes) std::cerr << "cpmsim: note: " << n << "\n";
  const auto [shard, shards] = parse_shard(args.shard);
  for (const std::string* out : {&args.csv, &args.json, &args.report}) {
    if (!out->empty() && mpi_rank() == 0) check_output_path(*out);
  }
  s.outcomes.resize(study_jobs(s.plan));
  // The journal: beside the first output written to a file (rank 0 writes the outputs).
  std::filesystem::path journal;
  for (const std::string* out : {&args.csv, &args.json, &args.report}) {
    if (journal.empty() && !out->empty() && *out != "-") journal = study_journal_path(*out);
  }
  std::error_code ec;
  const bool journal_exists = !journal.empty() && std::filesystem::exists(journal, ec);
  std::size_t keep = 0;  // bytes of the existing journal to append after
  std::vector<std::string> sources;  // what the resumed rows came from
  // Under MPI only rank 0 reads what a resumed study has done (rank 0 rewrites the journal
  // while the others would read it); run_study_mpi gives every rank rank 0's job list.
  if (!args.resume.empty() && mpi_rank() == 0) {
    if (std::filesystem::exists(args.resume, ec)) {
      if (is_study_journal(args.resume)) {
        const std::size_t k = read_study_journal(s.plan, args.resume, s.outcomes);
        if (std::filesystem::equivalent(args.resume, journal, ec)) keep = k;
      } else {
        read_study_results(s.plan, args.resume, s.outcomes);
      }
      sources.push_back(args.resume);
    } else if (mpi_rank() == 0 && !journal_exists) {
      std::cerr << "cpmsim: note: --resume " << args.resume << ": no such file yet; running every job\n";
    }
    // The journal of the output resumed (a run killed before it wrote its outputs).
    if (journal_exists && keep == 0 && !std::filesystem::equivalent(args.resume, journal, ec)) {
      keep = read_study_journal(s.plan, journal, s.outcomes);
      sources.push_back(journal.string());
    }
    for (const StudyOutcome& o : s.outcomes) s.resumed += o.ran ? 1 : 0;
    for (const std::string& f : sources) s.resumed_from += (s.resumed_from.empty() ? "" : " and ") + f;
  } else if (journal_exists && mpi_rank() == 0) {
    throw InputError(fmt::format(
        "{}: the journal of an unfinished run of a study is there (it keeps the jobs that "
        "finished before a kill): run with --resume {} to go on from it, or delete it",
        journal.string(), journal.string()));
  }
  if (!journal.empty() && mpi_rank() == 0) {
    s.journal = std::make_unique<StudyJournal>(s.plan, journal, keep);
  }
  const std::vector<std::size_t> jobs = study_shard(s.plan, shard, shards, s.outcomes);
  s.to_run = jobs.size();
  BatchOptions batch;
  batch.threads = args.threads;
  batch.lanes = args.lanes;
  // A width this machine cannot run: refused before any job.
  const int lanes = study_lane_width(s.plan, batch);
  // What the summary says of the lanes: the first job's verdict (a job the lanes cannot take
  // runs one at a time, whatever the width; run_study decides job by job).
  std::string lanes_text;
  if (lanes > 1 && !jobs.empty()) {
    const std::string why = study_job_lanes_unsupported(s.plan, jobs.front());
    lanes_text = why.empty() ? fmt::format(", in lanes of {}", lanes)
                             : fmt::format(", one at a time (not in lanes: {})", why);
  }
  batch.progress = true;
  batch.cancel = &g_cancel;
  if (mpi_rank() == 0) {
    fmt::print(summary(), "{} {}: {} jobs ({} points{}){}{}; running {} on {}\n", name,
               args.scenario, study_jobs(s.plan), study_points(s.plan),
               runs > 0 ? fmt::format(" x {} runs, seed {}", runs, args.seed) : std::string(),
               shards > 1 ? fmt::format(", shard {}/{}", shard, shards) : std::string(),
               s.resumed > 0 ? fmt::format(", {} resumed from {}", s.resumed, s.resumed_from) : std::string(),
               jobs.size(),
               mpi_size() > 1 ? fmt::format("{} MPI ranks{}", mpi_size(), lanes_text)
                              : fmt::format("{} threads{}", batch_threads(batch), lanes_text));
    std::fflush(summary());  // a script watching the output sees the jobs start
  }
  // One bar for the command (on a terminal only): the jobs this process runs.
  Progress progress(stderr);
  if (mpi_size() <= 1) {
    progress.begin(jobs.size(), name);
    batch.overall = &progress;
    batch.job_label = [&](std::size_t i) {
      return fmt::format("{} job {} ({}/{})", name, jobs[i], i + 1, jobs.size());
    };
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t ran = 0;
  const std::function<void(std::size_t)> done = [&s](std::size_t job) {
    if (s.journal) s.journal->append(job, s.outcomes[job]);
  };
  if (mpi_size() > 1) {
    ran = run_study_mpi(s.plan, jobs, s.outcomes, batch, done);
  } else {
    ran = run_study(s.plan, jobs, s.outcomes, batch, done);
  }
  if (s.journal) s.journal->sync();
  progress.finish();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.ran = ran;
  s.cancelled = ran < jobs.size();
  return s;
}

// A cancelled study's JSON says it is a part: how many of its jobs finished, of how many.
void mark_part(nlohmann::json& j, const StudyRun& s) {
  if (!s.cancelled) return;
  std::size_t done = 0;
  for (const StudyOutcome& o : s.outcomes) done += o.ran ? 1 : 0;
  j["complete"] = false;
  j["jobs_finished"] = done;
  j["jobs_planned"] = s.outcomes.size();
}

void print_counts(const StudyRun& s) {
  std::size_t ok = 0, stopped = 0, invalid = 0, done = 0;
  for (const StudyOutcome& o : s.outcomes) {
    if (!o.ran) continue;
    ++done;
    if (o.status == "ok") ++ok;
    else if (o.status == "invalid" || o.status == "error") ++invalid;
    else ++stopped;
  }
  // The rate is over the jobs this process finished (of those it was to run: a cancelled
  // study's are fewer).
  const std::string ran = s.ran == s.to_run ? fmt::format("{}", s.ran)
                                            : fmt::format("{} of {}", s.ran, s.to_run);
  fmt::print(summary(), "{} of {} jobs done: {} ok, {} stopped (safety status), {} invalid or "
                        "failed; {} run in {:.2f} s ({:.1f} runs/s)\n",
             done, s.outcomes.size(), ok, stopped, invalid, ran, s.seconds,
             s.seconds > 0 ? static_cast<double>(s.ran) / s.seconds : 0.0);
}

}  // namespace

int run_sweep(const SweepArgs& args) {
  if (args.dimensions.empty()) {
    throw InputError("sweep: nothing to sweep; give --set KEY=V1,V2,... or --range KEY=START:STOP:N");
  }
  StudyRun s = run_study_command(args, parse_dimensions(args.dimensions), {}, args.runs, "sweep");
  if (mpi_rank() != 0) return kOk;
  if (s.outcomes.size() <= 40) {
    const auto& names = study_metric_names();
    std::vector<std::string> heads;
    for (const StudyDimension& d : s.plan.dimensions) heads.push_back(d.key);
    std::string line = fmt::format("{:>5}", "job");
    for (const std::string& h : heads) line += fmt::format(" {:>16}", h);
    line += fmt::format(" {:>14} {:>12} {:>12} {:>10} {:>26}", "status", "pos RSME", "max|e|>set",
                        "peak |F|", "RMS F_x, F_y, F_z [N]");
    fmt::print(summary(), "\n{}\n", line);
    const std::size_t runs = std::max<std::size_t>(s.plan.runs, 1);
    for (std::size_t j = 0; j < s.outcomes.size(); ++j) {
      const StudyOutcome& o = s.outcomes[j];
      if (!o.ran) continue;
      std::string row = fmt::format("{:>5}", j);
      std::size_t p = j / runs;
      for (const StudyDimension& d : s.plan.dimensions) {
        row += fmt::format(" {:>16}", d.values[p % d.values.size()]);
        p /= d.values.size();
      }
      row += fmt::format(" {:>14}", o.status);
      if (o.status != "invalid" && o.status != "error") {
        const auto& a = o.metrics.actuators;
        row += fmt::format(" {:>12.4e} {:>12.3e} {:>10.2f} {:>26}", o.metrics.position_rsme,
                           o.metrics.max_position_error_after_settle, o.metrics.peak_force,
                           fmt::format("{:.2f}, {:.2f}, {:.2f}", a[0].rms_force, a[1].rms_force,
                                       a[2].rms_force));
      }
      fmt::print(summary(), "{}\n", row);
    }
    (void)names;
    fmt::print(summary(), "\n");
  }
  print_counts(s);
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.csv.empty()) files.emplace_back(args.csv, study_csv(s.plan, s.outcomes));
  if (!args.json.empty()) {
    nlohmann::json j = study_json(s.plan, s.outcomes, json_schema::sweep);
    mark_part(j, s);
    files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  }
  write_files_atomic(files);
  if (s.cancelled) {
    std::fprintf(stderr, "cpmsim: sweep cancelled; the finished rows are written; --resume FILE "
                         "goes on from them\n");
    return cancelled_code();
  }
  if (s.journal) s.journal->remove();  // the outputs hold every job now
  return kOk;
}

int run_montecarlo(const SweepArgs& args) {
  if (args.runs == 0) throw InputError("montecarlo: --runs N (N >= 1) is required");
  std::vector<Override> fixed;
  for (const std::string& a : args.set) fixed.push_back(parse_override(a));
  const std::filesystem::path assets =
      args.report.empty() ? std::filesystem::path() : report_assets_dir(args.report_assets);
  if (!args.report.empty()) check_report_assets(assets);
  StudyRun s = run_study_command(args, {}, std::move(fixed), args.runs, "montecarlo");
  if (mpi_rank() != 0) return kOk;
  const Scenario& sc = s.plan.base;
  std::optional<double> spec = args.spec;
  std::string spec_origin = "--spec";
  if (!spec) {
    spec = paper_table3_row(sc.controller.type).error_spec;
    spec_origin = fmt::format("the paper's spec of {}", controller_name(sc.controller.type));
  }
  nlohmann::json j = study_json(s.plan, s.outcomes, json_schema::montecarlo);
  j["summary"] = summarize_study_rows(j["results"], spec);
  mark_part(j, s);
  const nlohmann::json& sum = j["summary"];
  fmt::print(summary(), "\n{:<32} {:>5} {:>12} {:>12} {:>12} {:>12} {:>12}\n", "metric (runs ended ok)",
             "n", "mean", "sd", "p5", "p50", "p95");
  for (const std::string& m : study_metric_names()) {
    const nlohmann::json& x = sum["metrics"][m];
    if (x["n"].get<std::size_t>() == 0) {
      fmt::print(summary(), "{:<32} {:>5}\n", m, 0);
      continue;
    }
    fmt::print(summary(), "{:<32} {:>5} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}\n", m,
               x["n"].get<std::size_t>(), x["mean"].get<double>(), x["sd"].get<double>(),
               x["p5"].get<double>(), x["p50"].get<double>(), x["p95"].get<double>());
  }
  fmt::print(summary(), "\nmeeting the spec (max |e| after {} s < {}) and healthy: {}\n",
             sc.simulation.settle_time,
             spec ? fmt::format("{:g} m, {}", *spec, spec_origin)
                  : fmt::format("n/a: {} has no paper spec; give --spec", controller_name(sc.controller.type)),
             spec ? fmt::format("{:.1f}%", 100.0 * sum["meeting_spec"].get<double>()) : std::string("n/a"));
  if (sum["runs"].get<std::size_t>() > 0) {
    std::string apart;
    for (const auto& [name, share] : sum["unhealthy"].items()) {
      apart += fmt::format("{}{} {:.1f}%", apart.empty() ? "" : ", ", name,
                           100.0 * share.get<double>());
    }
    fmt::print(summary(), "healthy runs: {:.1f}%{}{}\n", 100.0 * sum["healthy"].get<double>(),
               apart.empty() ? "" : "; not healthy: ", apart);
    if (spec && sum["unhealthy_within_spec"].get<double>() > 0.0) {
      fmt::print(summary(),
                 "within the spec but not healthy (not counted as meeting it): {:.1f}%\n",
                 100.0 * sum["unhealthy_within_spec"].get<double>());
    }
  }
  if (sum["runs"].get<std::size_t>() > 0) {
    // Invalid draws are no run and are in none of the statistics above: how many, and the keys.
    std::string keys;
    for (const auto& [key, share] : sum["invalid_by_key"].items()) {
      keys += fmt::format("{}{} {:.1f}%", keys.empty() ? "" : ", ", key, 100.0 * share.get<double>());
    }
    fmt::print(summary(), "stopped on a safety status: {:.1f}%; invalid draws: {:.1f}%{}{}\n",
               100.0 * sum["stopped"].get<double>(), 100.0 * sum["invalid"].get<double>(),
               keys.empty() ? "" : " (left out of the statistics; by key: ", keys.empty() ? "" : keys + ")");
  }
  print_counts(s);
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.csv.empty()) files.emplace_back(args.csv, study_csv(s.plan, s.outcomes));
  if (!args.json.empty()) files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  if (!args.report.empty()) {
    // The worst three runs again, with their traces: stops first, then the largest max error.
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < s.outcomes.size(); ++k) {
      const StudyOutcome& o = s.outcomes[k];
      if (o.ran && o.status != "invalid" && o.status != "error") order.push_back(k);
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const StudyOutcome& x = s.outcomes[a];
      const StudyOutcome& y = s.outcomes[b];
      if ((x.status == "ok") != (y.status == "ok")) return y.status == "ok";
      return x.metrics.max_position_error_after_settle > y.metrics.max_position_error_after_settle;
    });
    order.resize(std::min<std::size_t>(order.size(), 3));
    std::vector<SimulationResult> results(order.size());
    std::vector<Scenario> scenarios;
    for (std::size_t k = 0; k < order.size(); ++k) {
      run_study_job(s.plan, order[k], &results[k]);
      scenarios.push_back(parse_scenario(s.plan.text, s.plan.source,
                                         study_job_overrides(s.plan, order[k]), false));
    }
    const Model model(sc.robot);
    ReportInput report;
    report.command = recorded_command();
    std::size_t ran = 0;
    for (const StudyOutcome& o : s.outcomes) ran += o.ran ? 1 : 0;
    report.title = s.cancelled ? fmt::format("cpmsim montecarlo, interrupted: {} of {} runs of {}, the worst {}",
                                             ran, s.plan.runs, sc.source, order.size())
                               : fmt::format("cpmsim montecarlo: {} runs of {}, the worst {}", s.plan.runs,
                                             sc.source, order.size());
    report.model = &model;
    report.trajectory = sc.trajectory;
    report.options = sc.simulation;
    // Histograms of the error and norm metrics, and of each actuator's RMS force.
    nlohmann::json values = nlohmann::json::object();
    for (const std::string& m : study_metric_names()) {
      if (m.find('.') != std::string::npos && m.substr(m.find('.') + 1) != "rms_force") continue;
      nlohmann::json v = nlohmann::json::array();
      for (const nlohmann::json& r : j["results"]) {
        if (r["status"] == "ok") v.push_back(study_row_value(r, m));
      }
      values[m] = v;
    }
    // The drawn values of the same runs, for the scatter of each metric against each key.
    nlohmann::json drawn = nlohmann::json::object();
    for (const Distribution& d : sc.uncertainty.entries) drawn[d.key] = nlohmann::json::array();
    for (const nlohmann::json& r : j["results"]) {
      if (r["status"] != "ok" || !r.contains("draws")) continue;
      for (const auto& [k, v] : r["draws"].items()) {
        if (drawn.contains(k)) drawn[k].push_back(v);
      }
    }
    report.study = {{"summary", sum}, {"values", values}, {"draws", drawn}};
    std::string desc = fmt::format("seed {}; draws:", s.plan.seed);
    for (const Distribution& d : sc.uncertainty.entries) {
      desc += fmt::format(" {} {} [{:g}, {:g}]{}", d.key, distribution_name(d.kind), d.p[0], d.p[1],
                          d.relative_to.empty() ? "" : " times " + d.relative_to);
    }
    for (const Correlation& c : sc.uncertainty.correlations) {
      desc += fmt::format("; correlation of {} and {} {:g}", c.a, c.b, c.rho);
    }
    report.description = desc;
    for (std::size_t k = 0; k < order.size(); ++k) {
      std::vector<double> draws;
      study_job_overrides(s.plan, order[k], &draws);
      std::string label = fmt::format("run {}", order[k] % s.plan.runs);
      const std::vector<std::string> keys = study_draw_keys(s.plan, order[k]);
      for (std::size_t i = 0; i < keys.size(); ++i) label += fmt::format(" {}={:.4g}", keys[i], draws[i]);
      report.runs.push_back({label, scenarios[k].controller, &results[k], std::nullopt,
                             scenarios[k].actuators, std::nullopt});
    }
    files.emplace_back(args.report, render_report(report, assets));
  }
  write_files_atomic(files);
  if (s.cancelled) {
    std::fprintf(stderr, "cpmsim: montecarlo cancelled; the finished rows are written; --resume "
                         "FILE goes on from them\n");
    return cancelled_code();
  }
  if (s.journal) s.journal->remove();  // the outputs hold every job now
  return kOk;
}

int run_merge(const MergeArgs& args) {
  if (args.files.empty()) throw InputError("merge: give the results files to join");
  check_output_path(args.output);
  std::vector<std::filesystem::path> paths(args.files.begin(), args.files.end());
  std::vector<std::size_t> missing;
  const std::string merged = merge_study_files(paths, &missing);
  write_file_atomic(args.output, merged);
  if (!missing.empty()) {
    std::cerr << fmt::format("cpmsim: warning: merge: {} jobs are in none of the files (the "
                             "first: {}); the study is incomplete\n",
                             missing.size(), missing.front());
  }
  fmt::print(summary(), "merged {} files into {}\n", args.files.size(), args.output);
  return kOk;
}

}  // namespace cpmsim::cli
