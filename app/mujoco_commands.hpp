#pragma once
// MJCF export, cross-validation against MuJoCo and the MuJoCo plant of simulate / table3. Each
// command returns the exit code and throws cpmsim::InputError for bad input; without MuJoCo
// (CPMSIM_WITH_MUJOCO off) validate and --plant mujoco say so (exit 2), export-mjcf works.

#include <string>
#include <vector>

#include "cpmsim/model/model.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim::cli {

/// Exit code of validate when MuJoCo and cpmsim disagree beyond the stated tolerances.
inline constexpr int kDisagreement = 5;

struct ExportMjcfArgs {
  std::string scenario;
  std::string output;
  std::string link2 = "lumped";
  std::vector<double> solref;  // 2 values, default MjcfOptions'
  std::vector<double> solimp;  // 5 values
  std::string integrator = "RK4";
};
int run_export_mjcf(const ExportMjcfArgs& args);

struct ValidateArgs {
  std::string scenario;
  std::string json;
  std::string controller = "all";  // all (Table 3's gains) or scenario
};
int run_validate(const ValidateArgs& args);

/// Plant of simulate / table3: "model" (the paper's Lagrangian model, RK4) or "mujoco"; link2
/// "lumped" or "rod" (MuJoCo only).
struct PlantChoice {
  std::string plant = "model";
  std::string link2 = "lumped";
};
/// Throws InputError for an unknown plant or link2, or rod with the model plant, or mujoco in a
/// build without MuJoCo.
void check_plant(const PlantChoice& choice);
/// One closed-loop run of the scenario on the chosen plant.
SimulationResult simulate_on_plant(const PlantChoice& choice, const Model& model,
                                   const Scenario& scenario);
/// Table 3's four runs on the chosen plant.
std::vector<Table3Result> run_table3_on_plant(const PlantChoice& choice,
                                              const SimulationOptions& options);
/// {"plant": ..., "link2": ..., "mujoco": version or null} for JSON outputs.
nlohmann::json plant_json(const PlantChoice& choice);

}  // namespace cpmsim::cli
