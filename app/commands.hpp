#pragma once
// Subcommands of the cpmsim CLI: each returns the process exit code and throws
// cpmsim::InputError for bad input (exit 2, printed by main).

#include <optional>
#include <string>
#include <vector>

namespace cpmsim::cli {

enum ExitCode : int { kOk = 0, kBadInput = 2, kSafetyStop = 3 };

struct Table3Args {
  std::string json;
  std::string csv_dir;
  double dt = 1e-4;
  double sample_rate = 1000.0;
};
int run_table3(const Table3Args& args);

struct SimulateArgs {
  std::string scenario;
  std::string json;
  std::string csv;
};
int run_simulate(const SimulateArgs& args);

struct InverseDynamicsArgs {
  std::string scenario;
  std::string csv;
};
int run_inverse_dynamics(const InverseDynamicsArgs& args);

struct KinematicsArgs {
  double x = 0.0, y = 0.0, z = 0.0;
  std::vector<int> posture;
  std::string scenario;
  std::string json;
};
int run_kinematics(const KinematicsArgs& args);

}  // namespace cpmsim::cli
