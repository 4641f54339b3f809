#pragma once
// Reading the [uncertainty] section of a scenario (internal to the library: scenario.cpp).

#include <functional>
#include <string>

#include <toml++/toml.h>

#include "cpmsim/io/uncertainty.hpp"

namespace cpmsim {

/// Reads [uncertainty]: each key a scenario key (quoted, "robot.m4"), each value a table with
/// one distribution. `where` formats a source region as "file:line:col". Throws InputError
/// naming the entry for a malformed key, an unknown distribution or invalid parameters (the
/// keys themselves are checked against the scenario by parse_scenario).
Uncertainty read_uncertainty(const toml::table& section,
                             const std::function<std::string(const toml::source_region&)>& where);

}  // namespace cpmsim
