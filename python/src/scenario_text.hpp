#pragma once
/// \file scenario_text.hpp
/// Changing one key of a scenario's TOML text, so that the changed text is validated by
/// parse_scenario exactly as a file would be (the same messages and keys).

#include <string>
#include <vector>

namespace cpmsim::python {

/// `text` with the dotted `key` ("robot.m4", `uncertainty."plant.m4"`) set to the TOML value
/// `literal` ("1.3"): an existing value is replaced where it stands (the other lines keep their
/// numbers); a missing key is added at the top of its table when the table has a header of its
/// own, else (a missing table, or one made only by a sub-table's header, as [plant] by
/// [plant.friction]) under a new header at the end. Throws InputError (key `key`) for a key that
/// is no dotted name or whose table is something else than a table.
std::string set_scenario_key(const std::string& text, const std::string& source,
                             const std::string& key, const std::string& literal);

/// After a change of controller.type (`changed`, set_scenario_key's result, from `text`): the
/// text without the [controller] keys the change drops, by the rule of an override of the key
/// on the command line (controller_type_change in io/overrides.hpp: the old law's gains, and the
/// keys the new law does not take), each key's line removed; `notes` receives the messages that
/// say so, as the command line prints them. Throws InputError (key controller.type) when a key
/// to drop is in an inline table, whose line cannot be removed alone.
std::string drop_for_type_change(const std::string& text, const std::string& changed,
                                 const std::string& source, std::vector<std::string>& notes);

}  // namespace cpmsim::python
