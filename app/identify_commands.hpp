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

// cpmsim excite: a Fourier trajectory whose coefficients minimise the condition number of the
// stacked regressor (study/excitation.hpp), written into a copy of the scenario.
struct ExciteArgs {
  std::string scenario;
  double duration = 0.0;        // [s], required
  int harmonics = 5;
  double base_frequency = 0.0;  // [Hz]; 0: nearest 0.2 Hz with whole periods in the duration
  std::string output;           // the scenario to write (-o); empty: none
  std::string json;
  int restarts = 2;
  int max_evaluations = 4000;   // per start
  double max_time = 60.0;       // [s]
  double force_margin = 0.1;
  double min_speed = 0.01;      // [m/s]
};
int run_excite(const ExciteArgs& args);

}  // namespace cpmsim::cli
