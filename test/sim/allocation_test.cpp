// The simulation's hot path allocates nothing: a counting global operator new is armed after
// the Simulator is set up and disarmed after run() (or after stepping it by hand). Every
// controller, continuous and zero-order-hold control, a trajectory of each type, and a run ending
// on a safety stop.
#include <atomic>
#include <cstdint>
#include <cstddef>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "cpmsim/study/paper.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept { return operator new(size, t); }
// Over-aligned types (cpmsim's work structures are aligned to cache lines) go through the
// aligned forms.
void* operator new(std::size_t size, std::align_val_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace cpmsim {
namespace {

long allocations_during_run(Simulator& sim) {
  g_allocations.store(0);
  g_counting.store(true);
  const SimulationResult& r = sim.run();
  g_counting.store(false);
  EXPECT_GT(r.trace.size(), 1u);
  return g_allocations.load();
}

TEST(Allocation, CountingAllocatorSeesAllocations) {
  g_allocations.store(0);
  g_counting.store(true);
  auto* v = new std::vector<double>(100);
  g_counting.store(false);
  delete v;
  EXPECT_GE(g_allocations.load(), 2);  // the vector and its buffer: the oracle works
  // Over-aligned objects too.
  static_assert(alignof(cpmsim::DynamicsData) > alignof(std::max_align_t));
  g_allocations.store(0);
  g_counting.store(true);
  auto* d = new cpmsim::DynamicsData;
  g_counting.store(false);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d) % alignof(cpmsim::DynamicsData), 0u);
  delete d;
  EXPECT_EQ(g_allocations.load(), 1);
}

TEST(Allocation, WholeRunsAllocateNothingAfterSetUp) {
  const Model model;
  for (ControllerType type : kAllControllers) {
    for (double control_rate : {0.0, 1000.0}) {
      const Scenario sc = paper_scenario(type);
      SimulationOptions o = sc.simulation;
      o.control_rate = control_rate;
      Simulator sim(model, sc.trajectory, sc.controller, o);
      EXPECT_EQ(allocations_during_run(sim), 0) << controller_name(type) << " " << control_rate;
      // A second run of the same simulator reuses its trace.
      EXPECT_EQ(allocations_during_run(sim), 0) << controller_name(type) << " again";
    }
  }
  const std::vector<Eigen::Vector3d> pts{{0.6, 0.425, 0.3}, {0.5, 0.5, 0.3}, {0.45, 0.4, 0.35}};
  const Trajectory trajectories[] = {LineTrajectory{{0.6, 0.425, 0.3}, {0.45, 0.55, 0.35}, 1.5},
                                     WaypointTrajectory(pts, {1.0, 1.0})};
  for (const Trajectory& tr : trajectories) {
    Simulator sim(model, tr, ControllerParams{}, SimulationOptions{});
    EXPECT_EQ(allocations_during_run(sim), 0) << tr.type_name();
  }
}

// A real-time loop steps the simulator itself: reset() and every step() allocate nothing, held
// control at the paper's rate and at one tick per step.
TEST(Allocation, SteppingByHandAllocatesNothing) {
  const Model model;
  for (ControllerType type : kAllControllers) {
    for (double control_rate : {0.0, 1e4}) {
      const Scenario sc = paper_scenario(type);
      SimulationOptions o = sc.simulation;
      o.control_rate = control_rate;
      Simulator sim(model, sc.trajectory, sc.controller, o);
      sim.run();  // the first run may fault its pages in; none allocates
      g_allocations.store(0);
      g_counting.store(true);
      sim.reset();
      std::int64_t steps = 0;
      while (sim.step()) ++steps;
      g_counting.store(false);
      EXPECT_EQ(g_allocations.load(), 0) << controller_name(type) << " " << control_rate;
      EXPECT_EQ(steps, 40000);
      EXPECT_TRUE(sim.result().status.ok());
    }
  }
}

TEST(Allocation, SafetyStopAllocatesNothing) {
  const Model model;
  ControllerParams none;
  none.type = ControllerType::pd;
  none.kp.setZero();
  none.kd.setZero();
  SimulationOptions o;
  o.duration = 2.0;
  Simulator sim(model, CircleTrajectory{}, none, o);  // falls along +z to a singular limb
  EXPECT_EQ(allocations_during_run(sim), 0);
  EXPECT_FALSE(sim.result().status.ok());
}

}  // namespace
}  // namespace cpmsim
