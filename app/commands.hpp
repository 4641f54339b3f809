#pragma once
// Subcommands of the cpmsim CLI: each returns the process exit code and throws
// cpmsim::InputError for bad input (exit 2, printed by main).

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cpmsim {
struct Scenario;
}

namespace cpmsim::cli {

enum ExitCode : int { kOk = 0, kBadInput = 2, kSafetyStop = 3 };

/// Where the commands print their human summary (tables, messages): stdout, unless an output
/// goes to standard output (`--json -`), which then carries that output alone and the summary
/// goes to stderr. Chosen once per command by main (set_summary).
std::FILE* summary();
void set_summary(std::FILE* stream);

/// Appends `more` to `all`, each prefixed by `prefix` (e.g. "pd: " for a row's warnings).
void add_warnings(std::vector<std::string>& all, const std::vector<std::string>& more,
                  const std::string& prefix = "");
/// Prints each warning on stderr as "cpmsim: warning: ...".
void print_warnings(const std::vector<std::string>& warnings);

/// Reads the scenario file with the --set overrides (each "KEY=VALUE"), and prints the notes
/// they raise on stderr ("cpmsim: note: ..."). Throws InputError.
Scenario load_scenario_with(const std::string& path, const std::vector<std::string>& set);

/// Where a command keeps its journal of runs (study/journal.hpp's RunJournal: tune, postures,
/// compare): "<first output>.partial" beside the first of `outputs` written to a file; empty when
/// none is. Checks `resume` (--resume; empty: not given): it must name that journal or one of
/// the outputs, beside which it is kept; without --resume, a journal there is refused (its runs
/// would be lost): run with --resume, or delete it. `command` names the command in messages.
/// Throws InputError (exit 2).
std::filesystem::path command_journal(const std::vector<std::string>& outputs,
                                      const std::string& resume, const std::string& command);

struct Table3Args {
  std::string json;
  std::string csv_dir;
  std::string report;         // HTML report to write
  std::string report_assets;  // folder of the report's npm libraries (default: see report.hpp)
  double dt = 1e-4;
  double sample_rate = 1000.0;
  std::string plant;  // model or mujoco; empty: the scenario's [plant] (resolve_plant)
  std::string link2;  // lumped or rod (MuJoCo plant); empty: the scenario's
};
int run_table3(const Table3Args& args);

struct SimulateArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string json;
  std::string csv;
  std::string sizing_csv;     // the actuators' sizing figures
  std::string moves_csv;      // the pick-and-place figures
  std::string report;         // HTML report to write
  std::string report_assets;  // folder of the report's npm libraries (default: see report.hpp)
  std::string plant;  // model or mujoco; empty: the scenario's [plant] (resolve_plant)
  std::string link2;  // lumped or rod (MuJoCo plant); empty: the scenario's
  bool joint_forces = false;  // the passive joints' forces in the CSV, summary, JSON, report
};
int run_simulate(const SimulateArgs& args);

struct InverseDynamicsArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string robot = "plant";   // plant or model
  std::string csv;
  bool joint_forces = false;  // the passive joints' forces in the CSV and the summary
};
int run_inverse_dynamics(const InverseDynamicsArgs& args);

struct KinematicsArgs {
  double x = 0.0, y = 0.0, z = 0.0;
  std::vector<int> posture;
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string json;
};
int run_kinematics(const KinematicsArgs& args);

struct KeysArgs {
  std::string prefix;  // a table or key ("plant.friction", "robot.L"); empty: every key
  std::string json;
};
int run_keys(const KeysArgs& args);

}  // namespace cpmsim::cli
