// --set overrides: key paths, value lists, ranges, and parse_scenario with overrides (messages
// naming the override; an override equal to the same key written in the file).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/scenario.hpp"

namespace cpmsim {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Overrides, KeyPaths) {
  EXPECT_EQ(parse_key_path("robot.m4", "t"), (std::vector<std::string>{"robot", "m4"}));
  EXPECT_EQ(parse_key_path("uncertainty.\"robot.m4\".normal", "t"),
            (std::vector<std::string>{"uncertainty", "robot.m4", "normal"}));
  EXPECT_THROW(parse_key_path("robot..m4", "t"), InputError);
  EXPECT_THROW(parse_key_path("", "t"), InputError);
  EXPECT_THROW(parse_key_path("robot.\"m4", "t"), InputError);
}

TEST(Overrides, SplitAtTopLevelCommasOnly) {
  EXPECT_EQ(split_values("pd,pd_gravity", "t"), (std::vector<std::string>{"pd", "pd_gravity"}));
  EXPECT_EQ(split_values("[1,2,3],[4,5,6]", "t"), (std::vector<std::string>{"[1,2,3]", "[4,5,6]"}));
  EXPECT_EQ(split_values("{a = [1, 2]},\"x,y\"", "t"),
            (std::vector<std::string>{"{a = [1, 2]}", "\"x,y\""}));
  EXPECT_THROW(split_values("[1,2", "t"), InputError);
  EXPECT_THROW(split_values("1,,2", "t"), InputError);
}

TEST(Overrides, RangesIncludeBothEnds) {
  EXPECT_EQ(range_values("0.3:2.3:5", "t"),
            (std::vector<std::string>{"0.3", "0.8", "1.3", "1.8", "2.3"}));
  EXPECT_EQ(range_values("1:1:1", "t"), (std::vector<std::string>{"1.0"}));
  EXPECT_THROW(range_values("0:1:0", "t"), InputError);
  EXPECT_THROW(range_values("0:1", "t"), InputError);
  EXPECT_THROW(range_values("a:1:3", "t"), InputError);
}

TEST(Overrides, MessagesNameTheOverrideInsteadOfAFilePosition) {
  const std::string text = "[robot]\nm4 = 0.3\n";
  EXPECT_EQ(message_of([&] { parse_scenario(text, "s.toml", {parse_override("robot.m4=-1")}); }),
            "--set robot.m4=-1: robot.m4 = -1: must be a finite number > 0 [kg]");
  // The file's own errors keep their position.
  EXPECT_EQ(message_of([&] { parse_scenario("[robot]\nm4 = -2\n", "s.toml", {parse_override("robot.m3=1")}); }),
            "s.toml:2:6: robot.m4 = -2: must be a finite number > 0 [kg]");
  EXPECT_NE(message_of([&] { parse_scenario(text, "s.toml", {parse_override("robot.masses=1")}); })
                .find("--set robot.masses=1: unknown key 'robot.masses'"),
            std::string::npos);
  EXPECT_NE(message_of([&] { parse_scenario(text, "s.toml", {parse_override("robot=1")}); })
                .find("--set robot=1: robot = 1: expected a table [robot]"),
            std::string::npos);
}

TEST(Overrides, EqualToTheSameKeyInTheFile) {
  const Scenario a = parse_scenario("[robot]\nm4 = 1.3\n[controller]\ntype = \"pd\"\n", "s.toml");
  const Scenario b = parse_scenario("", "s.toml",
                                    {parse_override("robot.m4=1.3"), parse_override("controller.type=pd")});
  EXPECT_EQ(scenario_to_json(a), scenario_to_json(b));
  // Later overrides win; a new section is created.
  const Scenario c = parse_scenario("", "s.toml",
                                    {parse_override("robot.m4=2"), parse_override("robot.m4=1.3"),
                                     parse_override("controller.type=\"pd\"")});
  EXPECT_EQ(scenario_to_json(a), scenario_to_json(c));
  EXPECT_TRUE(b.notes.empty());
}

TEST(Overrides, AnotherLawDoesNotInheritTheFilesGains) {
  const std::string text = "[controller]\ntype = \"computed_torque\"\nkp = 2550.25\nkd = 101\n";
  const Scenario pd = parse_scenario(text, "s.toml", {parse_override("controller.type=pd")});
  const Scenario paper_pd = parse_scenario("[controller]\ntype = \"pd\"\n", "s.toml");
  EXPECT_EQ(pd.controller.kp, paper_pd.controller.kp);
  EXPECT_EQ(pd.controller.kd, paper_pd.controller.kd);
  ASSERT_EQ(pd.notes.size(), 1u);
  // With kp given as well, the file's kd stays.
  const Scenario mixed = parse_scenario(text, "s.toml", {parse_override("controller.type=pd"),
                                                         parse_override("controller.kp=100")});
  EXPECT_EQ(mixed.controller.kp.x(), 100.0);
  EXPECT_EQ(mixed.controller.kd.x(), 101.0);
}

// Changing controller.type away from a law with keys of its own: the override equals the file
// edited by hand, the type changed and the old law's settings (keys the new law rejects) and
// gains (kp, kd, lambda) removed; every other key kept. The oracle is that hand-edited file.
TEST(Overrides, ChangingTheTypeDropsTheKeysTheNewLawRejects) {
  const std::string adaptive =
      "[controller]\ntype = \"adaptive\"\nlambda = 20\nkd = 300\ngain = [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
      "dead_zone = 1e-4\n";
  const std::string sliding =
      "[controller]\ntype = \"sliding_mode\"\nlambda = 30\nkd = 120\nrho = [10, 10, 25]\neta = 2\n"
      "phi = 0.02\n";
  const auto same = [](const std::string& text, const std::vector<std::string>& sets,
                       const std::string& by_hand) {
    std::vector<Override> o;
    for (const std::string& s : sets) o.push_back(parse_override(s));
    const Scenario a = parse_scenario(text, "s.toml", o);
    const Scenario b = parse_scenario(by_hand, "s.toml");
    EXPECT_EQ(scenario_to_json(a), scenario_to_json(b)) << text;
    return a;
  };
  // adaptive -> sliding_mode: lambda and kd are gains (dropped), gain and dead_zone rejected.
  const Scenario s1 = same(adaptive, {"controller.type=sliding_mode"}, "[controller]\ntype = \"sliding_mode\"\n");
  ASSERT_EQ(s1.notes.size(), 2u);
  EXPECT_NE(s1.notes[0].find("controller.kd and lambda"), std::string::npos) << s1.notes[0];
  EXPECT_NE(s1.notes[1].find("controller.dead_zone and gain"), std::string::npos) << s1.notes[1];
  // sliding_mode -> the paper's four and adaptive.
  for (const char* t : {"pd", "pd_gravity", "pd_feedforward", "computed_torque", "adaptive"}) {
    same(sliding, {std::string("controller.type=") + t},
         fmt::format("[controller]\ntype = \"{}\"\n", t));
  }
  same(adaptive, {"controller.type=computed_torque"}, "[controller]\ntype = \"computed_torque\"\n");
  // A gain the user sets keeps the file's other gains; the other law's settings still go.
  same(sliding, {"controller.type=adaptive", "controller.kd=200"},
       "[controller]\ntype = \"adaptive\"\nlambda = 30\nkd = 200\n");
  // Only the rejected keys go: computed_torque + fc -> pd_gravity keeps the compensation's
  // keys (and drops kp, kd); -> adaptive drops them (adaptive adapts friction itself).
  const std::string ct = "[controller]\ntype = \"computed_torque\"\nkp = 2550.25\nkd = 101\n"
                         "friction_compensation = true\nfriction_velocity = \"measured\"\n"
                         "friction_smoothing = 0.002\n";
  same(ct, {"controller.type=pd_gravity"},
       "[controller]\ntype = \"pd_gravity\"\nfriction_compensation = true\n"
       "friction_velocity = \"measured\"\nfriction_smoothing = 0.002\n");
  const Scenario s2 = same(ct, {"controller.type=adaptive"}, "[controller]\ntype = \"adaptive\"\n");
  EXPECT_FALSE(s2.controller.friction_compensation);
  // The same type, or no type override: nothing dropped, the file's keys are judged as written.
  EXPECT_TRUE(parse_scenario(sliding, "s.toml", {parse_override("controller.type=sliding_mode")}).notes.empty());
  // A key set by an override is not dropped: the reader rejects it, naming it.
  EXPECT_NE(message_of([&] {
              parse_scenario(adaptive, "s.toml", {parse_override("controller.type=pd"),
                                                  parse_override("controller.dead_zone=0.1")});
            }).find("unknown key 'controller.dead_zone'"),
            std::string::npos);
  // A whole [controller] table given by an override is taken as it is.
  EXPECT_NE(message_of([&] {
              parse_scenario(adaptive, "s.toml",
                             {parse_override("controller={type = \"pd\", rho = 1}")});
            }).find("unknown key 'controller.rho'"),
            std::string::npos);
  // An unknown type drops nothing and is reported as such.
  EXPECT_NE(message_of([&] {
              parse_scenario(adaptive, "s.toml", {parse_override("controller.type=pid")});
            }).find("controller.type"),
            std::string::npos);
}

TEST(Overrides, UncertaintyKeysAreCheckedAgainstTheScenario) {
  EXPECT_NE(message_of([] { parse_scenario("[uncertainty]\n\"robot.mass\" = {normal = [1, 0.1]}\n", "u.toml"); })
                .find("u.toml:2:1 ([uncertainty] \"robot.mass\""),
            std::string::npos);
  EXPECT_NE(message_of([] { parse_scenario("[uncertainty]\n\"robot.m4\" = {normal = [-1, 0.1]}\n", "u.toml"); })
                .find("robot.m4 = -1.0: must be"),
            std::string::npos);
  const Scenario sc = parse_scenario("[uncertainty]\n\"robot.m4\" = {uniform = [0.2, 0.4]}\n", "u.toml");
  ASSERT_EQ(sc.uncertainty.entries.size(), 1u);
  EXPECT_EQ(sc.robot.m4, RobotParams{}.m4);  // the file's value, not a draw
}

}  // namespace
}  // namespace cpmsim
