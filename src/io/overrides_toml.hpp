#pragma once
// Applying overrides to a parsed TOML document (internal to the library: scenario.cpp).

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "cpmsim/io/overrides.hpp"

namespace cpmsim {

/// Sets each override's key in root to its value, in order, creating missing tables. The
/// inserted nodes carry the override's origin as their source path (its line and column are
/// those of the text "KEY = VALUE"), so that a message locating them names the override. Throws
/// InputError naming the override when a table on its path is a value in the document.
///
/// One rule keeps gains with their law: an override of controller.type to another law, without
/// one of controller.kp / controller.kd / controller itself, drops the kp and kd the document
/// writes (they are in the units of the document's law; the new law takes Table 3's gains).
/// Returns a note for each such drop.
std::vector<std::string> apply_overrides(toml::table& root, const std::vector<Override>& overrides);

}  // namespace cpmsim
