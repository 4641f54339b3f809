#pragma once
// MJCF export, cross-validation against MuJoCo and the MuJoCo plant of simulate / table3. Each
// command returns the exit code and throws cpmsim::InputError for bad input; without MuJoCo
// (CPMSIM_WITH_MUJOCO off) validate and --plant mujoco say so (exit 2), export-mjcf works.

#include <string>
#include <vector>

#include "cpmsim/plant/plant_spec.hpp"

namespace cpmsim::cli {

/// Exit code of validate when MuJoCo and cpmsim disagree beyond the stated tolerances.
inline constexpr int kDisagreement = 5;

struct ExportMjcfArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string output;
  std::string link2 = "lumped";
  std::vector<double> solref;  // 2 values, default MjcfOptions'
  std::vector<double> solimp;  // 5 values
  std::string integrator = "RK4";
};
int run_export_mjcf(const ExportMjcfArgs& args);

struct ValidateArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string json;
  std::string controller = "all";  // all (Table 3's gains) or scenario
};
int run_validate(const ValidateArgs& args);

}  // namespace cpmsim::cli
