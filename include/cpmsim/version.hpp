#pragma once
/// \file version.hpp
/// The version of cpmsim: the project's (CMakeLists.txt), what `cpmsim --version` prints and
/// what every JSON output and report of the command line records as "tool_version". With
/// error.hpp and numeric.hpp, the floor of the tree: it includes no other header of the project.

namespace cpmsim {

/// The version, e.g. "0.1.0".
const char* version();

}  // namespace cpmsim
