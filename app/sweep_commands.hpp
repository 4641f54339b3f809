#pragma once
// Studies at scale in the cpmsim CLI: sweep, montecarlo and merge. Each returns the exit code
// and throws cpmsim::InputError for bad input.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cpmsim::cli {

struct SweepArgs {
  std::string scenario;
  /// --set KEY=V1,V2,... and --range KEY=START:STOP:N in command-line order: (flag, argument).
  std::vector<std::pair<std::string, std::string>> dimensions;
  std::vector<std::string> set;  // montecarlo: fixed --set KEY=VALUE overrides
  std::size_t runs = 0;          // Monte Carlo runs per point; 0: none
  std::uint64_t seed = 1;
  unsigned threads = 0;
  /// Runs per batch of SIMD lanes (--lanes; BatchOptions::lanes): 0 the widest, 1 one at a time.
  int lanes = 0;
  std::string csv;
  std::string json;
  std::string shard;   // "I/N"
  std::string resume;  // results file of an earlier, unfinished run
  std::optional<double> spec;  // montecarlo: bound on max |e| after settle [m]
  std::string report;
  std::string report_assets;
};
int run_sweep(const SweepArgs& args);
int run_montecarlo(const SweepArgs& args);

struct MergeArgs {
  std::vector<std::string> files;
  std::string output;
};
int run_merge(const MergeArgs& args);

}  // namespace cpmsim::cli
