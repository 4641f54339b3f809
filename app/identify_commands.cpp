#include "identify_commands.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "cpmsim/study/excitation.hpp"
#include "cpmsim/identification/identify.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/output/documents.hpp"
#include "provenance.hpp"

namespace cpmsim::cli {

namespace {

const char* unit_of(int j) {
  return j == kParamA ? "kg" : j == kParamB ? "kg m^2" : j == kParamC ? "N m" : j == kParamE ? "N"
         : j < kParamCoulomb ? "N s/m" : "N";
}

std::string parameter_list(const std::vector<int>& idx) {
  std::string s;
  for (int j : idx) s += (s.empty() ? "" : ", ") + std::string(base_parameter_name(j));
  return s;
}

std::string describe_condition(const RegressorCondition& c) {
  if (c.rank < kNumBaseParameters) {
    return fmt::format("inf: rank {} of {}, cannot separate {} (the null space)", c.rank,
                       kNumBaseParameters, parameter_list(c.weakest));
  }
  return fmt::format("{:.4g} (weakest direction: {})", c.condition_number,
                     c.weakest.empty() ? std::string("no parameter dominates it")
                                       : parameter_list(c.weakest));
}

}  // namespace

int run_identify(const IdentifyArgs& args) {
  Scenario scenario;
  if (!args.scenario.empty()) scenario = load_scenario_with(args.scenario, args.set);
  const RobotParams& robot = scenario.robot;
  const Model model(robot);
  const Measurements data = read_measurements_csv(args.data);
  IdentifyOptions opt;
  opt.cutoff_hz = args.cutoff;
  opt.holdout = args.holdout;
  opt.min_speed = args.min_speed;
  opt.zoh_forces = args.zoh;
  const IdentificationResult r = identify(model, data, opt);
  const BaseParameters nominal = base_parameters(model, FrictionParams{});

  std::FILE* out = summary();
  fmt::print(out, "{}: {} samples at {} Hz; cut-off {} Hz, every {}th filtered sample, {} s "
                  "dropped at either end, rows near rest (|v| < {} m/s) left out\n",
             data.source, data.t.size(), 1.0 / data.dt, opt.cutoff_hz, r.decimation,
             r.dropped_edge, opt.min_speed);
  fmt::print(out, "fit: {} samples ({} actuator rows); held out: {} samples\n", r.fit_samples,
             r.fit_rows, r.validation_samples);
  fmt::print(out, "condition number (columns scaled to unit norm): {:.4g}\n", r.condition_number);
  fmt::print(out, "{:<10} {:>13} {:>11} {:>8}  {:>13}  {}\n", "parameter", "WLS", "std",
             "rel std", "nominal", "unit");
  const nlohmann::json document = identify_document(data, opt, r);
  const nlohmann::json& moved = document["wls_vs_ols"];
  const double worst_shift = moved["max_shift_in_ols_std"].get<double>();
  const double ratio_min = moved["std_ratio_min"].get<double>();
  const double ratio_max = moved["std_ratio_max"].get<double>();
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double v = r.wls.theta[j], s = r.wls.std[j];
    const std::string nom = j < kParamViscous ? fmt::format("{:13.6g}", nominal[j]) : "";
    fmt::print(out, "{:<10} {:13.6g} {:11.3g} {:7.3f}%  {:>13}  {}\n", base_parameter_name(j), v,
               s, 100.0 * s / std::abs(v), nom, unit_of(j));
  }
  fmt::print(out, "nominal: the {} robot's masses\n",
             args.scenario.empty() ? "default (Tables 1-2)" : "scenario's [robot]");
  fmt::print(out, "residual RMS [N]: x {:.4g}, y {:.4g}, z {:.4g} (OLS: {:.4g}, {:.4g}, {:.4g})\n",
             r.wls.residual_rms[0], r.wls.residual_rms[1], r.wls.residual_rms[2],
             r.ols.residual_rms[0], r.ols.residual_rms[1], r.ols.residual_rms[2]);
  if (r.validation_samples > 0) {
    fmt::print(out, "cross-validation on the last {:.0f}%: residual RMS [N] x {:.4g}, y {:.4g}, z "
                    "{:.4g} (force RMS {:.4g}, {:.4g}, {:.4g})\n",
               100.0 * opt.holdout, r.validation_rms[0], r.validation_rms[1], r.validation_rms[2],
               r.validation_force_rms[0], r.validation_force_rms[1], r.validation_force_rms[2]);
  }
  fmt::print(out, "WLS vs OLS: parameters move by at most {:.3g} OLS std; std ratio WLS/OLS "
                  "{:.3g} to {:.3g}\n",
             worst_shift, ratio_min, ratio_max);
  print_warnings(r.warnings);

  if (!args.scenario_out.empty()) {
    // The scenario with the identified model as the controller's; the plant (the real robot)
    // stays what it was, written out when it was [robot]'s.
    std::vector<std::string> notes;
    Scenario out = scenario;
    if (!out.plant.robot) out.plant.robot = scenario.robot;
    out.robot = identified_model(scenario.robot, r.wls.theta, notes);
    out.controller.friction_compensation = true;
    print_warnings(notes);
    std::string header = fmt::format(
        "# Written by cpmsim identify from {}\n# ({}):\n# [robot] is the identified model (WLS, "
        "+- one standard deviation), friction compensation on;\n# every other key is the "
        "scenario's.\n",
        data.source, args.scenario.empty() ? "the default scenario" : "scenario " + args.scenario);
    for (int j = 0; j < kNumBaseParameters; ++j) {
      header += fmt::format("#   {:<10} {:>13.9g} +- {:.3g} {}\n", base_parameter_name(j),
                            r.wls.theta[j], r.wls.std[j], unit_of(j));
    }
    const std::string text = header + "\n" + scenario_to_toml(out);
    parse_scenario(text, args.scenario_out);  // the file must read back (throws InputError)
    write_file_atomic(args.scenario_out, text);
  }

  if (!args.json.empty()) write_file_atomic(args.json, stamped(document).dump(2) + "\n");
  return kOk;
}

int run_excite(const ExciteArgs& args) {
  const Scenario sc = load_scenario_with(args.scenario, {});
  if (!args.output.empty()) check_output_path(args.output);
  if (!args.json.empty()) check_output_path(args.json);
  ExcitationOptions opt;
  opt.duration = args.duration;
  opt.harmonics = args.harmonics;
  opt.base_frequency = args.base_frequency;
  opt.restarts = args.restarts;
  opt.max_evaluations = args.max_evaluations;
  opt.max_time = args.max_time;
  opt.force_margin = args.force_margin;
  opt.min_speed = args.min_speed;
  const ExcitationResult r = optimise_excitation(sc, opt);
  const FourierTrajectory& f = r.trajectory;
  const TrajectoryCondition scenario_condition = scenario_trajectory_condition(sc, opt, r);
  const RegressorCondition& own = scenario_condition.own;
  const RegressorCondition& own_all = scenario_condition.every_row;
  const std::vector<std::string> warnings = excitation_warnings(sc, opt, r);

  std::string text;
  if (!args.output.empty()) {
    const std::string header = fmt::format(
        "# Made by: cpmsim excite {} --duration {} --harmonics {} --base-frequency {}\n"
        "# The [trajectory] is a Fourier excitation whose coefficients minimise the condition "
        "number\n# of the stacked regressor ({:.4g}; columns scaled to unit norm); the rest is "
        "the input's.\n",
        sc.source, args.duration, args.harmonics, f.base_frequency(), r.condition.condition_number);
    text = replace_trajectory(read_scenario_text(sc.source), sc.source, f, header);
    // What is written must be a valid scenario (reachable at every step, within the margins).
    parse_scenario(text, args.output);
  }

  std::FILE* out = summary();
  fmt::print(out, "{}: Fourier excitation, {} harmonics of f_f = {} Hz (period {} s), {} "
                  "period(s) = {} s\n",
             sc.source, f.harmonics(), f.base_frequency(), f.period(), f.periods(), f.duration());
  fmt::print(out, "stacked regressor: rows of actuators slower than {} m/s left out, columns "
                  "scaled to unit norm\n",
             opt.min_speed);
  fmt::print(out, "condition number, optimised (one period, {} samples, {} rows): {}\n",
             r.condition.samples, r.condition.rows, describe_condition(r.condition));
  fmt::print(out, "condition number, first feasible start: {}\n", describe_condition(r.initial));
  fmt::print(out, "condition number, the scenario's {} trajectory ({} s, {} samples, {} rows): "
                  "{}\n",
             sc.trajectory.type_name(), sc.trajectory.duration(), own.samples, own.rows,
             describe_condition(own));
  fmt::print(out, "  with every row (none left out near rest): {}\n", describe_condition(own_all));
  fmt::print(out, "search: NLopt Sbplx, {} start(s) (best: {}), {} evaluations\n", r.starts,
             r.best_start == 0 ? std::string("the deterministic one")
                               : fmt::format("seed {}", r.best_start),
             r.evaluations);
  fmt::print(out, "peak |F| by inverse dynamics of the plant with its friction [N]: x {:.4g}, y "
                  "{:.4g}, z {:.4g} (limit {:.4g})\n",
             r.peak_force[0], r.peak_force[1], r.peak_force[2], r.force_limit);
  fmt::print(out, "smallest |sin(th_i1 - th_i2)|: {:.4g} (bound {:.4g})\n",
             r.min_singularity_measure, r.singularity_bound);
  print_warnings(warnings);

  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!args.output.empty()) files.emplace_back(args.output, text);
  if (!args.json.empty()) {
    nlohmann::json j = excite_document(sc, opt, r, scenario_condition);
    j["warnings"] = warnings;
    files.emplace_back(args.json, stamped(j).dump(2) + "\n");
  }
  write_files_atomic(files);
  return kOk;
}

}  // namespace cpmsim::cli
