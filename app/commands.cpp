#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "cpmsim/cpmsim.hpp"
#include "mujoco_commands.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

namespace {

std::FILE* g_summary = stdout;

std::string vec_str(const Eigen::Vector3d& v, const char* fmtspec = "{:.6f}") {
  return fmt::format("({}, {}, {})", fmt::format(fmt::runtime(fmtspec), v.x()),
                     fmt::format(fmt::runtime(fmtspec), v.y()),
                     fmt::format(fmt::runtime(fmtspec), v.z()));
}

void print_status(const SimulationStatus& s) {
  if (!s.ok()) std::cerr << "cpmsim: " << s.message() << "\n";
}

// The sentences as one paragraph on the summary, wrapped at `width` columns.
void print_paragraph(const std::vector<std::string>& sentences, std::size_t width = 96) {
  std::string line;
  for (const std::string& sentence : sentences) {
    std::size_t from = 0;
    while (from < sentence.size()) {
      std::size_t to = sentence.find(' ', from);
      if (to == std::string::npos) to = sentence.size();
      const std::string word = sentence.substr(from, to - from);
      if (!line.empty() && line.size() + 1 + word.size() > width) {
        fmt::print(summary(), "{}\n", line);
        line.clear();
      }
      line += (line.empty() ? "" : " ") + word;
      from = to + 1;
    }
  }
  if (!line.empty()) fmt::print(summary(), "{}\n", line);
}

// The actuators' sizing figures, one line per actuator (docs/sizing.md).
void print_sizing(const Metrics& m) {
  fmt::print(summary(), "  actuators   peak |F|   RMS F  peak|F_req| RMS F_req  peak |v|  peak |Fv|"
                        "   W+ run  W net run{}\n",
             m.periods > 0 ? "  W+/period W net/period" : "");
  for (std::size_t i = 0; i < 3; ++i) {
    const ActuatorSizing& a = m.actuators[i];
    std::string per_period;
    if (m.periods > 0) {
      per_period = fmt::format(" {:>10.4g} {:>12.4g}", a.positive_work_per_period,
                               a.net_work_per_period);
    }
    fmt::print(summary(), "  {:<9} {:>9.3f} {:>7.3f} {:>11.3f} {:>9.3f} {:>9.4f} {:>10.3f} {:>8.4g} "
                          "{:>10.4g}{}\n",
               std::string(1, "xyz"[i]), a.peak_force, a.rms_force, a.peak_requested_force,
               a.rms_requested_force, a.peak_speed, a.peak_power, a.positive_work, a.net_work,
               per_period);
  }
  fmt::print(summary(), "  (N, m/s, W, J over the samples; W+: positive work{})\n",
             m.periods > 0 ? fmt::format("; per period: mean over the {} whole period(s) of {:.6g} s",
                                         m.periods, m.period)
                           : std::string());
}

// The pick-and-place figures, one line per move (none for a path without moves).
void print_moves(const MoveReport& r) {
  if (r.moves.empty()) return;
  const auto v = [](const std::optional<double>& x, const char* spec) {
    return x ? fmt::format(fmt::runtime(spec), *x) : std::string("-");
  };
  fmt::print(summary(), "  moves       departure  arrival   |e| arrival   settling   max|e| move"
                        "   max|e| rest  (band {:g} m)\n",
             r.band);
  for (std::size_t k = 0; k < r.moves.size(); ++k) {
    const MoveMetrics& m = r.moves[k];
    fmt::print(summary(), "  {:<9} {:>9.4f} {:>8.4f} {:>13} {:>10} {:>13} {:>13}\n", k + 1,
               m.move.departure, m.move.arrival, v(m.arrival_error, "{:.4e}"),
               m.settling_time ? fmt::format("{:.4f}", *m.settling_time) : std::string("not settled"),
               v(m.max_error_moving, "{:.4e}"), v(m.max_error_at_rest, "{:.4e}"));
  }
  fmt::print(summary(), "  cycle time                    {}\n",
             r.cycle_time ? fmt::format("{:.4f} s (first departure to the last move settled)",
                                        *r.cycle_time)
                          : std::string("- (the last move did not settle)"));
}

// The passive joints' peak forces, one line per joint (docs/joint-forces.md).
void print_joint_force_peaks(const JointForcePeaks& peaks, const char* robot) {
  fmt::print(summary(), "  joint forces ({}; N, base frame, inner body on outer): peak |F| at t\n",
             robot);
  const auto line = [](const char* name, const char* what, std::size_t i, const JointForcePeak& p) {
    fmt::print(summary(), "    {}{}  {:<36} {:>10.3f} N at t = {:.3f} s\n", name, i + 1,
               fmt::format(fmt::runtime(what), i + 1), p.peak, p.time);
  };
  for (std::size_t i = 0; i < 3; ++i) line("A", "slider {0} on link 1 of limb {0}", i, peaks.A[i]);
  for (std::size_t i = 0; i < 3; ++i) line("M", "link 1 on link 2 of limb {0}", i, peaks.M[i]);
  for (std::size_t i = 0; i < 3; ++i) line("B", "link 2 of limb {0} on the platform", i, peaks.B[i]);
}

// --joint-forces needs the masses of the robot whose forces they are.
void check_joint_force_robot(const RobotParams& robot, const char* command, const char* whose) {
  if (robot.base) {
    throw InputError(fmt::format(
        "{} --joint-forces: {} is given by its base parameters A, B, C, E, which do not say its "
        "masses m1-m4; the forces at the passive joints need them (give the robot's masses)",
        command, whose));
  }
}

}  // namespace

std::FILE* summary() { return g_summary; }
void set_summary(std::FILE* stream) { g_summary = stream; }

void add_warnings(std::vector<std::string>& all, const std::vector<std::string>& more,
                  const std::string& prefix) {
  for (const std::string& w : more) all.push_back(prefix + w);
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) std::cerr << "cpmsim: warning: " << w << "\n";
}

std::filesystem::path command_journal(const std::vector<std::string>& outputs,
                                      const std::string& resume, const std::string& command) {
  namespace fs = std::filesystem;
  fs::path journal;
  std::vector<std::string> files;
  for (const std::string& out : outputs) {
    if (out.empty() || is_standard_output(out)) continue;
    files.push_back(out);
    if (journal.empty()) journal = study_journal_path(out);
  }
  std::error_code ec;
  const bool exists = !journal.empty() && fs::exists(journal, ec);
  if (!resume.empty()) {
    if (journal.empty()) {
      throw InputError(fmt::format("--resume {}: this {} writes no file (--json, --csv or --report), "
                                   "so it has no journal to resume from",
                                   resume, command),
                       "--resume");
    }
    // The journal itself, or one of the outputs it stands beside.
    const auto same = [&](const fs::path& p) {
      std::error_code e;
      if (fs::exists(resume, e) && fs::exists(p, e)) return fs::equivalent(resume, p, e);
      return fs::weakly_canonical(fs::absolute(resume), e) == fs::weakly_canonical(fs::absolute(p), e);
    };
    if (!same(journal) && std::none_of(files.begin(), files.end(), same)) {
      throw InputError(fmt::format("--resume {}: expected this {}'s journal, {} (or one of its "
                                   "outputs, beside which it is kept)",
                                   resume, command, journal.string()),
                       "--resume");
    }
    if (!exists) {
      fmt::print(stderr, "cpmsim: note: --resume {}: no journal {} yet; running the whole {}\n",
                 resume, journal.string(), command);
    }
  } else if (exists) {
    throw InputError(fmt::format(
        "{}: the journal of an unfinished run of this {} is there (it keeps the runs that "
        "finished before a kill): run with --resume {} to go on from it, or delete it",
        journal.string(), command, journal.string()));
  }
  return journal;
}

Scenario load_scenario_with(const std::string& path, const std::vector<std::string>& set) {
  std::vector<Override> overrides;
  for (const std::string& s : set) overrides.push_back(parse_override(s));
  Scenario sc = load_scenario(path, overrides);
  for (const std::string& n : sc.notes) std::cerr << "cpmsim: note: " << n << "\n";
  return sc;
}

int run_table3(const Table3Args& args) {
  SimulationOptions opt;
  opt.dt = args.dt;
  opt.sample_rate = args.sample_rate;
  // Validate the options, the trajectory and the outputs before any run.
  std::vector<std::string> warnings;
  try {
    Scenario sc = paper_scenario();
    sc.simulation = opt;
    validate_scenario(sc);
    warnings = scenario_warnings(sc);
  } catch (const InputError& e) {
    throw InputError(fmt::format("table3 --dt {} --sample-rate {}: {}", args.dt, args.sample_rate,
                                 e.what()));
  }
  if (!args.json.empty()) check_output_path(args.json);
  const std::filesystem::path report_assets = report_assets_dir(args.report_assets);
  if (!args.report.empty()) {
    check_output_path(args.report);
    check_report_assets(report_assets);
  }
  if (!args.csv_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.csv_dir, ec);
    if (ec || !std::filesystem::is_directory(args.csv_dir)) {
      throw InputError(fmt::format("--csv-dir {}: cannot create the folder ({})", args.csv_dir,
                                   ec ? ec.message() : "a file of that name exists"));
    }
  }
  const PlantSpec plant = resolve_plant(PlantSpec{}, args.plant, args.link2);
  if (plant.kind == PlantKind::mujoco) {
    fmt::print(summary(), "plant: {}\n", describe(plant, opt.dt));
  }
  const std::vector<Table3Result> rows = run_table3(opt, 0, plant);

  fmt::print(summary(),
             "Table 3, reproduced: circle r = 0.175 m, w = pi/2 rad/s, 4 s; RK4 dt = {} s; "
             "metrics over {} Hz samples; |F| <= 120 N\n\n",
             opt.dt, opt.sample_rate);
  fmt::print(summary(),
             "{:<16} {:>9} {:>6} | {:>11} {:>11} {:>6} | {:>9} {:>9} {:>6} | {:>11} {:>8} {:>8} {:>6}\n",
             "controller", "Kp", "Kd", "pos RSME", "paper", "ratio", "vel RSME", "paper",
             "ratio", "max|e|>0.3s", "spec", "peak |F|", "sat %");
  fmt::print(summary(), "{:-<145}\n", "");
  nlohmann::json out_rows = nlohmann::json::array();
  bool all_ok = true;
  for (const Table3Result& r : rows) {
    const Metrics& m = r.result.metrics;
    const PaperTable3Row& p = r.paper;
    fmt::print(summary(),
               "{:<16} {:>9.2f} {:>6.0f} | {:>11.4e} {:>11.4e} {:>6.3f} | {:>9.4f} {:>9.4f} {:>6.3f} | "
               "{:>11.3e} {:>8} {:>8.2f} {:>6.2f}\n",
               controller_name(p.type), p.kp, p.kd, m.position_rsme, p.position_rsme,
               m.position_rsme / p.position_rsme, m.velocity_rsme, p.velocity_rsme,
               m.velocity_rsme / p.velocity_rsme, m.max_position_error_after_settle,
               p.error_spec ? fmt::format("{:.0e}", *p.error_spec) : std::string("-"),
               m.peak_force, 100.0 * m.saturated_fraction);
    nlohmann::json row = table3_row(r, opt);
    add_warnings(warnings, row["warnings"].get<std::vector<std::string>>(),
                 std::string(controller_name(p.type)) + ": ");
    out_rows.push_back(row);
    if (!r.result.status.ok()) {
      all_ok = false;
      print_status(r.result.status);
    }
  }
  // Every sentence from the numbers above.
  const std::vector<std::string> conclusions = table3_conclusions(rows);
  fmt::print(summary(), "\n");
  print_paragraph(conclusions);
  print_warnings(warnings);

  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.json.empty()) {
    nlohmann::json j;
    j["schema"] = json_schema::table3;
    j["experiment"] = "paper Section 5, Table 3";
    j["plant"] = plant_to_json(plant);
    j["dt"] = opt.dt;
    j["sample_rate"] = opt.sample_rate;
    j["max_force"] = 120.0;
    j["results"] = out_rows;
    j["conclusions"] = conclusions;
    j["warnings"] = warnings;
    files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  }
  if (!args.csv_dir.empty()) {
    for (const Table3Result& r : rows) {
      files.emplace_back(std::filesystem::path(args.csv_dir) /
                             (std::string(controller_name(r.paper.type)) + ".csv"),
                         trace_to_csv(r.result.trace));
    }
  }
  if (!args.report.empty()) {
    const Scenario sc = paper_scenario();
    const Model model(sc.robot);
    ReportInput report;
    report.command = recorded_command();
    report.title = "Table 3, reproduced: the four controllers of the paper on its circle";
    report.description = fmt::format(
        "cpmsim table3: Elkady et al., Section 5; RK4 dt = {} s, {} Hz samples, |F| <= {} N",
        opt.dt, opt.sample_rate, sc.actuators.max_force);
    report.model = &model;
    report.trajectory = sc.trajectory;
    report.options = opt;
    for (const Table3Result& r : rows) {
      report.runs.push_back({controller_name(r.paper.type), paper_scenario(r.paper.type).controller,
                             &r.result, r.paper, sc.actuators, std::nullopt});
    }
    files.emplace_back(args.report, render_report(report, report_assets));
  }
  write_files_atomic(files);
  return all_ok ? kOk : kSafetyStop;
}

int run_simulate(const SimulateArgs& args) {
  const Scenario sc = load_scenario_with(args.scenario, args.set);
  if (!args.json.empty()) check_output_path(args.json);
  if (!args.csv.empty()) check_output_path(args.csv);
  if (!args.sizing_csv.empty()) check_output_path(args.sizing_csv);
  if (!args.moves_csv.empty()) check_output_path(args.moves_csv);
  const std::filesystem::path report_assets = report_assets_dir(args.report_assets);
  if (!args.report.empty()) {
    check_output_path(args.report);
    check_report_assets(report_assets);
  }
  const Model model(sc.robot);
  BatchJob job = job_from_scenario(sc);
  job.plant = resolve_plant(sc.plant, args.plant, args.link2);
  if (args.joint_forces) {
    if (job.plant.kind == PlantKind::mujoco) {
      throw InputError(
          "simulate --joint-forces on the MuJoCo plant (--plant mujoco, or the scenario's "
          "[plant] type): the joint forces are those of the analytic plant's model "
          "(docs/joint-forces.md); MuJoCo's closed chain carries its loads in soft constraints "
          "that this option does not read. Use --plant model");
    }
    check_joint_force_robot(job.plant.robot_for(sc.robot), "simulate", "the plant's robot");
  }
  if (job.plant.kind == PlantKind::mujoco) {
    fmt::print(summary(), "plant: {}\n", describe(job.plant, sc.simulation.dt));
  }
  if (const std::string real = describe_real_robot(sc); !real.empty()) {
    fmt::print(summary(), "real robot: {}\n", real);
  }
  const SimulationResult res = simulate(job);
  const Metrics& m = res.metrics;
  // A stopped run recorded fewer samples than planned: both counts, as its warnings give them.
  const std::size_t planned = plan_simulation(sc.simulation, sc.trajectory.duration()).samples;
  const std::string samples =
      res.status.ok() || m.samples == planned
          ? fmt::format("{} sample{}", m.samples, m.samples == 1 ? "" : "s")
          : fmt::format("{} of the {} planned samples", m.samples, planned);
  fmt::print(summary(), "{}: {} controller on a {} trajectory, {}, status {}\n", sc.source,
             controller_name(sc.controller.type), sc.trajectory.type_name(), samples,
             status_name(res.status.code));
  fmt::print(summary(), "  position RSME                 {:.6e} m\n", m.position_rsme);
  fmt::print(summary(), "  velocity RSME                 {:.6e} m/s\n", m.velocity_rsme);
  fmt::print(summary(), "  max |e| for t >= {:<6g} s     {:.6e} m\n", sc.simulation.settle_time,
             m.max_position_error_after_settle);
  fmt::print(summary(), "  peak |F| (max over actuators) {:.3f} N (limit {} N)\n", m.peak_force,
             sc.actuators.max_force);
  fmt::print(summary(), "  samples with saturation       {:.2f} %\n", 100.0 * m.saturated_fraction);
  const Eigen::Vector3d chat = chattering(res.trace, sc.simulation.settle_time);
  fmt::print(summary(), "  chattering for t >= {:<6g} s  [{:.4g}, {:.4g}, {:.4g}] N/s (total variation of F)\n",
             sc.simulation.settle_time, chat.x(), chat.y(), chat.z());
  if (!res.trace.state_names.empty() && res.trace.size() > 0) {
    std::string line;
    for (std::size_t i = 0; i < res.trace.state_names.size(); ++i) {
      line += fmt::format("{}{} {:.6g}", i == 0 ? "" : ", ", res.trace.state_names[i],
                          res.trace.state_at(res.trace.size() - 1, i));
    }
    fmt::print(summary(), "  final estimates               {}\n", line);
  }
  print_sizing(m);
  std::optional<TraceJointForces> joint_forces;
  if (args.joint_forces) {
    joint_forces = trace_joint_forces(Model(job.plant.robot_for(sc.robot)), res.trace);
    print_joint_force_peaks(joint_forces->peaks, "the plant's robot, at the applied force less friction");
  }
  const MoveReport moves = measure_moves(res.trace, sc.trajectory, sc.simulation.settle_band);
  print_moves(moves);
  print_status(res.status);
  const Health health = assess_health(sc, res);
  fmt::print(summary(), "  health                        {}\n",
             health.healthy() ? std::string("healthy")
                              : fmt::format("NOT healthy ({}): its numbers do not describe the "
                                            "law's tracking",
                                            health.label()));
  std::vector<std::string> warnings = scenario_warnings(sc);
  add_warnings(warnings, run_warnings(res, sc.simulation));
  if (res.status.ok()) {
    // The step-size guard (step doubling over the first second, on the plant run here): the run
    // just made is the one at dt, so only the run at dt / 2 is new.
    Scenario probed = sc;
    probed.plant = job.plant;
    add_warnings(warnings, step_size_warnings(probed, std::nullopt, m, &res.trace));
  }
  add_warnings(warnings, health.details, "not healthy: ");
  print_warnings(warnings);
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.json.empty()) {
    files.emplace_back(args.json,
                       stamped(simulate_document(sc, job.plant, res, warnings, &health,
                                                 joint_forces ? &joint_forces->peaks : nullptr))
                               .dump(2) +
                           "\n");
  }
  if (!args.csv.empty()) {
    files.emplace_back(args.csv,
                       trace_to_csv(res.trace, joint_forces ? &joint_forces->samples : nullptr));
  }
  if (!args.sizing_csv.empty()) files.emplace_back(args.sizing_csv, sizing_to_csv(m));
  if (!args.moves_csv.empty()) files.emplace_back(args.moves_csv, moves_to_csv(moves));
  if (!args.report.empty()) {
    ReportInput report;
    report.command = recorded_command();
    report.title = fmt::format("{}: {} on a {} trajectory", sc.source,
                               controller_name(sc.controller.type), sc.trajectory.type_name());
    report.description = fmt::format("cpmsim simulate {}; status {}", args.scenario,
                                     status_name(res.status.code));
    report.model = &model;
    report.trajectory = sc.trajectory;
    report.options = sc.simulation;
    report.runs.push_back(
        {controller_name(sc.controller.type), sc.controller, &res, std::nullopt, sc.actuators, std::nullopt});
    if (joint_forces) report.runs.back().joint_forces = &*joint_forces;
    files.emplace_back(args.report, render_report(report, report_assets));
  }
  write_files_atomic(files);
  return res.status.ok() ? kOk : kSafetyStop;
}

int run_inverse_dynamics(const InverseDynamicsArgs& args) {
  const Scenario sc = load_scenario_with(args.scenario, args.set);
  const ForceRobot robot = force_robot_from_name(args.robot, "--robot");
  if (!args.csv.empty()) check_output_path(args.csv);
  if (args.joint_forces) {
    check_joint_force_robot(force_robot_params(sc, robot), "inverse-dynamics",
                            robot == ForceRobot::plant ? "the plant's robot" : "the controller's model");
  }
  const Model model(force_robot_params(sc, robot));
  const bool with_friction = has_friction(sc, robot);
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  const double period = sc.simulation.dt * static_cast<double>(plan.steps_per_sample);
  DynamicsData data;
  std::string csv = "t,F_x,F_y,F_z,M_xx,M_yy,M_zz,K_x,K_y,K_z,F_fric_x,F_fric_y,F_fric_z";
  if (args.joint_forces) csv += joint_force_columns();
  csv += "\n";
  JointForces jf;
  JointForcePeaks jf_peaks;
  auto out = std::back_inserter(csv);
  Eigen::Vector3d peak = Eigen::Vector3d::Zero();
  Eigen::Vector3d peak_t = Eigen::Vector3d::Zero();
  const auto v = [](double x) { return x == 0.0 ? 0.0 : x; };  // -0 written as 0
  for (std::size_t k = 0; k < plan.samples; ++k) {
    const double t = static_cast<double>(k) * period;
    const TrajectoryPoint p = sc.trajectory.at(t);
    Eigen::Vector3d F;
    // check_trajectory (in load_scenario) has proved every sample reachable.
    inverse_dynamics(model, p.q, p.qd, p.qdd, data, F);
    if (args.joint_forces) {
      // The sliders' net force is the rigid-body one, F before the friction is added.
      joint_forces_from_kinematics(model, data.kin, p.qd, p.qdd, F, jf);
      jf_peaks.add(t, jf);
    }
    const Eigen::Vector3d Ff =
        with_friction ? robot_friction(sc, robot, p.qd) : Eigen::Vector3d::Zero();
    F += Ff;
    const DynamicsTerms& d = data.terms;
    fmt::format_to(out, "{},{},{},{},{},{},{},{},{},{},{},{},{}\n", v(t), v(F.x()), v(F.y()),
                   v(F.z()), v(d.M(0, 0)), v(d.M(1, 1)), v(d.M(2, 2)), v(d.K.x()), v(d.K.y()),
                   v(d.K.z()), v(Ff.x()), v(Ff.y()), v(Ff.z()));
    if (args.joint_forces) {
      csv.pop_back();  // the line's end, after the joint forces
      append_joint_forces_csv(csv, jf);
      csv += '\n';
    }
    for (int i = 0; i < 3; ++i) {
      if (std::abs(F[i]) > peak[i]) {
        peak[i] = std::abs(F[i]);
        peak_t[i] = t;
      }
    }
  }
  fmt::print(summary(), "{}: inverse dynamics of {}, {}, along the {} trajectory, {} samples\n",
             sc.source, robot == ForceRobot::plant ? "the plant's robot" : "the controller's model",
             with_friction ? "friction included (columns F_fric)" : "without friction",
             sc.trajectory.type_name(), plan.samples);
  const char* axis = "xyz";
  for (int i = 0; i < 3; ++i) {
    fmt::print(summary(),
               "  peak |F_{}| = {:9.3f} N at t = {:.3f} s{}\n", axis[i], peak[i], peak_t[i],
               peak[i] > sc.actuators.max_force ? "  (above actuators.max_force)" : "");
  }
  if (args.joint_forces) {
    print_joint_force_peaks(jf_peaks, robot == ForceRobot::plant ? "the plant's robot"
                                                                 : "the controller's model");
  }
  if (!args.csv.empty()) write_file_atomic(args.csv, csv);
  return kOk;
}

int run_kinematics(const KinematicsArgs& args) {
  if (args.scenario.empty() && !args.set.empty()) {
    throw InputError(fmt::format("--set {}: kinematics reads no scenario without --scenario FILE",
                                 args.set.front()));
  }
  const Scenario sc = args.scenario.empty() ? Scenario{} : load_scenario_with(args.scenario, args.set);
  RobotParams robot = sc.robot;
  if (!args.posture.empty()) {
    for (std::size_t i = 0; i < 3; ++i) {
      if (args.posture[i] != 1 && args.posture[i] != -1) {
        throw InputError(fmt::format("--posture: entry {} = {}: must be +1 or -1", i + 1,
                                     args.posture[i]));
      }
      robot.posture[i] = args.posture[i];
    }
  }
  const Model model(robot);
  const Eigen::Vector3d q(args.x, args.y, args.z);
  if (!q.allFinite()) throw InputError("X Y Z: must be finite numbers [m]");
  KinematicsData kin;
  if (inverse_kinematics(model, q, kin) != KinematicsStatus::ok) {
    throw InputError("point " + workspace_exit_message(model, q, kin.failed_limb));
  }
  const PassiveAngles a = passive_angles(kin);
  const JointPositions j = joint_positions(model, q, kin);
  fmt::print(summary(),
             "platform P = {} m, posture ({:+d}, {:+d}, {:+d})\n", vec_str(q), robot.posture[0],
             robot.posture[1], robot.posture[2]);
  fmt::print(summary(), "{:<5} {:>10} {:>10} {:>10} {:>10} {:>12}   {:<28} {:<28} {:<28}\n", "limb",
             "th_i1 rad", "th_i2 rad", "th_i1 deg", "th_i2 deg", "|sin(th1-th2)|", "A_i [m]",
             "M_i [m]", "B_i [m]");
  nlohmann::json limbs = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    const double deg = 180.0 / M_PI;
    fmt::print(summary(),
               "{:<5} {:>10.6f} {:>10.6f} {:>10.4f} {:>10.4f} {:>14.6f}   {:<28} {:<28} {:<28}\n",
               i + 1, a.theta1[i], a.theta2[i], a.theta1[i] * deg, a.theta2[i] * deg,
               singularity_measure(kin, i), vec_str(j.A.col(i)), vec_str(j.M.col(i)),
               vec_str(j.B.col(i)));
    limbs.push_back({{"limb", limb_number(i)},
                     {"theta1", a.theta1[i]},
                     {"theta2", a.theta2[i]},
                     {"singularity_measure", singularity_measure(kin, i)},
                     {"A", vec_to_json(j.A.col(i))},
                     {"M", vec_to_json(j.M.col(i))},
                     {"B", vec_to_json(j.B.col(i))}});
  }
  // A limb within the singularity margin (folded or stretched: its links aligned) is where a
  // simulation stops (status singular); at the singularity itself Gamma (eq. 30) is unbounded.
  // Non-finite values are never written as numbers (JSON has none): Gamma is then left out.
  const double margin = sc.simulation.singularity_margin;
  std::vector<std::string> warnings;
  nlohmann::json singular = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    const double m = singularity_measure(kin, i);
    if (m >= margin) continue;
    singular.push_back(limb_number(i));
    warnings.push_back(fmt::format(
        "limb {}: |sin(th_{}1 - th_{}2)| = {:.3g} is below the singularity margin {} "
        "(simulation.singularity_margin): its two links are (nearly) aligned, where a run stops "
        "with status singular",
        i + 1, i + 1, i + 1, m, margin));
  }
  const bool gamma_finite = kin.Gamma.allFinite();
  if (!gamma_finite) {
    warnings.push_back(
        "Gamma (eq. 30) is not finite at this point (a limb's links are aligned): the JSON leaves "
        "it out and lists the limb under singular_limbs");
  }
  print_warnings(warnings);
  if (!args.json.empty()) {
    nlohmann::json out;
    out["schema"] = json_schema::kinematics;
    out["position"] = vec_to_json(q);
    out["posture"] = {robot.posture[0], robot.posture[1], robot.posture[2]};
    out["limbs"] = limbs;
    if (gamma_finite) {
      out["Gamma"] = {vec_to_json(kin.Gamma.row(0).transpose()),
                      vec_to_json(kin.Gamma.row(1).transpose()),
                      vec_to_json(kin.Gamma.row(2).transpose())};
    }
    out["singular_limbs"] = singular;
    out["singularity_margin"] = margin;
    write_file_atomic(args.json, stamped(out).dump(2) + "\n");
  }
  return kOk;
}

int run_keys(const KeysArgs& args) {
  const std::string& prefix = args.prefix;
  std::vector<const ScenarioKey*> chosen;
  for (const ScenarioKey& k : scenario_keys()) {
    const std::string_view key = k.key;
    if (prefix.empty() || key == prefix ||
        (key.size() > prefix.size() && key.substr(0, prefix.size()) == prefix &&
         key[prefix.size()] == '.')) {
      chosen.push_back(&k);
    }
  }
  if (chosen.empty()) {
    std::string tables;
    for (const std::string_view t : scenario_table_keys("")) {
      tables += (tables.empty() ? "" : ", ") + std::string(t);
    }
    throw InputError(fmt::format("keys {}: no scenario key is or starts with '{}'; expected a key "
                                 "or a table, e.g. robot, plant.friction, controller.kp (tables: "
                                 "{})",
                                 prefix, prefix, tables));
  }
  for (const ScenarioKey* k : chosen) {
    std::string facts = std::string(k->type);
    if (!k->unit.empty()) facts += ", " + std::string(k->unit);
    if (!k->default_value.empty()) facts += ", default " + std::string(k->default_value);
    if (!k->range.empty()) facts += ", " + std::string(k->range);
    fmt::print(summary(), "{}{} ({}): {}\n", k->key,
               k->when.empty() ? std::string() : fmt::format(" [{}]", k->when), facts, k->meaning);
  }
  if (!args.json.empty()) {
    nlohmann::json keys = nlohmann::json::array();
    for (const ScenarioKey* k : chosen) {
      nlohmann::json when = nlohmann::json::array();
      for (std::size_t b = 0; b < k->when.size();) {
        const std::size_t e = std::min(k->when.find(' ', b), k->when.size());
        when.push_back(std::string(k->when.substr(b, e - b)));
        b = e + 1;
      }
      keys.push_back({{"key", k->key},
                      {"when", when},
                      {"type", k->type},
                      {"unit", k->unit},
                      {"default", k->default_value},
                      {"default_is_value", k->literal},
                      {"range", k->range},
                      {"meaning", k->meaning}});
    }
    nlohmann::json out;
    out["schema"] = json_schema::keys;
    out["keys"] = keys;
    write_file_atomic(args.json, stamped(out).dump(2) + "\n");
  }
  return kOk;
}

}  // namespace cpmsim::cli
