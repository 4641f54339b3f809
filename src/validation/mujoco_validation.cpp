#include "cpmsim/validation/mujoco_validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {

InverseDynamicsComparison compare_inverse_dynamics(const Model& model,
                                                   const Trajectory& trajectory, double duration,
                                                   double dt, Link2Mass link2) {
  if (!(dt > 0.0) || !(duration >= 0.0) || !std::isfinite(duration) || !std::isfinite(dt)) {
    throw InputError(fmt::format("inverse-dynamics comparison: duration = {} s, dt = {} s: "
                                 "need duration >= 0 and dt > 0",
                                 duration, dt));
  }
  MjcfOptions mo;
  mo.link2 = link2;
  mo.max_force = std::numeric_limits<double>::infinity();
  MujocoPlant plant(model, trajectory.at(0.0).q, mo);
  InverseDynamicsComparison c;
  c.link2 = link2;
  const auto n = static_cast<std::size_t>(std::floor(duration / dt * (1.0 + 1e-12))) + 1;
  c.samples = n;
  std::vector<TrajectoryPoint> points(n);
  for (std::size_t k = 0; k < n; ++k) points[k] = trajectory.at(static_cast<double>(k) * dt);
  std::vector<Eigen::Vector3d> ours(n), theirs(n);
  DynamicsData data;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    if (inverse_dynamics(model, points[k].q, points[k].qd, points[k].qdd, data, ours[k]) !=
        KinematicsStatus::ok) {
      throw InputError(fmt::format("inverse-dynamics comparison: q_d(t = {} s) is outside the "
                                   "workspace",
                                   static_cast<double>(k) * dt));
    }
  }
  const auto t1 = Clock::now();
  for (std::size_t k = 0; k < n; ++k) {
    plant.inverse_dynamics(points[k].q, points[k].qd, points[k].qdd, theirs[k]);
  }
  const auto t2 = Clock::now();
  c.seconds_ours = std::chrono::duration<double>(t1 - t0).count();
  c.seconds_mujoco = std::chrono::duration<double>(t2 - t1).count();

  KinematicsData kin;
  TreeState lo, hi;
  const double h = 1e-4;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Eigen::Vector3d diff = theirs[k] - ours[k];
    Eigen::Index imax = 0;
    const double dmax = diff.cwiseAbs().maxCoeff(&imax);
    c.peak_force = std::max(c.peak_force, ours[k].cwiseAbs().maxCoeff());
    c.max_abs_per_actuator = c.max_abs_per_actuator.cwiseMax(diff.cwiseAbs());
    c.peak_per_actuator = c.peak_per_actuator.cwiseMax(ours[k].cwiseAbs());
    if (dmax > c.max_abs_difference) {
      c.max_abs_difference = dmax;
      c.time_of_max = t;
      c.actuator_of_max = static_cast<int>(imax);
    }
    c.max_pointwise_relative =
        std::max(c.max_pointwise_relative, dmax / std::max(ours[k].cwiseAbs().maxCoeff(), 1.0));
    Eigen::Vector3d F;
    plant.inverse_dynamics(points[k].q, points[k].qd, points[k].qdd, F);
    c.max_position_closure = std::max(c.max_position_closure, plant.open_tree_position_closure());
    c.max_velocity_closure = std::max(c.max_velocity_closure, plant.open_tree_velocity_closure());
    // qacc against central differences of qvel along the motion (error O(h^2)).
    const TrajectoryPoint a = trajectory.at(t - h);
    const TrajectoryPoint b = trajectory.at(t + h);
    TreeState mid;
    if (tree_state(model, a.q, a.qd, a.qdd, kin, lo) == KinematicsStatus::ok &&
        tree_state(model, b.q, b.qd, b.qdd, kin, hi) == KinematicsStatus::ok &&
        tree_state(model, points[k].q, points[k].qd, points[k].qdd, kin, mid) ==
            KinematicsStatus::ok) {
      const TreeVector fd = (hi.qvel - lo.qvel) / (2.0 * h);
      c.max_acceleration_consistency =
          std::max(c.max_acceleration_consistency, (fd - mid.qacc).cwiseAbs().maxCoeff());
    }
  }
  c.max_relative_difference = c.peak_force > 0.0 ? c.max_abs_difference / c.peak_force : 0.0;
  return c;
}

MujocoRun run_on_mujoco(const Model& model, const Trajectory& trajectory,
                        const ControllerParams& controller, const SimulationOptions& options,
                        const ActuatorParams& actuators, const MjcfOptions& mjcf) {
  (void)plan_simulation(options, trajectory.duration());  // the options' errors first
  MjcfOptions mo = mjcf;
  mo.timestep = options.dt;
  mo.max_force = actuators.max_force;
  MujocoPlant plant(model, options.start_position(trajectory), mo);
  const std::unique_ptr<ControlLaw> law = make_control_law(model, controller);
  MujocoRun run;
  const auto t0 = std::chrono::steady_clock::now();
  run.result = simulate(plant, *law, trajectory, options, actuators);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MujocoRunStats& st = plant.run_stats();
  run.max_loop_residual = st.max_loop_residual;
  run.max_slider_mismatch = st.max_slider_mismatch;
  run.mean_solver_iterations = st.mean_solver_iterations();
  return run;
}

ForwardComparison compare_forward(const Model& model, const Trajectory& trajectory,
                                  const ControllerParams& controller,
                                  const SimulationOptions& options,
                                  const ActuatorParams& actuators, const MjcfOptions& mjcf,
                                  const FrictionParams& friction) {
  if (friction.any()) {
    PlantSpec spec;
    spec.kind = PlantKind::mujoco;
    spec.friction = friction;
    validate(spec);  // one that MuJoCo can represent
  }
  SimulationOptions matched = options;
  if (matched.control_rate == 0.0) matched.control_rate = 1.0 / options.dt;
  ForwardComparison c;
  const auto t0 = std::chrono::steady_clock::now();
  if (friction.any()) {
    AnalyticPlant plant(model, friction);
    const std::unique_ptr<ControlLaw> law = make_control_law(model, controller);
    c.ours = simulate(plant, *law, trajectory, matched, actuators);
  } else {
    c.ours = simulate(model, trajectory, controller, matched, actuators);
  }
  c.seconds_ours = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MjcfOptions mo = mjcf;
  set_slider_friction(friction, mo);
  c.mujoco = run_on_mujoco(model, trajectory, controller, matched, actuators, mo);
  const Trace& a = c.ours.trace;
  const Trace& b = c.mujoco.result.trace;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    c.max_position_difference = std::max(c.max_position_difference, (a.q[k] - b.q[k]).norm());
    c.max_velocity_difference = std::max(c.max_velocity_difference, (a.qd[k] - b.qd[k]).norm());
    c.max_friction_difference =
        std::max(c.max_friction_difference, (a.friction[k] - b.friction[k]).cwiseAbs().maxCoeff());
  }
  for (const Eigen::Vector3d& f : a.friction) {
    c.peak_friction = std::max(c.peak_friction, f.cwiseAbs().maxCoeff());
  }
  return c;
}

FrictionParams viscous_part(const FrictionParams& friction) {
  FrictionParams v = friction;
  v.coulomb.setZero();
  v.breakaway.setZero();
  return v;
}

double predicted_loop_residual(const Model& model, const Trajectory& trajectory, double duration,
                               double dt, const MjcfOptions& mjcf) {
  KinematicsData kin;
  TreeState s;
  double worst = 0.0;
  const auto n = static_cast<std::size_t>(std::floor(duration / dt * (1.0 + 1e-12))) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    const TrajectoryPoint p = trajectory.at(static_cast<double>(k) * dt);
    if (tree_state(model, p.q, p.qd, p.qdd, kin, s) != KinematicsStatus::ok) continue;
    std::array<double, 3> centripetal{};
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Index j = i == 0 ? 0 : (i == 1 ? 4 : 7);
      const double th1d = s.qvel[j + 1];
      const double th2d = th1d + s.qvel[j + 2];
      centripetal[i] = model.L1() * th1d * th1d + model.L2() * th2d * th2d;
    }
    worst = std::max(worst, centripetal[0] + std::max(centripetal[1], centripetal[2]));
  }
  // MuJoCo raises the time constant to 2 timesteps (mjDSBL_REFSAFE not set).
  const double tau = std::max(mjcf.solref[0], 2.0 * mjcf.timestep);
  // aref = -b r_dot - k d r with k = 1 / (dmax tau zeta)^2 and impedance d near dmax.
  const double dmax = mjcf.solimp[1];
  const double zeta = mjcf.solref[1];
  return worst * dmax * tau * tau * zeta * zeta;
}

ValidationReport validate_against_mujoco(const Scenario& sc, ValidationControllers which,
                                         Progress* progress) {
  const auto step = [progress](const std::string& label) {
    if (progress != nullptr) progress->set_label(label);
  };
  const auto done = [progress] {
    if (progress != nullptr) progress->advance();
  };
  // The plant's robot (the controller's model unless [plant] has its own), in both engines.
  const Model model(sc.plant.robot_for(sc.robot));
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  {
    PlantSpec spec;  // the friction must be one MuJoCo can represent
    spec.kind = PlantKind::mujoco;
    spec.friction = sc.plant.friction;
    validate(spec);
  }
  const FrictionParams viscous = viscous_part(sc.plant.friction);
  const bool coulomb = (sc.plant.friction.coulomb.array() != 0.0).any();
  const double dt = sc.simulation.dt;
  ValidationReport r;
  r.duration = plan.duration;
  r.dt = dt;
  r.friction = sc.plant.friction;
  r.judged = sc.plant.link2;
  const bool rod_judged = r.judged == Link2Mass::rod;
  const std::size_t n_controllers = which == ValidationControllers::scenario ? 1 : kAllControllers.size();
  const bool coulomb_rows = (sc.plant.friction.coulomb.array() != 0.0).any();
  const std::size_t kSettings = 6;  // the settings of part 3
  if (progress != nullptr) {
    progress->set_total(progress->done() + 2 + n_controllers * (coulomb_rows ? 3 : 2) + kSettings);
  }
  // 1. Inverse dynamics, both link 2 models.
  step("inverse dynamics (lumped link 2)");
  r.inverse_dynamics[0] =
      compare_inverse_dynamics(model, sc.trajectory, plan.duration, dt, Link2Mass::lumped);
  done();
  step("inverse dynamics (rod link 2)");
  r.inverse_dynamics[1] =
      compare_inverse_dynamics(model, sc.trajectory, plan.duration, dt, Link2Mass::rod);
  done();
  const InverseDynamicsComparison& judged_id = r.inverse_dynamics[rod_judged ? 1 : 0];
  r.inverse_dynamics_agree = judged_id.max_abs_difference <= kInverseDynamicsAbsTol ||
                             judged_id.max_relative_difference <= kInverseDynamicsRelTol;

  // 2. Forward simulation.
  std::vector<std::pair<std::string, ControllerParams>> controllers;
  if (which == ValidationControllers::scenario) {
    controllers.emplace_back(controller_name(sc.controller.type), sc.controller);
  } else {
    for (ControllerType t : kAllControllers) {
      controllers.emplace_back(controller_name(t), paper_scenario(t).controller);
    }
  }
  MjcfOptions mo;
  mo.timestep = dt;
  r.forward_mjcf = mo;
  r.predicted_loop_residual = predicted_loop_residual(model, sc.trajectory, plan.duration, dt, mo);
  r.forward_agree = true;
  r.all_complete = true;
  for (const auto& [name, params] : controllers) {
    ForwardValidationRow row;
    row.controller = name;
    row.params = params;
    MjcfOptions rod = mo;
    rod.link2 = Link2Mass::rod;
    set_slider_friction(viscous, rod);
    step(fmt::format("closed loop {}: cpmsim and MuJoCo", name));
    row.lumped =
        compare_forward(model, sc.trajectory, params, sc.simulation, sc.actuators, mo, viscous);
    done();
    step(fmt::format("closed loop {}: MuJoCo, rod link 2", name));
    row.rod = run_on_mujoco(model, sc.trajectory, params, sc.simulation, sc.actuators, rod);
    done();
    const Trace& ours = row.lumped.ours.trace;
    const Trace& rt = row.rod.result.trace;
    for (std::size_t k = 0; k < std::min(ours.size(), rt.size()); ++k) {
      row.max_position_difference_rod =
          std::max(row.max_position_difference_rod, (ours.q[k] - rt.q[k]).norm());
    }
    row.complete = row.lumped.ours.status.ok() && row.lumped.mujoco.result.status.ok() &&
                   row.rod.result.status.ok();
    r.all_complete = r.all_complete && row.complete;
    const double judged_difference = rod_judged ? row.max_position_difference_rod
                                                : row.lumped.max_position_difference;
    const double judged_loop =
        rod_judged ? row.rod.max_loop_residual : row.lumped.mujoco.max_loop_residual;
    r.forward_agree = r.forward_agree && (!row.complete ||
                                          (judged_difference <= r.predicted_loop_residual &&
                                           judged_loop <= r.predicted_loop_residual));
    if (coulomb) {
      step(fmt::format("closed loop {}: Coulomb friction", name));
      row.coulomb = compare_forward(model, sc.trajectory, params, sc.simulation, sc.actuators, mo,
                                    sc.plant.friction);
      done();
    }
    r.forward.push_back(std::move(row));
  }

  // 3. What limits the agreement: the scenario's controller under other constraint settings.
  const std::array<double, 5> soft{0.9, 0.95, 0.001, 0.5, 2.0};
  const std::array<double, 5> stiff = mo.solimp;
  struct Setting {
    const char* label;
    std::array<double, 2> solref;
    std::array<double, 5> solimp;
    double dt;
    MjcfIntegrator integrator;
  };
  const std::vector<Setting> settings{
      {"MuJoCo's defaults", {0.02, 1.0}, soft, dt, MjcfIntegrator::rk4},
      {"", {0.002, 1.0}, {0.99, 0.99, 0.001, 0.5, 2.0}, dt, MjcfIntegrator::rk4},
      {"export default", mo.solref, stiff, dt, MjcfIntegrator::rk4},
      {"", {0.02, 1.0}, stiff, dt, MjcfIntegrator::rk4},
      {"half step", {mo.solref[0] / 2.0, 1.0}, stiff, dt / 2.0, MjcfIntegrator::rk4},
      {"semi-implicit Euler", mo.solref, stiff, dt, MjcfIntegrator::euler},
  };
  for (const Setting& s : settings) {
    SimulationOptions so = sc.simulation;
    so.dt = s.dt;
    MjcfOptions m2;
    m2.solref = s.solref;
    m2.solimp = s.solimp;
    m2.integrator = s.integrator;
    m2.timestep = s.dt;
    step(fmt::format("MuJoCo setting {}/{}", &s - settings.data() + 1, settings.size()));
    try {
      (void)plan_simulation(so, sc.trajectory.duration());
    } catch (const InputError&) {
      done();
      continue;  // dt / 2 not compatible with the sample rate: skip this row
    }
    SensitivityRow row;
    row.label = s.label;
    row.solref = s.solref;
    row.solimp = s.solimp;
    row.dt = s.dt;
    row.integrator = s.integrator;
    row.comparison =
        compare_forward(model, sc.trajectory, sc.controller, so, sc.actuators, m2, viscous);
    row.predicted_loop_residual =
        predicted_loop_residual(model, sc.trajectory, plan.duration, s.dt, m2);
    r.sensitivity.push_back(std::move(row));
    done();
  }
  return r;
}

}  // namespace cpmsim

namespace cpmsim {

namespace {

nlohmann::json inverse_dynamics_json(const InverseDynamicsComparison& c) {
  return {{"link2", link2_mass_name(c.link2)},
          {"samples", c.samples},
          {"peak_force", c.peak_force},
          {"max_abs_difference", c.max_abs_difference},
          {"max_relative_difference", c.max_relative_difference},
          {"max_pointwise_relative", c.max_pointwise_relative},
          {"time_of_max", c.time_of_max},
          {"actuator_of_max", limb_number(c.actuator_of_max)},
          {"max_abs_per_actuator", vec_to_json(c.max_abs_per_actuator)},
          {"peak_per_actuator", vec_to_json(c.peak_per_actuator)},
          {"max_position_closure", c.max_position_closure},
          {"max_velocity_closure", c.max_velocity_closure},
          {"max_acceleration_consistency", c.max_acceleration_consistency},
          {"seconds_ours", c.seconds_ours},
          {"seconds_mujoco", c.seconds_mujoco}};
}

nlohmann::json coulomb_json(const ForwardComparison& c) {
  return {{"max_friction_difference", c.max_friction_difference},
          {"peak_friction", c.peak_friction},
          {"max_position_difference", c.max_position_difference},
          {"max_velocity_difference", c.max_velocity_difference},
          {"cpmsim", run_to_json(c.ours)},
          {"mujoco_lumped", run_to_json(c.mujoco.result)}};
}

nlohmann::json forward_row_json(const ForwardValidationRow& row, bool friction) {
  const ForwardComparison& a = row.lumped;
  const MujocoRun& ml = a.mujoco;
  const MujocoRun& b = row.rod;
  nlohmann::json j;
  j["controller"] = row.controller;
  j["kp"] = vec_to_json(row.params.kp);
  j["kd"] = vec_to_json(row.params.kd);
  j["cpmsim"] = run_to_json(a.ours);
  j["cpmsim"]["seconds"] = a.seconds_ours;
  j["mujoco_lumped"] = run_to_json(ml.result);
  j["mujoco_lumped"]["max_position_difference"] = a.max_position_difference;
  j["mujoco_lumped"]["max_velocity_difference"] = a.max_velocity_difference;
  j["mujoco_lumped"]["max_loop_residual"] = ml.max_loop_residual;
  j["mujoco_lumped"]["max_slider_mismatch"] = ml.max_slider_mismatch;
  j["mujoco_lumped"]["mean_solver_iterations"] = ml.mean_solver_iterations;
  j["mujoco_lumped"]["seconds"] = ml.seconds;
  j["mujoco_rod"] = run_to_json(b.result);
  j["mujoco_rod"]["max_position_difference"] = row.max_position_difference_rod;
  j["mujoco_rod"]["max_loop_residual"] = b.max_loop_residual;
  j["mujoco_rod"]["max_slider_mismatch"] = b.max_slider_mismatch;
  j["mujoco_rod"]["seconds"] = b.seconds;
  if (friction) {
    j["mujoco_lumped"]["max_friction_difference"] = a.max_friction_difference;
    j["mujoco_lumped"]["peak_friction"] = a.peak_friction;
  }
  if (row.coulomb) j["coulomb"] = coulomb_json(*row.coulomb);
  return j;
}

}  // namespace

nlohmann::json validation_document(const Scenario& scenario, const ValidationReport& rep) {
  nlohmann::json out;
  out["schema"] = json_schema::validate;
  out["scenario"] = scenario_to_json(scenario);
  out["mujoco"] = mujoco_version();
  nlohmann::json ids = nlohmann::json::array();
  for (const InverseDynamicsComparison& c : rep.inverse_dynamics) ids.push_back(inverse_dynamics_json(c));
  out["inverse_dynamics"] = ids;
  const MjcfOptions& mo = rep.forward_mjcf;
  nlohmann::json fwd = nlohmann::json::array();
  for (const ForwardValidationRow& row : rep.forward) fwd.push_back(forward_row_json(row, rep.friction.any()));
  out["forward"] = {{"solref", mo.solref},
                    {"solimp", mo.solimp},
                    {"timestep", scenario.simulation.dt},
                    {"predicted_loop_residual", rep.predicted_loop_residual},
                    {"results", fwd}};
  if (rep.friction.any()) {
    const FrictionParams& f = rep.friction;
    const bool coulomb = (f.coulomb.array() != 0.0).any();
    out["friction"] = {{"viscous", vec_to_json(f.viscous)},
                       {"coulomb", vec_to_json(f.coulomb)},
                       {"breakaway_velocity", vec_to_json(f.breakaway_velocity)},
                       {"mujoco_damping", vec_to_json(f.viscous)},
                       {"mujoco_frictionloss", vec_to_json(f.coulomb)},
                       {"friction_solref", mo.friction_solref},
                       {"friction_solimp", mo.friction_solimp},
                       {"forward_runs", coulomb ? "viscous part" : "all of it"},
                       {"coulomb_judged", false}};
  }
  nlohmann::json sweep = nlohmann::json::array();
  for (const SensitivityRow& s : rep.sensitivity) {
    const ForwardComparison& c = s.comparison;
    sweep.push_back({{"setting", s.label},
                     {"solref", s.solref},
                     {"solimp", s.solimp},
                     {"dt", s.dt},
                     {"integrator", s.integrator == MjcfIntegrator::rk4 ? "RK4" : "Euler"},
                     {"max_position_difference", c.max_position_difference},
                     {"max_loop_residual", c.mujoco.max_loop_residual},
                     {"predicted_loop_residual", s.predicted_loop_residual},
                     {"status", status_to_json(c.mujoco.result.status)},
                     {"seconds", c.mujoco.seconds}});
  }
  out["sensitivity"] = sweep;
  out["agree"] = rep.agree();
  // Only for a rod plant, so that the JSON of a lumped plant keeps its bytes.
  if (rep.judged == Link2Mass::rod) out["judged_link2"] = link2_mass_name(rep.judged);
  return out;
}

}  // namespace cpmsim
