#pragma once
// Study subcommands of the cpmsim CLI (tune, feasibility, postures): each returns the exit code
// and throws cpmsim::InputError for bad input.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cpmsim::cli {

/// Exit code of a study that found no gain or posture meeting its criterion.
inline constexpr int kNoSolution = 4;
/// Exit code after Ctrl-C cancelled a study.
inline constexpr int kCancelled = 130;
/// A study stopped by SIGTERM (kill, scancel, a time limit): its finished rows are written.
inline constexpr int kTerminated = 143;

struct TuneArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::string controller = "all";
  std::optional<double> spec;
  std::string objective = "paper";
  double tolerance = 1e-3;
  double min_gain_margin = 2.0;
  double min_delay_margin = 2.0;  // control periods
  bool no_round = false;
  unsigned threads = 0;
  std::string json;
  std::string plant;  // empty: the scenario's [plant]
  std::string link2;
  std::string report;         // HTML report of the tuned runs, side by side
  std::string report_assets;  // folder of the report's npm libraries (see report.hpp)
  std::string resume;         // the journal of an interrupted run (or its first output)
};
int run_tune(const TuneArgs& args);

struct FeasibilityArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  double margin = 0.1;           // headroom asked, a share of max_force
  std::string robot = "plant";   // plant or model
  std::string json;
  std::string plant;  // empty: the scenario's [plant]
  std::string link2;
};
int run_feasibility(const FeasibilityArgs& args);

struct RetimeArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  double margin = 0.1;           // headroom kept, a share of max_force
  int grid = 200;                // cells along the path
  std::string robot = "plant";   // plant or model
  std::string json;
  std::string scenario_out;  // the scenario with the retimed trajectory (TOML)
  std::string plant;         // empty: the scenario's [plant]
  std::string link2;
};
int run_retime(const RetimeArgs& args);

struct SizeArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  std::optional<double> spec;    // default: the paper's spec of the controller
  double step = 0.5;             // [N]
  std::size_t runs = 0;          // Monte Carlo draws at each limit (0: the scenario's robot)
  double quantile = 0.95;
  std::uint64_t seed = 1;
  unsigned threads = 0;
  std::string json;
};
int run_size(const SizeArgs& args);

struct StabilityArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  int points = 50;
  bool no_margins = false;
  std::string json;
  std::string plant;  // empty: the scenario's [plant]
  std::string link2;
};
int run_stability(const StabilityArgs& args);

struct WorkspaceArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  double resolution = 0.02;      // [m]
  std::optional<double> margin;  // default: robot.design_margin, else simulation.singularity_margin
  int refine = 3;
  std::string robot = "plant";   // plant or model
  unsigned threads = 0;
  std::string json;
  std::string csv;
  std::string plant;  // empty: the scenario's [plant]
  std::string link2;
  std::string report;         // HTML report: figures, slices and the workspace in 3D
  std::string report_assets;  // folder of the report's npm libraries (see report.hpp)
};
int run_workspace(const WorkspaceArgs& args);

struct DesignArgs {
  std::string scenario;
  std::vector<std::string> set;   // --set KEY=VALUE overrides, in order
  std::vector<std::string> vary;  // KEY=MIN:MAX
  std::string objectives;         // comma-separated names
  unsigned generations = 50;
  unsigned population = 48;
  std::uint64_t seed = 1;
  unsigned threads = 0;
  double resolution = 0.04;  // of the workspace volume [m]
  int refine = 2;
  std::optional<double> margin;
  std::optional<double> link1_density;  // [kg/m]
  std::optional<double> link2_density;
  std::string json;
  std::string csv;
  std::string scenario_out;  // a folder: one scenario per front member
  std::string report;        // the front as an HTML page (it needs no assets)
  std::optional<std::size_t> choose;  // the front member whose workspace the report shows; unset: the knee
  std::optional<double> report_resolution;  // its grid [m]; unset: resolution
  std::string resume;        // the journal OUT.partial of an interrupted search, or OUT
};
int run_design(const DesignArgs& args);

struct PosturesArgs {
  std::string scenario;
  std::vector<std::string> set;  // --set KEY=VALUE overrides, in order
  bool tune = false;
  unsigned threads = 0;
  std::string json;
  std::string plant;  // empty: the scenario's [plant]
  std::string link2;
  std::string report;         // HTML report of the 8 postures' runs, side by side
  std::string report_assets;  // folder of the report's npm libraries (see report.hpp)
  std::string resume;         // the journal of an interrupted run (or its first output)
};
int run_postures(const PosturesArgs& args);

}  // namespace cpmsim::cli
