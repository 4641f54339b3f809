// The journal of runs (tune, postures, compare): runs read back to their exact bits (NaN,
// infinities, subnormals, a stop's status and detail included), a line cut by a kill dropped and
// overwritten, a journal of another run or command refused with the file named and left as it
// was, the memo key moved by each thing tune and postures vary, and run_batch taking a job from
// the memo instead of simulating it. The commands resumed from it are tested end to end by
// test/cli/tune_journal_cli_test.sh and test/cli/compare_journal_cli_test.sh.
#include "cpmsim/study/journal.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/plant/plant.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {
// Named, so that the helpers collide with none of the other files of the unity build.
namespace run_journal_test {

namespace fs = std::filesystem;

struct TempFile {
  fs::path path;
  TempFile() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("cpmsim_run_journal_test_" + std::to_string(rd()) + ".partial");
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Metrics whose every field differs from every other and from 0, some not finite.
Metrics odd_metrics() {
  Metrics m;
  double v = 1.0 / 3.0;
  for (double* x : {&m.position_rsme, &m.velocity_rsme, &m.max_position_error_after_settle,
                    &m.peak_force, &m.saturated_fraction, &m.saturated_fraction_after_settle,
                    &m.force_step_after_settle, &m.chattering, &m.period}) {
    *x = v;
    v = std::nextafter(v * 1.7, 10.0);
  }
  for (ActuatorSizing& a : m.actuators) {
    for (double* x : {&a.peak_force, &a.rms_force, &a.peak_requested_force, &a.rms_requested_force,
                      &a.peak_speed, &a.peak_power, &a.positive_work, &a.net_work,
                      &a.positive_work_per_period, &a.net_work_per_period}) {
      *x = -v;
      v = v * 1.3 + 0.1;
    }
  }
  m.velocity_rsme = std::numeric_limits<double>::quiet_NaN();
  m.peak_force = std::numeric_limits<double>::infinity();
  m.actuators[2].net_work = std::numeric_limits<double>::denorm_min();
  m.samples = 4001;
  m.samples_after_settle = 3701;
  m.periods = 7;
  return m;
}

void expect_same(const Metrics& a, const Metrics& b) {
  EXPECT_TRUE(same_bits(a.position_rsme, b.position_rsme));
  EXPECT_TRUE(std::isnan(b.velocity_rsme));
  for (const auto& [u, v] :
       std::map<const char*, std::pair<double, double>>{
           {"max_e", {a.max_position_error_after_settle, b.max_position_error_after_settle}},
           {"peak", {a.peak_force, b.peak_force}},
           {"sat", {a.saturated_fraction, b.saturated_fraction}},
           {"sat_after", {a.saturated_fraction_after_settle, b.saturated_fraction_after_settle}},
           {"step", {a.force_step_after_settle, b.force_step_after_settle}},
           {"chattering", {a.chattering, b.chattering}},
           {"period", {a.period, b.period}}}) {
    EXPECT_TRUE(same_bits(v.first, v.second)) << u;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < sizing_names().size(); ++k) {
      EXPECT_TRUE(same_bits(sizing_value(a.actuators[i], k), sizing_value(b.actuators[i], k)))
          << "actuator " << i << " " << sizing_names()[k];
    }
  }
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.samples_after_settle, b.samples_after_settle);
  EXPECT_EQ(a.periods, b.periods);
}

// A memo that counts what run_batch asks and tells it.
class CountingMemo : public BatchMemo {
 public:
  BatchOutcome held;
  std::string held_key;
  mutable int asked = 0;
  int recorded = 0;
  bool find(const BatchJob& job, BatchOutcome& outcome) const override {
    ++asked;
    if (job_memo_key(job) != held_key) return false;
    outcome = held;
    return true;
  }
  void record(const BatchJob&, const BatchOutcome&) override { ++recorded; }
};

}  // namespace run_journal_test

namespace rjt = run_journal_test;

TEST(RunJournal, RunsReadBackToTheirExactBits) {
  rjt::TempFile f;
  BatchOutcome o;
  o.ran = true;
  o.metrics = rjt::odd_metrics();
  o.status.code = SimulationStatusCode::singular;
  o.status.time = 1.2345678901234567;
  o.status.limb = 2;
  o.status.position = Eigen::Vector3d(0.6, -0.0, 1e-300);
  o.status.singularity_measure = 0.0049999999999999;
  set_detail(o.status.detail, "a plant's message, with \"quotes\", commas,\ttabs");
  o.controller_evaluations = 160004;
  o.saturated_evaluations = 17;
  o.peak_requested_force = 120.00000000000001;
  CompareRun c;
  c.outcome.ran = true;
  c.outcome.status = "left_workspace";
  c.outcome.message = "limb 1 could not reach (0.1, 0.2, 0.3), line\nbreak";
  c.outcome.metrics = rjt::odd_metrics();
  c.outcome.health = "saturated+limit_cycle";
  c.outcome.peak_requested_force = -std::numeric_limits<double>::infinity();
  c.rms_force = 0.1 + 0.2;
  c.chattering = std::numeric_limits<double>::min();
  {
    RunJournal j("tune", "0123456789abcdef", "s.toml", f.path, false);
    j.record("a", batch_outcome_to_journal(o));
    j.record("7", compare_run_to_journal(c));
  }
  const RunJournal j("tune", "0123456789abcdef", "s.toml", f.path, true);
  ASSERT_EQ(j.resumed(), 2u);
  ASSERT_NE(j.find("a"), nullptr);
  EXPECT_EQ(j.find("b"), nullptr);
  const BatchOutcome r = batch_outcome_from_journal(*j.find("a"), j.where("a"));
  EXPECT_TRUE(r.ran);
  rjt::expect_same(o.metrics, r.metrics);
  EXPECT_EQ(r.status.code, o.status.code);
  EXPECT_TRUE(rjt::same_bits(r.status.time, o.status.time));
  EXPECT_EQ(r.status.limb, 2);
  EXPECT_TRUE(rjt::same_bits(r.status.position.y(), -0.0));
  EXPECT_TRUE(rjt::same_bits(r.status.position.z(), 1e-300));
  EXPECT_TRUE(rjt::same_bits(r.status.singularity_measure, o.status.singularity_measure));
  EXPECT_STREQ(r.status.detail.data(), o.status.detail.data());
  EXPECT_EQ(r.controller_evaluations, 160004);
  EXPECT_EQ(r.saturated_evaluations, 17);
  EXPECT_TRUE(rjt::same_bits(r.peak_requested_force, o.peak_requested_force));
  const CompareRun rc = compare_run_from_journal(*j.find("7"), j.where("7"));
  EXPECT_EQ(rc.outcome.status, c.outcome.status);
  EXPECT_EQ(rc.outcome.message, c.outcome.message);
  EXPECT_EQ(rc.outcome.health, c.outcome.health);
  rjt::expect_same(c.outcome.metrics, rc.outcome.metrics);
  EXPECT_TRUE(rjt::same_bits(rc.outcome.peak_requested_force, c.outcome.peak_requested_force));
  EXPECT_TRUE(rjt::same_bits(rc.rms_force, 0.1 + 0.2));
  EXPECT_TRUE(rjt::same_bits(rc.chattering, std::numeric_limits<double>::min()));
  // Every line of the file is one run: the message's line break and the tab are escaped.
  const std::string text = rjt::text_of(f.path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
}

TEST(RunJournal, ALineCutByAKillIsDroppedAndOverwritten) {
  rjt::TempFile f;
  BatchOutcome o;
  o.metrics = rjt::odd_metrics();
  {
    RunJournal j("postures", "00000000000000ff", "s.toml", f.path, false);
    j.record("a", batch_outcome_to_journal(o));
  }
  const std::string whole = rjt::text_of(f.path);
  { std::ofstream(f.path, std::ios::app) << "b\t{\"metric_val"; }
  {
    RunJournal j("postures", "00000000000000ff", "s.toml", f.path, true);
    EXPECT_EQ(j.resumed(), 1u);
    EXPECT_EQ(j.find("b"), nullptr);
    j.record("c", batch_outcome_to_journal(o));
  }
  const std::string after = rjt::text_of(f.path);
  EXPECT_EQ(after.substr(0, whole.size()), whole);
  EXPECT_EQ(after.substr(whole.size(), 2), "c\t");
  EXPECT_EQ(std::count(after.begin(), after.end(), '\n'), 4);
}

TEST(RunJournal, AJournalOfAnotherRunOrCommandIsRefusedAndKept) {
  rjt::TempFile f;
  { RunJournal j("tune", "1111111111111111", "s.toml", f.path, false); }
  const std::string before = rjt::text_of(f.path);
  try {
    RunJournal j("tune", "2222222222222222", "s.toml", f.path, true);
    ADD_FAILURE() << "another fingerprint was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(f.path.string() + ": a journal of another run"), std::string::npos)
        << e.what();
  }
  try {
    RunJournal j("compare", "1111111111111111", "s.toml", f.path, true);
    ADD_FAILURE() << "another command's journal was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a cpmsim journal of this command"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(rjt::text_of(f.path), before);
  // A malformed run names its line.
  { std::ofstream(f.path, std::ios::app) << "k\tnot json\n"; }
  try {
    RunJournal j("tune", "1111111111111111", "s.toml", f.path, true);
    ADD_FAILURE() << "a malformed line was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(f.path.string() + ":3: the run is not JSON"), std::string::npos)
        << e.what();
  }
}

TEST(RunJournal, TheMemoKeyMovesWithWhatTheSearchesVary) {
  const Scenario sc;
  const BatchJob base = job_from_scenario(sc);
  const std::string k = job_memo_key(base);
  EXPECT_EQ(job_memo_key(job_from_scenario(sc)), k);
  BatchJob j = base;
  j.controller.kp.x() = std::nextafter(j.controller.kp.x(), 1e9);
  EXPECT_NE(job_memo_key(j), k);
  j = base;
  j.controller.kd.z() += 1.0;
  EXPECT_NE(job_memo_key(j), k);
  j = base;
  j.controller.lambda.y() += 1.0;
  EXPECT_NE(job_memo_key(j), k);
  j = base;
  j.controller.type = ControllerType::pd;
  EXPECT_NE(job_memo_key(j), k);
  j = base;
  j.robot.posture = {1, 1, 1};
  EXPECT_NE(job_memo_key(j), k);
  j = base;
  j.options.stop_on_saturation = !j.options.stop_on_saturation;
  EXPECT_NE(job_memo_key(j), k);
  j = base;
  j.options.stop_if_error_after_settle_exceeds = 1e-3;
  EXPECT_NE(job_memo_key(j), k);
}

TEST(RunJournal, RunBatchTakesAJobFromTheMemo) {
  const Scenario sc = paper_scenario(ControllerType::pd_gravity);
  BatchJob a = job_from_scenario(sc);
  a.options.duration = 0.05;
  BatchJob b = a;
  b.controller.kp *= 2.0;
  rjt::CountingMemo memo;
  memo.held.metrics.position_rsme = 12345.0;  // no run gives this
  memo.held_key = job_memo_key(b);
  BatchOptions o;
  o.threads = 1;
  o.memo = &memo;
  const std::vector<BatchOutcome> out = run_batch({a, b}, o);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].ran && out[1].ran);
  EXPECT_EQ(out[1].metrics.position_rsme, 12345.0);
  EXPECT_LT(out[0].metrics.position_rsme, 1.0);
  EXPECT_EQ(memo.asked, 2);
  EXPECT_EQ(memo.recorded, 1);
  // Traces kept: the memo holds none, so every job runs.
  memo.asked = 0;
  const std::vector<BatchOutcome> traced = run_batch({b}, o, true);
  EXPECT_EQ(memo.asked, 0);
  EXPECT_LT(traced[0].metrics.position_rsme, 1.0);
}

}  // namespace
}  // namespace cpmsim
