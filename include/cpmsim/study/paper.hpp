#pragma once
/// \file paper.hpp
/// The paper's experiment (Section 5) and its Table 3 run: the circle at the default robot, the
/// four controllers with the paper's gains (io/paper.hpp, with the published RSMEs), compared.

#include <string>
#include <vector>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/io/paper.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// Our run of one Table 3 row.
struct Table3Result {
  PaperTable3Row paper;
  SimulationResult result;
};

/// Runs the four controllers of Table 3 on the paper's scenario with the given options and plant,
/// on `threads` threads (0: one per hardware thread); the results do not depend on the count.
std::vector<Table3Result> run_table3(const SimulationOptions& options = {}, unsigned threads = 0,
                                     const PlantSpec& plant = {});

/// Samples before this time [s] are the velocity error's transient in table3_conclusions.
inline constexpr double kTable3Transient = 0.1;

/// What the rows say against the paper's Table 3, one sentence each, derived from their
/// numbers: the order of the position RSMEs against the paper's order (worst to best), the
/// range of the position ratios, whether the velocity RSMEs are all lower, all higher or mixed
/// against the paper's and the range of their ratios, and (rows with a trace) the share of
/// sum |e_dot|^2 in the samples before kTable3Transient. Rows whose run did not complete are
/// named and left out of the comparison.
std::vector<std::string> table3_conclusions(const std::vector<Table3Result>& rows);

}  // namespace cpmsim
