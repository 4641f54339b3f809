#pragma once
/// \file overrides.hpp
/// Overrides of scenario keys (`--set KEY=VALUE` on the command line, the drawn values of a
/// Monte Carlo study): applied to the parsed TOML document before the scenario reader runs, so
/// that an override is validated exactly like the same key written in the file, and any key the
/// reader knows (today's or a future one) can be overridden.
///
/// KEY is a dotted path of TOML keys, bare (`robot.m4`) or quoted (`uncertainty."robot.m4"`);
/// missing tables on the way are created. VALUE is one TOML value (`1.3`, `[3, 3, 4]`, `true`,
/// `"pd"`, `{normal = [1, 0.2]}`); a VALUE that is not a TOML value is taken as a string, so
/// `controller.type=pd` needs no quotes.

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace cpmsim {

/// One override: the key it sets, the value's TOML text, and where it came from, which messages
/// name in place of file:line:col (e.g. "--set robot.m4=-1").
struct Override {
  std::vector<std::string> path;  ///< the key's segments: {"robot", "m4"}
  std::string key;                ///< the key as given: "robot.m4"
  std::string value;              ///< the value's text: "1.3"
  std::string origin;             ///< "--set robot.m4=1.3"
};

/// Splits a dotted key ("robot.m4", `uncertainty."robot.m4"`) into its segments. Throws
/// InputError (naming `what`) for an empty or malformed key.
std::vector<std::string> parse_key_path(std::string_view key, const std::string& what);

/// An override from "KEY=VALUE" (the argument of --set); `flag` names it in messages ("--set").
/// Throws InputError for a missing '=', a malformed KEY or a VALUE of more than one line.
Override parse_override(std::string_view argument, const std::string& flag = "--set");

/// An override of `key` with `value` (TOML text), messages naming `origin`.
Override make_override(std::string_view key, std::string value, std::string origin);

/// Splits "V1,V2,..." at its top-level commas: not inside [...], {...} or quotes, so that
/// "[1,2,3],[4,5,6]" is two values. Throws InputError (naming `what`) for unbalanced brackets
/// or an empty value.
std::vector<std::string> split_values(std::string_view values, const std::string& what);

/// The N values START + k (STOP - START) / (N - 1), k = 0..N-1 (START alone for N = 1), from
/// "START:STOP:N", as TOML floats written to round-trip ("0.3", "0.8", ..., "2.3"): START and
/// STOP exactly, the values between rounded to 15 significant digits.
/// Throws InputError naming `what` for a malformed range or N < 1.
std::vector<std::string> range_values(std::string_view range, const std::string& what);

/// The value of an override as JSON (a number, string, boolean, array or object), as the TOML
/// reader sees it.
nlohmann::json override_value_json(const Override& override_);

/// What a change of controller.type from law `from` to law `to` drops from the document's
/// [controller] keys `keys` (the rule of an override of controller.type, and of Python's
/// Scenario.set): `gains`, the document's kp, kd and lambda (in the units of `from`'s law),
/// unless `gains_chosen` (the user sets one of them too); `others`, the keys `to`'s law does not
/// accept (controller_keys), but those in `chosen` (set by the user, judged by the reader).
/// Nothing when `to` is `from` or no known law.
struct ControllerTypeChange {
  std::vector<std::string> gains;
  std::vector<std::string> others;
};
ControllerTypeChange controller_type_change(const std::string& from, const std::string& to,
                                            const std::vector<std::string>& keys,
                                            const std::vector<std::string>& chosen, bool gains_chosen);
/// The notes that say so (none for an empty change), each starting with `origin`.
std::vector<std::string> controller_type_change_notes(const ControllerTypeChange& change,
                                                      const std::string& origin,
                                                      const std::string& from, const std::string& to);

/// A double as a TOML float that reads back to the same double ("0.3", "1.0", "1e-05", "inf").
std::string toml_float(double value);

}  // namespace cpmsim
