// Batch runner: results independent of the thread count (bit for bit), every job run once,
// cancellation, and errors passed on.
#include "cpmsim/study/batch.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/progress.hpp"

namespace cpmsim {
namespace {

std::vector<BatchJob> gain_grid() {
  std::vector<BatchJob> jobs;
  for (double kp : {4000.0, 8000.0, 12000.0}) {
    for (ControllerType t : kAllControllers) {
      const Scenario sc = paper_scenario(t);
      BatchJob j = job_from_scenario(sc);
      if (t != ControllerType::computed_torque) j.controller.kp.setConstant(kp);
      j.options.duration = 1.0;
      jobs.push_back(j);
    }
  }
  return jobs;
}

TEST(Batch, BitIdenticalForOneAndTwoThreads) {
  const std::vector<BatchJob> jobs = gain_grid();
  BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const std::vector<BatchOutcome> a = run_batch(jobs, one, true);
  const std::vector<BatchOutcome> b = run_batch(jobs, two, true);
  ASSERT_EQ(a.size(), jobs.size());
  ASSERT_EQ(b.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    ASSERT_TRUE(a[i].ran && b[i].ran);
    EXPECT_EQ(std::memcmp(&a[i].metrics, &b[i].metrics, sizeof(Metrics)), 0) << i;
    ASSERT_EQ(a[i].trace.size(), b[i].trace.size());
    EXPECT_EQ(std::memcmp(a[i].trace.q.data(), b[i].trace.q.data(),
                          a[i].trace.size() * sizeof(Eigen::Vector3d)),
              0);
    EXPECT_EQ(a[i].peak_requested_force, b[i].peak_requested_force);
  }
  // And each equals the same run done alone.
  const Model model(jobs[5].robot);
  const SimulationResult alone =
      simulate(model, jobs[5].trajectory, jobs[5].controller, jobs[5].options);
  EXPECT_EQ(std::memcmp(&alone.metrics, &b[5].metrics, sizeof(Metrics)), 0);
}

TEST(Batch, ParallelForRunsEveryIndexOnce) {
  std::vector<std::atomic<int>> hits(1000);
  BatchOptions o;
  o.threads = 2;
  EXPECT_EQ(parallel_for(hits.size(), [&](std::size_t i) { hits[i].fetch_add(1); }, o), 1000u);
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(Batch, CancelStopsTakingJobs) {
  std::atomic<bool> cancel{false};
  BatchOptions o;
  o.threads = 2;
  o.cancel = &cancel;
  std::atomic<int> ran{0};
  const std::size_t n = parallel_for(
      100,
      [&](std::size_t i) {
        ran.fetch_add(1);
        if (i == 10) cancel.store(true);
      },
      o);
  EXPECT_LT(n, 100u);
  EXPECT_EQ(static_cast<int>(n), ran.load());
  cancel.store(true);
  const std::vector<BatchOutcome> out = run_batch(gain_grid(), o);
  for (const BatchOutcome& b : out) EXPECT_FALSE(b.ran);
}

TEST(Batch, RethrowsTheErrorOfTheLowestIndex) {
  BatchOptions o;
  o.threads = 2;
  EXPECT_THROW(parallel_for(50,
                            [](std::size_t i) {
                              if (i == 7 || i == 30) throw std::runtime_error(std::to_string(i));
                            },
                            o),
               std::runtime_error);
  try {
    o.threads = 1;
    parallel_for(50, [](std::size_t i) { if (i >= 7) throw std::runtime_error(std::to_string(i)); }, o);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "7");
  }
  // An invalid job surfaces as the InputError of its Simulator.
  std::vector<BatchJob> jobs = gain_grid();
  jobs[3].options.dt = -1.0;
  EXPECT_THROW(run_batch(jobs, o), InputError);
}

// The whole of what a stream received.
std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(Progress, CountsLabelsAndEstimates) {
  Progress p(nullptr);  // no stream: never draws
  EXPECT_FALSE(p.enabled());
  p.begin(10, "posture 1/8: tuning pd");
  p.advance(3);
  EXPECT_EQ(p.done(), 3u);
  EXPECT_EQ(p.total(), 10u);
  const std::string line = p.line();
  EXPECT_NE(line.find("  30%  3/10  posture 1/8: tuning pd  "), std::string::npos) << line;
  EXPECT_NE(line.find("[#########.....................]"), std::string::npos) << line;
  EXPECT_NE(line.find(" s left"), std::string::npos) << line;
  // A new estimate never drops below what is done; more jobs than estimated raise the total.
  p.set_total(2);
  EXPECT_EQ(p.total(), 3u);
  p.advance(2);
  EXPECT_EQ(p.total(), 5u);
  EXPECT_NE(p.line().find("100%  5/5"), std::string::npos) << p.line();
  EXPECT_NE(p.line().find("done in"), std::string::npos) << p.line();
}

TEST(Progress, DrawsOnlyOnATerminalOrWhenForced) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress quiet(f);  // a file is no terminal
    EXPECT_FALSE(quiet.enabled());
    quiet.begin(2, "x");
    quiet.advance(2);
  }
  EXPECT_EQ(contents(f), "");
  {
    Progress drawn(f, /*force=*/true);
    drawn.begin(2, "job");
    drawn.advance(2);
  }
  const std::string s = contents(f);
  std::fclose(f);
  EXPECT_EQ(s.front(), '\r');
  EXPECT_NE(s.find("100%  2/2  job  done in"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n');
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1);  // one line, ended once
}

TEST(Progress, BatchesAdvanceTheCommandsBar) {
  Progress p(nullptr);
  p.begin(7, "study");
  BatchOptions o;
  o.threads = 2;
  o.overall = &p;
  parallel_for(4, [](std::size_t) {}, o);
  parallel_for(3, [](std::size_t) {}, o);
  EXPECT_EQ(p.done(), 7u);
  EXPECT_EQ(p.total(), 7u);
}

}  // namespace
}  // namespace cpmsim
