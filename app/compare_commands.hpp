#pragma once
// cpmsim compare: every control law on one scenario's plant (the paper's four with and without
// friction compensation, adaptive, sliding_mode, anfis_pd given a model), optionally over the
// robots of its [uncertainty] (study/compare.hpp).
// Returns the exit code; throws cpmsim::InputError for bad input.

#include <cstdint>
#include <string>
#include <vector>

namespace cpmsim::cli {

struct CompareArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string controllers = "all";
  std::size_t runs = 0;  // Monte Carlo runs per law; 0: none
  std::uint64_t seed = 1;
  unsigned threads = 0;
  std::string json;
  std::string csv;
  std::string report;
  std::string report_assets;
  std::string anfis_model;  // --anfis-model: the model file of anfis_pd (else the scenario's)
  std::string resume;       // the journal of an interrupted run (or its first output)
};
int run_compare(const CompareArgs& args);

}  // namespace cpmsim::cli
