// --set overrides: key paths, value lists, ranges, and parse_scenario with overrides (messages
// naming the override; an override equal to the same key written in the file).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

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
