#pragma once
// cpmsim train-anfis: the ANFIS feedforward of anfis_pd from measured positions and forces
// (control/anfis.hpp). Returns the exit code; throws cpmsim::InputError for bad input.

#include <string>
#include <vector>

namespace cpmsim::cli {

struct TrainAnfisArgs {
  std::string data;        // CSV with t, x, y, z, F_x, F_y, F_z
  std::string output;      // the model file (cpmsim-anfis/1)
  std::string json;        // a summary (cpmsim-train-anfis/1)
  std::string inputs = "positions";  // or "joint"
  int membership = 2;      // per premise input
  int velocity_membership = 2;  // on q_i' (inputs = positions)
  double ridge = 1e-3;     // towards the shared linear model
  int epochs = 100;
  double cutoff = 20.0;    // [Hz]
  double holdout = 0.2;    // fraction at the end
  std::vector<std::string> evaluate;  // scenarios: feedforward error along their trajectories
};
int run_train_anfis(const TrainAnfisArgs& args);

}  // namespace cpmsim::cli
