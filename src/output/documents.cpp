#include "cpmsim/output/documents.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cpmsim/io/json.hpp"
#include "cpmsim/study/warnings.hpp"

namespace cpmsim {

nlohmann::json outcome_to_json(const BatchOutcome& o) {
  nlohmann::json j = metrics_to_json(o.metrics);
  j["status"] = status_to_json(o.status);
  j["peak_requested_force"] = o.peak_requested_force;
  j["saturated_evaluations"] = o.saturated_evaluations;
  return j;
}

nlohmann::json health_to_json(const Health& h) {
  return {{"healthy", h.healthy()}, {"violations", h.violations}, {"details", h.details}};
}

nlohmann::json simulate_document(const Scenario& scenario, const PlantSpec& plant,
                                 const SimulationResult& result,
                                 const std::vector<std::string>& warnings, const Health* health,
                                 const JointForcePeaks* joint_forces) {
  nlohmann::json j;
  j["schema"] = json_schema::simulate;
  j["scenario"] = scenario_to_json(scenario);
  j["plant"] = plant_to_json(plant);
  j["status"] = status_to_json(result.status);
  j["complete"] = result.trace.complete;
  j["metrics"] = metrics_to_json(result.metrics);
  const MoveReport moves =
      measure_moves(result.trace, scenario.trajectory, scenario.simulation.settle_band);
  j["moves"] = moves_to_json(moves);
  j["cycle_time"] = moves.cycle_time ? nlohmann::json(*moves.cycle_time) : nlohmann::json(nullptr);
  j["steps"] = result.steps;
  j["controller_evaluations"] = result.controller_evaluations;
  j["saturated_evaluations"] = result.saturated_evaluations;
  // A law with an internal state (the adaptive law's estimates): its value at the last sample.
  const Trace& trace = result.trace;
  if (!trace.state_names.empty() && trace.size() > 0) {
    nlohmann::json last = nlohmann::json::object();
    for (std::size_t i = 0; i < trace.state_names.size(); ++i) {
      last[trace.state_names[i]] = trace.state_at(trace.size() - 1, i);
    }
    j["final_estimates"] = last;
  }
  if (health != nullptr) j["health"] = health_to_json(*health);
  if (joint_forces != nullptr) {
    j["joint_forces"] = {
        {"robot", "plant"},
        {"convention",
         "force [N] in the base frame exerted by the inner body on the outer one: A_i slider on "
         "link 1, M_i link 1 on link 2, B_i link 2 on the platform; peak = max |F| over the "
         "samples, time = its first sample"},
        {"peaks", joint_force_peaks_to_json(*joint_forces)}};
  }
  j["warnings"] = warnings;
  return j;
}

nlohmann::json table3_row(const Table3Result& row, const SimulationOptions& options) {
  const Metrics& m = row.result.metrics;
  const PaperTable3Row& p = row.paper;
  nlohmann::json j = metrics_to_json(m);
  j["controller"] = controller_name(p.type);
  j["kp"] = vec_to_json(Eigen::Vector3d::Constant(p.kp));
  j["kd"] = vec_to_json(Eigen::Vector3d::Constant(p.kd));
  j["paper_position_rsme"] = p.position_rsme;
  j["paper_velocity_rsme"] = p.velocity_rsme;
  j["error_spec"] = p.error_spec ? nlohmann::json(*p.error_spec) : nlohmann::json(nullptr);
  j["meets_error_spec"] = p.error_spec
                              ? nlohmann::json(m.max_position_error_after_settle < *p.error_spec)
                              : nlohmann::json(nullptr);
  j["status"] = status_to_json(row.result.status);
  j["saturated_evaluations"] = row.result.saturated_evaluations;
  j["controller_evaluations"] = row.result.controller_evaluations;
  j["warnings"] = run_warnings(row.result, options);
  return j;
}

nlohmann::json tune_row(const TuneResult& r, const std::string& objective,
                        const SimulationOptions& options) {
  nlohmann::json j = outcome_to_json(r.outcome);
  j["controller"] = controller_name(r.type);
  j["kp"] = vec_to_json(Eigen::Vector3d::Constant(r.kp));
  j["kd"] = vec_to_json(Eigen::Vector3d::Constant(r.kd));
  if (r.type == ControllerType::adaptive || r.type == ControllerType::sliding_mode) {
    j["lambda"] = r.lambda;
  }
  j["objective"] = r.objective == TuneObjective::rsme ? std::string("rsme") : objective;
  j["gain_margin"] = r.gain_margin ? nlohmann::json(*r.gain_margin) : nlohmann::json(nullptr);
  j["delay_margin"] = r.delay_margin ? nlohmann::json(*r.delay_margin) : nlohmann::json(nullptr);
  j["margins_ok"] = r.margins_ok;
  j["ok"] = r.ok;
  j["spec"] = r.spec ? nlohmann::json(*r.spec) : nlohmann::json(nullptr);
  j["simulations"] = r.simulations;
  j["message"] = r.message;
  j["warnings"] = run_warnings(r.outcome, options);
  return j;
}

nlohmann::json posture_row(const PostureResult& r, const SimulationOptions& options) {
  nlohmann::json j = outcome_to_json(r.outcome);
  j["posture"] = {r.posture[0], r.posture[1], r.posture[2]};
  j["kp"] = vec_to_json(r.kp);
  j["kd"] = vec_to_json(r.kd);
  j["tuned"] = r.tuned;
  j["min_singularity_measure"] = r.min_singularity_measure;
  j["max_mass_condition"] = r.max_mass_condition;
  j["peak_inverse_dynamics_force"] = r.peak_inverse_dynamics_force;
  if (r.tuned) j["tune_message"] = r.tune_message;
  j["warnings"] = run_warnings(r.outcome, options);
  return j;
}

nlohmann::json feasibility_document(const Scenario& scenario, const FeasibilityReport& f) {
  nlohmann::json j;
  j["schema"] = json_schema::feasibility;
  j["scenario"] = scenario_to_json(scenario);
  j["times"] = f.times;
  j["max_force"] = f.max_force;
  j["peak_force"] = f.peak_force.maxCoeff();
  j["peak_force_per_actuator"] = vec_to_json(f.peak_force);
  j["peak_time_per_actuator"] = vec_to_json(f.peak_time);
  j["robot"] = force_robot_name(f.robot);
  j["friction"] = f.with_friction;
  j["feasible"] = f.feasible;
  j["margin"] = f.margin;
  j["headroom"] = f.headroom;
  j["feasible_with_margin"] = f.feasible_with_margin;
  j["max_speed_factor"] = std::isinf(f.max_speed_factor) ? nlohmann::json("inf")
                                                         : nlohmann::json(f.max_speed_factor);
  j["min_speed_factor"] = f.min_speed_factor;
  j["limiting_actuator"] = limb_number(f.limiting_actuator);
  j["limiting_time"] = f.limiting_time;
  j["min_singularity_measure"] = f.min_singularity_measure;
  j["min_singularity_limb"] = limb_number(f.min_singularity_limb);
  j["min_singularity_time"] = f.min_singularity_time;
  j["min_singularity_point"] = vec_to_json(f.min_singularity_point);
  return j;
}

nlohmann::json retime_document(const Scenario& scenario, const RetimeResult& r) {
  nlohmann::json j;
  j["schema"] = json_schema::retime;
  j["scenario"] = scenario_to_json(scenario);
  j["robot"] = force_robot_name(r.robot);
  j["friction"] = r.with_friction;
  // An infinite limit as the scenario's JSON writes it ("inf").
  const auto force = [](double f) { return std::isfinite(f) ? nlohmann::json(f) : nlohmann::json("inf"); };
  j["max_force"] = force(scenario.actuators.max_force);
  j["margin"] = r.margin;
  j["limit"] = force(r.limit);
  nlohmann::json speed = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    speed.push_back(std::isfinite(r.max_speed[i]) ? nlohmann::json(r.max_speed[i])
                                                  : nlohmann::json(nullptr));
  }
  j["max_speed"] = speed;
  j["optimal_duration"] = r.optimal_duration;
  j["written_duration"] = r.written_duration;
  j["uniform_duration"] =
      std::isfinite(r.uniform_duration) ? nlohmann::json(r.uniform_duration) : nlohmann::json(nullptr);
  j["original_duration"] = r.original_duration;
  j["original_at_rest"] = r.original_at_rest;
  j["uniform_over_optimal"] = std::isfinite(r.uniform_duration)
                                  ? nlohmann::json(r.uniform_duration / r.optimal_duration)
                                  : nlohmann::json(nullptr);
  j["slowdown"] = r.slowdown;
  j["tightening_rounds"] = r.tightening_rounds;
  j["limiting_actuator"] = limb_number(r.limiting_actuator);
  j["actuator_share"] = vec_to_json(r.actuator_share);
  j["speed_share"] = r.speed_share;
  j["friction_iterations"] = r.iterations;
  j["friction_change"] = r.friction_change;
  j["check"] = {{"points", r.checked_points},
                {"worst_force_ratio", r.worst_force_ratio},
                {"worst_force_time", r.worst_force_time},
                {"worst_speed_ratio", r.worst_speed_ratio}};
  nlohmann::json grid = nlohmann::json::array();
  for (const RetimeGridPoint& g : r.grid) {
    grid.push_back({{"s", g.s},
                    {"t", g.t},
                    {"s_dot", g.s_dot},
                    {"s_ddot", g.s_ddot},
                    {"force", vec_to_json(g.force)},
                    {"bound", retime_bound_name(g.bound)}});
  }
  j["grid"] = grid;
  return j;
}

namespace {

nlohmann::json size_probe(const SizeProbe& p, bool monte_carlo) {
  nlohmann::json j = {{"max_force", p.max_force}, {"meets", p.meets}};
  if (monte_carlo) {
    j["share"] = p.share;
    j["runs"] = p.runs;
  } else {
    j["status"] = p.status;
    j["max_position_error_after_settle"] = p.max_error;
    j["health"] = p.health;
    j["peak_requested_force"] = p.peak_requested_force;
    j["metrics"] = metrics_to_json(p.metrics);
  }
  return j;
}

}  // namespace

nlohmann::json size_document(const SizeResult& r) {
  nlohmann::json j;
  j["schema"] = json_schema::size;
  j["spec"] = r.spec;
  j["spec_origin"] = r.spec_origin;
  j["step"] = r.step;
  j["runs"] = r.runs;
  j["quantile"] = r.quantile;
  j["found"] = r.found;
  const bool mc = r.runs > 0;
  j["max_force"] = r.found ? nlohmann::json(r.at.max_force) : nlohmann::json(nullptr);
  j["at"] = r.found ? size_probe(r.at, mc) : nlohmann::json(nullptr);
  j["below"] = r.below ? size_probe(*r.below, mc) : nlohmann::json(nullptr);
  j["needed_speed"] = r.found && !mc ? vec_to_json(r.needed_speed) : nlohmann::json(nullptr);
  nlohmann::json probes = nlohmann::json::array();
  for (const SizeProbe& p : r.probes) probes.push_back(size_probe(p, mc));
  j["probes"] = probes;
  return j;
}

namespace {

nlohmann::json stability_point(const StabilityPoint& p, bool margins) {
  nlohmann::json j;
  j["time"] = p.time;
  j["position"] = vec_to_json(p.position);
  j["stable"] = p.loop.stable;
  j["spectral_radius"] = finite_or_null(p.loop.spectral_radius);
  j["max_real_part"] = finite_or_null(p.loop.max_real_part);
  j["rk4_amplification"] = finite_or_null(p.loop.rk4_amplification);
  j["states"] = p.loop.states;
  if (margins) {
    j["gain_margin"] = p.margins.gain_margin ? finite_or_null(*p.margins.gain_margin)
                                             : nlohmann::json(nullptr);
    j["delay_margin"] = finite_or_null(p.margins.delay_margin);
    j["delay_margin_capped"] = p.margins.delay_margin_capped;
  }
  return j;
}

}  // namespace

nlohmann::json stability_document(const Scenario& scenario, const StabilityReport& r) {
  nlohmann::json j;
  j["schema"] = json_schema::stability;
  j["scenario"] = scenario_to_json(scenario);
  const LoopTiming& t = r.timing;
  j["timing"] = {{"kind", loop_timing_name(t.kind)},
                 {"period", t.period},
                 {"dt", t.dt},
                 {"time_constant", t.time_constant},
                 {"delay", t.delay},
                 {"velocity", velocity_sensing_name(t.velocity)},
                 {"velocity_cutoff", t.velocity_cutoff}};
  j["stable"] = r.stable;
  const bool margins = !r.results.empty() && r.margins;
  if (margins) {
    j["gain_margin"] = r.gain_margin ? nlohmann::json(*r.gain_margin) : nlohmann::json(nullptr);
    j["delay_margin"] = finite_or_null(r.delay_margin);
    j["delay_margin_capped"] = r.delay_margin_capped;
    j["gain_margin_time"] = r.results[r.gain_limiting].time;
    j["delay_margin_time"] = r.results[r.delay_limiting].time;
  }
  nlohmann::json rows = nlohmann::json::array();
  for (const StabilityPoint& p : r.results) rows.push_back(stability_point(p, margins));
  j["worst"] = r.results.empty() ? nlohmann::json(nullptr) : rows[r.worst];
  j["results"] = std::move(rows);
  return j;
}

void add_plant_if_not_default(nlohmann::json& document, const PlantSpec& plant) {
  if (plant.kind != PlantKind::analytic) document["plant"] = plant_to_json(plant);
}

nlohmann::json base_parameters_to_json(const BaseParameters& p) {
  nlohmann::json j;
  j["A"] = p[kParamA];
  j["B"] = p[kParamB];
  j["C"] = p[kParamC];
  j["E"] = p[kParamE];
  j["viscous"] = vec_to_json(p.segment<3>(kParamViscous));
  j["coulomb"] = vec_to_json(p.segment<3>(kParamCoulomb));
  return j;
}

nlohmann::json identify_document(const Measurements& data, const IdentifyOptions& options,
                                 const IdentificationResult& r) {
  double worst_shift = 0.0, ratio_min = 1e300, ratio_max = 0.0;
  BaseParameters rel;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    worst_shift = std::max(worst_shift, std::abs(r.wls.theta[j] - r.ols.theta[j]) / r.ols.std[j]);
    ratio_min = std::min(ratio_min, r.wls.std[j] / r.ols.std[j]);
    ratio_max = std::max(ratio_max, r.wls.std[j] / r.ols.std[j]);
    rel[j] = r.wls.std[j] / std::abs(r.wls.theta[j]);
  }
  nlohmann::json j;
  j["schema"] = json_schema::identify;
  j["source"] = data.source;
  j["samples"] = data.t.size();
  j["dt"] = data.dt;
  j["cutoff_hz"] = options.cutoff_hz;
  j["min_speed"] = options.min_speed;
  j["zoh_forces"] = options.zoh_forces;
  j["decimation"] = r.decimation;
  j["fit_samples"] = r.fit_samples;
  j["fit_rows"] = r.fit_rows;
  j["validation_samples"] = r.validation_samples;
  j["condition_number"] = r.condition_number;
  j["parameters"] = base_parameters_to_json(r.wls.theta);
  j["std"] = base_parameters_to_json(r.wls.std);
  j["relative_std"] = base_parameters_to_json(rel);
  j["ols"] = {{"parameters", base_parameters_to_json(r.ols.theta)},
              {"std", base_parameters_to_json(r.ols.std)},
              {"residual_rms", vec_to_json(r.ols.residual_rms)}};
  j["residual_rms"] = vec_to_json(r.wls.residual_rms);
  j["validation"] = {{"fraction", options.holdout},
                     {"residual_rms", vec_to_json(r.validation_rms)},
                     {"force_rms", vec_to_json(r.validation_force_rms)}};
  j["wls_vs_ols"] = {{"max_shift_in_ols_std", worst_shift},
                     {"std_ratio_min", ratio_min},
                     {"std_ratio_max", ratio_max}};
  j["warnings"] = r.warnings;
  return j;
}

nlohmann::json workspace_document(const Scenario& scenario, const WorkspaceResult& r,
                                  const WorkspacePathCheck& path, ForceRobot robot) {
  using nlohmann::json;
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["schema"] = json_schema::workspace;
  j["scenario"] = scenario_to_json(scenario);
  j["robot"] = force_robot_name(robot);
  j["margin"] = r.margin;
  j["resolution"] = r.resolution;
  j["refine"] = r.refine;
  j["max_force"] = std::isfinite(r.max_force) ? json(r.max_force) : json("inf");
  j["box"] = {{"min", vec_to_json(r.box_min)}, {"max", vec_to_json(r.box_max)},
              {"volume", r.box_volume}};
  j["cells"] = r.cells;
  j["grid_points"] = r.grid_points;
  j["usable_points"] = r.usable_points;
  j["inside_cells"] = r.inside_cells;
  j["boundary_cells"] = r.boundary_cells;
  j["boundary_leaves"] = r.boundary_leaves;
  j["volume"] = r.volume;
  j["volume_lower"] = r.volume_lower;
  j["volume_upper"] = r.volume_upper;
  j["volume_error_bound"] = r.volume_error_bound;
  j["volume_share_of_box"] = r.box_volume > 0.0 ? json(r.volume / r.box_volume) : json(nullptr);
  const bool any = r.usable_points > 0;
  j["usable_extent"] = any ? json{{"min", vec_to_json(r.usable_min)}, {"max", vec_to_json(r.usable_max)}}
                           : json(nullptr);
  const auto extreme = [&](const WorkspaceExtreme& e) {
    return any ? json{{"value", number(e.value)}, {"q", vec_to_json(e.q)}} : json(nullptr);
  };
  j["min_measure"] = extreme(r.min_measure);
  j["max_mass_condition"] = extreme(r.max_mass_condition);
  j["max_holding_force"] = extreme(r.max_holding_force);
  j["min_force_capability"] = extreme(r.min_force_capability);
  j["cancelled"] = r.cancelled;
  json p;
  p["inside"] = path.inside;
  p["first_outside_time"] = path.inside ? json(nullptr) : json(path.first_outside_time);
  p["first_outside_point"] = path.inside ? json(nullptr) : vec_to_json(path.first_outside_point);
  p["min_singularity_measure"] = number(path.min_singularity_measure);
  p["min_singularity_limb"] = limb_number(path.min_singularity_limb);
  p["min_singularity_time"] = path.min_singularity_time;
  p["min_singularity_point"] = vec_to_json(path.min_singularity_point);
  j["path"] = p;
  return j;
}

std::string workspace_csv(const WorkspaceResult& r) {
  const WorkspacePoints& p = r.points;
  std::string out =
      "x,y,z,min_measure,min_limb,mass_condition,K_x,K_y,K_z,force_capability\n";
  out.reserve(out.size() + p.size() * 200);
  const auto num = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::string(v > 0 ? "inf" : (v < 0 ? "-inf" : "nan"));
  };
  for (std::size_t n = 0; n < p.size(); ++n) {
    const Eigen::Vector3d& q = p.q[n];
    const Eigen::Vector3d& K = p.holding_force[n];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", num(q.x()), num(q.y()), num(q.z()),
                       num(p.min_measure[n]), p.min_limb[n] + 1, num(p.mass_condition[n]),
                       num(K.x()), num(K.y()), num(K.z()), num(p.force_capability[n]));
  }
  return out;
}

nlohmann::json design_document(const Scenario& sc, const DesignOptions& o, const DesignResult& r) {
  using nlohmann::json;
  const auto sense = [](DesignObjective d) { return design_objective_maximised(d) ? "max" : "min"; };
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  const auto member = [&](const DesignEvaluation& e) {
    json d = json::object(), f = json::object();
    for (std::size_t i = 0; i < o.vary.size(); ++i) d[o.vary[i].key] = e.x[i];
    for (std::size_t k = 0; k < o.objectives.size(); ++k) {
      f[design_objective_name(o.objectives[k])] = number(e.objectives[k]);
    }
    return json{{"design", d}, {"objectives", f}, {"feasible", e.feasible}, {"violation", e.violation}};
  };
  json j;
  j["schema"] = json_schema::design;
  j["scenario"] = scenario_to_json(sc);
  json vary = json::array();
  for (const DesignVariable& v : o.vary) vary.push_back({{"key", v.key}, {"min", v.min}, {"max", v.max}});
  j["vary"] = vary;
  json objs = json::array();
  for (DesignObjective d : o.objectives) {
    objs.push_back({{"name", design_objective_name(d)}, {"sense", sense(d)}});
  }
  j["objectives"] = objs;
  j["algorithm"] = o.objectives.size() >= 2 ? "nsga2" : "pso_gen";
  j["population"] = o.population;
  j["generations"] = r.generations;
  j["seed"] = o.seed;
  j["evaluations"] = r.evaluations;
  j["margin"] = r.margin;
  j["resolution"] = o.resolution;
  j["refine"] = o.refine;
  j["link1_density"] = o.link1_density ? json(*o.link1_density) : json(nullptr);
  j["link2_density"] = o.link2_density ? json(*o.link2_density) : json(nullptr);
  json front = json::array();
  for (const DesignEvaluation& e : r.front) front.push_back(member(e));
  j["front"] = front;
  json base = member(r.baseline);
  base["dominated_by"] = r.baseline_dominated_by;
  base["on_front"] = r.baseline.feasible && r.baseline_dominated_by == 0;
  j["baseline"] = base;
  return j;
}

std::string design_csv(const DesignOptions& o, const DesignResult& r) {
  std::string csv = "member";
  for (const DesignVariable& v : o.vary) csv += "," + v.key;
  for (DesignObjective d : o.objectives) csv += std::string(",") + design_objective_name(d);
  csv += ",feasible\n";
  const auto line = [&](const std::string& name, const DesignEvaluation& e) {
    std::string l = name;
    for (double x : e.x) l += fmt::format(",{:.17g}", x);
    for (double v : e.objectives) l += std::isfinite(v) ? fmt::format(",{:.17g}", v) : std::string(",nan");
    return l + (e.feasible ? ",1\n" : ",0\n");
  };
  for (std::size_t i = 0; i < r.front.size(); ++i) csv += line(fmt::format("front_{:03d}", i), r.front[i]);
  csv += line("scenario", r.baseline);
  return csv;
}

nlohmann::json regressor_condition_json(const RegressorCondition& c) {
  nlohmann::json names = nlohmann::json::array();
  for (int j : c.weakest) names.push_back(base_parameter_name(j));
  return {{"condition_number", std::isfinite(c.condition_number) ? nlohmann::json(c.condition_number)
                                                                 : nlohmann::json("inf")},
          {"rank", c.rank},
          {c.rank < kNumBaseParameters ? "null_space" : "weakest_direction", names},
          {"samples", c.samples},
          {"rows", c.rows}};
}

nlohmann::json excite_document(const Scenario& sc, const ExcitationOptions& opt,
                               const ExcitationResult& r, const TrajectoryCondition& own) {
  const FourierTrajectory& f = r.trajectory;
  nlohmann::json j;
  j["schema"] = json_schema::excite;
  j["source"] = sc.source;
  j["harmonics"] = f.harmonics();
  j["base_frequency"] = f.base_frequency();
  j["periods"] = f.periods();
  j["duration"] = f.duration();
  j["min_speed"] = opt.min_speed;
  j["optimised"] = regressor_condition_json(r.condition);
  j["start"] = regressor_condition_json(r.initial);
  j["scenario_trajectory"] = regressor_condition_json(own.own);
  j["scenario_trajectory"]["type"] = sc.trajectory.type_name();
  j["scenario_trajectory_every_row"] = regressor_condition_json(own.every_row);
  j["search"] = {{"algorithm", "NLOPT_LN_SBPLX"},
                 {"starts", r.starts},
                 {"best_start", r.best_start},
                 {"evaluations", r.evaluations},
                 {"hit_time_limit", r.hit_time_limit}};
  j["peak_force"] = r.peak_force.maxCoeff();
  j["peak_force_per_actuator"] = vec_to_json(r.peak_force);
  j["force_limit"] = std::isfinite(r.force_limit) ? nlohmann::json(r.force_limit) : nlohmann::json("inf");
  j["min_singularity_measure"] = r.min_singularity_measure;
  j["singularity_bound"] = r.singularity_bound;
  Scenario with = sc;
  with.trajectory = f;
  j["trajectory"] = scenario_to_json(with).at("trajectory");
  return j;
}

}  // namespace cpmsim
