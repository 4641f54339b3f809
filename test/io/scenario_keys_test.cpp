// The table of scenario keys (io/scenario_keys.hpp), which docs/scenario.md and `cpmsim keys`
// show, against the reader itself: every key the table lists is read (a bad value of it is
// reported at that key, not as unknown), with the unit the reader's own messages give; every
// default the table states as a value is the reader's (writing it changes nothing, writing
// another value does); the laws' keys are the controller's.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/io/scenario_keys.hpp"
#include "cpmsim/plant/plant_spec.hpp"

namespace cpmsim {
namespace {
// Named, so that the helpers collide with none of the other files of the unity build.
namespace keys_table {

// A scenario document assembled from (table, line) pairs.
using Lines = std::vector<std::pair<std::string, std::string>>;

std::string document(const Lines& lines) {
  std::map<std::string, std::vector<std::string>> tables;
  std::vector<std::string> order;
  for (const auto& [table, line] : lines) {
    if (tables.find(table) == tables.end()) order.push_back(table);
    tables[table].push_back(line);
  }
  std::string out;
  for (const std::string& t : order) {
    out += "[" + t + "]\n";
    for (const std::string& l : tables[t]) out += l + "\n";
  }
  return out;
}

// The table of a dotted key and its last part: "plant.friction.coulomb" -> (plant.friction, coulomb).
std::pair<std::string, std::string> split(std::string_view key) {
  const std::size_t dot = key.rfind('.');
  return {std::string(key.substr(0, dot)), std::string(key.substr(dot + 1))};
}

std::string first_variant(std::string_view when) {
  return std::string(when.substr(0, std::min(when.find(' '), when.size())));
}

// What a key needs around it to be read: its variant selected, the keys its variant requires
// (but itself and those exclusive with it), and a few switches that make it matter.
Lines context(const ScenarioKey& k) {
  Lines c;
  const auto [table, name] = split(k.key);
  // anfis_model is read by anfis_pd only (the paper's four ignore it).
  const std::string variant =
      k.key == "controller.anfis_model" ? std::string("anfis_pd") : first_variant(k.when);
  if (table == "trajectory" && !variant.empty()) {
    c.emplace_back("trajectory", fmt::format("type = \"{}\"", variant));
    if (variant == "line") {
      if (name != "start") c.emplace_back("trajectory", "start = [0.5, 0.4, 0.3]");
      if (name != "end") c.emplace_back("trajectory", "end = [0.55, 0.4, 0.3]");
      if (name != "duration") c.emplace_back("trajectory", "duration = 1.0");
    }
    if (variant == "waypoints" || variant == "spline") {
      if (name != "points") c.emplace_back("trajectory", "points = [[0.5, 0.4, 0.3], [0.55, 0.4, 0.3]]");
      if (name != "segment_duration" && name != "durations") {
        c.emplace_back("trajectory", "segment_duration = 1.0");
      }
    }
  }
  if (table == "controller" && !variant.empty()) {
    c.emplace_back("controller", fmt::format("type = \"{}\"", variant));
  }
  if (table == "plant.friction" && !variant.empty()) {
    c.emplace_back("plant.friction", fmt::format("model = \"{}\"", variant));
  }
  if (k.key == "controller.friction_velocity" || k.key == "controller.friction_smoothing") {
    c.emplace_back("controller", "friction_compensation = true");
  }
  if (table == "sensors") c.emplace_back("simulation", "control_rate = 1000.0");
  if (k.key == "sensors.velocity_cutoff") c.emplace_back("sensors", "velocity = \"difference\"");
  if (k.key == "plant.link2") c.emplace_back("plant", "type = \"mujoco\"");  // a rod is MuJoCo's
  return c;
}

Lines with(Lines lines, const ScenarioKey& k, const std::string& value) {
  const auto [table, name] = split(k.key);
  lines.emplace_back(table, name + " = " + value);
  return lines;
}

// The scenario as the reader understood it, every default filled in (simulate's JSON echo).
nlohmann::json understood(const std::string& text) {
  nlohmann::json j = scenario_to_json(parse_scenario(text, "keys.toml"));
  j.erase("source");
  return j;
}

// The rows of keys that hold one value (not tables, not [uncertainty]'s entries, not the
// timing of a retimed trajectory, whose arrays must agree with each other).
bool single_value(const ScenarioKey& k) {
  return k.type != "table" && k.type != "distribution" &&
         std::string_view(k.key).rfind("uncertainty.", 0) != 0 &&
         std::string_view(k.key).rfind("trajectory.timing.", 0) != 0;
}

// A value of the key's type that no range accepts (or no type: a number where text is due).
std::string bad_value(const ScenarioKey& k) {
  const std::string_view t = k.type;
  if (t == "number" || t == "number or [x, y, z]") return "nan";
  if (t == "[x, y, z]") return "[nan, 0.0, 0.0]";
  if (t == "[s1, s2, s3]") return "[0, 1, 1]";
  if (t == "integer") return "-1";
  if (t == "10 numbers") return "[nan, 0, 0, 0, 0, 0, 0, 0, 0, 0]";
  if (t == "3 arrays of numbers") return "[[nan], [0.0], [0.0]]";
  if (t == "array of numbers") return "[nan]";
  if (t == "[[x, y, z], ...]") return "[[nan, 0.4, 0.3], [0.5, 0.4, 0.3]]";
  if (t == "[min, max] or [[min, max] x 3]") return "[nan, 0.5]";
  if (t == "boolean" || t == "string") return "1";
  ADD_FAILURE() << k.key << ": no bad value for the type '" << t << "'";
  return "nan";
}

// The unit a message gives after the key's value, "[m]" in "...: robot.L = nan: must be a
// finite number > 0 [m]"; empty when it gives none.
std::string unit_in(const std::string& message, const std::string& key) {
  const std::size_t at = message.find(key + " = ");
  if (at == std::string::npos) return {};
  const std::size_t what = message.find(": ", at + key.size() + 3);
  if (what == std::string::npos) return {};
  // The first bracket that is no range ("[1, 1000000]") or index.
  for (std::size_t open = message.find('[', what); open != std::string::npos;
       open = message.find('[', open + 1)) {
    const std::size_t close = message.find(']', open);
    if (close == std::string::npos) return {};
    const char c = message[open + 1];
    if ((c >= '0' && c <= '9') || c == '-') continue;
    return message.substr(open + 1, close - open - 1);
  }
  return {};
}

TEST(ScenarioKeys, EveryKeyIsReadWithTheTablesUnit) {
  // The keys whose checks state no unit (gains, counts, switches, ratios): listed, so that a
  // key the reader stops reading with its unit is noticed.
  const std::set<std::string> no_unit_in_message = {
      "controller.kp", "controller.kd", "controller.lambda", "controller.rho", "controller.eta",
      "controller.phi"};
  std::set<std::string> without_unit;
  int with_unit = 0;
  for (const ScenarioKey& k : scenario_keys()) {
    if (!single_value(k)) continue;
    const std::string text = document(with(context(k), k, bad_value(k)));
    try {
      parse_scenario(text, "keys.toml");
      ADD_FAILURE() << k.key << " = " << bad_value(k) << " was accepted:\n" << text;
    } catch (const InputError& e) {
      const std::string message = e.what();
      // Reported at the key (or one of its elements), never as an unknown key.
      EXPECT_EQ(e.key().rfind(std::string(k.key), 0), 0u) << k.key << ": " << message;
      EXPECT_EQ(message.find("unknown key"), std::string::npos) << message;
      const std::string unit = unit_in(message, e.key());
      if (unit.empty()) {
        if (!k.unit.empty()) without_unit.insert(std::string(k.key));
      } else {
        EXPECT_EQ(unit, k.unit) << k.key << ": the table says [" << k.unit << "], the reader: "
                                << message;
        ++with_unit;
      }
    }
  }
  EXPECT_EQ(without_unit, no_unit_in_message);
  EXPECT_GE(with_unit, 60);  // most keys: the count guards the parsing of messages above
}

// Another valid value of each key whose default is a value: writing it must change what the
// reader understands (so that writing the default and changing nothing is a finding).
const std::map<std::string, std::string>& other_values() {
  static const std::map<std::string, std::string> v = {
      {"robot.L", "0.11"}, {"robot.L1", "0.52"}, {"robot.L2", "0.38"}, {"robot.D", "0.92"},
      {"robot.m1", "2.0"}, {"robot.m2", "0.7"}, {"robot.m3", "0.25"}, {"robot.m4", "0.4"},
      {"robot.g", "9.8"}, {"robot.gravity", "[0.0, 0.0, 9.8]"}, {"robot.posture", "[1, 1, 1]"},
      {"robot.viscous", "1.0"}, {"robot.coulomb", "1.0"}, {"actuators.max_force", "100.0"},
      {"plant.type", "\"mujoco\""}, {"plant.link2", "\"rod\""},
      {"plant.friction.model", "\"lugre\""}, {"plant.friction.coulomb", "1.0"},
      {"plant.friction.viscous", "1.0"}, {"plant.friction.breakaway_velocity", "0.02"},
      {"plant.friction.bristle_stiffness", "200000.0"}, {"plant.friction.bristle_damping", "300.0"},
      {"plant.actuators.time_constant", "0.002"}, {"plant.actuators.delay", "0.001"},
      {"trajectory.type", "\"fourier\""}, {"trajectory.center", "[0.43, 0.425, 0.3]"},
      {"trajectory.radius", "0.17"}, {"trajectory.omega", "1.5"}, {"trajectory.phase", "0.1"},
      {"trajectory.duration", "2.0"}, {"trajectory.base_frequency", "0.25"},
      {"trajectory.periods", "2"}, {"controller.type", "\"pd\""},
      {"controller.friction_compensation", "true"}, {"controller.friction_velocity", "\"measured\""},
      {"controller.friction_smoothing", "0.002"}, {"controller.lambda", "20.0"},
      {"controller.kd", "90.0"}, {"controller.dead_zone", "0.001"}, {"controller.eta", "2.0"},
      {"controller.phi", "0.01"}, {"simulation.dt", "0.0002"}, {"simulation.sample_rate", "500.0"},
      {"simulation.settle_time", "0.2"}, {"simulation.settle_band", "0.0002"},
      {"simulation.control_rate", "1000.0"}, {"simulation.initial_velocity", "[0.01, 0.0, 0.0]"},
      {"simulation.singularity_margin", "0.02"}, {"sensors.position_resolution", "1e-6"},
      {"sensors.position_noise", "1e-6"}, {"sensors.seed", "1"},
      {"sensors.velocity", "\"difference\""}, {"sensors.velocity_cutoff", "100.0"}};
  return v;
}

TEST(ScenarioKeys, EveryDefaultValueIsTheReaders) {
  int checked = 0;
  for (const ScenarioKey& k : scenario_keys()) {
    if (!k.literal) continue;
    std::string key(k.key);
    if (k.key == "trajectory.center" && k.when == "fourier") key += " (fourier)";
    const Lines c = context(k);
    SCOPED_TRACE(key);
    if ((k.key == "plant.type" || k.key == "plant.link2") && !plant_available(PlantKind::mujoco)) {
      // A build without MuJoCo: the reader refuses a MuJoCo plant, naming plant.type and the
      // build option; the analytic default still reads as the default.
      const Lines mujoco = k.key == "plant.type" ? with(c, k, "\"mujoco\"") : c;
      try {
        understood(document(mujoco));
        ADD_FAILURE() << "a MuJoCo plant was accepted by a build without MuJoCo";
      } catch (const InputError& e) {
        EXPECT_EQ(e.key(), "plant.type");
        EXPECT_NE(std::string(e.what()).find("CPMSIM_WITH_MUJOCO"), std::string::npos) << e.what();
      }
      if (k.key == "plant.type") {
        EXPECT_EQ(understood(document(with(c, k, std::string(k.default_value)))),
                  understood(document(c)));
      }
      ++checked;
      continue;
    }
    const nlohmann::json base = understood(document(c));
    EXPECT_EQ(understood(document(with(c, k, std::string(k.default_value)))), base)
        << key << " = " << k.default_value << " is not the reader's default";
    const auto other = other_values().find(std::string(k.key));
    if (k.key == "trajectory.center" && k.when == "fourier") {
      EXPECT_NE(understood(document(with(c, k, "[0.47, 0.41, 0.36]"))), base);
    } else {
      ASSERT_NE(other, other_values().end()) << key << ": no other value to write";
      EXPECT_NE(understood(document(with(c, k, other->second))), base)
          << key << " = " << other->second << " changes nothing the reader understands";
    }
    ++checked;
  }
  EXPECT_GE(checked, 50);
}

TEST(ScenarioKeys, TheLawsKeysAreTheControllers) {
  for (ControllerType type : {ControllerType::pd, ControllerType::pd_gravity,
                              ControllerType::pd_feedforward, ControllerType::computed_torque,
                              ControllerType::adaptive, ControllerType::sliding_mode,
                              ControllerType::anfis_pd}) {
    EXPECT_EQ(scenario_table_keys("controller", controller_name(type)), controller_keys(type))
        << controller_name(type);
  }
}

TEST(ScenarioKeys, TablesAndUnknownKeys) {
  // Every table of the list parses empty, and a key it does not list is refused with the list.
  for (const ScenarioKey& k : scenario_keys()) {
    if (k.type != "table" || std::string_view(k.key).rfind("trajectory.", 0) == 0) continue;
    SCOPED_TRACE(k.key);
    const std::string table(k.key);
    EXPECT_NO_THROW(parse_scenario(fmt::format("[{}]\n", table), "keys.toml")) << table;
    // The keys of the table's default variant (the paper's circle, computed torque).
    const std::string_view variant =
        table == "trajectory" ? "circle" : table == "controller" ? "computed_torque" : "";
    std::string expected;
    for (std::string_view name : scenario_table_keys(table, variant)) {
      expected += (expected.empty() ? "" : ", ") + std::string(name);
    }
    try {
      parse_scenario(fmt::format("[{}]\nno_such_key = 1\n", table), "keys.toml");
      if (table != "uncertainty") ADD_FAILURE() << table << ".no_such_key was accepted";
    } catch (const InputError& e) {
      if (table == "uncertainty") continue;  // its keys are other keys: "no such key" there
      EXPECT_NE(std::string(e.what()).find("unknown key '" + table + ".no_such_key'; expected one of: " +
                                           expected),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(scenario_table_keys(""),
            (std::vector<std::string_view>{"robot", "actuators", "trajectory", "controller",
                                           "simulation", "plant", "sensors", "uncertainty"}));
  EXPECT_EQ(scenario_table_keys("trajectory", "line"),
            (std::vector<std::string_view>{"type", "start", "end", "duration"}));
}

}  // namespace keys_table
}  // namespace
}  // namespace cpmsim
