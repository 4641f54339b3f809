#pragma once
/// \file scenario_keys.hpp
/// The keys of a scenario file, one table: name, type, unit, default, range and meaning. The
/// reader (scenario.cpp) takes the keys each table accepts from here, so a key it does not list is
/// refused; `cpmsim keys` prints the table and docs/scenario.md is generated from it
/// (scripts/scenario_reference.py); test/io/scenario_keys_test.cpp holds the reader to the units
/// and defaults written here.

#include <string_view>
#include <vector>

namespace cpmsim {

/// One key of a scenario file.
struct ScenarioKey {
  /// The dotted key, as --set and [uncertainty] name it: "robot.L", "plant.friction.coulomb"; a
  /// table is a key too ("plant.friction"). `uncertainty.KEY` stands for any key drawn.
  std::string_view key;
  /// The variants it belongs to, space separated, of its table's selector (trajectory.type,
  /// controller.type, plant.friction.model); empty: every variant.
  std::string_view when;
  std::string_view type;           ///< "number", "number or [x, y, z]", "[x, y, z]", "string", ...
  std::string_view unit;           ///< SI unit, "" for none
  std::string_view default_value;  ///< the default, as TOML writes it when `literal`, else in words
  bool literal;                    ///< default_value is the TOML value the reader defaults to
  std::string_view range;          ///< the values accepted beyond the type
  std::string_view meaning;        ///< one sentence
};

/// Every key, in the order of the documentation: by table, then as the reader takes them.
const std::vector<ScenarioKey>& scenario_keys();

/// The names (the last part of the dotted key) of the keys of the table `table` ("" for the top
/// level, "robot", "plant.friction", ...) for the variant `variant` of its selector (empty:
/// the keys of every variant), in the table's order. What the reader accepts in that table.
std::vector<std::string_view> scenario_table_keys(std::string_view table,
                                                  std::string_view variant = {});

/// Whether `variant` is one of the space-separated names of `when` (an empty `when`: always).
bool scenario_key_applies(std::string_view when, std::string_view variant);

}  // namespace cpmsim
