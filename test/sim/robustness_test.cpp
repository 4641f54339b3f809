// Robustness at the edges of the input, beyond scenario_test's table of bad values: number
// literals beyond double and int64, run plans whose step count overflows int64, bytes that are
// not text, TOML structures the reader does not expect, odd files; inputs that must be accepted
// despite an unusual spelling (CRLF, BOM, quoted keys, hex integers, non-ASCII comments); and
// the cost of a validation, bounded whatever the durations and steps.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define CPMSIM_INSTRUMENTED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define CPMSIM_INSTRUMENTED 1
#endif
#endif

namespace cpmsim {
namespace {

namespace fs = std::filesystem;

// The message of the InputError that parse_scenario(text, source) throws, or a failure.
::testing::AssertionResult RejectedWith(const std::string& text,
                                        const std::vector<std::string>& pieces,
                                        const std::string& source = "sc.toml") {
  try {
    (void)parse_scenario(text, source);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    std::string missing;
    if (msg.rfind(source, 0) != 0) missing += "\n    does not start with the source name";
    for (const std::string& p : pieces) {
      if (msg.find(p) == std::string::npos) missing += "\n    missing: \"" + p + "\"";
    }
    if (missing.empty()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "message: " << msg << missing;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw something other than InputError: " << e.what();
  }
  return ::testing::AssertionFailure() << "accepted";
}

struct EdgeInput {
  const char* name;
  std::string toml;
  std::vector<std::string> pieces;
};

std::ostream& operator<<(std::ostream& os, const EdgeInput& b) { return os << b.name; }

std::string Repeated(const std::string& piece, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += piece;
  return s;
}

std::string Nested(int depth) {
  return "[controller]\nkp = " + std::string(static_cast<std::size_t>(depth), '[') + "1" +
         std::string(static_cast<std::size_t>(depth), ']') + "\n";
}

// Kinds: numbers beyond double or int64 and other extreme numbers; run plans at and beyond the
// limits of 1e7 samples and 4e9 RK4 steps (int64 overflow of samples x steps); values of a TOML
// type with no meaning here (dates, times, booleans); TOML structures (duplicate or repeated
// tables, inline tables, dotted keys, nesting); bytes that are not valid text.
const std::vector<EdgeInput>& EdgeInputs() {
  static const std::vector<EdgeInput> cases = {
      // Numbers beyond double and int64: TOML cannot represent them (TOML 1.0: 64-bit integers,
      // IEEE 754 binary64 floats).
      {"float_beyond_double", "[robot]\nL1 = 1e400\n", {"sc.toml:2:", "invalid TOML", "1e400"}},
      {"negative_float_beyond_double", "[simulation]\ndt = -1e400\n",
       {"sc.toml:2:", "invalid TOML", "1e400"}},
      {"integer_beyond_int64", "[robot]\nL1 = 99999999999999999999\n",
       {"sc.toml:2:", "invalid TOML", "99999999999999999999"}},
      {"negative_integer_beyond_int64", "[controller]\nkp = -99999999999999999999\n",
       {"sc.toml:2:", "invalid TOML", "99999999999999999999"}},
      {"integer_beyond_int64_in_array", "[robot]\nposture = [1, 99999999999999999999, 1]\n",
       {"sc.toml:2:", "invalid TOML"}},
      // Extreme but representable numbers.
      // L1 = 2^63 - 1 m: |L1 - L2| ~ 9.2e18 m exceeds every reach the circle needs (~0.44 m).
      {"int64_max_length", "[robot]\nL1 = 9223372036854775807\n",
       {"sc.toml", "trajectory", "t = 0", "outside the workspace", "L1 + L2"}},
      {"int64_max_posture", "[robot]\nposture = [9223372036854775807, -1, -1]\n",
       {"sc.toml:2:12:", "robot.posture[0] = 9223372036854775807", "+1 or -1"}},
      {"int64_min_posture", "[robot]\nposture = [1, -9223372036854775808, -1]\n",
       {"sc.toml:2:15:", "robot.posture[1] = -9223372036854775808", "+1 or -1"}},
      // A sample period of 1.08e-19 s is shorter than dt = 1e-4 s.
      {"int64_max_sample_rate", "[simulation]\nsample_rate = 9223372036854775807\n",
       {"sc.toml:1:1:", "simulation.dt", "larger than the sample period"}},
      // 1e-3 s / 5e-324 s is no integer a double can hold.
      {"subnormal_dt", "[simulation]\ndt = 5e-324\n",
       {"sc.toml:", "simulation.sample_rate", "multiple", "dt"}},
      {"negative_zero_dt", "[simulation]\ndt = -0.0\n",
       {"sc.toml:2:6:", "simulation.dt = -0.0", "> 0"}},
      {"largest_double_duration", "[simulation]\nduration = 1.7976931348623157e308\n",
       {"sc.toml:2:12:", "simulation.duration"}},
      {"largest_double_sample_rate", "[simulation]\nsample_rate = 1.7976931348623157e308\n",
       {"sc.toml:", "simulation.dt", "sample period"}},
      // Run plans. 10000 s at dt = 1e-15 s: 1e19 RK4 steps, beyond int64 (9.2e18) and the 4e9 limit.
      {"steps_overflow_int64", "[simulation]\ndt = 1e-15\nsample_rate = 1\nduration = 10000\n",
       {"sc.toml:4:12:", "simulation.duration = 10000", "limits", "4000000000 steps"}},
      // 4001 s at dt = 1e-6 s: 4.001e9 steps, one sample period past the limit.
      {"steps_just_over_limit", "[simulation]\ndt = 1e-6\nsample_rate = 1\nduration = 4001\n",
       {"sc.toml:4:12:", "simulation.duration = 4001", "limits"}},
      // 1e7 s at 1 Hz: 1e7 + 1 samples, one past the limit.
      {"samples_just_over_limit",
       "[simulation]\ndt = 1e-4\nsample_rate = 1\nduration = 10000000\n",
       {"sc.toml:4:12:", "simulation.duration", "10000001 samples", "limits"}},
      // TOML types with no meaning here.
      {"date_where_number", "[simulation]\ndt = 1979-05-27\n",
       {"sc.toml:2:6:", "simulation.dt = 1979-05-27", "expected a number"}},
      {"time_where_number", "[robot]\nL1 = 07:32:00\n",
       {"sc.toml:2:6:", "robot.L1 = 07:32:00", "expected a number"}},
      {"datetime_where_string", "[trajectory]\ntype = 1979-05-27T07:32:00Z\n",
       {"sc.toml:2:8:", "trajectory.type", "expected a string"}},
      {"bool_in_posture", "[robot]\nposture = [true, -1, -1]\n",
       {"sc.toml:2:12:", "robot.posture[0] = true", "+1 or -1"}},
      {"array_where_string", "[controller]\ntype = [\"pd\"]\n",
       {"sc.toml:2:8:", "controller.type", "expected a string"}},
      // TOML structures.
      {"duplicate_table", "[robot]\nL1 = 0.5\n[robot]\nL2 = 0.4\n", {"sc.toml:3:", "invalid TOML"}},
      {"array_of_tables", "[[robot]]\nL1 = 0.5\n", {"sc.toml:1:", "robot", "expected a table"}},
      {"inline_table_unknown_key", "robot = { L1 = 0.5, l3 = 1 }\n",
       {"sc.toml:1:21:", "robot.l3", "L1", "posture"}},
      {"inline_table_bad_value", "simulation = { dt = -1 }\n",
       {"sc.toml:1:21:", "simulation.dt = -1", "> 0"}},
      {"dotted_unknown_key", "simulation.step = 1e-4\n", {"sc.toml:1:12:", "simulation.step", "dt"}},
      {"nested_arrays_as_gain", Nested(5), {"sc.toml:2:6:", "controller.kp", "array of 3 numbers"}},
      {"nesting_beyond_toml_limit", Nested(300), {"sc.toml:2:", "invalid TOML"}},
      {"nested_point", "[trajectory]\ntype = \"waypoints\"\n"
                       "points = [[[0.5, 0.35, 0.3]], [0.5, 0.5, 0.3]]\nsegment_duration = 1\n",
       {"sc.toml:3:11:", "trajectory.points[0]", "array of 3 numbers"}},
      {"empty_points", "[trajectory]\ntype = \"waypoints\"\npoints = []\nsegment_duration = 1\n",
       {"sc.toml:3:10:", "trajectory.points", "at least 2"}},
      {"unterminated_string", "[controller]\ntype = \"pd\n", {"sc.toml:2:", "invalid TOML"}},
      {"unterminated_array", "[trajectory]\ncenter = [0.4, 0.4, 0.3\n[robot]\n",
       {"sc.toml:3:", "invalid TOML"}},
      {"key_without_value", "[robot]\nL1 =\n", {"sc.toml:2:", "invalid TOML"}},
      {"value_without_key", "[robot]\n= 0.5\n", {"sc.toml:2:1:", "invalid TOML"}},
      // Bytes that are not valid text.
      {"nul_byte_in_value", std::string("[robot]\nL1 = 0.5\0\n", 18),
       {"sc.toml:2:9:", "invalid TOML"}},
      {"nul_byte_first", std::string("\0[robot]\n", 9), {"sc.toml:1:1:", "invalid TOML"}},
      {"control_character", "[robot]\nL1 = 0.5\x01\n", {"sc.toml:2:9:", "invalid TOML"}},
      {"invalid_utf8_in_comment", "[robot]\nL1 = 0.5 # \xff\xfe\n", {"sc.toml:2:", "invalid TOML"}},
      {"truncated_utf8", "[controller]\ntype = \"pd\xc3\"\n", {"sc.toml:2:", "invalid TOML"}},
      {"lone_carriage_return", "[robot]\rL1 = 0.5\n", {"sc.toml:1:", "invalid TOML"}},
      {"non_ascii_string_value", "[controller]\ntype = \"p\xc3\xa9\"\n",
       {"sc.toml:2:8:", "controller.type", "p\xc3\xa9", "computed_torque"}},
      // Arrays echoed in messages, as written: floats below 1 (toml++ 3.3.0's own printer has
      // undefined behaviour on them), the most negative int64, nested arrays and tables.
      {"echo_small_floats", "[trajectory]\ncenter = [0.4, 0.005]\n",
       {"sc.toml:2:10:", "trajectory.center = [0.4, 0.005]: expected an array of 3 numbers"}},
      {"echo_one_point", "[trajectory]\ntype = \"waypoints\"\npoints = [[1.405, 0.005, 3]]\n"
                         "segment_duration = 1\n",
       {"sc.toml:3:10:", "trajectory.points = [[1.405, 0.005, 3]]: expected an array of at least 2"}},
      {"echo_int64_min", "[robot]\nposture = [-9223372036854775808]\n",
       {"sc.toml:2:11:", "robot.posture = [-9223372036854775808]: expected an array of 3 entries"}},
      {"echo_table_in_array", "[controller]\nkp = [1, { x = 2 }]\n",
       {"sc.toml:2:6:", "controller.kp = [1, (a table)]: expected an array of 3 numbers"}},
      {"echo_long_array", "[robot]\ngravity = [" + Repeated("0.123456789, ", 12) + "1]\n",
       {"sc.toml:2:11:", "robot.gravity = [0.123456789, 0.123456789, ",
        "...: expected an array of 3 numbers"}},
  };
  return cases;
}

class EdgeScenario : public ::testing::TestWithParam<EdgeInput> {};

TEST_P(EdgeScenario, ThrowsInputErrorNamingTheInput) {
  EXPECT_TRUE(RejectedWith(GetParam().toml, GetParam().pieces));
}

INSTANTIATE_TEST_SUITE_P(Table, EdgeScenario, ::testing::ValuesIn(EdgeInputs()),
                         [](const ::testing::TestParamInfo<EdgeInput>& info) {
                           return std::string(info.param.name);
                         });

TEST(EdgeScenarioTable, NamesAreUnique) {
  std::set<std::string> names;
  for (const EdgeInput& b : EdgeInputs()) EXPECT_TRUE(names.insert(b.name).second) << b.name;
}

// Random bytes: never anything but an InputError that names the source (seeded, 200 inputs).
TEST(BinaryInput, RandomBytesAreRejectedAsInvalidToml) {
  std::mt19937 rng(20240607);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(20, 400);
  for (int i = 0; i < 200; ++i) {
    std::string text(static_cast<std::size_t>(length(rng)), '\0');
    for (char& c : text) {
      // No lead byte of a 2- or 3-byte UTF-8 sequence: toml++ 3.3.0 has undefined behaviour on
      // some code points below U+FFFF outside strings and comments (docs/testing.md, "Fuzzing and
      // sanitizers"), which the sanitizer build would report.
      do {
        c = static_cast<char>(byte(rng));
      } while (static_cast<unsigned char>(c) >= 0xC2 && static_cast<unsigned char>(c) <= 0xEF);
    }
    SCOPED_TRACE(i);
    EXPECT_TRUE(RejectedWith(text, {"bin.toml:"}, "bin.toml"));
  }
}

// A value far longer than a line is echoed shortened, so that the message stays readable.
TEST(LongInput, HugeStringValueGivesAShortMessage) {
  const std::string text = "[controller]\ntype = \"" + std::string(100000, 'x') + "\"\n";
  try {
    (void)parse_scenario(text, "sc.toml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_LT(msg.size(), 1000u) << msg.substr(0, 300);
    EXPECT_NE(msg.find("sc.toml:2:8:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("controller.type"), std::string::npos) << msg;
  }
}

// ---------------------------------------------------------------------------------------------
// Accepted despite an unusual spelling: TOML 1.0 allows each of these.

TEST(OddSpelling, CrlfLineEndings) {
  EXPECT_DOUBLE_EQ(parse_scenario("[robot]\r\nL1 = 0.55\r\n", "sc.toml").robot.L1, 0.55);
  // Lines are still counted right.
  EXPECT_TRUE(RejectedWith("[robot]\r\nL2 = 0.4\r\nL1 = -0.5\r\n", {"sc.toml:3:6:", "robot.L1"}));
}

TEST(OddSpelling, Utf8ByteOrderMark) {
  EXPECT_DOUBLE_EQ(parse_scenario("\xEF\xBB\xBF[robot]\nL1 = 0.55\n", "sc.toml").robot.L1, 0.55);
  EXPECT_TRUE(RejectedWith("\xEF\xBB\xBF[robot]\nL1 = -0.5\n", {"sc.toml:2:6:", "robot.L1"}));
}

TEST(OddSpelling, QuotedKeysAndHeaders) {
  const Scenario sc = parse_scenario("[\"robot\"]\n\"L1\" = 0.55\n'L2' = 0.4\n", "sc.toml");
  EXPECT_DOUBLE_EQ(sc.robot.L1, 0.55);
  EXPECT_DOUBLE_EQ(sc.robot.L2, 0.4);
}

TEST(OddSpelling, IntegerAndFloatForms) {
  const Scenario sc = parse_scenario(
      "[robot]\nposture = [0x1, -1, -1]\nL1 = 5e-1\nL2 = 0.373_0\n"
      "[simulation]\nsample_rate = 1_000\ndt = 1E-4\n",
      "sc.toml");
  EXPECT_EQ(sc.robot.posture, (Posture{1, -1, -1}));
  EXPECT_DOUBLE_EQ(sc.robot.L1, 0.5);
  EXPECT_DOUBLE_EQ(sc.robot.L2, 0.373);
  EXPECT_DOUBLE_EQ(sc.simulation.sample_rate, 1000.0);
  EXPECT_DOUBLE_EQ(sc.simulation.dt, 1e-4);
  // A leading + is allowed in decimal; hexadecimal, octal and binary have no sign.
  EXPECT_EQ(parse_scenario("[robot]\nposture = [+1, -1, 0o1]\n", "sc.toml").robot.posture,
            (Posture{1, -1, 1}));
  EXPECT_TRUE(RejectedWith("[robot]\nposture = [-0x1, -1, -1]\n", {"sc.toml:2:", "invalid TOML"}));
}

TEST(OddSpelling, InlineTablesAndDottedKeys) {
  const Scenario sc = parse_scenario(
      "robot = { L1 = 0.55, posture = [-1, 1, -1] }\ntrajectory.radius = 0.15\n", "sc.toml");
  EXPECT_DOUBLE_EQ(sc.robot.L1, 0.55);
  EXPECT_EQ(sc.robot.posture, (Posture{-1, 1, -1}));
  const auto* c = std::get_if<CircleTrajectory>(&sc.trajectory.variant());
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->radius, 0.15);
}

TEST(OddSpelling, NonAsciiComments) {
  // An em dash, a theta, a degree sign and a CJK ideograph, all in comments.
  EXPECT_DOUBLE_EQ(parse_scenario("# r = 0.175 m \xE2\x80\x94 paper, Section 5.1\n[robot]\n"
                                  "L1 = 0.55 # \xCE\xB8" "11 in \xC2\xB0, \xE8\xBE\xBA\n",
                                  "sc.toml")
                       .robot.L1,
                   0.55);
}

// The largest plan the limits allow (4e9 RK4 steps, the message's "exceed" being strict) is
// accepted; one sample period more is not (steps_just_over_limit above).
TEST(RunPlanLimits, ExactlyTheStepLimitIsAccepted) {
  const Scenario sc =
      parse_scenario("[simulation]\ndt = 1e-6\nsample_rate = 1\nduration = 4000\n", "sc.toml");
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  EXPECT_EQ(plan.total_steps, 4'000'000'000);
  EXPECT_EQ(plan.samples, 4001u);
}

// ---------------------------------------------------------------------------------------------
// Files

class RobustnessDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("cpmsim_robustness_test_") + info->name() + "_" +
            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void Write(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
  }
  // The message of load_scenario's InputError, or "<no throw>".
  static std::string LoadError(const fs::path& p) {
    try {
      (void)load_scenario(p);
    } catch (const InputError& e) {
      return e.what();
    }
    return "<no throw>";
  }
  fs::path dir_;
};

using ScenarioFile = RobustnessDir;

// docs/scenario.md: every key is optional and defaults to the paper's value; scenarios/paper_circle.toml
// spells out every default. An empty file is therefore the paper's scenario.
TEST_F(ScenarioFile, EmptyFileIsThePapersScenario) {
  const fs::path p = dir_ / "empty.toml";
  Write(p, "");
  nlohmann::json empty = scenario_to_json(load_scenario(p));
  nlohmann::json paper =
      scenario_to_json(load_scenario(fs::path(CPMSIM_SOURCE_DIR) / "scenarios/paper_circle.toml"));
  empty.erase("source");
  paper.erase("source");
  EXPECT_EQ(empty, paper);
}

TEST_F(ScenarioFile, BinaryFileIsInvalidToml) {
  const fs::path p = dir_ / "binary.toml";
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes.push_back(static_cast<char>(i));
  Write(p, bytes);
  const std::string msg = LoadError(p);
  EXPECT_EQ(msg.rfind(p.string() + ":1:", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid TOML"), std::string::npos) << msg;
}

TEST_F(ScenarioFile, PathThroughARegularFile) {
  const fs::path file = dir_ / "file.toml";
  Write(file, "[robot]\n");
  const fs::path p = file / "inner.toml";
  const std::string msg = LoadError(p);
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST_F(ScenarioFile, SymlinkLoop) {
  const fs::path p = dir_ / "loop.toml";
  fs::create_symlink(p, p);
  const std::string msg = LoadError(p);
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST_F(ScenarioFile, DanglingSymlink) {
  const fs::path p = dir_ / "dangling.toml";
  fs::create_symlink(dir_ / "no_such_target.toml", p);
  const std::string msg = LoadError(p);
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("no such file"), std::string::npos) << msg;
}

TEST_F(ScenarioFile, EmptyPath) {
  const std::string msg = LoadError(fs::path());
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

// ---------------------------------------------------------------------------------------------
// The cost of a validation, counted: check_trajectory evaluates every RK4 step time, thinned to
// kMaxTrajectoryChecks / (evaluation weight x models) + the end, and a periodic motion over its
// first period only. The time this takes is measured by BM_ValidateScenario (bench/), and the
// fuzzer fails any input slower than 25 times the paper's scenario.

// The points that validation evaluates for the scenario as read.
std::int64_t PointsChecked(const std::string& toml) {
  return check_scenario_trajectory(parse_scenario(toml, "sc.toml"));
}

std::string FourierOf(int harmonics, double base_frequency, int periods) {
  // Small coefficients that meet the rest constraints: sum_l a_il = 0 (the last one takes
  // -(N - 1) a) and sum_l l b_il = 0 (b = 0).
  std::string a = "[", b = "[";
  for (int i = 0; i < 3; ++i) {
    a += i ? ", [" : "[";
    b += i ? ", [" : "[";
    for (int l = 0; l < harmonics; ++l) {
      a += (l ? ", " : "") + std::string(l + 1 < harmonics ? "0.0005" : std::to_string(-0.0005 * (harmonics - 1)));
      b += l ? ", 0" : "0";
    }
    a += "]";
    b += "]";
  }
  return "[trajectory]\ntype = \"fourier\"\ncenter = [0.45, 0.42, 0.35]\nbase_frequency = " +
         std::to_string(base_frequency) + "\nperiods = " + std::to_string(periods) +
         "\na = " + a + "]\nb = " + b + "]\n";
}

TEST(ValidationCost, PointsBoundedWhateverTheStepCount) {
  struct Plan {
    const char* what;
    std::string toml;
    std::int64_t expected;  // the points the rule above gives
  };
  const std::int64_t n = kMaxTrajectoryChecks;
  for (const Plan& p : {
           // The paper's scenario: 4 s at 1e-4 s, every one of its 40001 step times + the end.
           Plan{"the paper's scenario", "", 40001 + 1},
           // Just under twice 200000 steps: the stride rounds up to 2, 200000 points + the end.
           Plan{"399999 steps", "[trajectory]\nduration = 39.9999\n[simulation]\nsample_rate = 10000\n",
                200000 + 1},
           Plan{"4e6 steps", "[trajectory]\nduration = 400\n", n + 1 + 1},
           Plan{"7999999 steps", "[simulation]\ndt = 1e-5\nsample_rate = 100000\nduration = 79.99999\n",
                200000 + 1},
           Plan{"3.9996e9 steps", "[simulation]\ndt = 1e-5\nsample_rate = 250\nduration = 39996\n",
                200001 + 1},  // stride 19998, which divides 3.9996e9
           Plan{"4e9 steps, waypoints",
                "[trajectory]\ntype = \"waypoints\"\npoints = [[0.5, 0.35, 0.3], [0.5, 0.5, 0.3], "
                "[0.35, 0.5, 0.3]]\nsegment_duration = 2000\n[simulation]\ndt = 1e-6\n"
                "sample_rate = 1\n",
                n + 1 + 1},
           // A plant with other lengths: both robots at each point, so half the points.
           Plan{"4e6 steps, plant's own lengths", "[trajectory]\nduration = 400\n[plant]\nL1 = 0.49\n",
                n / 2 + 1 + 1},
           // A plant differing only in masses has the model's reach: one robot checked.
           Plan{"4e6 steps, heavier plant", "[trajectory]\nduration = 400\n[plant]\nm4 = 1.3\n",
                n + 1 + 1},
           // 20 harmonics weigh 4: 50000 points of one period (100 s, 1e6 steps: stride 20).
           Plan{"fourier, 20 harmonics, 1e6 steps", FourierOf(20, 0.01, 1), 50000 + 1 + 1},
           // ... and a quarter of that with a plant of other lengths.
           Plan{"fourier, 20 harmonics, plant's own lengths",
                FourierOf(20, 0.01, 1) + "[plant]\nL1 = 0.49\n", 25000 + 1 + 1},
           // 1000 periods of 1 s: the first period only, each of its 10001 step times.
           Plan{"fourier, 1000 periods", FourierOf(2, 1.0, 1000), 10001 + 1},
       }) {
    SCOPED_TRACE(p.what);
    EXPECT_EQ(PointsChecked(p.toml), p.expected);
  }
}

// A periodic motion checked over its first period is checked everywhere: a point of any later
// period is the same point of the first (the series is periodic to rounding).
TEST(ValidationCost, FourierPeriodsRepeatTheFirst) {
  const Scenario sc = parse_scenario(FourierOf(5, 2.0, 7), "sc.toml");
  const auto& f = std::get<FourierTrajectory>(sc.trajectory.variant());
  for (double t : {0.013, 0.1, 0.25, 0.377, 0.4999}) {
    for (int k = 1; k < 7; ++k) {
      const TrajectoryPoint a = f.at(t), b = f.at(t + 0.5 * k);
      EXPECT_LT((a.q - b.q).norm(), 1e-13);
      EXPECT_LT((a.qd - b.qd).norm(), 1e-12);
      EXPECT_LT((a.qdd - b.qdd).norm(), 1e-10);
    }
  }
}

// [uncertainty]: however many entries, the ones that move the reach are checked together at
// their centres (and a centre that leaves the workspace is rejected, naming them).
TEST(ValidationCost, UncertaintyCentresCheckedTogether) {
  const std::string base = "[trajectory]\nradius = 0.1\n[uncertainty]\n";
  EXPECT_NO_THROW(parse_scenario(base + "\"trajectory.radius\" = {uniform = [0.1, 0.2]}\n"
                                        "\"robot.m4\" = {uniform = [0.2, 0.4]}\n"
                                        "\"plant.L1\" = {uniform = [0.49, 0.51]}\n",
                                 "sc.toml"));
  // radius 0.6 at the midpoint leaves the workspace (the paper's circle has 0.175 m).
  try {
    parse_scenario(base + "\"trajectory.radius\" = {uniform = [0.1, 1.1]}\n"
                          "\"robot.m4\" = {uniform = [0.2, 0.4]}\n",
                   "sc.toml");
    FAIL() << "a centre outside the workspace must be rejected";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("sc.toml:", 0), 0u) << msg;
    EXPECT_NE(msg.find("\"trajectory.radius\" = 0.6"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("robot.m4\" ="), std::string::npos) << msg;  // masses do not move it
    EXPECT_NE(msg.find("outside the workspace"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace cpmsim
