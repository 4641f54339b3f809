#include "identify_commands.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "cpmsim/identification/identify.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim::cli {

namespace {

const char* unit_of(int j) {
  return j == kParamA ? "kg" : j == kParamB ? "kg m^2" : j == kParamC ? "N m" : j == kParamE ? "N"
         : j < kParamCoulomb ? "N s/m" : "N";
}

// {A, B, C, E, viscous [x, y, z], coulomb [x, y, z]}
nlohmann::json parameters_json(const BaseParameters& p) {
  nlohmann::json j;
  j["A"] = p[kParamA];
  j["B"] = p[kParamB];
  j["C"] = p[kParamC];
  j["E"] = p[kParamE];
  j["viscous"] = vec_to_json(p.segment<3>(kParamViscous));
  j["coulomb"] = vec_to_json(p.segment<3>(kParamCoulomb));
  return j;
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
  double worst_shift = 0.0, ratio_min = 1e300, ratio_max = 0.0;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double v = r.wls.theta[j], s = r.wls.std[j];
    const std::string nom = j < kParamViscous ? fmt::format("{:13.6g}", nominal[j]) : "";
    fmt::print(out, "{:<10} {:13.6g} {:11.3g} {:7.3f}%  {:>13}  {}\n", base_parameter_name(j), v,
               s, 100.0 * s / std::abs(v), nom, unit_of(j));
    worst_shift = std::max(worst_shift, std::abs(r.wls.theta[j] - r.ols.theta[j]) / r.ols.std[j]);
    ratio_min = std::min(ratio_min, r.wls.std[j] / r.ols.std[j]);
    ratio_max = std::max(ratio_max, r.wls.std[j] / r.ols.std[j]);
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

  if (!args.json.empty()) {
    nlohmann::json j;
    j["schema"] = json_schema::identify;
    j["source"] = data.source;
    j["samples"] = data.t.size();
    j["dt"] = data.dt;
    j["cutoff_hz"] = opt.cutoff_hz;
    j["min_speed"] = opt.min_speed;
    j["zoh_forces"] = opt.zoh_forces;
    j["decimation"] = r.decimation;
    j["fit_samples"] = r.fit_samples;
    j["fit_rows"] = r.fit_rows;
    j["validation_samples"] = r.validation_samples;
    j["condition_number"] = r.condition_number;
    j["parameters"] = parameters_json(r.wls.theta);
    j["std"] = parameters_json(r.wls.std);
    BaseParameters rel;
    for (int k = 0; k < kNumBaseParameters; ++k) rel[k] = r.wls.std[k] / std::abs(r.wls.theta[k]);
    j["relative_std"] = parameters_json(rel);
    j["ols"] = {{"parameters", parameters_json(r.ols.theta)},
                {"std", parameters_json(r.ols.std)},
                {"residual_rms", vec_to_json(r.ols.residual_rms)}};
    j["residual_rms"] = vec_to_json(r.wls.residual_rms);
    j["validation"] = {{"fraction", opt.holdout},
                       {"residual_rms", vec_to_json(r.validation_rms)},
                       {"force_rms", vec_to_json(r.validation_force_rms)}};
    j["wls_vs_ols"] = {{"max_shift_in_ols_std", worst_shift},
                       {"std_ratio_min", ratio_min},
                       {"std_ratio_max", ratio_max}};
    j["warnings"] = r.warnings;
    write_file_atomic(args.json, j.dump(2) + "\n");
  }
  return kOk;
}

}  // namespace cpmsim::cli
