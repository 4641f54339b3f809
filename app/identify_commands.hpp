#pragma once
// cpmsim identify: base parameters from measured positions and forces (identification/).
// Returns the exit code; throws cpmsim::InputError for bad input.

#include <string>
#include <vector>

namespace cpmsim::cli {

struct IdentifyArgs {
  std::string data;      // CSV with t, x, y, z, F_x, F_y, F_z
  std::string scenario;  // geometry, posture and gravity of the robot; empty: Tables 1-2
  std::vector<std::string> set;
  std::string json;
  std::string scenario_out;  // the scenario with the identified model, TOML
  double cutoff = 20.0;    // [Hz]
  double holdout = 0.2;    // fraction at the end
  double min_speed = 0.01; // [m/s]
  bool zoh = false;        // forces held between samples
};
int run_identify(const IdentifyArgs& args);

}  // namespace cpmsim::cli
