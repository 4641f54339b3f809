// cpmsim: command-line front end of the library. Exit codes: 0 done, 2 bad input (usage, file,
// value), 3 a simulation ended on a safety status. Messages go to stderr.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "study_commands.hpp"
#include "sweep_commands.hpp"
#include "mpi_study.hpp"
#include "mujoco_commands.hpp"
#include "compare_commands.hpp"
#include "identify_commands.hpp"
#include "anfis_commands.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/version.hpp"
#include "cpmsim/io/output.hpp"
#include "provenance.hpp"

namespace {

// Options whose value is a file to write; "-" (standard output) is allowed on each.
constexpr const char* kOutputOptions[] = {"json", "csv", "report", "output"};

// Edit distance (insertions, deletions, substitutions) between a and b.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The candidate closest to word, if it is close enough to be a likely typo (at most one edit in
// three characters), else "".
std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, (word.size() + 2) / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

bool is_number(const std::string& s) {
  char* end = nullptr;
  (void)std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

// A usage error in CLI11's words, as the other errors are printed: "cpmsim: error: ...", with
// what was wrong (an unknown option and the closest valid one) and where to look.
void print_usage_error(CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  CLI::App* sub = nullptr;
  if (argc >= 2) {
    for (CLI::App* s : app.get_subcommands({})) {
      if (s->check_name(argv[1])) sub = s;
    }
  }
  CLI::App& scope = sub != nullptr ? *sub : app;
  const std::string command = sub != nullptr ? "cpmsim " + sub->get_name() : "cpmsim";
  std::vector<std::string> names;
  for (const CLI::Option* opt : scope.get_options()) {
    for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
  }
  std::string what;
  for (int i = sub != nullptr ? 2 : 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-' || is_number(arg)) continue;
    const std::string name = arg[1] == '-' ? arg.substr(0, arg.find('=')) : arg.substr(0, 2);
    if (scope.get_option_no_throw(name) != nullptr) continue;
    const std::string hint = arg[1] == '-' ? closest(name, names) : std::string();
    what += fmt::format("{}unknown option '{}'{}", what.empty() ? "" : "; ", name,
                        hint.empty() ? std::string() : fmt::format(" (did you mean '{}'?)", hint));
  }
  // CLI11's own words when they say more than "not expected" (a missing argument, a bad value).
  if (what.empty() || dynamic_cast<const CLI::ExtrasError*>(&e) == nullptr) {
    what += (what.empty() ? "" : "; ") + std::string(e.what());
  }
  std::cerr << "cpmsim: error: " << (sub != nullptr ? sub->get_name() + ": " : std::string())
            << what << "; run '" << command << " --help' for the usage\n";
}

// Standard output carries at most one output, and then that output alone: the human summary
// goes to stderr. Throws InputError (exit 2) for two outputs on standard output, or a folder
// there.
void route_standard_output(const CLI::App& sub) {
  std::vector<std::string> on_stdout;
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0) continue;
    if (opt->check_lname("csv-dir") && opt->as<std::string>() == "-") {
      throw cpmsim::InputError(
          "--csv-dir -: standard output cannot hold a folder of CSV files; give a folder name "
          "(./- for a folder named '-')");
    }
    for (const char* name : kOutputOptions) {
      if (opt->check_lname(name) && cpmsim::is_standard_output(opt->as<std::string>())) {
        on_stdout.push_back(fmt::format("--{} {}", name, opt->as<std::string>()));
      }
    }
  }
  if (on_stdout.size() > 1) {
    std::string list;
    for (const std::string& o : on_stdout) list += (list.empty() ? "" : ", ") + o;
    throw cpmsim::InputError(fmt::format(
        "{}: standard output can carry one output only; write the others to files", list));
  }
  if (!on_stdout.empty()) cpmsim::cli::set_summary(stderr);
}

// Options whose values are files the command reads (positional or not).
constexpr const char* kInputOptions[] = {"scenario", "data", "files", "anfis-model", "evaluate"};

// The same file, for two paths: both existing and equivalent, or the same lexically normal
// absolute path (a file still to be written). Only regular files and names of files to be
// made count: two outputs to /dev/null or to a FIFO are fine.
bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ea, eb;
  const fs::file_status sa = fs::status(a, ea), sb = fs::status(b, eb);
  if ((fs::exists(sa) && !fs::is_regular_file(sa)) || (fs::exists(sb) && !fs::is_regular_file(sb))) {
    return false;
  }
  if (fs::exists(sa) && fs::exists(sb)) return fs::equivalent(a, b, ea) && !ea;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ea);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), eb);
  return !ea && !eb && ca == cb;
}

// No output may overwrite a file the command reads (simulate s.toml --csv s.toml wrote the trace
// over the scenario) or be written by two options (--json a.json --csv a.json kept the last).
// sweep's --resume FILE --csv FILE is a continuation, not a clash: --resume is no input here.
void check_distinct_files(const CLI::App& sub) {
  std::vector<std::pair<std::string, std::string>> inputs, outputs;  // (option, path)
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0) continue;
    const std::string label =
        opt->get_lnames().empty() ? opt->get_name() : "--" + opt->get_lnames().front();
    for (const char* name : kInputOptions) {
      if (opt->check_name(name) || opt->check_lname(name)) {
        for (const std::string& v : opt->results()) inputs.emplace_back(label, v);
      }
    }
    for (const char* name : {"json", "csv", "report", "output", "scenario-out", "sizing-csv",
                             "moves-csv"}) {
      if (!opt->check_lname(name)) continue;
      for (const std::string& v : opt->results()) {
        if (!cpmsim::is_standard_output(v)) outputs.emplace_back(label, v);
      }
    }
  }
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [out_opt, out] = outputs[i];
    for (const auto& [in_opt, in] : inputs) {
      if (same_file(out, in)) {
        throw cpmsim::InputError(fmt::format(
            "{} {}: the same file as the input {} {}, which it would overwrite; expected an output "
            "file apart from the inputs",
            out_opt, out, in_opt, in));
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_file(out, outputs[j].second)) {
        throw cpmsim::InputError(fmt::format(
            "{} {} and {} {}: the same file for two outputs; expected one file per output",
            outputs[j].first, outputs[j].second, out_opt, out));
      }
    }
  }
}

}  // namespace

namespace {

// --plant and --link2 of the commands that run simulations: empty unless given, so that the
// scenario's [plant] holds otherwise (cpmsim::resolve_plant, plant/plant_spec.hpp).
void add_plant_options(CLI::App* cmd, std::string& plant, std::string& link2) {
  cmd->add_option("--plant", plant,
                  "The plant: model (the paper's Lagrangian model, RK4) or mujoco (the MJCF model "
                  "in MuJoCo; controller held over each step); default: the scenario's [plant] "
                  "type, else model");
  cmd->add_option("--link2", link2,
                  "Link 2 of the MuJoCo plant: lumped or rod; default: the scenario's [plant] "
                  "link2, else lumped");
}

// --set KEY=VALUE (repeatable) of the commands that read a scenario.
void add_set_option(CLI::App* cmd, std::vector<std::string>& set) {
  cmd->add_option("--set", set,
                  "Override a scenario key, KEY=VALUE (repeatable): robot.m4=1.3, "
                  "controller.type=pd, plant.friction.coulomb=[3,3,4]; validated as the file's keys")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUE");
}

}  // namespace

int main(int argc, char** argv) {
  // MPI only for the studies that use it, and only under mpirun/srun (see mpi_study.hpp).
  const bool study_command = argc >= 2 && (std::string(argv[1]) == "sweep" ||
                                           std::string(argv[1]) == "montecarlo");
  cpmsim::cli::mpi_start(argc, argv, study_command);
  struct MpiGuard {
    ~MpiGuard() { cpmsim::cli::mpi_stop(); }
  } mpi_guard;
  using namespace cpmsim::cli;
  CLI::App app{"cpmsim: model, control and simulation of the 3-PRRR Cartesian Parallel "
               "Manipulator (Kim & Tsai; Elkady et al.)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("cpmsim ") + cpmsim::version());

  Table3Args t3;
  CLI::App* table3 = app.add_subcommand(
      "table3", "The paper's experiment (Section 5): the four controllers with Table 3's gains on "
                "the circle, compared with the paper's RSMEs");
  table3->add_option("--json", t3.json, "Write the rows as JSON to FILE");
  table3->add_option("--csv-dir", t3.csv_dir,
                     "Write one trace per controller to DIR/<controller>.csv (DIR is created)");
  table3->add_option("--dt", t3.dt, "RK4 step [s]")->capture_default_str();
  table3->add_option("--sample-rate", t3.sample_rate, "Trace and metric sample rate [Hz]")
      ->capture_default_str();
  table3->add_option("--report", t3.report,
                     "Write an HTML report (plots, metrics, 3D animation) to FILE.html");
  table3->add_option("--report-assets", t3.report_assets,
                     "Folder of the report's npm libraries (default: $CPMSIM_REPORT_ASSETS, else "
                     "web/node_modules of the source tree)");
  add_plant_options(table3, t3.plant, t3.link2);

  SimulateArgs sim;
  CLI::App* simulate = app.add_subcommand("simulate", "Run one scenario file (TOML)");
  simulate->add_option("scenario", sim.scenario, "Scenario file (TOML)")->required();
  simulate->add_option("--json", sim.json, "Write scenario as understood, status and metrics");
  simulate->add_option("--csv", sim.csv, "Write the sampled trace");
  simulate->add_option("--sizing-csv", sim.sizing_csv,
                       "Write the actuators' sizing figures, one line per actuator x, y, z");
  simulate->add_option("--moves-csv", sim.moves_csv,
                       "Write the pick-and-place figures, one line per move (header only "
                       "for a path without moves)");
  simulate->add_option("--report", sim.report,
                       "Write an HTML report (plots, metrics, 3D animation) to FILE.html");
  simulate->add_option("--report-assets", sim.report_assets,
                       "Folder of the report's npm libraries (default: $CPMSIM_REPORT_ASSETS, "
                       "else web/node_modules of the source tree)");
  simulate->add_flag("--joint-forces", sim.joint_forces,
                     "Add the forces at the passive joints A_i, M_i, B_i (FA1_x ... FB3_z, N, base "
                     "frame, inner body on outer) to --csv, their peaks to the summary, --json and "
                     "--report (analytic plant only; docs/joint-forces.md)");
  add_plant_options(simulate, sim.plant, sim.link2);
  add_set_option(simulate, sim.set);

  InverseDynamicsArgs id;
  CLI::App* inverse = app.add_subcommand(
      "inverse-dynamics", "Actuator forces the scenario's trajectory needs (the paper's Fig. 10)");
  inverse->add_option("scenario", id.scenario, "Scenario file (TOML)")->required();
  inverse->add_option("--csv", id.csv,
                      "Write t, F_x, F_y, F_z (friction included), M_xx, M_yy, M_zz, K_x, K_y, "
                      "K_z, F_fric_x, F_fric_y, F_fric_z (the friction)");
  inverse->add_option("--robot", id.robot,
                      "Whose inverse dynamics: plant (the robot simulated, with its friction) or "
                      "model (the controller's, with its own)")
      ->capture_default_str();
  inverse->add_flag("--joint-forces", id.joint_forces,
                    "Add the forces at the passive joints A_i, M_i, B_i (FA1_x ... FB3_z, N, base "
                    "frame, inner body on outer) to --csv and their peaks to the summary "
                    "(docs/joint-forces.md)");
  add_set_option(inverse, id.set);

  KinematicsArgs kin;
  CLI::App* kinematics = app.add_subcommand(
      "kinematics", "Inverse kinematics at one platform position: passive angles, joints, "
                    "singularity measure");
  kinematics->add_option("X", kin.x, "Platform x [m]")->required();
  kinematics->add_option("Y", kin.y, "Platform y [m]")->required();
  kinematics->add_option("Z", kin.z, "Platform z [m]")->required();
  kinematics->add_option("--posture", kin.posture, "Elbow signs of limbs 1-3, e.g. 1 -1 -1")
      ->expected(3);
  kinematics->add_option("--scenario", kin.scenario, "Take the robot from this scenario file");
  kinematics->add_option("--json", kin.json, "Write the result as JSON to FILE (singular_limbs: the limbs within simulation.singularity_margin; Gamma left out where it is not finite, as at an aligned limb)");
  add_set_option(kinematics, kin.set);

  TuneArgs tu;
  CLI::App* tune = app.add_subcommand(
      "tune", "Gains by the paper's procedure (Kd from the force limit at t = 0, the smallest Kp "
              "meeting an error spec; critical damping for computed torque), or minimum RSME");
  tune->add_option("scenario", tu.scenario, "Scenario file (TOML)")->required();
  tune->add_option("--controller", tu.controller,
                   "pd, pd_gravity, pd_feedforward, computed_torque, adaptive, sliding_mode, or all "
                   "(the paper's four)")
      ->capture_default_str();
  tune->add_option("--spec", tu.spec,
                   "Bound on |e| for t >= settle_time [m] (default: the paper's, 3e-3, 3e-4, 1e-5)");
  tune->add_option("--objective", tu.objective,
                   "paper (the procedure above) or rsme (minimum position RSME with no actuator "
                   "beyond max_force, NLopt COBYLA)")
      ->capture_default_str();
  tune->add_option("--tolerance", tu.tolerance, "Relative tolerance of the searches")
      ->capture_default_str();
  tune->add_option("--min-gain-margin", tu.min_gain_margin,
                   "Every search keeps the loop stable with all its gains times this "
                   "(cpmsim stability's gain margin)")
      ->capture_default_str();
  tune->add_option("--min-delay-margin", tu.min_delay_margin,
                   "... and with this many control periods (RK4 steps when continuous) of delay "
                   "added to the actuators'")
      ->capture_default_str();
  tune->add_flag("--no-round", tu.no_round,
                 "Keep fractional gains (default: whole numbers, rounded to the safe side)");
  tune->add_option("--threads", tu.threads, "Worker threads (0 = all cores)")->capture_default_str();
  tune->add_option("--json", tu.json, "Write the gains and their metrics as JSON");
  add_plant_options(tune, tu.plant, tu.link2);
  add_set_option(tune, tu.set);
  tune->add_option("--report", tu.report,
                   "Write an HTML report of the tuned runs, side by side, to FILE.html");
  tune->add_option("--report-assets", tu.report_assets,
                   "Folder of the report's npm libraries (default: $CPMSIM_REPORT_ASSETS, else the "
                   "installed copy, else web/node_modules of the source tree)");
  tune->add_option("--resume", tu.resume,
                   "The journal OUT.partial of an interrupted tune (or OUT, the first output it is "
                   "kept beside): its runs are read, not simulated again");

  FeasibilityArgs fe;
  CLI::App* feasibility = app.add_subcommand(
      "feasibility", "Forces the trajectory needs against max_force, the fastest feasible time "
                     "scaling, and the smallest singularity margin");
  feasibility->add_option("scenario", fe.scenario, "Scenario file (TOML)")->required();
  feasibility->add_option("--margin", fe.margin,
                          "Headroom asked of the actuators, a share of max_force: feasible when "
                          "every |F_i| <= max_force x (1 - margin); the speed factor keeps it")
      ->capture_default_str();
  feasibility->add_option("--robot", fe.robot,
                          "Whose inverse dynamics: plant (the robot simulated, with its friction) "
                          "or model (the controller's, with its own)")
      ->capture_default_str();
  feasibility->add_option("--json", fe.json, "Write the analysis as JSON");
  add_plant_options(feasibility, fe.plant, fe.link2);
  add_set_option(feasibility, fe.set);

  SizeArgs sz;
  CLI::App* size = app.add_subcommand(
      "size", "The smallest max_force with which the scenario meets its error spec with a "
              "healthy run, on its robot or on a share of the robots [uncertainty] draws");
  size->add_option("scenario", sz.scenario, "Scenario file (TOML)")->required();
  size->add_option("--spec", sz.spec,
                   "Error spec [m] on max |e| after settle_time (default: the paper's spec of the "
                   "controller: 3e-3, 3e-4, 1e-5 m for pd, pd_gravity, pd_feedforward)");
  size->add_option("--step", sz.step, "Resolution of the limit [N]")->capture_default_str();
  size->add_option("--runs", sz.runs,
                   "Robots drawn from [uncertainty] at each limit (0: the scenario's own)")
      ->capture_default_str();
  size->add_option("--quantile", sz.quantile,
                   "Share of the drawn robots that must meet the spec (with --runs)")
      ->capture_default_str();
  size->add_option("--seed", sz.seed, "Seed of the draws")->capture_default_str();
  size->add_option("--threads", sz.threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  size->add_option("--json", sz.json, "Write every limit tried and the result as JSON");
  add_set_option(size, sz.set);

  RetimeArgs rt;
  CLI::App* retime = app.add_subcommand(
      "retime", "The fastest timing of the trajectory's path within the actuators' force (and "
                "speed) limits: time-optimal path parameterisation, checked, and written as a "
                "scenario");
  retime->add_option("scenario", rt.scenario, "Scenario file (TOML)")->required();
  retime->add_option("--margin", rt.margin,
                     "Headroom kept on the actuators, a share of max_force: every |F_i| <= "
                     "max_force x (1 - margin)")
      ->capture_default_str();
  retime->add_option("--grid", rt.grid, "Grid cells along the path (over all its moves)")
      ->capture_default_str()
      ->check(CLI::Range(10, 100000));
  retime->add_option("--robot", rt.robot,
                     "Whose inverse dynamics: plant (the robot simulated, with its friction) or "
                     "model (the controller's, with its own)")
      ->capture_default_str();
  retime->add_option("--json", rt.json, "Write the result and its grid as JSON");
  retime->add_option("--scenario-out", rt.scenario_out,
                     "Write the scenario with the retimed trajectory (type = \"retimed\") to FILE");
  add_plant_options(retime, rt.plant, rt.link2);
  add_set_option(retime, rt.set);

  StabilityArgs st;
  CLI::App* stability = app.add_subcommand(
      "stability", "Frozen-time linear stability of the closed loop along the trajectory: "
                   "spectral radius, gain and delay margins, with sampling, lag, delay and sensing");
  stability->add_option("scenario", st.scenario, "Scenario file (TOML)")->required();
  stability->add_option("--points", st.points,
                        "Times analysed, evenly spaced over the run, start and end included")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  stability->add_flag("--no-margins", st.no_margins,
                      "Only the stability at the law's own gains (no gain or delay margin)");
  stability->add_option("--json", st.json, "Write the analysis as JSON");
  add_plant_options(stability, st.plant, st.link2);
  add_set_option(stability, st.set);

  PosturesArgs po;
  WorkspaceArgs ws;
  CLI::App* workspace = app.add_subcommand(
      "workspace", "The usable workspace of the scenario's robot: its volume with an error bound, "
                   "the singularity, inertia and force measures over it, and the task path in it");
  workspace->add_option("scenario", ws.scenario, "Scenario file (TOML)")->required();
  workspace->add_option("--resolution", ws.resolution, "Grid spacing [m]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  workspace->add_option("--margin", ws.margin,
                        "Least |sin(th_i1 - th_i2)| of every limb, in [0, 1) (default: "
                        "robot.design_margin, else simulation.singularity_margin)");
  workspace->add_option("--refine", ws.refine, "Bisections of the boundary cubes for the volume (0-6)")
      ->capture_default_str();
  workspace->add_option("--robot", ws.robot,
                        "The robot measured: plant (the robot built) or model (the controller's)")
      ->capture_default_str();
  workspace->add_option("--threads", ws.threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  workspace->add_option("--json", ws.json, "Write the figures as JSON");
  workspace->add_option("--csv", ws.csv, "Write every usable grid point and its measures as CSV");
  workspace->add_option("--report", ws.report,
                        "Write an HTML report (figures, slices of the grid coloured by a measure, "
                        "the workspace and the task path in 3D) to FILE.html");
  workspace->add_option("--report-assets", ws.report_assets,
                        "Folder of the report's npm libraries (default: $CPMSIM_REPORT_ASSETS, "
                        "else the installed copy, else web/node_modules of the source tree)");
  add_plant_options(workspace, ws.plant, ws.link2);
  add_set_option(workspace, ws.set);

  CLI::App* postures = app.add_subcommand(
      "postures", "The scenario's controller on each of the 8 postures, and the best one");
  postures->add_option("scenario", po.scenario, "Scenario file (TOML)")->required();
  postures->add_flag("--tune", po.tune, "Tune the gains per posture (paper's procedure)");
  postures->add_option("--threads", po.threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  postures->add_option("--json", po.json, "Write the rows as JSON");
  add_plant_options(postures, po.plant, po.link2);
  add_set_option(postures, po.set);
  postures->add_option("--report", po.report,
                       "Write an HTML report of the 8 postures' runs, side by side, to FILE.html");
  postures->add_option("--report-assets", po.report_assets,
                       "Folder of the report's npm libraries (default: $CPMSIM_REPORT_ASSETS, else "
                       "the installed copy, else web/node_modules of the source tree)");
  postures->add_option("--resume", po.resume,
                       "The journal OUT.partial of an interrupted run (or OUT, the first output it "
                       "is kept beside): its runs are read, not simulated again");

  KeysArgs ke;
  CLI::App* keys = app.add_subcommand(
      "keys", "The keys of a scenario file: type, unit, default, range and meaning (the reader's "
              "own table, as docs/scenario.md shows it)");
  keys->add_option("prefix", ke.prefix,
                   "Only this table or key and the keys under it: robot, plant.friction, "
                   "controller.kp, ...");
  keys->add_option("--json", ke.json, "Write the keys as JSON");

  DesignArgs de;
  CLI::App* design = app.add_subcommand(
      "design", "Multi-objective design of the robot's lengths and masses for the scenario's task "
                "(NSGA-II): the Pareto front, and where the scenario's own design lies");
  design->add_option("scenario", de.scenario, "Scenario file (TOML)")->required();
  design->add_option("--vary", de.vary,
                     "KEY=MIN:MAX, a design key and its range (repeatable): robot.L, robot.L1, "
                     "robot.L2, robot.D [m], robot.m1 ... robot.m4 [kg]")
      ->required();
  design->add_option("--objectives", de.objectives,
                     "Comma-separated: workspace_volume (max), peak_force (min), min_singularity "
                     "(max), mass_condition (min), joint_force (min)")
      ->required();
  design->add_option("--generations", de.generations, "Generations")->capture_default_str();
  design->add_option("--population", de.population, "Designs per generation (NSGA-II: a multiple of 4, >= 8)")
      ->capture_default_str();
  design->add_option("--seed", de.seed, "Seed of the search")->capture_default_str();
  design->add_option("--threads", de.threads, "Worker threads (0 = all cores)")->capture_default_str();
  design->add_option("--resolution", de.resolution, "Grid of the workspace volume [m]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  design->add_option("--refine", de.refine, "Bisections of the volume's boundary cubes (0-6)")
      ->capture_default_str();
  design->add_option("--margin", de.margin,
                     "Least |sin(th_i1 - th_i2)| of the usable workspace (default: "
                     "robot.design_margin, else simulation.singularity_margin)");
  design->add_option("--link1-density", de.link1_density,
                     "Link 1's mass per length [kg/m]: robot.m1 = it x robot.L1 in every design");
  design->add_option("--link2-density", de.link2_density,
                     "Link 2's mass per length [kg/m]: robot.m2 = it x robot.L2 in every design");
  design->add_option("--json", de.json, "Write the front and the scenario's design as JSON");
  design->add_option("--csv", de.csv, "Write the front (and the scenario's design, last) as CSV");
  design->add_option("--scenario-out", de.scenario_out,
                     "Folder to write each front design's scenario to (front_000.toml, ...)");
  design->add_option("--report", de.report,
                     "Write an HTML page of the front (its 2-D projections, each member's "
                     "design, the scenario's own design) to FILE.html");
  design->add_option("--choose", de.choose,
                     "The front member whose usable workspace the report shows, by its index "
                     "(front_NNN; default: the knee, the member nearest the ideal point with "
                     "each objective normalised over the front)");
  design->add_option("--report-resolution", de.report_resolution,
                     "Grid of that workspace on the page [m] (default: --resolution; the page "
                     "grows as its inverse cube)")
      ->check(CLI::PositiveNumber);
  design->add_option("--resume", de.resume,
                     "The journal OUT.partial of an interrupted search (or OUT, the first output it "
                     "is kept beside): its evaluations are read, not computed again");
  add_set_option(design, de.set);

  ExportMjcfArgs mj;
  CLI::App* export_mjcf = app.add_subcommand(
      "export-mjcf", "MuJoCo model (MJCF) of the scenario's robot, at its start in its posture");
  export_mjcf->add_option("scenario", mj.scenario, "Scenario file (TOML)")->required();
  export_mjcf->add_option("-o,--output", mj.output, "MJCF file to write")->required();
  export_mjcf->add_option("--link2", mj.link2, "lumped (the paper's m2/2 at M_i and B_i) or rod")
      ->capture_default_str();
  export_mjcf->add_option("--solref", mj.solref,
                          "Loop equalities: time constant [s] and damping ratio (default 2e-4 1)")
      ->expected(2);
  export_mjcf->add_option("--solimp", mj.solimp,
                          "Loop equalities: dmin dmax width midpoint power (default 0.9999 "
                          "0.9999 0.001 0.5 2)")
      ->expected(5);
  export_mjcf->add_option("--integrator", mj.integrator, "RK4, Euler or implicit")
      ->capture_default_str();
  add_set_option(export_mjcf, mj.set);

  ValidateArgs va;
  cpmsim::cli::IdentifyArgs ida;
  CLI::App* identify = app.add_subcommand(
      "identify", "Base parameters A, B, C, E and slider friction from measured positions and "
                  "forces (CSV with t, x, y, z, F_x, F_y, F_z), by least squares");
  identify->add_option("data", ida.data, "Measurements (CSV, as cpmsim simulate --csv writes)")
      ->required();
  identify->add_option("--scenario", ida.scenario,
                       "The robot's geometry, posture and gravity ([robot]); default: Tables 1-2");
  add_set_option(identify, ida.set);
  identify->add_option("--json", ida.json, "Write the estimates as JSON (cpmsim-identify/1)");
  identify->add_option("--scenario-out", ida.scenario_out,
                       "Write the scenario (--scenario's, else the defaults) with the identified "
                       "model as [robot] (A, B, C, E, viscous, coulomb) and "
                       "controller.friction_compensation = true; its plant stays the scenario's");
  identify->add_option("--cutoff", ida.cutoff, "Zero-phase low-pass cut-off [Hz] (default 20)");
  identify->add_option("--holdout", ida.holdout,
                       "Fraction at the end held out for cross-validation (default 0.2)");
  identify->add_option("--min-speed", ida.min_speed,
                       "Rows within 1/cutoff of |v| below this are left out [m/s] (default 0.01)");
  identify->add_flag("--zoh", ida.zoh,
                     "The forces were held from each sample to the next (sampled control at the "
                     "sample rate, as control_rate = sample_rate in a scenario)");

  cpmsim::cli::ExciteArgs exa;
  CLI::App* excite = app.add_subcommand(
      "excite", "A Fourier trajectory for identification: coefficients that minimise the "
                "condition number of the stacked regressor, within the workspace and max_force "
                "(NLopt); writes the scenario with it");
  excite->add_option("scenario", exa.scenario, "Scenario (robot, plant, limits) to excite")
      ->required();
  excite->add_option("--duration", exa.duration, "Length of the experiment [s]")->required();
  excite->add_option("--harmonics", exa.harmonics, "Harmonics per axis, N >= 2 (default 5)");
  excite->add_option("--base-frequency", exa.base_frequency,
                     "f_f [Hz]; the duration must hold whole periods (default: nearest 0.2 Hz "
                     "that does)");
  excite->add_option("-o,--output", exa.output,
                     "Scenario to write: the input with its [trajectory] replaced");
  excite->add_option("--json", exa.json, "Write the figures as JSON (cpmsim-excite/2)");
  excite->add_option("--restarts", exa.restarts,
                     "Seeded starts after the deterministic one (default 2)");
  excite->add_option("--max-evaluations", exa.max_evaluations,
                     "Cost evaluations per start (default 4000)");
  excite->add_option("--max-time", exa.max_time,
                     "Safety cap on the search [s] (default 60; reaching it makes the result "
                     "depend on timing)");
  excite->add_option("--force-margin", exa.force_margin,
                     "Keep |F_i| <= (1 - margin) max_force (default 0.1)");
  excite->add_option("--min-speed", exa.min_speed,
                     "Rows of actuators slower than this are left out, as identify does [m/s] "
                     "(default 0.01)");
  cpmsim::cli::TrainAnfisArgs ta;
  CLI::App* train_anfis = app.add_subcommand(
      "train-anfis", "The ANFIS feedforward of [controller] type = \"anfis_pd\": one network per "
                     "joint trained on measured positions and forces (CSV, as identify reads)");
  train_anfis->add_option("data", ta.data, "Measurements (CSV, as cpmsim simulate --csv writes)")
      ->required();
  train_anfis->add_option("-o,--output", ta.output, "The model file to write (JSON, cpmsim-anfis/1)")
      ->required();
  train_anfis->add_option("--membership", ta.membership,
                          "Gaussian memberships per position input (default 2)");
  train_anfis->add_option("--velocity-membership", ta.velocity_membership,
                          "With --inputs positions: memberships on q_i' too (default 2; 0: q_i' linear only)");
  train_anfis->add_option("--ridge", ta.ridge,
                          "Ridge of the least squares, towards the shared linear model (default 1e-3)");
  train_anfis->add_option("--epochs", ta.epochs, "Hybrid-learning epochs at most (default 100)");
  train_anfis->add_option("--cutoff", ta.cutoff, "Zero-phase low-pass cut-off [Hz] (default 20)");
  train_anfis->add_option("--holdout", ta.holdout,
                          "Fraction at the end held out for validation and stopping (default 0.2)");
  train_anfis->add_option("--inputs", ta.inputs,
                          "positions: (x, y, z, q_i', q_i''), memberships on x, y, z and q_i' (default); "
                          "joint: (q_i, q_i', q_i'')");
  train_anfis->add_option("--evaluate", ta.evaluate,
                          "Scenario(s): the feedforward's error along their trajectory against "
                          "their plant's inverse dynamics");
  train_anfis->add_option("--json", ta.json, "Write a summary as JSON (cpmsim-train-anfis/1)");

  CLI::App* validate = app.add_subcommand(
      "validate", "Cross-validation against MuJoCo: inverse dynamics, closed-loop runs, lumped "
                  "against rod link 2");
  validate->add_option("scenario", va.scenario, "Scenario file (TOML)")->required();
  validate->add_option("--json", va.json, "Write every figure as JSON");
  validate->add_option("--controller", va.controller,
                       "all (the four with Table 3's gains) or scenario (its own)")
      ->capture_default_str();
  add_set_option(validate, va.set);

  SweepArgs sw;
  std::vector<std::string> sweep_set, sweep_range;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Runs of a scenario over the cartesian product of key values (the first --set or "
               "--range varies fastest), one row per run; with [uncertainty] and --runs, each "
               "point with the Monte Carlo draws");
  sweep->add_option("scenario", sw.scenario, "Scenario file (TOML)")->required();
  sweep->add_option("--set", sweep_set,
                    "KEY=V1,V2,... values of a key (split at top-level commas: "
                    "[1,2,3],[4,5,6] is two values); repeatable")
      ->allow_extra_args(false)
      ->type_name("KEY=VALUES");
  sweep->add_option("--range", sweep_range,
                    "KEY=START:STOP:N, N values from START to STOP (both included); repeatable")
      ->allow_extra_args(false)
      ->type_name("KEY=START:STOP:N");
  sweep->add_option("--runs", sw.runs, "Monte Carlo runs per point, drawn from [uncertainty]");
  sweep->add_option("--seed", sw.seed, "Seed of the draws")->capture_default_str();
  sweep->add_option("--csv", sw.csv, "Write the rows as CSV");
  sweep->add_option("--json", sw.json, "Write the rows as JSON");
  sweep->add_option("--threads", sw.threads, "Worker threads (0 = all cores)")->capture_default_str();
  sweep->add_option("--lanes", sw.lanes,
                    "Runs per batch of SIMD lanes: 1 = one at a time (the scalar loop), 4 (AVX2) "
                    "or 8 (AVX-512F); 0 = the widest this CPU runs. The outputs are the same "
                    "bytes whatever N")
      ->capture_default_str();
  sweep->add_option("--shard", sw.shard, "I/N: run only the jobs whose index mod N is I");
  sweep->add_option("--resume", sw.resume,
                    "Results file (CSV or JSON) of an unfinished run, or its journal OUT.partial (read too when "
                    "it is beside FILE): its rows are kept, the "
                    "other jobs run");

  SweepArgs mc;
  CLI::App* montecarlo = app.add_subcommand(
      "montecarlo", "Monte Carlo robustness: runs with the keys of [uncertainty] drawn, the "
                    "metrics' statistics and the share meeting the error spec");
  montecarlo->add_option("scenario", mc.scenario, "Scenario file (TOML) with [uncertainty]")->required();
  montecarlo->add_option("--runs", mc.runs, "Number of runs")->required();
  montecarlo->add_option("--seed", mc.seed, "Seed of the draws")->capture_default_str();
  montecarlo->add_option("--threads", mc.threads, "Worker threads (0 = all cores)")->capture_default_str();
  montecarlo->add_option("--lanes", mc.lanes,
                         "Runs per batch of SIMD lanes: 1 = one at a time (the scalar loop), 4 "
                         "(AVX2) or 8 (AVX-512F); 0 = the widest this CPU runs. The outputs are "
                         "the same bytes whatever N")
      ->capture_default_str();
  montecarlo->add_option("--json", mc.json, "Write the runs and the summary as JSON");
  montecarlo->add_option("--csv", mc.csv, "Write the runs as CSV");
  montecarlo->add_option("--spec", mc.spec,
                         "Bound on max |e| after settle_time [m] (default: the paper's for the "
                         "controller: 3e-3 pd, 3e-4 pd_gravity, 1e-5 pd_feedforward; none for "
                         "computed_torque)");
  montecarlo->add_option("--report", mc.report,
                         "Write an HTML report (histograms, the worst 3 runs) to FILE.html");
  montecarlo->add_option("--report-assets", mc.report_assets,
                         "Folder of the report's npm libraries (default: see simulate --help)");
  montecarlo->add_option("--shard", mc.shard, "I/N: run only the runs whose index mod N is I");
  montecarlo->add_option("--resume", mc.resume,
                         "Results file (CSV or JSON) of an unfinished run, or its journal "
                         "OUT.partial (read too when it is beside FILE): its rows are kept");
  add_set_option(montecarlo, mc.set);

  cpmsim::cli::CompareArgs cmp;
  CLI::App* compare = app.add_subcommand(
      "compare", "Every control law on the scenario's plant: the paper's four without and "
                 "with friction compensation, adaptive, sliding_mode and anfis_pd (and with "
                 "--runs N over its [uncertainty]): errors, forces, saturation, chattering");
  compare->add_option("scenario", cmp.scenario, "Scenario file (TOML)")->required();
  compare->add_option("--controllers", cmp.controllers,
                      "all, or laws separated by commas (pd,pd_gravity,pd_feedforward,"
                      "computed_torque, each without and with friction compensation; adaptive, "
                      "sliding_mode, anfis_pd); all leaves anfis_pd out without a model")
      ->capture_default_str();
  compare->add_option("--anfis-model", cmp.anfis_model,
                      "ANFIS model (cpmsim train-anfis) for anfis_pd; default: the scenario's "
                      "controller.anfis_model");
  compare->add_option("--runs", cmp.runs,
                      "Also run each law on N robots drawn from [uncertainty] (the same N for all)");
  compare->add_option("--seed", cmp.seed, "Seed of the draws")->capture_default_str();
  compare->add_option("--threads", cmp.threads, "Worker threads (0 = all cores)")->capture_default_str();
  compare->add_option("--json", cmp.json, "Write the table and the Monte Carlo summaries as JSON");
  compare->add_option("--csv", cmp.csv, "Write every run as CSV");
  compare->add_option("--report", cmp.report,
                      "Write an HTML report of the laws' runs on the scenario to FILE.html");
  compare->add_option("--report-assets", cmp.report_assets,
                      "Folder of the report's npm libraries (default: see simulate --help)");
  compare->add_option("--resume", cmp.resume,
                      "The journal OUT.partial of an interrupted compare (or OUT, the first output "
                      "it is kept beside): its runs are read, not simulated again");
  compare->add_option("--set", cmp.set,
                      "Override a scenario key for every law, KEY=VALUE, or for one law only, "
                      "LAW:KEY=VALUE (computed_torque:controller.kp=40000; LAW+fc: that entry "
                      "alone); repeatable, validated as the file's keys")
      ->allow_extra_args(false)
      ->type_name("[LAW:]KEY=VALUE");

  MergeArgs me;
  CLI::App* merge = app.add_subcommand(
      "merge", "Joins results files of one sweep or montecarlo (shards) into the file one "
               "process would have written");
  merge->add_option("files", me.files, "Results files (all CSV or all JSON)")->required();
  merge->add_option("-o,--output", me.output, "File to write")->required();

  // Every option that names a file or folder: an empty name (`--json ""`) is an error, not
  // "no output".
  const CLI::Validator non_empty_path(
      [](std::string& value) {
        return value.empty() ? std::string("an empty name; expected a file or folder path")
                             : std::string();
      },
      "PATH");
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      for (const char* name : {"json", "csv", "csv-dir", "report", "report-assets", "output"}) {
        if (opt->check_lname(name)) opt->check(non_empty_path);
      }
    }
  }

  if (argc >= 2 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->check_name(argv[1]);
    if (!known) {
      std::vector<std::string> commands;
      for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
      const std::string hint = closest(argv[1], commands);
      std::cerr << "cpmsim: error: unknown command '" << argv[1] << "'"
                << (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)")
                << "; expected one of: " << fmt::format("{}", fmt::join(commands, ", "))
                << " (see --help)\n";
      return kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? kOk : kBadInput;  // --help, --version
    print_usage_error(app, e, argc, argv);
    return kBadInput;
  }
  set_recorded_command(recorded_command(std::vector<std::string>(argv + 1, argv + argc)));
  try {
    for (const CLI::App* sub : app.get_subcommands()) {
      check_distinct_files(*sub);
      route_standard_output(*sub);
    }
    if (*table3) return run_table3(t3);
    if (*simulate) return run_simulate(sim);
    if (*inverse) return run_inverse_dynamics(id);
    if (*kinematics) return run_kinematics(kin);
    if (*tune) return run_tune(tu);
    if (*feasibility) return run_feasibility(fe);
    if (*stability) return run_stability(st);
    if (*retime) return run_retime(rt);
    if (*size) return run_size(sz);
    if (*postures) return run_postures(po);
    if (*workspace) return run_workspace(ws);
    if (*design) return run_design(de);
    if (*keys) return run_keys(ke);
    if (*export_mjcf) return run_export_mjcf(mj);
    if (*validate) return run_validate(va);
    if (*identify) return cpmsim::cli::run_identify(ida);
    if (*excite) return cpmsim::cli::run_excite(exa);
    if (*train_anfis) return cpmsim::cli::run_train_anfis(ta);
    if (*sweep) {
      // The dimensions in command-line order.
      std::size_t next_set = 0, next_range = 0;
      for (const CLI::Option* opt : sweep->parse_order()) {
        if (opt->check_lname("set")) sw.dimensions.emplace_back("--set", sweep_set.at(next_set++));
        if (opt->check_lname("range")) sw.dimensions.emplace_back("--range", sweep_range.at(next_range++));
      }
      return run_sweep(sw);
    }
    if (*montecarlo) return run_montecarlo(mc);
    if (*compare) return cpmsim::cli::run_compare(cmp);
    if (*merge) return run_merge(me);
  } catch (const cpmsim::InputError& e) {
    std::cerr << "cpmsim: error: " << e.what() << "\n";
    mpi_abort_on_error(kBadInput);
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "cpmsim: internal error: " << e.what() << "\n";
    mpi_abort_on_error(1);
    return 1;
  }
  return kBadInput;
}
