#include "study_commands.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "cpmsim/cpmsim.hpp"
#include "mujoco_commands.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

namespace {

std::atomic<bool> g_cancel{false};

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_interrupt(int sig) {
  g_signal = sig;
  g_cancel.store(true);
}

// 130 after Ctrl-C, 143 after SIGTERM.
int cancelled_code() { return g_signal == SIGTERM ? kTerminated : kCancelled; }

// Ctrl-C and SIGTERM stop a study between simulations instead of killing it mid-write.
BatchOptions interruptible(unsigned threads) {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  BatchOptions b;
  b.threads = threads;
  b.progress = true;
  b.cancel = &g_cancel;
  return b;
}

// Checks the report's output path and assets before a study runs (empty: no report).
std::filesystem::path check_report(const std::string& report, const std::string& assets) {
  if (report.empty()) return {};
  check_output_path(report);
  const std::filesystem::path dir = report_assets_dir(assets);
  check_report_assets(dir);
  return dir;
}

// The HTML report of a study: the runs it chose, side by side, each run again with its trace.
// `gains` are the runs: a label, the controller with its gains, and the robot (posture) it ran.
struct ChosenRun {
  std::string label;
  ControllerParams controller;
  RobotParams robot;
};
void write_study_report(const std::string& path, const std::filesystem::path& assets,
                        const Scenario& sc, const std::string& title,
                        const std::vector<ChosenRun>& chosen) {
  if (path.empty()) return;
  std::vector<SimulationResult> results;
  results.reserve(chosen.size());
  for (const ChosenRun& c : chosen) {
    BatchJob job = job_from_scenario(sc);
    job.robot = c.robot;
    job.controller = c.controller;
    results.push_back(simulate(job));
  }
  const Model model(sc.robot);
  ReportInput report;
  report.command = recorded_command();
  report.title = title;
  report.description = fmt::format("{}; {}", sc.source, describe(sc.plant, sc.simulation.dt));
  report.model = &model;
  report.trajectory = sc.trajectory;
  report.options = sc.simulation;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    report.runs.push_back(
        {chosen[i].label, chosen[i].controller, &results[i], std::nullopt, sc.actuators, std::nullopt});
  }
  write_file_atomic(path, render_report(report, assets));
}

// The scenario with the plant of --plant / --link2; printed when it is not the default.
Scenario with_plant(Scenario sc, const std::string& plant, const std::string& link2) {
  sc.plant = resolve_plant(sc.plant, plant, link2);
  if (sc.plant.kind != PlantKind::analytic) {
    fmt::print(summary(), "plant: {}\n", describe(sc.plant, sc.simulation.dt));
  }
  return sc;
}

// The plant in a study's JSON, when it is not the default (the analytic plant's outputs keep
// their layout).

void write_json(const std::string& path, const nlohmann::json& j) {
  if (!path.empty()) write_file_atomic(path, stamped(j).dump(2) + "\n");
}

// A number of the fingerprint by its exact bits, or "unset".
std::string exact(const std::optional<double>& v) { return v ? journal_number(*v) : std::string("unset"); }

// The journal of runs of tune or postures (with its memo for the batches), when the command
// writes a file; a bad option that ends the command before any run leaves no new journal.
struct CommandJournal {
  std::unique_ptr<RunJournal> journal;
  std::unique_ptr<RunJournalMemo> memo;
  bool resumed = false;  // opened with --resume: kept whatever happens

  CommandJournal(const std::string& command, const Fingerprint& f, const Scenario& sc,
                 const std::vector<std::string>& outputs, const std::string& resume) {
    const std::filesystem::path path = command_journal(outputs, resume, command);
    if (path.empty()) return;
    resumed = !resume.empty();
    journal = std::make_unique<RunJournal>(command, f.hex(), sc.source, path, resumed);
    memo = std::make_unique<RunJournalMemo>(*journal);
  }
  BatchMemo* batch_memo() { return memo.get(); }
  // A note on stderr: how many runs the journal gave.
  void note() const {
    if (memo && memo->found() > 0) {
      fmt::print(stderr, "cpmsim: note: {} runs read from the journal {}\n", memo->found(),
                 journal->path().string());
    }
  }
  // Once the outputs are written whole.
  void remove() {
    if (journal) journal->remove();
  }
  // A command ended by bad input: a journal it made that holds no run goes.
  void drop_if_empty() {
    if (journal && !resumed && journal->recorded() == 0) journal->remove();
  }
};

}  // namespace

int run_tune(const TuneArgs& args) {
  const Scenario sc = with_plant(load_scenario_with(args.scenario, args.set), args.plant, args.link2);
  if (!args.json.empty()) check_output_path(args.json);
  const std::filesystem::path assets = check_report(args.report, args.report_assets);
  std::vector<ControllerType> types;
  if (args.controller == "all") {
    types.assign(kAllControllers.begin(), kAllControllers.end());
  } else if (const auto t = controller_from_name(args.controller);
             t && *t != ControllerType::anfis_pd) {
    types.push_back(*t);
  } else {
    throw InputError(fmt::format("--controller {}: expected all (the paper's four), pd, "
                                 "pd_gravity, pd_feedforward, computed_torque, adaptive or "
                                 "sliding_mode",
                                 args.controller));
  }
  TuneObjective objective;
  if (args.objective == "paper") {
    objective = TuneObjective::paper;
  } else if (args.objective == "rsme") {
    objective = TuneObjective::rsme;
  } else {
    throw InputError(fmt::format("--objective {}: expected paper or rsme", args.objective));
  }
  TuneOptions opt;
  opt.spec = args.spec;
  opt.rel_tol = args.tolerance;
  opt.round_gains = !args.no_round;
  opt.margins.gain = args.min_gain_margin;
  opt.margins.delay_periods = args.min_delay_margin;
  opt.batch = interruptible(args.threads);
  // The journal: every run of the searches, so that --resume after a kill reads them instead of
  // simulating them again (the searches are deterministic: the same runs in the same order).
  Fingerprint f;
  f.part(version());
  f.part("tune");
  f.part(sc.source);
  f.part(scenario_to_toml(sc));
  for (const ControllerType t : types) f.part(std::string("--controller ") + controller_name(t));
  f.part("--objective " + args.objective);
  f.part("--spec " + exact(opt.spec));
  f.part("--tolerance " + exact(opt.rel_tol));
  f.part(opt.round_gains ? "rounded" : "--no-round");
  f.part("--min-gain-margin " + exact(opt.margins.gain));
  f.part("--min-delay-margin " + exact(opt.margins.delay_periods));
  CommandJournal journal("tune", f, sc, {args.json, args.report}, args.resume);
  opt.batch.memo = journal.batch_memo();

  const auto start = std::chrono::steady_clock::now();
  std::vector<TuneResult> results;
  bool cancelled = false;
  // One bar for the command: the searches' lengths are not known in advance, so the total is
  // estimated (about 35 simulations a search for the paper's objective, 100 for the RSME's; the
  // searches done so far once there are some) and corrected after each search.
  Progress progress(stderr);
  const std::size_t per_search = objective == TuneObjective::rsme ? 100 : 35;
  progress.begin(types.size() * per_search);
  opt.batch.overall = &progress;
  for (std::size_t i = 0; i < types.size(); ++i) {
    const ControllerType t = types[i];
    progress.set_label(fmt::format("tune {}/{}: {}", i + 1, types.size(), controller_name(t)));
    TuneResult r;
    try {
      r = tune(sc, t, objective, opt);
    } catch (const InputError&) {
      journal.drop_if_empty();  // a bad option (--spec, --tolerance, a margin) stops before any run
      throw;
    }
    progress.set_total(progress.done() + (types.size() - i - 1) * (progress.done() / (i + 1)));
    if (r.cancelled) {
      // Ctrl-C: the rows finished before it are kept (printed and written).
      cancelled = true;
      break;
    }
    results.push_back(std::move(r));
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  journal.note();

  fmt::print(summary(),
             "{}: tuning ({} objective), max_force {} N, settle_time {} s\n\n", sc.source,
             args.objective, sc.actuators.max_force, sc.simulation.settle_time);
  fmt::print(summary(),
             "{:<16} {:>11} {:>9} | {:>11} {:>9} {:>11} {:>8} {:>5} | {:>8} {:>6} {:>5} | {:>7} "
             "{:>8}\n",
             "controller", "Kp", "Kd", "pos RSME", "vel RSME", "max|e|>set", "spec", "ok",
             "peak |F|", "sat %", "sims", "GM", "DM [ms]");
  fmt::print(summary(), "{:-<137}\n", "");
  nlohmann::json rows = nlohmann::json::array();
  int total = 0;
  bool all_ok = true;
  // The gains are tune's own: the scenario's are no trap here.
  std::vector<std::string> warnings = trajectory_warnings(sc.trajectory);
  add_warnings(warnings, simulation_warnings(sc.simulation, sc.trajectory));
  for (const TuneResult& r : results) {
    const Metrics& m = r.outcome.metrics;
    fmt::print(summary(),
               "{:<16} {:>11.6g} {:>9.6g} | {:>11.4e} {:>9.4f} {:>11.3e} {:>8} {:>5} | {:>8.2f} "
               "{:>6.2f} {:>5} | {:>7} {:>8}\n",
               controller_name(r.type), r.kp, r.kd, m.position_rsme, m.velocity_rsme,
               m.max_position_error_after_settle,
               r.spec ? fmt::format("{:.0e}", *r.spec) : std::string("-"), r.ok ? "yes" : "NO",
               m.peak_force, 100.0 * m.saturated_fraction, r.simulations,
               !r.outcome.ran ? std::string("-")
               : r.gain_margin ? fmt::format("{:.4g}", *r.gain_margin)
                               : std::string(">1e6"),
               !r.outcome.ran  ? std::string("-")
               : r.delay_margin ? fmt::format("{:.4g}", 1e3 * *r.delay_margin)
                                : std::string("inf"));
    total += r.simulations;
    all_ok = all_ok && r.ok;
    nlohmann::json j = tune_row(r, args.objective, sc.simulation);
    add_warnings(warnings, j["warnings"].get<std::vector<std::string>>(),
                 std::string(controller_name(r.type)) + ": ");
    rows.push_back(j);
  }
  fmt::print(summary(), "\n");
  for (const TuneResult& r : results) fmt::print(summary(),
                                                 "{}: {}\n", controller_name(r.type), r.message);
  fmt::print(summary(), "\n{} simulations in {:.2f} s on {} thread(s)\n", total, wall,
             batch_threads(opt.batch));
  print_warnings(warnings);
  nlohmann::json j = {{"schema", json_schema::tune},
                      {"scenario", scenario_to_json(sc)},
                      {"results", rows},
                      {"simulations", total},
                      {"wall_time", wall},
                      {"warnings", warnings}};
  add_plant_if_not_default(j, sc.plant);
  if (cancelled) {
    // What finished: the controllers whose search ended; the journal keeps the runs of the
    // search that was cut.
    j["cancelled"] = true;
    j["complete"] = false;
    j["jobs_finished"] = results.size();
    j["jobs_planned"] = types.size();
    write_json(args.json, j);
    std::fprintf(stderr, "cpmsim: tune cancelled after %zu of %zu controllers (their rows are "
                 "kept)%s\n", results.size(), types.size(),
                 journal.journal ? fmt::format("; the journal {} keeps the runs made: the same "
                                               "command with --resume {} goes on from them",
                                               journal.journal->path().string(),
                                               journal.journal->path().string()).c_str()
                                 : "");
    return cancelled_code();
  }
  write_json(args.json, j);
  std::vector<ChosenRun> chosen;
  for (const TuneResult& r : results) {
    ControllerParams c = sc.controller;
    c = with_gains(sc, r.type, r.kp, r.kd, r.lambda);
    chosen.push_back({fmt::format("{} (Kp {:.6g}, Kd {:.6g})", controller_name(r.type), r.kp, r.kd),
                      c, sc.robot});
  }
  write_study_report(args.report, assets, sc,
                     fmt::format("cpmsim tune: the gains found ({} objective)", args.objective),
                     chosen);
  journal.remove();  // the outputs hold every search now
  return all_ok ? 0 : kNoSolution;
}

int run_feasibility(const FeasibilityArgs& args) {
  const Scenario sc = with_plant(load_scenario_with(args.scenario, args.set), args.plant, args.link2);
  if (!args.json.empty()) check_output_path(args.json);
  FeasibilityOptions options;
  options.margin = args.margin;
  options.robot = force_robot_from_name(args.robot, "--robot");
  const FeasibilityReport f = analyse_feasibility(sc, options);
  const double T = plan_simulation(sc.simulation, sc.trajectory.duration()).duration;
  fmt::print(summary(),
             "{}: {} trajectory, {} s, inverse dynamics at {} times (every RK4 step) of {}, {}\n\n",
             sc.source, sc.trajectory.type_name(), T, f.times,
             f.robot == ForceRobot::plant ? "the plant's robot" : "the controller's model",
             f.with_friction ? "friction included" : "without friction");
  const char* axis = "xyz";
  for (int i = 0; i < 3; ++i) {
    fmt::print(summary(),
               "  actuator {} (F_{}): peak {:9.3f} N at t = {:.4f} s  ({:.1f}% of {} N)\n", i + 1,
               axis[i], f.peak_force[i], f.peak_time[i], 100.0 * f.peak_force[i] / f.max_force,
               f.max_force);
  }
  const double pct = 100.0 * f.margin;
  std::string verdict;
  if (!f.feasible) {
    verdict = "INFEASIBLE (an actuator needs more than max_force)";
  } else if (f.feasible_with_margin) {
    verdict = fmt::format("feasible with {:.1f}% headroom (at least the {:g}% asked)",
                          100.0 * f.headroom, pct);
  } else {
    verdict = fmt::format("feasible, but with only {:.1f}% headroom (less than the {:g}% asked: "
                          "--margin)",
                          100.0 * f.headroom, pct);
  }
  fmt::print(summary(), "\n  at the nominal speed: {}\n", verdict);
  std::string speed;
  const std::string keep = pct > 0.0 ? fmt::format(" (keeping {:g}% headroom)", pct) : "";
  if (std::isinf(f.max_speed_factor)) {
    speed = "no speed up to 1e6 times the nominal is limiting";
  } else if (f.max_speed_factor == 0.0) {
    speed = "no uniform time scaling is feasible" + keep;
  } else if (f.max_speed_factor >= 1.0) {
    speed = fmt::format(
        "the path can run up to {:.4f}x faster{} (in {:.4g} s instead of {:.4g} s); actuator {} "
        "then reaches the limit near t = {:.4f} s of the nominal timing",
        f.max_speed_factor, keep, T / f.max_speed_factor, T, f.limiting_actuator + 1,
        f.limiting_time);
  } else {
    speed = fmt::format(
        "the path must be slowed down {:.4f}x{} (to {:.4g} s instead of {:.4g} s); actuator {} "
        "limits near t = {:.4f} s of the nominal timing",
        1.0 / f.max_speed_factor, keep, T / f.max_speed_factor, T, f.limiting_actuator + 1,
        f.limiting_time);
  }
  fmt::print(summary(), "  fastest uniform time scaling: {}\n", speed);
  if (f.min_speed_factor > 0.0) {
    fmt::print(summary(),
               "  and it must run at least {:.4f}x the nominal speed\n", f.min_speed_factor);
  }
  fmt::print(summary(),
             "  smallest singularity margin: |sin(th{}1 - th{}2)| = {:.4f} at t = {:.4f} s, "
             "point ({:.4f}, {:.4f}, {:.4f}) m (limb {})\n",
             f.min_singularity_limb + 1, f.min_singularity_limb + 1, f.min_singularity_measure,
             f.min_singularity_time, f.min_singularity_point.x(), f.min_singularity_point.y(),
             f.min_singularity_point.z(), f.min_singularity_limb + 1);
  nlohmann::json j = feasibility_document(sc, f);
  // Inverse dynamics only: the gains and the sampling are no trap here.
  const std::vector<std::string> warnings = trajectory_warnings(sc.trajectory);
  print_warnings(warnings);
  j["warnings"] = warnings;
  add_plant_if_not_default(j, sc.plant);
  write_json(args.json, j);
  // A path infeasible, or without the headroom asked, is a study that found nothing, as for tune
  // and postures.
  return f.feasible_with_margin ? kOk : kNoSolution;
}

int run_retime(const RetimeArgs& args) {
  const Scenario sc = with_plant(load_scenario_with(args.scenario, args.set), args.plant, args.link2);
  if (!args.json.empty()) check_output_path(args.json);
  if (!args.scenario_out.empty()) check_output_path(args.scenario_out);
  {
    // No output over the input or over the other output.
    namespace fs = std::filesystem;
    const auto same = [](const std::string& a, const std::string& b) {
      return !a.empty() && !b.empty() && fs::weakly_canonical(a) == fs::weakly_canonical(b);
    };
    for (const auto& [option, path] : {std::pair<const char*, const std::string*>{"--json", &args.json},
                                       {"--scenario-out", &args.scenario_out}}) {
      if (same(*path, args.scenario)) {
        throw InputError(fmt::format("{} {}: is the scenario read; write to another file", option,
                                     *path),
                         option);
      }
    }
    if (same(args.json, args.scenario_out)) {
      throw InputError(fmt::format("--json and --scenario-out are both {}: give two files",
                                   args.json),
                       "--scenario-out");
    }
  }
  // A scenario that cannot be written with the new trajectory is refused before any work.
  if (!args.scenario_out.empty()) (void)with_trajectory(sc, sc.trajectory);
  RetimeOptions options;
  options.margin = args.margin;
  options.grid = args.grid;
  options.robot = force_robot_from_name(args.robot, "--robot");
  const RetimeResult r = retime(sc, options);
  const char* axis = "xyz";
  std::string limits;
  if (std::isfinite(r.limit)) {
    limits = fmt::format("|F| <= {:g} N ({:g} N less {:g}% headroom)", r.limit,
                         sc.actuators.max_force, 100.0 * r.margin);
  }
  for (int i = 0; i < 3; ++i) {
    if (std::isfinite(r.max_speed[i])) {
      limits += fmt::format("{}|v_{}| <= {:g} m/s", limits.empty() ? "" : ", ", axis[i],
                            r.max_speed[i]);
    }
  }
  fmt::print(summary(),
             "{}: the {} path retimed on {} grid points, {} of {}, {}\n  limits: {}\n\n",
             sc.source, (std::holds_alternative<RetimedTrajectory>(sc.trajectory.variant())
                             ? std::get<RetimedTrajectory>(sc.trajectory.variant()).path()
                             : sc.trajectory)
                            .type_name(),
             r.grid.size(),
             "inverse dynamics",
             r.robot == ForceRobot::plant ? "the plant's robot" : "the controller's model",
             r.with_friction ? fmt::format("friction included ({} fixed-point iterations)",
                                           r.iterations)
                             : std::string("without friction"),
             limits);
  fmt::print(summary(), "  time-optimal duration T*     {:10.4f} s\n", r.optimal_duration);
  fmt::print(summary(),
             "  written (smooth) duration    {:10.4f} s  ({:+.2f}% of T*: C2 through the grid, "
             "limits lowered where it overshot, {:.4f}x slower to whole sample periods)\n",
             r.written_duration, 100.0 * (r.written_duration / r.optimal_duration - 1.0),
             r.slowdown);
  if (std::isfinite(r.uniform_duration)) {
    fmt::print(summary(),
               "  uniform time scaling         {:10.4f} s  (the scenario's own timing, {:.4g} s, "
               "scaled; {:.3f}x T*)\n",
               r.uniform_duration, r.original_duration, r.uniform_duration / r.optimal_duration);
  } else {
    fmt::print(summary(), "  uniform time scaling         none is feasible\n");
  }
  if (!r.original_at_rest) {
    fmt::print(summary(),
               "  (the scenario's own timing does not start and end at rest, its scaling keeps "
               "that; T* starts and ends at rest)\n");
  }
  if (r.limiting_actuator >= 0) {
    fmt::print(summary(), "  limiting actuator            {} (F_{}): at its limit {:.1f}% of T*",
               r.limiting_actuator + 1, axis[r.limiting_actuator],
               100.0 * r.actuator_share[r.limiting_actuator]);
  } else {
    fmt::print(summary(), "  limiting actuator            none");
  }
  fmt::print(summary(), " (x {:.1f}%, y {:.1f}%, z {:.1f}%, speed {:.1f}%)\n",
             100.0 * r.actuator_share[0], 100.0 * r.actuator_share[1],
             100.0 * r.actuator_share[2], 100.0 * r.speed_share);
  fmt::print(summary(),
             "  check at {} points (10 a cell): worst |F| / limit = {:.6f} at t = {:.4f} s{}\n",
             r.checked_points, r.worst_force_ratio, r.worst_force_time,
             r.max_speed.allFinite() || (r.max_speed.array() < 1e300).any()
                 ? fmt::format(", worst |v| / max_speed = {:.6f}", r.worst_speed_ratio)
                 : std::string());
  nlohmann::json j = retime_document(sc, r);
  const std::vector<std::string> warnings = trajectory_warnings(sc.trajectory);
  print_warnings(warnings);
  j["warnings"] = warnings;
  add_plant_if_not_default(j, sc.plant);
  // Every output is made before any is written, so that a failure leaves none.
  std::string toml;
  if (!args.scenario_out.empty()) {
    const Scenario out = with_trajectory(sc, r.trajectory);
    validate_scenario(out);
    toml = fmt::format("# Written by cpmsim retime from {}: its path with the time-optimal "
                       "timing ({:.6g} s instead of {:.6g} s)\n\n",
                       sc.source, r.written_duration, r.original_duration) +
           scenario_to_toml(out);
  }
  write_json(args.json, j);
  if (!args.scenario_out.empty()) {
    write_file_atomic(args.scenario_out, toml);
    fmt::print(summary(), "  wrote {} (cpmsim simulate runs it)\n", args.scenario_out);
  }
  return kOk;
}

int run_workspace(const WorkspaceArgs& args) {
  const Scenario sc = with_plant(load_scenario_with(args.scenario, args.set), args.plant, args.link2);
  // (The outputs apart from the input and from each other: main's check_distinct_files.)
  if (!args.json.empty()) check_output_path(args.json);
  if (!args.csv.empty()) check_output_path(args.csv);
  // The assets are checked before the computation, which takes minutes at a fine resolution.
  const std::filesystem::path assets = check_report(args.report, args.report_assets);
  const ForceRobot robot = force_robot_from_name(args.robot, "--robot");
  WorkspaceOptions options;
  options.resolution = args.resolution;
  options.margin = args.margin;
  options.refine = args.refine;
  options.keep_points = !args.csv.empty() || !args.report.empty();
  const BatchOptions batch = interruptible(args.threads);
  options.threads = batch.threads;
  options.cancel = batch.cancel;
  const WorkspaceResult w = analyse_workspace(sc, options, robot);
  if (w.cancelled) {
    fmt::print(stderr, "workspace: interrupted; nothing written\n");
    return cancelled_code();
  }
  // The report draws the task path: 400 samples show a circle smoothly; otherwise 2 suffice.
  const WorkspacePathCheck path =
      check_workspace_path(sc, w.margin, args.report.empty() ? 2 : 400, robot);
  const RobotParams& params = force_robot_params(sc, robot);
  fmt::print(summary(),
             "{}: usable workspace of {} (posture {}), |sin(th_i1 - th_i2)| >= {:g}{}\n",
             sc.source, robot == ForceRobot::plant ? "the plant's robot" : "the controller's model",
             fmt::format("{:+d} {:+d} {:+d}", params.posture[0], params.posture[1], params.posture[2]),
             w.margin, has_stroke(params) ? ", within the sliders' strokes" : "");
  fmt::print(summary(),
             "  grid: {} x {} x {} cubes of {:g} m over the bounding box [{:.4f}, {:.4f}] x "
             "[{:.4f}, {:.4f}] x [{:.4f}, {:.4f}] m, boundary cubes bisected {} times\n\n",
             w.cells[0], w.cells[1], w.cells[2], w.resolution, w.box_min.x(), w.box_max.x(),
             w.box_min.y(), w.box_max.y(), w.box_min.z(), w.box_max.z(), w.refine);
  fmt::print(summary(),
             "  volume             {:.6f} m^3 +- {:.6f} (it lies in [{:.6f}, {:.6f}]; {:.1f}% of "
             "the box)\n",
             w.volume, w.volume_error_bound, w.volume_lower, w.volume_upper,
             w.box_volume > 0.0 ? 100.0 * w.volume / w.box_volume : 0.0);
  fmt::print(summary(), "  usable grid points {} of {}\n", w.usable_points, w.grid_points);
  if (w.usable_points > 0) {
    const auto at = [](const WorkspaceExtreme& e) {
      return fmt::format("at ({:.4f}, {:.4f}, {:.4f}) m", e.q.x(), e.q.y(), e.q.z());
    };
    fmt::print(summary(), "  extent             [{:.4f}, {:.4f}] x [{:.4f}, {:.4f}] x [{:.4f}, {:.4f}] m\n",
               w.usable_min.x(), w.usable_max.x(), w.usable_min.y(), w.usable_max.y(),
               w.usable_min.z(), w.usable_max.z());
    fmt::print(summary(), "  least |sin|        {:.4f} {}\n", w.min_measure.value, at(w.min_measure));
    fmt::print(summary(), "  largest cond(M)    {:.4g} {}\n", w.max_mass_condition.value,
               at(w.max_mass_condition));
    fmt::print(summary(), "  largest |K_i|      {:.3f} N {} (the force holding the platform at rest)\n",
               w.max_holding_force.value, at(w.max_holding_force));
    if (std::isfinite(w.max_force)) {
      fmt::print(summary(),
                 "  least capability   {:.3f} m/s^2 {} (the acceleration {:g} N gives in every "
                 "direction from rest{})\n",
                 w.min_force_capability.value, at(w.min_force_capability), w.max_force,
                 w.min_force_capability.value < 0.0 ? "; < 0: it cannot hold the platform there" : "");
    }
  }
  if (path.inside) {
    fmt::print(summary(),
               "\n  the task path lies inside: its least |sin(th{}1 - th{}2)| is {:.4f} at t = "
               "{:.4f} s\n",
               path.min_singularity_limb + 1, path.min_singularity_limb + 1,
               path.min_singularity_measure, path.min_singularity_time);
  } else {
    fmt::print(summary(),
               "\n  the task path LEAVES the usable workspace at t = {:.4f} s, q_d = ({:.4f}, "
               "{:.4f}, {:.4f}) m\n",
               path.first_outside_time, path.first_outside_point.x(), path.first_outside_point.y(),
               path.first_outside_point.z());
  }
  nlohmann::json j = workspace_document(sc, w, path, robot);
  const std::vector<std::string> warnings = trajectory_warnings(sc.trajectory);
  print_warnings(warnings);
  j["warnings"] = warnings;
  add_plant_if_not_default(j, sc.plant);
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.json.empty()) files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  if (!args.csv.empty()) files.emplace_back(args.csv, workspace_csv(w));
  if (!args.report.empty()) {
    const Model model(params);
    WorkspaceReportInput report;
    report.title = fmt::format("cpmsim workspace: {}", sc.source);
    report.description = fmt::format("{}; {}", sc.source, describe(sc.plant, sc.simulation.dt));
    report.command = recorded_command();
    report.robot_label = robot == ForceRobot::plant ? "the plant's robot" : "the controller's model";
    report.model = &model;
    report.workspace = &w;
    report.path = &path;
    files.emplace_back(args.report, render_workspace_report(report, assets));
  }
  // All or nothing: a report that cannot be written leaves no JSON or CSV behind either.
  write_files_atomic(files);
  // A task that leaves the usable workspace is a study that found no solution, as feasibility's.
  return path.inside ? kOk : kNoSolution;
}

int run_size(const SizeArgs& args) {
  if (!args.json.empty()) check_output_path(args.json);
  std::vector<Override> overrides;
  for (const std::string& a : args.set) overrides.push_back(parse_override(a));
  const std::string text = read_scenario_text(args.scenario);
  SizeOptions options;
  options.spec = args.spec;
  options.step = args.step;
  options.runs = args.runs;
  options.quantile = args.quantile;
  options.seed = args.seed;
  options.batch = interruptible(args.threads);
  options.batch.progress = false;
  const SizeResult r = size_actuators(text, args.scenario, overrides, options);
  if (r.cancelled) {
    std::fprintf(stderr, "cpmsim: size cancelled after %zu limits tried; a search cut short has "
                         "no answer, so nothing is written\n",
                 r.probes.size());
    return cancelled_code();
  }
  const char* axis = "xyz";
  std::string criterion =
      fmt::format("max |e| after settle_time < {:g} m ({}) with a healthy run", r.spec, r.spec_origin);
  if (r.runs > 0) {
    criterion += fmt::format(", in at least {:g}% of {} robots drawn from [uncertainty]",
                             100.0 * r.quantile, r.runs);
  }
  fmt::print(summary(), "{}: the smallest max_force, in steps of {:g} N, meeting {}\n\n",
             args.scenario, r.step, criterion);
  const auto describe = [&](const SizeProbe& p) {
    if (r.runs > 0) {
      return fmt::format("{:.1f}% of {} runs meet it", 100.0 * p.share, p.runs);
    }
    return fmt::format("{}, max |e| after settle {:.4g} m, {}, peak requested {:.2f} N", p.status,
                       p.max_error, p.health, p.peak_requested_force);
  };
  if (!r.found) {
    fmt::print(summary(), "  no limit up to {:g} N meets it: {}\n",
               r.probes.empty() ? kMaxSizeForce : r.probes.back().max_force,
               r.probes.empty() ? std::string() : describe(r.probes.back()));
  } else {
    fmt::print(summary(), "  max_force = {:g} N meets it: {}\n", r.at.max_force, describe(r.at));
    if (r.below) {
      fmt::print(summary(), "  max_force = {:g} N does not: {}\n", r.below->max_force,
                 describe(*r.below));
    } else {
      fmt::print(summary(), "  (the lowest step, {:g} N, meets it)\n", r.at.max_force);
    }
    if (r.runs == 0) {
      fmt::print(summary(), "\n  at {:g} N, per actuator (docs/sizing.md):\n", r.at.max_force);
      for (int i = 0; i < 3; ++i) {
        const ActuatorSizing& a = r.at.metrics.actuators[static_cast<std::size_t>(i)];
        fmt::print(summary(),
                   "    {}: peak |F| {:8.3f} N, RMS {:8.3f} N, peak speed {:.4f} m/s, peak |F v| "
                   "{:.3f} W\n",
                   axis[i], a.peak_force, a.rms_force, a.peak_speed, a.peak_power);
      }
    }
    fmt::print(summary(), "  ({} limits tried)\n", r.probes.size());
  }
  nlohmann::json j = size_document(r);
  j["scenario"] = scenario_to_json(parse_scenario(text, args.scenario, overrides));
  write_json(args.json, j);
  return r.found ? kOk : kNoSolution;
}

namespace {

std::string timing_sentence(const LoopTiming& t) {
  std::string s;
  switch (t.kind) {
    case LoopTimingKind::continuous:
      s = fmt::format("the law at every RK4 stage (continuous control, dt = {} s)", t.dt);
      break;
    case LoopTimingKind::held:
      s = fmt::format("the law held over each step of {} s (continuous control with actuator "
                      "dynamics)",
                      t.dt);
      break;
    case LoopTimingKind::sampled:
      s = fmt::format("sampled at {:.6g} Hz with a zero-order hold (period {} s)", 1.0 / t.period,
                      t.period);
      break;
  }
  if (t.time_constant > 0.0 || t.delay > 0.0) {
    s += fmt::format("; actuators: lag {} s, delay {} s", t.time_constant, t.delay);
  }
  if (t.velocity == VelocitySensing::difference) {
    s += t.velocity_cutoff > 0.0
             ? fmt::format("; velocity by difference, low-passed at {} Hz", t.velocity_cutoff)
             : std::string("; velocity by difference");
  }
  return s;
}

std::string margin_text(const std::optional<double>& g) {
  return g ? fmt::format("{:.4g}", *g) : std::string(">1e6");
}

std::string delay_text(double d, bool capped) {
  if (!std::isfinite(d)) return "unbounded";
  return fmt::format("{}{:.4g} ms", capped ? ">=" : "", 1e3 * d);
}

}  // namespace

int run_stability(const StabilityArgs& args) {
  const Scenario sc = with_plant(load_scenario_with(args.scenario, args.set), args.plant, args.link2);
  if (!args.json.empty()) check_output_path(args.json);
  StabilityOptions options;
  options.points = args.points;
  options.margins = !args.no_margins;
  const StabilityReport r = analyze_stability(sc, options);
  const LoopTiming& t = r.timing;
  fmt::print(summary(), "{}: {} on {}, {} trajectory\n", sc.source,
             controller_name(sc.controller.type),
             sc.plant.robot || sc.plant.friction.any() ? "the plant's robot" : "the model",
             sc.trajectory.type_name());
  fmt::print(summary(), "  loop: {}\n", timing_sentence(t));
  fmt::print(summary(),
             "  linearised about q_d at {} times: the plant's M, G, K and viscous friction, the "
             "law's own model and gains{}\n\n",
             r.results.size(),
             sc.controller.type == ControllerType::adaptive ? " (adaptation frozen at the initial "
                                                              "estimates)"
                                                            : "");
  const bool continuous = t.kind == LoopTimingKind::continuous;
  fmt::print(summary(), "  {:>9}  {:>16}  {:>8}  {:>11}  {:>12}\n", "t [s]",
             continuous ? "max Re(l) [1/s]" : "spectral radius", "stable", "gain margin",
             "delay margin");
  // At most 12 rows on screen: evenly spaced, the worst and the limiting points included.
  const std::size_t n = r.results.size();
  std::vector<bool> shown(n, n <= 12);
  if (n > 12) {
    for (std::size_t k = 0; k < 10; ++k) shown[k * (n - 1) / 9] = true;
    shown[r.worst] = true;
    shown[r.gain_limiting] = true;
    shown[r.delay_limiting] = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!shown[i]) continue;
    const StabilityPoint& p = r.results[i];
    const double score = continuous ? p.loop.max_real_part : p.loop.spectral_radius;
    fmt::print(summary(), "  {:9.4f}  {:>16}  {:>8}  {:>11}  {:>12}{}\n", p.time,
               std::isfinite(score) ? fmt::format("{:.6g}", score) : std::string("-"),
               p.loop.stable ? "yes" : "NO",
               options.margins ? margin_text(p.margins.gain_margin) : std::string("-"),
               options.margins ? delay_text(p.margins.delay_margin, p.margins.delay_margin_capped)
                               : std::string("-"),
               i == r.worst ? "  <- worst" : "");
  }
  if (n > 12) {
    fmt::print(summary(), "  ({} of {} points shown; --json has all)\n",
               std::count(shown.begin(), shown.end(), true), n);
  }
  const StabilityPoint& w = r.results[r.worst];
  fmt::print(summary(), "\n  verdict: {}", r.stable ? "stable at every point"
                                                  : fmt::format("UNSTABLE (worst at t = {:.4f} s)",
                                                                w.time));
  if (options.margins) {
    fmt::print(summary(), "; gain margin {} (at t = {:.4f} s), delay margin {} (at t = {:.4f} s)",
               margin_text(r.gain_margin), r.results[r.gain_limiting].time,
               delay_text(r.delay_margin, r.delay_margin_capped),
               r.results[r.delay_limiting].time);
  }
  fmt::print(summary(), "\n");
  const std::vector<std::string> warnings = stability_warnings(sc, r);
  print_warnings(warnings);
  nlohmann::json j = stability_document(sc, r);
  j["warnings"] = warnings;
  add_plant_if_not_default(j, sc.plant);
  write_json(args.json, j);
  return r.stable ? kOk : kNoSolution;
}

int run_postures(const PosturesArgs& args) {
  const Scenario sc = with_plant(load_scenario_with(args.scenario, args.set), args.plant, args.link2);
  if (!args.json.empty()) check_output_path(args.json);
  const std::filesystem::path assets = check_report(args.report, args.report_assets);
  std::optional<TuneOptions> tune_opt;
  if (args.tune && !is_paper_controller(sc.controller.type)) {
    throw InputError(fmt::format("postures --tune: controller.type = {}: the tuner chooses Kp and Kd "
                                 "of the paper's four laws; {} has gains of its own "
                                 "(docs/control.md)",
                                 controller_name(sc.controller.type),
                                 controller_name(sc.controller.type)));
  }
  if (args.tune) tune_opt = TuneOptions{};
  BatchOptions batch = interruptible(args.threads);
  // The journal: every run (the 8 postures', and with --tune their searches'), read instead of
  // simulated again by --resume after a kill.
  Fingerprint f;
  f.part(version());
  f.part("postures");
  f.part(sc.source);
  f.part(scenario_to_toml(sc));
  f.part(args.tune ? "--tune" : "the scenario's gains");
  CommandJournal journal("postures", f, sc, {args.json, args.report}, args.resume);
  batch.memo = journal.batch_memo();
  Progress progress(stderr);  // one bar for the command; study_postures sets its total
  progress.begin(8, "postures");
  batch.overall = &progress;
  PostureStudy st;
  try {
    st = study_postures(sc, tune_opt, batch);
  } catch (const InputError&) {
    journal.drop_if_empty();
    throw;
  }
  progress.finish();
  journal.note();
  if (st.cancelled) {
    // The postures whose run finished, and no verdict: the best of a part is no answer.
    std::size_t finished = 0;
    nlohmann::json rows = nlohmann::json::array();
    for (const PostureResult& r : st.rows) {
      if (!r.outcome.ran) continue;
      ++finished;
      rows.push_back(posture_row(r, sc.simulation));
    }
    nlohmann::json j;
    j["schema"] = json_schema::postures;
    j["scenario"] = scenario_to_json(sc);
    j["results"] = rows;
    j["complete"] = false;
    j["jobs_finished"] = finished;
    j["jobs_planned"] = st.rows.size();
    j["best"] = nullptr;
    add_plant_if_not_default(j, sc.plant);
    write_json(args.json, j);
    fmt::print(stderr, "cpmsim: postures cancelled after {} of {} postures' runs{}\n", finished,
               st.rows.size(),
               journal.journal ? fmt::format(" (their rows are written); the journal {} keeps the "
                                             "runs made: the same command with --resume {} goes "
                                             "on from them",
                                             journal.journal->path().string(),
                                             journal.journal->path().string())
                               : std::string());
    return cancelled_code();
  }
  fmt::print(summary(), "{}: {} controller on the 8 postures, {} gains\n\n", sc.source,
             controller_name(sc.controller.type), args.tune ? "tuned (paper's procedure)" : "the scenario's");
  fmt::print(summary(),
             "{:<12} {:>10} {:>8} | {:>11} {:>9} {:>11} {:>8} {:>6} | {:>9} {:>9} {:>9} {:<14}\n",
             "posture", "Kp", "Kd", "pos RSME", "vel RSME", "max|e|>set", "peak |F|", "sat %",
             "cond(M)", "min |s12|", "ID peak", "status");
  fmt::print(summary(), "{:-<135}\n", "");
  nlohmann::json rows = nlohmann::json::array();
  // With --tune the gains are tune's own: the scenario's are no trap then.
  std::vector<std::string> warnings = args.tune ? trajectory_warnings(sc.trajectory)
                                                : scenario_warnings(sc);
  if (args.tune) add_warnings(warnings, simulation_warnings(sc.simulation, sc.trajectory));
  for (int k = 0; k < 8; ++k) {
    const PostureResult& r = st.rows[static_cast<std::size_t>(k)];
    const Metrics& m = r.outcome.metrics;
    const std::string name =
        fmt::format("({:+d},{:+d},{:+d}){}", r.posture[0], r.posture[1], r.posture[2],
                    k == st.best ? " *" : "");
    fmt::print(summary(),
               "{:<12} {:>10.6g} {:>8.6g} | {:>11.4e} {:>9.4f} {:>11.3e} {:>8.2f} {:>6.2f} | "
               "{:>9.4f} {:>9.4f} {:>9.3f} {:<14}\n",
               name, r.kp.maxCoeff(), r.kd.maxCoeff(), m.position_rsme, m.velocity_rsme,
               m.max_position_error_after_settle, m.peak_force, 100.0 * m.saturated_fraction,
               r.max_mass_condition, r.min_singularity_measure, r.peak_inverse_dynamics_force,
               status_name(r.outcome.status.code));
    nlohmann::json j = posture_row(r, sc.simulation);
    add_warnings(warnings, j["warnings"].get<std::vector<std::string>>(),
                 fmt::format("({:+d},{:+d},{:+d}): ", r.posture[0], r.posture[1], r.posture[2]));
    rows.push_back(j);
  }
  fmt::print(summary(), "\nbest (*): {}\ncriterion: {}\n",
             st.best >= 0 ? fmt::format("({:+d}, {:+d}, {:+d})", st.rows[st.best].posture[0],
                                        st.rows[st.best].posture[1], st.rows[st.best].posture[2])
                          : std::string("none qualifies"),
             st.criterion);
  fmt::print(summary(), "cond(M): the largest condition number of the mass matrix M along the path\n");
  bool same_margin = true;
  for (const PostureResult& r : st.rows) {
    same_margin = same_margin && r.min_singularity_measure == st.rows[0].min_singularity_measure;
  }
  if (same_margin) {
    fmt::print(summary(), "min |s12| (the singularity margin) is the same for every posture: "
                          "flipping an elbow mirrors\nlink 1 and link 2 about A_i B_i, which "
                          "changes the sign of th_i1 - th_i2, not |sin|\n");
  }
  print_warnings(warnings);
  nlohmann::json j;
  j["schema"] = json_schema::postures;
  j["scenario"] = scenario_to_json(sc);
  j["results"] = rows;
  j["warnings"] = warnings;
  j["best"] = st.best >= 0 ? nlohmann::json(rows[static_cast<std::size_t>(st.best)]["posture"])
                           : nlohmann::json(nullptr);
  j["criterion"] = st.criterion;
  add_plant_if_not_default(j, sc.plant);
  write_json(args.json, j);
  std::vector<ChosenRun> chosen;
  for (int k = 0; k < 8; ++k) {
    const PostureResult& r = st.rows[static_cast<std::size_t>(k)];
    ControllerParams c = sc.controller;
    c.kp = r.kp;
    c.kd = r.kd;
    RobotParams robot = sc.robot;
    robot.posture = r.posture;
    chosen.push_back({fmt::format("({:+d},{:+d},{:+d}){}", r.posture[0], r.posture[1],
                                  r.posture[2], k == st.best ? " best" : ""),
                      c, robot});
  }
  write_study_report(args.report, assets, sc,
                     fmt::format("cpmsim postures: the {} controller on the 8 postures",
                                 controller_name(sc.controller.type)),
                     chosen);
  journal.remove();  // the outputs hold every posture now
  return st.best >= 0 ? 0 : kNoSolution;
}

int run_design(const DesignArgs& args) {
  const Scenario sc = load_scenario_with(args.scenario, args.set);
  DesignOptions o;
  for (const std::string& v : args.vary) o.vary.push_back(parse_design_variable(v));
  o.objectives = parse_design_objectives(args.objectives, "--objectives");
  o.generations = args.generations;
  o.population = args.population;
  o.seed = args.seed;
  o.resolution = args.resolution;
  o.refine = args.refine;
  o.margin = args.margin;
  o.link1_density = args.link1_density;
  o.link2_density = args.link2_density;
  if (!args.json.empty()) check_output_path(args.json);
  if (!args.csv.empty()) check_output_path(args.csv);
  if (!args.report.empty()) check_output_path(args.report);
  if (args.report.empty() && (args.choose || args.report_resolution)) {
    throw InputError(fmt::format("{}: chooses the workspace the report shows; give --report FILE.html",
                                 args.choose ? "--choose" : "--report-resolution"),
                     args.choose ? "--choose" : "--report-resolution");
  }
  namespace fs = std::filesystem;
  if (!args.scenario_out.empty()) {
    fs::path dir = fs::path(args.scenario_out).lexically_normal();
    if (!dir.has_filename()) dir = dir.parent_path();  // "front/": the folder front
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
      throw InputError(fmt::format("--scenario-out {}: is a file; expected a folder for the front's "
                                   "scenarios",
                                   args.scenario_out),
                       "--scenario-out");
    }
    const fs::path parent = fs::absolute(dir).parent_path();
    if (!fs::is_directory(parent, ec)) {
      throw InputError(fmt::format("--scenario-out {}: the folder {} does not exist", args.scenario_out,
                                   parent.string()),
                       "--scenario-out");
    }
  }
  // The journal: beside the first output written to a file (design_journal.hpp).
  fs::path journal_path;
  std::vector<std::string> outputs;
  for (const std::string* out : {&args.json, &args.csv, &args.report, &args.scenario_out}) {
    if (out->empty() || is_standard_output(*out)) continue;
    outputs.push_back(*out);
    fs::path first = fs::path(*out).lexically_normal();
    if (!first.has_filename()) first = first.parent_path();  // a folder given as "front/"
    if (journal_path.empty()) journal_path = study_journal_path(first);
  }
  std::error_code ec;
  const bool journal_exists = !journal_path.empty() && fs::exists(journal_path, ec);
  if (!args.resume.empty()) {
    if (journal_path.empty()) {
      throw InputError(fmt::format("--resume {}: this search writes no file (--json, --csv, --report "
                                   "or --scenario-out), so it has no journal to resume from",
                                   args.resume),
                       "--resume");
    }
    // The journal itself, or one of the outputs it stands beside.
    const auto same = [&](const fs::path& p) {
      std::error_code e1;
      if (fs::exists(args.resume, e1) && fs::exists(p, e1)) return fs::equivalent(args.resume, p, e1);
      return fs::weakly_canonical(fs::absolute(args.resume), e1) == fs::weakly_canonical(fs::absolute(p), e1);
    };
    const bool ours = same(journal_path) || std::any_of(outputs.begin(), outputs.end(), same);
    if (!ours) {
      throw InputError(fmt::format("--resume {}: expected this search's journal, {} (or one of its "
                                   "outputs, beside which it is kept)",
                                   args.resume, journal_path.string()),
                       "--resume");
    }
    if (!journal_exists) {
      fmt::print(stderr, "cpmsim: note: --resume {}: no journal {} yet; running the whole search\n",
                 args.resume, journal_path.string());
    }
  } else if (journal_exists) {
    throw InputError(fmt::format(
        "{}: the journal of an unfinished run of this design search is there (it keeps the "
        "evaluations made before a kill): run with --resume {} to go on from it, or delete it",
        journal_path.string(), journal_path.string()));
  }
  const BatchOptions batch = interruptible(args.threads);
  check_design_options(sc, o);  // before the journal is made: a bad option leaves no file
  std::unique_ptr<DesignJournal> journal;
  if (!journal_path.empty()) {
    journal = std::make_unique<DesignJournal>(sc, o, journal_path, !args.resume.empty());
    o.journal = journal.get();
  }
  o.threads = batch.threads;
  o.cancel = batch.cancel;
  o.progress = true;
  const DesignResult r = optimise_design(sc, o);
  if (r.cancelled) {
    if (journal) {
      fmt::print(stderr,
                 "cpmsim: design interrupted after {} of {} generations; nothing written; its "
                 "journal {} keeps the evaluations made: the same command with --resume {} goes "
                 "on from them\n",
                 r.generations, o.generations, journal->path().string(), journal->path().string());
    } else {
      fmt::print(stderr, "cpmsim: design interrupted after {} of {} generations; nothing written\n",
                 r.generations, o.generations);
    }
    return cancelled_code();
  }
  const auto sense = [](DesignObjective d) { return design_objective_maximised(d) ? "max" : "min"; };
  std::string objectives;
  for (DesignObjective d : o.objectives) {
    objectives += fmt::format("{}{} ({})", objectives.empty() ? "" : ", ", design_objective_name(d), sense(d));
  }
  fmt::print(summary(),
             "{}: design of {} key(s) for the {} path, objectives {}; {} {} x {} generations, "
             "seed {}, {} evaluations{}; the path inside the usable workspace at |sin| >= {:g}\n\n",
             sc.source, o.vary.size(), sc.trajectory.type_name(), objectives,
             o.objectives.size() >= 2 ? "NSGA-II" : "PSO", o.population, r.generations, o.seed,
             r.evaluations,
             r.resumed_evaluations > 0
                 ? fmt::format(" ({} read from the journal {})", r.resumed_evaluations, journal->path().string())
                 : std::string(),
             r.margin);
  // The front as a table: the keys, then the objectives.
  std::string head;
  for (const DesignVariable& v : o.vary) head += fmt::format("{:>12}", v.key.substr(6));
  for (DesignObjective d : o.objectives) head += fmt::format("{:>18}", design_objective_name(d));
  fmt::print(summary(), "  front: {} non-dominated design(s)\n  {:>8}{}\n", r.front.size(), "", head);
  const auto row = [&](const DesignEvaluation& e) {
    std::string line;
    for (double x : e.x) line += fmt::format("{:12.5g}", x);
    for (double v : e.objectives) line += fmt::format("{:18.6g}", v);
    return line;
  };
  for (std::size_t i = 0; i < r.front.size(); ++i) {
    fmt::print(summary(), "  {:>8}{}\n", fmt::format("#{}", i), row(r.front[i]));
  }
  if (r.baseline.feasible) {
    fmt::print(summary(), "  {:>8}{}\n  the scenario's design: {}\n", "scenario", row(r.baseline),
               r.baseline_dominated_by > 0
                   ? fmt::format("dominated by {} front design(s)", r.baseline_dominated_by)
                   : std::string("on the front (no front design dominates it)"));
  } else {
    fmt::print(summary(),
               "  the scenario's design: infeasible ({:.1f}% of the path outside the usable "
               "workspace)\n",
               100.0 * r.baseline.violation);
  }
  // The report's chosen member: its usable workspace as `cpmsim workspace` computes it for the
  // member's scenario (--scenario-out's front_NNN.toml) at the design's margin and refinement.
  std::optional<std::size_t> chosen;
  std::string chosen_rule;
  std::optional<Scenario> chosen_scenario;
  std::optional<Model> chosen_model;
  WorkspaceResult chosen_workspace;
  WorkspacePathCheck chosen_path;
  if (!args.report.empty() && !r.front.empty()) {
    if (args.choose) {
      if (*args.choose >= r.front.size()) {
        throw InputError(
            fmt::format("--choose {}: the front has {} member(s), 0 to {}; nothing written{}", *args.choose,
                        r.front.size(), r.front.size() - 1,
                        journal ? fmt::format("; the journal {} keeps the search: the same command with "
                                              "a valid --choose and --resume {} writes it at once",
                                              journal->path().string(), journal->path().string())
                                : std::string()),
            "--choose");
      }
      chosen = *args.choose;
      chosen_rule = fmt::format("--choose {}", *chosen);
    } else {
      chosen = design_knee(o, r);
      chosen_rule = "the knee: the member nearest the ideal point, each objective normalised over the front";
    }
    chosen_scenario = design_scenario(sc, o, r.front[*chosen].x);
    WorkspaceOptions wo;
    wo.resolution = args.report_resolution.value_or(o.resolution);
    wo.margin = r.margin;
    wo.refine = o.refine;
    wo.threads = batch.threads;
    wo.cancel = batch.cancel;
    chosen_workspace = analyse_workspace(*chosen_scenario, wo, ForceRobot::plant);
    if (chosen_workspace.cancelled) {
      fmt::print(stderr, "cpmsim: design interrupted while computing the report's workspace; nothing "
                         "written{}\n",
                 journal ? fmt::format("; the same command with --resume {} goes on from its journal",
                                       journal->path().string())
                         : std::string());
      return cancelled_code();
    }
    chosen_path = check_workspace_path(*chosen_scenario, chosen_workspace.margin, 400, ForceRobot::plant);
    chosen_model.emplace(force_robot_params(*chosen_scenario, ForceRobot::plant));
    fmt::print(summary(), "  the report shows front_{:03d}'s usable workspace ({}), on a grid of {:g} m\n",
               *chosen, args.choose ? "--choose" : "the knee", chosen_workspace.resolution);
  }
  nlohmann::json j = design_document(sc, o, r);
  j["warnings"] = trajectory_warnings(sc.trajectory);
  std::vector<std::pair<fs::path, std::string>> files;
  if (!args.json.empty()) files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  if (!args.csv.empty()) files.emplace_back(args.csv, design_csv(o, r));
  if (!args.scenario_out.empty()) {
    std::error_code ec;
    fs::create_directory(args.scenario_out, ec);
    if (ec) {
      throw InputError(fmt::format("--scenario-out {}: cannot create the folder ({})", args.scenario_out,
                                   ec.message()),
                       "--scenario-out");
    }
    for (std::size_t i = 0; i < r.front.size(); ++i) {
      std::string comment = fmt::format("# Written by cpmsim design from {}: front design #{}", sc.source, i);
      for (std::size_t k = 0; k < o.objectives.size(); ++k) {
        comment += fmt::format("{} {} = {:.6g}", k == 0 ? ";" : ",", design_objective_name(o.objectives[k]),
                               r.front[i].objectives[k]);
      }
      files.emplace_back(fs::path(args.scenario_out) / fmt::format("front_{:03d}.toml", i),
                         comment + "\n\n" + scenario_to_toml(design_scenario(sc, o, r.front[i].x)));
    }
  }
  if (!args.report.empty()) {
    DesignReportInput report;
    report.title = fmt::format("cpmsim design: {}", sc.source);
    report.description = fmt::format("{}; the {} path", sc.source, sc.trajectory.type_name());
    report.command = recorded_command();
    report.scenario = &sc;
    report.options = &o;
    report.result = &r;
    report.warnings = j["warnings"].get<std::vector<std::string>>();
    if (chosen) {
      report.chosen = chosen;
      report.chosen_rule = chosen_rule;
      report.chosen_model = &*chosen_model;
      report.chosen_workspace = &chosen_workspace;
      report.chosen_path = &chosen_path;
    }
    files.emplace_back(args.report, render_design_report(report));
  }
  // All or nothing: an output that cannot be written leaves none of the others behind.
  write_files_atomic(files);
  if (journal) journal->remove();  // the outputs hold the search now
  return r.front.empty() ? kNoSolution : kOk;
}

}  // namespace cpmsim::cli
