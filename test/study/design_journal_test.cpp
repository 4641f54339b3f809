// The design search's journal: evaluations read back to their exact bits (NaN, infinities,
// subnormals included), a line cut by a kill dropped and overwritten, a journal of another
// search refused with the file named, and the fingerprint moved by every option that can change
// an evaluation or the search, by none of the others. The search resumed from it is tested end
// to end by test/cli/design_journal_cli_test.sh.
#include "cpmsim/study/design_journal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"

namespace cpmsim {
namespace {
// Named, so that the helpers collide with none of the other files of the unity build.
namespace design_journal_test {

namespace fs = std::filesystem;

struct TempFile {
  fs::path path;
  TempFile() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("cpmsim_design_journal_test_" + std::to_string(rd()) + ".partial");
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

DesignOptions options() {
  DesignOptions o;
  o.vary = {{"robot.L1", 0.35, 0.65}, {"robot.L2", 0.25, 0.5}};
  o.objectives = {DesignObjective::workspace_volume, DesignObjective::peak_force};
  o.population = 16;
  o.generations = 4;
  return o;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace design_journal_test

namespace djt = design_journal_test;

TEST(DesignJournal, EvaluationsReadBackToTheirExactBits) {
  djt::TempFile f;
  const Scenario sc;
  const DesignOptions o = djt::options();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<DesignEvaluation> written = {
      {{0.1, 1.0 / 3.0}, true, 0.0, {std::nextafter(1.7, 2.0), 39.982814988510341}},
      {{0.6, std::numeric_limits<double>::denorm_min()}, false, 0.125, {nan, nan}},
      {{std::nextafter(0.5, 1.0), 0.373}, true, 0.0, {inf, -0.0}},
  };
  {
    DesignJournal j(sc, o, f.path, false);
    EXPECT_EQ(j.resumed(), 0u);
    for (const DesignEvaluation& e : written) j.record(e);
  }
  DesignJournal j(sc, o, f.path, true);
  EXPECT_EQ(j.resumed(), written.size());
  for (const DesignEvaluation& e : written) {
    const DesignEvaluation* r = j.find(e.x);
    ASSERT_NE(r, nullptr);
    EXPECT_EQ(r->feasible, e.feasible);
    EXPECT_TRUE(djt::same_bits(r->violation, e.violation));
    ASSERT_EQ(r->objectives.size(), e.objectives.size());
    for (std::size_t k = 0; k < e.objectives.size(); ++k) {
      EXPECT_TRUE(djt::same_bits(r->objectives[k], e.objectives[k]) ||
                  (std::isnan(r->objectives[k]) && std::isnan(e.objectives[k])))
          << k << ": " << r->objectives[k] << " for " << e.objectives[k];
    }
  }
  // A design one ulp away is another design.
  EXPECT_EQ(j.find({0.1, std::nextafter(1.0 / 3.0, 1.0)}), nullptr);
  EXPECT_EQ(j.find({std::nextafter(0.5, 0.0), 0.373}), nullptr);
}

TEST(DesignJournal, ACutLineIsDroppedAndOverwritten) {
  djt::TempFile f;
  const Scenario sc;
  const DesignOptions o = djt::options();
  {
    DesignJournal j(sc, o, f.path, false);
    j.record({{0.4, 0.3}, true, 0.0, {1.5, 38.0}});
  }
  { std::ofstream(f.path, std::ios::app) << "0x1.999999999999ap-2,0x1.3"; }  // a kill mid-write
  {
    DesignJournal j(sc, o, f.path, true);
    EXPECT_EQ(j.resumed(), 1u);
    j.record({{0.45, 0.35}, true, 0.0, {1.75, 37.5}});
  }
  const std::string text = djt::text_of(f.path);
  EXPECT_EQ(text.find("0x1.3\n"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;  // first line, header, 2 rows
  DesignJournal j(sc, o, f.path, true);
  EXPECT_EQ(j.resumed(), 2u);
  ASSERT_NE(j.find({0.45, 0.35}), nullptr);
  EXPECT_EQ(j.find({0.45, 0.35})->objectives[1], 37.5);
  // Without resume the file is made again.
  DesignJournal fresh(sc, o, f.path, false);
  EXPECT_EQ(fresh.resumed(), 0u);
}

TEST(DesignJournal, AnotherSearchsJournalIsRefusedNamingTheFile) {
  djt::TempFile f;
  const Scenario sc;
  DesignOptions o = djt::options();
  { DesignJournal j(sc, o, f.path, false); }
  const std::string before = djt::text_of(f.path);
  o.seed = 2;
  try {
    DesignJournal j(sc, o, f.path, true);
    FAIL() << "a journal of seed 1 was read for seed 2";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(f.path.string() + ": a journal of another design search"), std::string::npos) << what;
  }
  EXPECT_EQ(djt::text_of(f.path), before);
  { std::ofstream(f.path, std::ios::trunc) << "x,y\n1,2\n"; }
  EXPECT_THROW(DesignJournal(sc, djt::options(), f.path, true), InputError);
}

TEST(DesignJournal, FingerprintFollowsWhatChangesTheSearchOnly) {
  const Scenario sc;
  const DesignOptions o = djt::options();
  const std::string base = design_fingerprint(sc, o);
  EXPECT_EQ(base.size(), 16u);
  const auto differs = [&](DesignOptions c) { return design_fingerprint(sc, c) != base; };
  DesignOptions c = o;
  c.seed = 2;
  EXPECT_TRUE(differs(c));
  c = o;
  c.vary[0].max = std::nextafter(0.65, 1.0);
  EXPECT_TRUE(differs(c));
  c = o;
  std::swap(c.objectives[0], c.objectives[1]);
  EXPECT_TRUE(differs(c));
  c = o;
  c.generations = 5;
  EXPECT_TRUE(differs(c));
  c = o;
  c.population = 20;
  EXPECT_TRUE(differs(c));
  c = o;
  c.resolution = 0.05;
  EXPECT_TRUE(differs(c));
  c = o;
  c.refine = 3;
  EXPECT_TRUE(differs(c));
  c = o;
  c.margin = 0.01;
  EXPECT_TRUE(differs(c));
  c = o;
  c.link2_density = 1.86;
  EXPECT_TRUE(differs(c));
  Scenario heavier = sc;
  heavier.robot.m4 += 0.1;
  EXPECT_NE(design_fingerprint(heavier, o), base);
  // The execution's options change no evaluation.
  c = o;
  c.threads = 7;
  c.progress = true;
  EXPECT_FALSE(differs(c));
}

}  // namespace
}  // namespace cpmsim
