#pragma once
/// \file scenario_text.hpp
/// Changing one key of a scenario's TOML text, so that the changed text is validated by
/// parse_scenario exactly as a file would be (the same messages and keys).

#include <string>

namespace cpmsim::python {

/// `text` with the dotted `key` ("robot.m4", `uncertainty."plant.m4"`) set to the TOML value
/// `literal` ("1.3"): an existing value is replaced where it stands (the other lines keep their
/// numbers); a missing key is added at the top of its table when the table has a header of its
/// own, else (a missing table, or one made only by a sub-table's header, as [plant] by
/// [plant.friction]) under a new header at the end. Throws InputError (key `key`) for a key that
/// is no dotted name or whose table is something else than a table.
std::string set_scenario_key(const std::string& text, const std::string& source,
                             const std::string& key, const std::string& literal);

}  // namespace cpmsim::python
