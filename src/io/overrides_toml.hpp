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
/// Two rules keep a law's settings with their law when an override of controller.type names
/// another (known) law, unless an override sets the [controller] table itself:
/// - gains: without an override of one of controller.kp / kd / lambda, the kp, kd and lambda
///   the document writes are dropped (they are tuned for the document's law; the new law takes
///   its defaults: Table 3's for the paper's four, control/adaptive.hpp's and
///   control/sliding_mode.hpp's for those);
/// - other keys: the document's [controller] keys the new law does not accept
///   (controller_keys, e.g. an adaptive scenario's gain or a sliding-mode one's rho) are
///   dropped, and only those; a key an override sets is kept (and judged by the reader).
/// Returns a note for each kind of drop.
std::vector<std::string> apply_overrides(toml::table& root, const std::vector<Override>& overrides);

}  // namespace cpmsim
