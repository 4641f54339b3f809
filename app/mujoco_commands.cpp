#include "mujoco_commands.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "cpmsim/cpmsim.hpp"

namespace cpmsim::cli {

namespace {

#if !defined(CPMSIM_WITH_MUJOCO)
constexpr const char* kNoMujoco =
    "this cpmsim was built without MuJoCo (CMake option CPMSIM_WITH_MUJOCO is off; on Debian: "
    "apt-get install libmujoco-dev libqhull-dev libgl-dev, then reconfigure)";
#endif

Link2Mass parse_link2(const std::string& name) {
  if (const auto l = link2_mass_from_name(name)) return *l;
  throw InputError(fmt::format("--link2 {}: expected lumped or rod", name));
}

MjcfIntegrator parse_integrator(const std::string& name) {
  if (name == "RK4") return MjcfIntegrator::rk4;
  if (name == "Euler") return MjcfIntegrator::euler;
  if (name == "implicit") return MjcfIntegrator::implicit;
  throw InputError(fmt::format("--integrator {}: expected RK4, Euler or implicit", name));
}

// Where the exported model starts: the scenario's initial position, else its trajectory's start.
Eigen::Vector3d start_position(const Scenario& sc) {
  return sc.simulation.initial_position ? *sc.simulation.initial_position
                                        : sc.trajectory.at(0.0).q;
}

}  // namespace

int run_export_mjcf(const ExportMjcfArgs& args) {
  const Scenario sc = load_scenario(args.scenario);
  check_output_path(args.output);
  MjcfOptions o;
  o.link2 = parse_link2(args.link2);
  o.integrator = parse_integrator(args.integrator);
  o.timestep = sc.simulation.dt;
  o.max_force = sc.controller.max_force;
  if (!args.solref.empty()) o.solref = {args.solref[0], args.solref[1]};
  if (!args.solimp.empty()) {
    std::copy(args.solimp.begin(), args.solimp.end(), o.solimp.begin());
  }
  const Model model(sc.robot);
  const Eigen::Vector3d q0 = start_position(sc);
  const std::string xml = export_mjcf(model, q0, o);
  write_file_atomic(args.output, xml);
  fmt::print(summary(),
             "{}: MJCF written to {} (link 2 {}, posture ({:+d}, {:+d}, {:+d}), qpos0 at "
             "({:.6g}, {:.6g}, {:.6g}) m, timestep {} s, {})\n",
             sc.source, args.output, link2_mass_name(o.link2), sc.robot.posture[0],
             sc.robot.posture[1], sc.robot.posture[2], q0.x(), q0.y(), q0.z(), o.timestep,
             args.integrator);
  return kOk;
}

void check_plant(const PlantChoice& choice) {
  if (choice.plant != "model" && choice.plant != "mujoco") {
    throw InputError(fmt::format("--plant {}: expected model or mujoco", choice.plant));
  }
  parse_link2(choice.link2);
  if (choice.plant == "model" && choice.link2 != "lumped") {
    throw InputError(fmt::format("--link2 {}: the model plant is the paper's (lumped link 2); "
                                 "use --plant mujoco",
                                 choice.link2));
  }
#if !defined(CPMSIM_WITH_MUJOCO)
  if (choice.plant == "mujoco") throw InputError(fmt::format("--plant mujoco: {}", kNoMujoco));
#endif
}

nlohmann::json plant_json(const PlantChoice& choice) {
  nlohmann::json j;
  j["plant"] = choice.plant;
  j["link2"] = choice.link2;
#if defined(CPMSIM_WITH_MUJOCO)
  j["mujoco"] = choice.plant == "mujoco" ? nlohmann::json(mujoco_version()) : nlohmann::json();
#else
  j["mujoco"] = nullptr;
#endif
  if (choice.plant == "mujoco") {
    j["note"] = "controller held over each MuJoCo step (zero-order hold at 1/dt unless "
                "simulation.control_rate is set); MuJoCo RK4, loops closed by connect equalities";
  }
  return j;
}

#if defined(CPMSIM_WITH_MUJOCO)

namespace {

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json id_json(const InverseDynamicsComparison& c) {
  return {{"link2", link2_mass_name(c.link2)},
          {"samples", c.samples},
          {"peak_force", c.peak_force},
          {"max_abs_difference", c.max_abs_difference},
          {"max_relative_difference", c.max_relative_difference},
          {"max_pointwise_relative", c.max_pointwise_relative},
          {"time_of_max", c.time_of_max},
          {"actuator_of_max", c.actuator_of_max + 1},
          {"max_abs_per_actuator", vec_json(c.max_abs_per_actuator)},
          {"peak_per_actuator", vec_json(c.peak_per_actuator)},
          {"max_position_closure", c.max_position_closure},
          {"max_velocity_closure", c.max_velocity_closure},
          {"max_acceleration_consistency", c.max_acceleration_consistency},
          {"seconds_ours", c.seconds_ours},
          {"seconds_mujoco", c.seconds_mujoco}};
}

nlohmann::json run_json(const SimulationResult& r) {
  nlohmann::json j = metrics_to_json(r.metrics);
  j["status"] = status_to_json(r.status);
  j["saturated_evaluations"] = r.saturated_evaluations;
  j["controller_evaluations"] = r.controller_evaluations;
  return j;
}

struct Engine {
  const char* name;
  const SimulationResult* result;
  double dq;
  double loop;
  double mismatch;
  double seconds;
};

void print_run(const char* controller, const Engine& e) {
  const Metrics& m = e.result->metrics;
  fmt::print(summary(),
             "{:<16} {:<14} {:>11.5e} {:>11.5e} {:>11.4e} {:>8.2f} {:>6.2f} | {:>10} {:>10} {:>10} "
             "{:>7.2f}\n",
             controller, e.name, m.position_rsme, m.velocity_rsme,
             m.max_position_error_after_settle, m.peak_force, 100.0 * m.saturated_fraction,
             e.dq < 0 ? std::string("-") : fmt::format("{:.3e}", e.dq),
             e.loop < 0 ? std::string("-") : fmt::format("{:.3e}", e.loop),
             e.mismatch < 0 ? std::string("-") : fmt::format("{:.3e}", e.mismatch), e.seconds);
}

std::string solimp_str(const std::array<double, 5>& s) {
  return fmt::format("({:g}, {:g}, {:g}, {:g}, {:g})", s[0], s[1], s[2], s[3], s[4]);
}

}  // namespace

int run_validate(const ValidateArgs& args) {
  const Scenario sc = load_scenario(args.scenario);
  if (!args.json.empty()) check_output_path(args.json);
  if (args.controller != "all" && args.controller != "scenario") {
    throw InputError(fmt::format("--controller {}: expected all or scenario", args.controller));
  }
  const Model model(sc.robot);
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  const double dt = sc.simulation.dt;
  bool agree = true;
  bool all_complete = true;
  nlohmann::json out;
  out["scenario"] = scenario_to_json(sc);
  out["mujoco"] = mujoco_version();

  // 1. Inverse dynamics.
  fmt::print(summary(),
             "{}: cross-validation against MuJoCo {} ({} trajectory, {} s)\n\n", sc.source,
             mujoco_version(), sc.trajectory.type_name(), plan.duration);
  fmt::print(summary(),
             "Inverse dynamics: MuJoCo's mj_inverse on the open tree (loops cut, joint motion "
             "from our kinematics),\nprojected on the sliders by virtual work, F = A^T "
             "qfrc_inverse, against eq. 39, every {} s:\n\n",
             dt);
  fmt::print(summary(),
             "{:<8} {:>8} {:>11} {:>11} {:>11} {:>9} {:>4} | {:>10} {:>10} | {:>9} {:>9}\n",
             "link 2", "samples", "peak |F| N", "max |dF| N", "relative", "at t s", "F_i",
             "closure m", "m/s", "us ours", "us MuJoCo");
  fmt::print(summary(), "{:-<125}\n", "");
  nlohmann::json ids = nlohmann::json::array();
  for (Link2Mass l : {Link2Mass::lumped, Link2Mass::rod}) {
    const InverseDynamicsComparison c =
        compare_inverse_dynamics(model, sc.trajectory, plan.duration, dt, l);
    const double n = static_cast<double>(c.samples);
    fmt::print(summary(),
               "{:<8} {:>8} {:>11.4f} {:>11.3e} {:>11.3e} {:>9.4f} {:>4} | {:>10.2e} {:>10.2e} | "
               "{:>9.3f} {:>9.3f}\n",
               link2_mass_name(l), c.samples, c.peak_force, c.max_abs_difference,
               c.max_relative_difference, c.time_of_max, c.actuator_of_max + 1,
               c.max_position_closure, c.max_velocity_closure, 1e6 * c.seconds_ours / n,
               1e6 * c.seconds_mujoco / n);
    fmt::print(summary(),
               "{:<8} per actuator: max |dF_i| / peak |F_i| = {:.3e} / {:.3f}, {:.3e} / {:.3f}, "
               "{:.3e} / {:.3f} N\n",
               "", c.max_abs_per_actuator.x(), c.peak_per_actuator.x(), c.max_abs_per_actuator.y(),
               c.peak_per_actuator.y(), c.max_abs_per_actuator.z(), c.peak_per_actuator.z());
    if (l == Link2Mass::lumped) {
      agree = agree && (c.max_abs_difference <= 1e-6 || c.max_relative_difference <= 1e-6);
    }
    ids.push_back(id_json(c));
  }
  out["inverse_dynamics"] = ids;
  fmt::print(summary(),
             "\nlumped: the paper's model, so the two must agree to rounding; rod: the cost of "
             "lumping link 2 (same mass and centre,\ninertia about the centre m2 L2^2/12 instead "
             "of m2 L2^2/4).\n\n");

  // 2. Forward simulation.
  std::vector<std::pair<std::string, ControllerParams>> controllers;
  if (args.controller == "scenario") {
    controllers.emplace_back(controller_name(sc.controller.type), sc.controller);
  } else {
    for (ControllerType t : kAllControllers) {
      ControllerParams p = paper_scenario(t).controller;
      p.max_force = sc.controller.max_force;
      controllers.emplace_back(controller_name(t), p);
    }
  }
  MjcfOptions mo;
  mo.timestep = dt;
  const double bound = predicted_loop_residual(model, sc.trajectory, plan.duration, dt, mo);
  fmt::print(summary(),
             "Forward simulation: the controllers read MuJoCo's platform position and velocity and "
             "command its motors, held\nover each {} s step (ours with the same zero-order hold); "
             "MuJoCo RK4, loops closed by connect equalities,\nsolref ({:g}, {:g}), solimp {}. "
             "A priori bound of the loop-closure residual: {:.3e} m.\n\n",
             dt, mo.solref[0], mo.solref[1], solimp_str(mo.solimp), bound);
  fmt::print(summary(),
             "{:<16} {:<14} {:>11} {:>11} {:>11} {:>8} {:>6} | {:>10} {:>10} {:>10} {:>7}\n",
             "controller", "plant", "pos RSME", "vel RSME", "max|e|>set", "peak |F|", "sat %",
             "max |dq| m", "loop m", "slider m", "time s");
  fmt::print(summary(), "{:-<125}\n", "");
  nlohmann::json fwd = nlohmann::json::array();
  for (const auto& [name, params] : controllers) {
    MjcfOptions lumped = mo;
    MjcfOptions rod = mo;
    rod.link2 = Link2Mass::rod;
    const ForwardComparison a = compare_forward(model, sc.trajectory, params, sc.simulation, lumped);
    const MujocoRun b = simulate_mujoco(model, sc.trajectory, params, sc.simulation, rod);
    const MujocoRun& ml = a.mujoco;
    double dq_rod = 0.0;
    for (std::size_t k = 0; k < std::min(a.ours.trace.size(), b.result.trace.size()); ++k) {
      dq_rod = std::max(dq_rod, (a.ours.trace.q[k] - b.result.trace.q[k]).norm());
    }
    print_run(name.c_str(), {"cpmsim", &a.ours, -1.0, -1.0, -1.0, a.seconds_ours});
    print_run("", {"MuJoCo lumped", &ml.result, a.max_position_difference, ml.max_loop_residual,
                   ml.max_slider_mismatch, ml.seconds});
    print_run("", {"MuJoCo rod", &b.result, dq_rod, b.max_loop_residual, b.max_slider_mismatch,
                   b.seconds});
    const bool complete = a.ours.status.ok() && ml.result.status.ok() && b.result.status.ok();
    all_complete = all_complete && complete;
    agree = agree && (!complete || (a.max_position_difference <= bound &&
                                    ml.max_loop_residual <= bound));
    nlohmann::json j;
    j["controller"] = name;
    j["kp"] = vec_json(params.kp);
    j["kd"] = vec_json(params.kd);
    j["cpmsim"] = run_json(a.ours);
    j["cpmsim"]["seconds"] = a.seconds_ours;
    j["mujoco_lumped"] = run_json(ml.result);
    j["mujoco_lumped"]["max_position_difference"] = a.max_position_difference;
    j["mujoco_lumped"]["max_velocity_difference"] = a.max_velocity_difference;
    j["mujoco_lumped"]["max_loop_residual"] = ml.max_loop_residual;
    j["mujoco_lumped"]["max_slider_mismatch"] = ml.max_slider_mismatch;
    j["mujoco_lumped"]["mean_solver_iterations"] = ml.mean_solver_iterations;
    j["mujoco_lumped"]["seconds"] = ml.seconds;
    j["mujoco_rod"] = run_json(b.result);
    j["mujoco_rod"]["max_position_difference"] = dq_rod;
    j["mujoco_rod"]["max_loop_residual"] = b.max_loop_residual;
    j["mujoco_rod"]["max_slider_mismatch"] = b.max_slider_mismatch;
    j["mujoco_rod"]["seconds"] = b.seconds;
    fwd.push_back(j);
    for (const SimulationResult* r : {&a.ours, &ml.result, &b.result}) {
      if (!r->status.ok()) std::cerr << "cpmsim: " << name << ": " << r->status.message() << "\n";
    }
  }
  out["forward"] = {{"solref", mo.solref},
                    {"solimp", mo.solimp},
                    {"timestep", dt},
                    {"predicted_loop_residual", bound},
                    {"runs", fwd}};
  fmt::print(summary(),
             "\nmax |dq|: largest distance between MuJoCo's platform and ours over the samples; "
             "loop: largest separation of\nthe connect points; slider: largest |d_i - P_i| of "
             "limbs 2 and 3. MuJoCo's constraints are soft: it drives the\nviolation r to "
             "aref = -b r_dot - k r (k = 1/tau^2) and leaves the velocity product J_dot qvel out "
             "of the\nconstraint acceleration, so r settles near J_dot qvel tau^2: the time "
             "constant tau (at least 2 steps) sets it.\n\n");

  // 3. What limits the agreement: the scenario's controller under other constraint settings.
  struct Setting {
    const char* label;
    std::array<double, 2> solref;
    std::array<double, 5> solimp;
    double dt;
    MjcfIntegrator integrator;
  };
  const std::array<double, 5> soft{0.9, 0.95, 0.001, 0.5, 2.0};
  const std::array<double, 5> stiff = mo.solimp;
  const std::vector<Setting> settings{
      {"MuJoCo's defaults", {0.02, 1.0}, soft, dt, MjcfIntegrator::rk4},
      {"", {0.002, 1.0}, {0.99, 0.99, 0.001, 0.5, 2.0}, dt, MjcfIntegrator::rk4},
      {"export default", mo.solref, stiff, dt, MjcfIntegrator::rk4},
      {"", {0.02, 1.0}, stiff, dt, MjcfIntegrator::rk4},
      {"half step", {mo.solref[0] / 2.0, 1.0}, stiff, dt / 2.0, MjcfIntegrator::rk4},
      {"semi-implicit Euler", mo.solref, stiff, dt, MjcfIntegrator::euler},
  };
  fmt::print(summary(),
             "What limits the agreement ({}, MuJoCo lumped, against ours at the same step):\n\n",
             controller_name(sc.controller.type));
  fmt::print(summary(),
             "{:<20} {:>9} {:>6} {:>34} {:>8} {:>9} | {:>10} {:>10} {:>10} {:>7}\n", "setting",
             "tau s", "zeta", "solimp", "dt s", "integr.", "max |dq| m", "loop m", "predicted",
             "time s");
  fmt::print(summary(), "{:-<135}\n", "");
  nlohmann::json sweep = nlohmann::json::array();
  for (const Setting& s : settings) {
    SimulationOptions so = sc.simulation;
    so.dt = s.dt;
    MjcfOptions m2;
    m2.solref = s.solref;
    m2.solimp = s.solimp;
    m2.integrator = s.integrator;
    m2.timestep = s.dt;
    try {
      (void)plan_simulation(so, sc.trajectory.duration());
    } catch (const InputError&) {
      continue;  // dt / 2 not compatible with the sample rate: skip this row
    }
    const ForwardComparison c = compare_forward(model, sc.trajectory, sc.controller, so, m2);
    const double pred = predicted_loop_residual(model, sc.trajectory, plan.duration, s.dt, m2);
    const char* integ = s.integrator == MjcfIntegrator::rk4 ? "RK4" : "Euler";
    fmt::print(summary(),
               "{:<20} {:>9.2e} {:>6g} {:>34} {:>8.1e} {:>9} | {:>10.3e} {:>10.3e} {:>10.3e} "
               "{:>7.2f}\n",
               s.label, s.solref[0], s.solref[1], solimp_str(s.solimp), s.dt, integ,
               c.max_position_difference, c.mujoco.max_loop_residual, pred, c.mujoco.seconds);
    sweep.push_back({{"setting", s.label},
                     {"solref", s.solref},
                     {"solimp", s.solimp},
                     {"dt", s.dt},
                     {"integrator", integ},
                     {"max_position_difference", c.max_position_difference},
                     {"max_loop_residual", c.mujoco.max_loop_residual},
                     {"predicted_loop_residual", pred},
                     {"status", status_name(c.mujoco.result.status.code)},
                     {"seconds", c.mujoco.seconds}});
  }
  out["sensitivity"] = sweep;
  fmt::print(summary(),
             "\n'predicted' assumes dmax near 1; with softer solimp the violation also carries "
             "(1 - d) of the unconstrained\nacceleration. Semi-implicit Euler adds its own "
             "first-order error in dt.\n");
  out["agree"] = agree;
  fmt::print(summary(),
             "\n{}\n", agree ? "MuJoCo and cpmsim agree within the stated tolerances (lumped "
                               "inverse dynamics within 1e-6 N or 1e-6 relative; max |dq| and "
                               "loop residual within the a priori bound)."
                             : "DISAGREEMENT beyond the stated tolerances (see above).");
  if (!args.json.empty()) write_file_atomic(args.json, out.dump(2) + "\n");
  if (!all_complete) return kSafetyStop;
  return agree ? kOk : kDisagreement;
}

SimulationResult simulate_on_plant(const PlantChoice& choice, const Model& model,
                                   const Scenario& sc) {
  check_plant(choice);
  if (choice.plant == "model") {
    return simulate(model, sc.trajectory, sc.controller, sc.simulation);
  }
  MjcfOptions mo;
  mo.link2 = parse_link2(choice.link2);
  fmt::print(summary(),
             "plant: MuJoCo {}, link 2 {}; the controller held over each {} s MuJoCo step\n",
             mujoco_version(), choice.link2, sc.simulation.dt);
  return simulate_mujoco(model, sc.trajectory, sc.controller, sc.simulation, mo).result;
}

std::vector<Table3Result> run_table3_on_plant(const PlantChoice& choice,
                                              const SimulationOptions& options) {
  check_plant(choice);
  if (choice.plant == "model") return run_table3(options);
  MjcfOptions mo;
  mo.link2 = parse_link2(choice.link2);
  fmt::print(summary(),
             "plant: MuJoCo {}, link 2 {}; each controller held over each {} s MuJoCo step\n",
             mujoco_version(), choice.link2, options.dt);
  std::vector<Table3Result> out;
  const Model model{RobotParams{}};
  for (const PaperTable3Row& row : paper_table3()) {
    Scenario sc = paper_scenario(row.type);
    sc.simulation = options;
    out.push_back({row, simulate_mujoco(model, sc.trajectory, sc.controller, sc.simulation, mo)
                            .result});
  }
  return out;
}

#else  // without MuJoCo

int run_validate(const ValidateArgs&) { throw InputError(fmt::format("validate: {}", kNoMujoco)); }

SimulationResult simulate_on_plant(const PlantChoice& choice, const Model& model,
                                   const Scenario& sc) {
  check_plant(choice);
  return simulate(model, sc.trajectory, sc.controller, sc.simulation);
}

std::vector<Table3Result> run_table3_on_plant(const PlantChoice& choice,
                                              const SimulationOptions& options) {
  check_plant(choice);
  return run_table3(options);
}

#endif

}  // namespace cpmsim::cli
