#include "mujoco_commands.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "commands.hpp"
#include "cpmsim/cpmsim.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

namespace {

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


}  // namespace

int run_export_mjcf(const ExportMjcfArgs& args) {
  const Scenario sc = load_scenario_with(args.scenario, args.set);
  check_output_path(args.output);
  MjcfOptions o;
  o.link2 = parse_link2(args.link2);
  o.integrator = parse_integrator(args.integrator);
  o.timestep = sc.simulation.dt;
  o.max_force = sc.actuators.max_force;
  if (!args.solref.empty()) o.solref = {args.solref[0], args.solref[1]};
  if (!args.solimp.empty()) {
    std::copy(args.solimp.begin(), args.solimp.end(), o.solimp.begin());
  }
  const Model model(sc.robot);
  const Eigen::Vector3d q0 = sc.simulation.start_position(sc.trajectory);
  const std::string xml = export_mjcf(model, q0, o);
  write_file_atomic(args.output, xml);
  fmt::print(summary(), "{}: MJCF written to {} (link 2 {}, posture ({:+d}, {:+d}, {:+d}), qpos0 at "
             "({:.6g}, {:.6g}, {:.6g}) m, timestep {} s, {})\n",
             sc.source, args.output, link2_mass_name(o.link2), sc.robot.posture[0],
             sc.robot.posture[1], sc.robot.posture[2], q0.x(), q0.y(), q0.z(), o.timestep,
             args.integrator);
  return kOk;
}

#if defined(CPMSIM_WITH_MUJOCO)

namespace {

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
  fmt::print(summary(), "{:<16} {:<14} {:>11.5e} {:>11.5e} {:>11.4e} {:>8.2f} {:>6.2f} | {:>10} {:>10} {:>10} "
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

std::string vec_str(const Eigen::Vector3d& v) {
  return fmt::format("({:g}, {:g}, {:g})", v.x(), v.y(), v.z());
}

// The sliders' friction: how it maps to MuJoCo, the viscous part's agreement (judged with the
// forward runs) and, with Coulomb friction, the difference of MuJoCo's frictionloss from our
// tanh (reported, not judged).
void print_friction(const ValidationReport& rep) {
  const FrictionParams& f = rep.friction;
  const MjcfOptions& mo = rep.forward_mjcf;
  const bool coulomb = (f.coulomb.array() != 0.0).any();
  fmt::print(summary(), "Slider friction ([plant.friction]): viscous f_v = {} N s/m as MuJoCo's joint "
             "damping (explicit in RK4, as ours),\nCoulomb F_C = {} N as frictionloss, a "
             "dry-friction constraint (solreffriction ({:g}, {:g}), solimpfriction {}).\n",
             vec_str(f.viscous), vec_str(f.coulomb), mo.friction_solref[0], mo.friction_solref[1],
             solimp_str(mo.friction_solimp));
  fmt::print(summary(), "The forward runs above have the viscous part only (MuJoCo's damping is ours "
             "exactly: judged within the estimate);\nmax |dF_f| of the viscous runs:");
  for (const ForwardValidationRow& row : rep.forward) {
    fmt::print(summary(), " {} {:.3e} N", row.controller, row.lumped.max_friction_difference);
  }
  fmt::print(summary(), ".\n");
  if (coulomb) {
    fmt::print(summary(), "\nCoulomb friction (a report, not judged): ours F_C tanh(v / v_C) + f_v v, v_C = "
               "v_brk / 10 = {} m/s, smooth, creeps under any force;\nMuJoCo's frictionloss sticks "
               "(up to its soft constraint's creep) and takes any force in [-F_C, F_C] at v = 0:\n\n",
               vec_str(0.1 * f.breakaway_velocity));
    fmt::print(summary(), "{:<16} {:>12} {:>11} {:>11} {:>11} {:>11} {:>11}\n", "controller",
               "max |dF_f| N", "peak |F_f|", "max |dq| m", "max |dqd|", "RSME ours", "RSME MuJoCo");
    fmt::print(summary(), "{:-<90}\n", "");
    for (const ForwardValidationRow& row : rep.forward) {
      const ForwardComparison& c = *row.coulomb;
      fmt::print(summary(), "{:<16} {:>12.4f} {:>11.4f} {:>11.3e} {:>11.3e} {:>11.4e} {:>11.4e}\n",
                 row.controller, c.max_friction_difference, c.peak_friction,
                 c.max_position_difference, c.max_velocity_difference, c.ours.metrics.position_rsme,
                 c.mujoco.result.metrics.position_rsme);
    }
    fmt::print(summary(), "\nmax |dF_f| reaches F_C where a slider is at rest or reverses (our tanh is 0 "
               "at v = 0, MuJoCo's constraint holds);\nsee docs/mujoco-validation.md, "
               "\"Friction\".\n");
  }
  fmt::print(summary(), "\n");
}

}  // namespace

int run_validate(const ValidateArgs& args) {
  const Scenario sc = load_scenario_with(args.scenario, args.set);
  if (!args.json.empty()) check_output_path(args.json);
  ValidationControllers which;
  if (args.controller == "all") {
    which = ValidationControllers::all;
  } else if (args.controller == "scenario") {
    which = ValidationControllers::scenario;
  } else {
    throw InputError(fmt::format("--controller {}: expected all or scenario", args.controller));
  }
  const double dt = sc.simulation.dt;
  Progress progress(stderr);  // one bar for the command's comparisons, on a terminal only
  progress.begin(0, "validate");
  const ValidationReport rep = validate_against_mujoco(sc, which, &progress);
  progress.finish();

  // 1. Inverse dynamics.
  fmt::print(summary(), "{}: cross-validation against MuJoCo {} ({} trajectory, {} s)\n\n", sc.source,
             mujoco_version(), sc.trajectory.type_name(), rep.duration);
  fmt::print(summary(), "Inverse dynamics: MuJoCo's mj_inverse on the open tree (loops cut, joint motion "
             "from our kinematics),\nprojected on the sliders by virtual work, F = A^T "
             "qfrc_inverse, against eq. 39, every {} s:\n\n",
             dt);
  fmt::print(summary(), "{:<8} {:>8} {:>11} {:>11} {:>11} {:>9} {:>4} | {:>10} {:>10} | {:>9} {:>9}\n",
             "link 2", "samples", "peak |F| N", "max |dF| N", "relative", "at t s", "F_i",
             "closure m", "m/s", "us ours", "us MuJoCo");
  fmt::print(summary(), "{:-<125}\n", "");
  for (const InverseDynamicsComparison& c : rep.inverse_dynamics) {
    const double n = static_cast<double>(c.samples);
    fmt::print(summary(), "{:<8} {:>8} {:>11.4f} {:>11.3e} {:>11.3e} {:>9.4f} {:>4} | {:>10.2e} {:>10.2e} | "
               "{:>9.3f} {:>9.3f}\n",
               link2_mass_name(c.link2), c.samples, c.peak_force, c.max_abs_difference,
               c.max_relative_difference, c.time_of_max, c.actuator_of_max + 1,
               c.max_position_closure, c.max_velocity_closure, 1e6 * c.seconds_ours / n,
               1e6 * c.seconds_mujoco / n);
    fmt::print(summary(), "{:<8} per actuator: max |dF_i| / peak |F_i| = {:.3e} / {:.3f}, {:.3e} / {:.3f}, "
               "{:.3e} / {:.3f} N\n",
               "", c.max_abs_per_actuator.x(), c.peak_per_actuator.x(), c.max_abs_per_actuator.y(),
               c.peak_per_actuator.y(), c.max_abs_per_actuator.z(), c.peak_per_actuator.z());
  }
  fmt::print(summary(), "\nlumped: the paper's model, so the two must agree to rounding; rod: the cost of "
             "lumping link 2 (same mass and centre,\ninertia about the centre m2 L2^2/12 instead "
             "of m2 L2^2/4).\n\n");

  // 2. Forward simulation.
  const MjcfOptions& mo = rep.forward_mjcf;
  const double bound = rep.predicted_loop_residual;
  fmt::print(summary(), "Forward simulation: the controllers read MuJoCo's platform position and velocity and "
             "command its motors, held\nover each {} s step (ours with the same zero-order hold); "
             "MuJoCo RK4, loops closed by connect equalities,\nsolref ({:g}, {:g}), solimp {}. "
             "Estimated loop-closure residual (a heuristic, see below): {:.3e} m.\n\n",
             dt, mo.solref[0], mo.solref[1], solimp_str(mo.solimp), bound);
  fmt::print(summary(), "{:<16} {:<14} {:>11} {:>11} {:>11} {:>8} {:>6} | {:>10} {:>10} {:>10} {:>7}\n",
             "controller", "plant", "pos RSME", "vel RSME", "max|e|>set", "peak |F|", "sat %",
             "max |dq| m", "loop m", "slider m", "time s");
  fmt::print(summary(), "{:-<125}\n", "");
  for (const ForwardValidationRow& row : rep.forward) {
    const ForwardComparison& a = row.lumped;
    const MujocoRun& ml = a.mujoco;
    const MujocoRun& b = row.rod;
    const char* name = row.controller.c_str();
    print_run(name, {"cpmsim", &a.ours, -1.0, -1.0, -1.0, a.seconds_ours});
    print_run("", {"MuJoCo lumped", &ml.result, a.max_position_difference, ml.max_loop_residual,
                   ml.max_slider_mismatch, ml.seconds});
    print_run("", {"MuJoCo rod", &b.result, row.max_position_difference_rod, b.max_loop_residual,
                   b.max_slider_mismatch, b.seconds});
    for (const SimulationResult* r : {&a.ours, &ml.result, &b.result}) {
      if (!r->status.ok()) std::cerr << "cpmsim: " << name << ": " << r->status.message() << "\n";
    }
    if (row.coulomb) {
      for (const SimulationResult* r : {&row.coulomb->ours, &row.coulomb->mujoco.result}) {
        if (!r->status.ok()) {
          std::cerr << "cpmsim: " << name << " with Coulomb friction: " << r->status.message()
                    << "\n";
        }
      }
    }
  }
  fmt::print(summary(), "\nmax |dq|: largest distance between MuJoCo's platform and ours over the samples; "
             "loop: largest separation of\nthe connect points; slider: largest |d_i - P_i| of "
             "limbs 2 and 3. MuJoCo's constraints are soft: it drives the\nviolation r to "
             "aref = -b r_dot - k r (k = 1/tau^2) and leaves the velocity product J_dot qvel out "
             "of the\nconstraint acceleration, so r settles near J_dot qvel tau^2: the time "
             "constant tau (at least 2 steps) sets it.\n\n");

  if (rep.friction.any()) print_friction(rep);

  // 3. What limits the agreement: the scenario's controller under other constraint settings.
  fmt::print(summary(), "What limits the agreement ({}, MuJoCo lumped, against ours at the same step):\n\n",
             controller_name(sc.controller.type));
  fmt::print(summary(), "{:<20} {:>9} {:>6} {:>34} {:>8} {:>9} | {:>10} {:>10} {:>10} {:>7}\n", "setting",
             "tau s", "zeta", "solimp", "dt s", "integr.", "max |dq| m", "loop m", "predicted",
             "time s");
  fmt::print(summary(), "{:-<135}\n", "");
  for (const SensitivityRow& s : rep.sensitivity) {
    const ForwardComparison& c = s.comparison;
    const double pred = s.predicted_loop_residual;
    const char* integ = s.integrator == MjcfIntegrator::rk4 ? "RK4" : "Euler";
    fmt::print(summary(), "{:<20} {:>9.2e} {:>6g} {:>34} {:>8.1e} {:>9} | {:>10.3e} {:>10.3e} {:>10.3e} "
               "{:>7.2f}\n",
               s.label, s.solref[0], s.solref[1], solimp_str(s.solimp), s.dt, integ,
               c.max_position_difference, c.mujoco.max_loop_residual, pred, c.mujoco.seconds);
  }
  fmt::print(summary(), "\n'predicted' is an estimate, not a bound: it assumes dmax near 1 and a violation "
             "that has settled (with softer\nsolimp the violation also carries (1 - d) of the "
             "unconstrained acceleration); semi-implicit Euler adds its own\nfirst-order error in "
             "dt.\n");
  const bool agree = rep.agree();
  const bool rod = rep.judged == Link2Mass::rod;
  if (rod) {
    fmt::print(summary(), "\nThe scenario's plant has a rod link 2 ([plant] link2 = \"rod\"): judged on the "
               "rod rows, which cpmsim's model\n(the paper's lumped link 2) does not reproduce.\n");
  }
  fmt::print(summary(), "\n{}\n",
             agree ? fmt::format("MuJoCo and cpmsim agree within the stated tolerances ({} inverse "
                                 "dynamics within 1e-6 N or 1e-6 relative; max |dq| and loop "
                                 "residual within the estimate).",
                                 link2_mass_name(rep.judged))
                   : fmt::format("DISAGREEMENT beyond the stated tolerances ({} link 2, see above).",
                                 link2_mass_name(rep.judged)));
  if (!args.json.empty()) {
    write_file_atomic(args.json, stamped(validation_document(sc, rep)).dump(2) + "\n");
  }
  if (!rep.all_complete) return kSafetyStop;
  return agree ? kOk : kDisagreement;
}

#else  // without MuJoCo

int run_validate(const ValidateArgs&) { throw InputError(fmt::format("validate: {}", kNoMujocoBuild)); }

#endif

}  // namespace cpmsim::cli
