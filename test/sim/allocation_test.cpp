// The simulation's hot path allocates nothing: a counter of heap allocations is armed after the
// Simulator is set up and disarmed after run() (or after stepping it by hand). Every controller,
// continuous and zero-order-hold control, a trajectory of each type, and a run ending on a
// safety stop.
//
// The counter sees both ways onto the heap: all forms of operator new and new[] (plain, nothrow,
// aligned, aligned nothrow), replaced here, and the C allocation functions (malloc, calloc,
// realloc, reallocarray, aligned_alloc, posix_memalign, memalign, valloc, pvalloc), interposed
// in this executable and forwarded to glibc's own allocator (__libc_malloc and its siblings).
// Eigen's dynamic matrices, for one, allocate through std::malloc, not operator new. Each
// allocation is counted once: operator new takes its memory from glibc directly, not through
// the counted malloc.
//
// Under AddressSanitizer the C functions must stay ASan's (memory taken from glibc behind its
// back would reach ASan's free), so nothing is interposed: operator new takes its memory from
// ASan's malloc, and a malloc hook of the sanitizer's allocator, which sees every allocation of
// the program whichever function made it, does the counting instead.
#include <atomic>
#include <cmath>
#include <cerrno>
#include <cstdint>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>

#include <malloc.h>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "cpmsim/control/anfis.hpp"
#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif

#include "cpmsim/study/paper.hpp"
#include "cpmsim/sim/lanes.hpp"
#include "cpmsim/sim/simulation.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define CPMSIM_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CPMSIM_ASAN 1
#endif
#endif
#ifndef CPMSIM_ASAN
#define CPMSIM_ASAN 0
#endif

namespace {
// Constant-initialised: the C functions below run before any dynamic initialisation.
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

inline void count_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

#if CPMSIM_ASAN
// From <sanitizer/allocator_interface.h>, which gcc does not install.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void* p, std::size_t size),
    void (*free_hook)(const volatile void* p));
namespace {
void on_sanitizer_malloc(const volatile void*, std::size_t) { count_allocation(); }
void on_sanitizer_free(const volatile void*) {}
const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(&on_sanitizer_malloc, &on_sanitizer_free);
}  // namespace
#else
// glibc's allocator under its exported internal names (GLIBC_2.2.5).
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t n, std::size_t size) noexcept;
void* __libc_realloc(void* p, std::size_t size) noexcept;
void __libc_free(void* p) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;
void* __libc_valloc(std::size_t size) noexcept;
void* __libc_pvalloc(std::size_t size) noexcept;

void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(p, size);
}
void* reallocarray(void* p, std::size_t n, std::size_t size) noexcept {
  count_allocation();
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  return __libc_realloc(p, bytes);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  if (alignment == 0 || alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) {
    return EINVAL;
  }
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_valloc(size);
}
void* pvalloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_pvalloc(size);
}
}  // extern "C"
#endif

namespace {
// Memory for operator new. Outside ASan it is uncounted and operator new counts itself; under
// ASan the sanitizer's hook counts it.
inline void count_operator_new() {
#if !CPMSIM_ASAN
  count_allocation();
#endif
}
void* raw_malloc(std::size_t size) {
#if CPMSIM_ASAN
  return std::malloc(size);
#else
  return __libc_malloc(size);
#endif
}
void* raw_aligned(std::size_t alignment, std::size_t size) {
#if CPMSIM_ASAN
  return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
#else
  return __libc_memalign(alignment, size);
#endif
}
// Not inlined: gcc would otherwise see operator new's memory reach std::free and warn
// (-Wmismatched-new-delete), although both ends are ours.
[[gnu::noinline]] void raw_free(void* p) {
#if CPMSIM_ASAN
  std::free(p);
#else
  __libc_free(p);
#endif
}
}  // namespace

void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_operator_new();
  return raw_malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size) {
  if (void* p = operator new(size, std::nothrow)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept { return operator new(size, t); }
// Over-aligned types (cpmsim's work structures are aligned to cache lines) go through the
// aligned forms.
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  count_operator_new();
  return raw_aligned(static_cast<std::size_t>(align), size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t align) {
  if (void* p = operator new(size, align, std::nothrow)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void* operator new[](std::size_t size, std::align_val_t align, const std::nothrow_t& t) noexcept {
  return operator new(size, align, t);
}
void operator delete(void* p) noexcept { raw_free(p); }
void operator delete[](void* p) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t) noexcept { raw_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { raw_free(p); }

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

// The allocations counted while f runs.
template <class F>
long allocations_in(F&& f) {
  g_allocations.store(0);
  g_counting.store(true);
  f();
  g_counting.store(false);
  return g_allocations.load();
}

// Results go out through volatile objects and the C functions are called through volatile
// pointers, so that the compiler can neither drop an allocation nor see which function it calls.
void* volatile g_sink = nullptr;

bool aligned_to(const void* p, std::size_t a) {
  return reinterpret_cast<std::uintptr_t>(p) % a == 0;
}

TEST(Allocation, CountingAllocatorSeesEveryFormOfOperatorNew) {
  constexpr std::align_val_t a64{64};
  EXPECT_EQ(allocations_in([] { g_sink = ::operator new(24); }), 1);
  ::operator delete(g_sink);
  EXPECT_EQ(allocations_in([] { g_sink = ::operator new[](24); }), 1);
  ::operator delete[](g_sink);
  EXPECT_EQ(allocations_in([] { g_sink = ::operator new(24, std::nothrow); }), 1);
  ::operator delete(g_sink, std::nothrow);
  EXPECT_EQ(allocations_in([] { g_sink = ::operator new[](24, std::nothrow); }), 1);
  ::operator delete[](g_sink, std::nothrow);
  EXPECT_EQ(allocations_in([&] { g_sink = ::operator new(24, a64); }), 1);
  EXPECT_TRUE(aligned_to(g_sink, 64));
  ::operator delete(g_sink, a64);
  EXPECT_EQ(allocations_in([&] { g_sink = ::operator new[](24, a64); }), 1);
  EXPECT_TRUE(aligned_to(g_sink, 64));
  ::operator delete[](g_sink, a64);
  EXPECT_EQ(allocations_in([&] { g_sink = ::operator new(24, a64, std::nothrow); }), 1);
  EXPECT_TRUE(aligned_to(g_sink, 64));
  ::operator delete(g_sink, a64, std::nothrow);
  EXPECT_EQ(allocations_in([&] { g_sink = ::operator new[](24, a64, std::nothrow); }), 1);
  EXPECT_TRUE(aligned_to(g_sink, 64));
  ::operator delete[](g_sink, a64, std::nothrow);
  // An over-aligned object created with new (std::nothrow).
  EXPECT_EQ(allocations_in([] { g_sink = new (std::nothrow) cpmsim::KinematicsData; }), 1);
  EXPECT_TRUE(aligned_to(g_sink, alignof(cpmsim::KinematicsData)));
  delete static_cast<cpmsim::KinematicsData*>(g_sink);
}

// The allocation that operator new alone missed: an Eigen::VectorXd, whose storage comes from
// std::malloc.
TEST(Allocation, CountingAllocatorSeesEigenDynamicVectors) {
  volatile Eigen::Index n = 100;
  EXPECT_GE(allocations_in([&] {
              Eigen::VectorXd v(n);
              g_sink = v.data();
            }),
            1);
  EXPECT_GE(allocations_in([&] {
              Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, 3);
              g_sink = m.data();
            }),
            1);
}

TEST(Allocation, CountingAllocatorSeesTheCAllocationFunctions) {
#if CPMSIM_ASAN
  ASSERT_NE(g_hooks_installed, 0) << "the sanitizer's malloc hook is not installed";
#endif
  void* (*volatile malloc_fn)(std::size_t) = &std::malloc;
  void* (*volatile calloc_fn)(std::size_t, std::size_t) = &std::calloc;
  void* (*volatile realloc_fn)(void*, std::size_t) = &std::realloc;
  void* (*volatile reallocarray_fn)(void*, std::size_t, std::size_t) = &::reallocarray;
  void* (*volatile aligned_alloc_fn)(std::size_t, std::size_t) = &std::aligned_alloc;
  int (*volatile posix_memalign_fn)(void**, std::size_t, std::size_t) = &::posix_memalign;
  void* (*volatile memalign_fn)(std::size_t, std::size_t) = &::memalign;
  void* (*volatile valloc_fn)(std::size_t) = &::valloc;
  void* (*volatile pvalloc_fn)(std::size_t) = &::pvalloc;
  char* (*volatile strdup_fn)(const char*) = &::strdup;

  EXPECT_EQ(allocations_in([&] { g_sink = malloc_fn(800); }), 1);
  void* p = g_sink;
  EXPECT_EQ(allocations_in([&] { g_sink = realloc_fn(p, 8000); }), 1);  // grows a block
  std::free(g_sink);
  EXPECT_EQ(allocations_in([&] { g_sink = realloc_fn(nullptr, 800); }), 1);
  p = g_sink;
  EXPECT_EQ(allocations_in([&] { g_sink = reallocarray_fn(p, 1000, 8); }), 1);
  std::free(g_sink);
  EXPECT_EQ(allocations_in([&] { g_sink = calloc_fn(100, 8); }), 1);
  std::free(g_sink);
  EXPECT_EQ(allocations_in([&] { g_sink = aligned_alloc_fn(64, 640); }), 1);
  EXPECT_TRUE(aligned_to(g_sink, 64));
  std::free(g_sink);
  int rc = -1;
  EXPECT_EQ(allocations_in([&] {
              void* q = nullptr;
              rc = posix_memalign_fn(&q, 64, 800);
              g_sink = q;
            }),
            1);
  EXPECT_EQ(rc, 0);
  EXPECT_TRUE(aligned_to(g_sink, 64));
  std::free(g_sink);
  EXPECT_EQ(allocations_in([&] { g_sink = memalign_fn(128, 800); }), 1);
  EXPECT_TRUE(aligned_to(g_sink, 128));
  std::free(g_sink);
  EXPECT_EQ(allocations_in([&] { g_sink = valloc_fn(800); }), 1);
  std::free(g_sink);
  EXPECT_EQ(allocations_in([&] { g_sink = pvalloc_fn(800); }), 1);
  std::free(g_sink);
  // Allocations made inside the C library reach the interposed malloc too.
  EXPECT_GE(allocations_in([&] { g_sink = strdup_fn("the C library allocates too"); }), 1);
  std::free(g_sink);
  // Freeing is not an allocation.
  p = malloc_fn(8);
  EXPECT_EQ(allocations_in([&] { std::free(p); }), 0);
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
  // A retimed path (cpmsim retime's trajectory type): its timing's knots, a waypoints path.
  RetimedTrajectory::Timing timing;
  timing.time = {0.0, 0.5, 1.0, 1.5, 2.0};
  timing.s = {0.0, 0.5, 1.0, 1.5, 2.0};
  timing.s_dot = {0.0, 1.5, 0.0, 1.5, 0.0};
  timing.s_ddot = {0.0, 0.0, 0.0, 0.0, 0.0};
  const Trajectory trajectories[] = {LineTrajectory{{0.6, 0.425, 0.3}, {0.45, 0.55, 0.35}, 1.5},
                                     WaypointTrajectory(pts, {1.0, 1.0}),
                                     SplineTrajectory(pts, {1.0, 1.0}),
                                     FourierTrajectory{},
                                     RetimedTrajectory(WaypointTrajectory(pts, {1.0, 1.0}), timing)};
  for (const Trajectory& tr : trajectories) {
    Simulator sim(model, tr, ControllerParams{}, SimulationOptions{});
    EXPECT_EQ(allocations_during_run(sim), 0) << tr.type_name();
  }
}

// A real-time loop steps the simulator itself: reset() and every step() allocate nothing, held
// control at the paper's rate and at one tick per step, recording the trace or (as a study
// does) only the metrics.
TEST(Allocation, SteppingByHandAllocatesNothing) {
  const Model model;
  for (ControllerType type : kAllControllers) {
    for (double control_rate : {0.0, 1e4}) {
      const Scenario sc = paper_scenario(type);
      SimulationOptions o = sc.simulation;
      o.control_rate = control_rate;
      Simulator sim(model, sc.trajectory, sc.controller, o);
      // Held control keeps only the metrics.
      if (control_rate > 0.0) sim.set_recording(Recording::metrics);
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

// The lane engine (sim/lanes.hpp) at every width this CPU runs: its steps allocate nothing, with
// every law it runs (the paper's four, sliding mode, adaptive, ANFIS + PD), continuous and held control, Stribeck and LuGre friction with the laws' friction
// compensation (at the desired velocity), and a lane that stops early (PD without gains: the
// platform falls out of the workspace) beside lanes that do not; held at 1 kHz also with the
// sensors (encoders, noise, velocity by difference, low-passed) and the actuators' lag and delay.
// The set-up (start) allocates the traces and the delay lines; it is not counted. Held control
// without the sensors keeps only the metrics (Recording::metrics, a study's).
// Networks of 27 rules a joint (3 memberships on x, y, z) with made-up consequents.
std::shared_ptr<const AnfisFeedforward> test_anfis_feedforward() {
  Eigen::MatrixXd X(64, 5);
  for (int s = 0; s < 64; ++s) {
    for (int k = 0; k < 5; ++k) X(s, k) = (k < 3 ? 0.425 : 0.0) + 0.2 * std::sin(0.7 * s + 1.3 * k);
  }
  auto ff = std::make_shared<AnfisFeedforward>();
  for (int i = 0; i < 3; ++i) {
    AnfisNetwork net = anfis_grid({0, 1, 2, 3 + i, 6 + i}, {3, 3, 3, 0, 0}, X);
    for (Eigen::Index r = 0; r < net.consequents.rows(); ++r) {
      net.consequents.row(r) << 1.0, -2.0, 0.5, 3.0, 1.5, i == 2 ? 40.0 : 0.1 * r;
    }
    ff->joint[static_cast<std::size_t>(i)] = net;
  }
  return ff;
}

TEST(Allocation, LaneStepsAllocateNothing) {
  std::vector<ControllerType> laws(kAllControllers.begin(), kAllControllers.end());
  laws.push_back(ControllerType::sliding_mode);
  laws.push_back(ControllerType::adaptive);
  laws.push_back(ControllerType::anfis_pd);
  const std::shared_ptr<const AnfisFeedforward> anfis = test_anfis_feedforward();
  for (int width : {1, 4, 8}) {
    if (!lane_width_supported(width)) continue;
    for (ControllerType type : laws) {
      // Continuous, held at 1 kHz, held at 1 kHz with sensors, lag and delay.
      for (int mode : {0, 1, 2}) {
        const double control_rate = mode == 0 ? 0.0 : 1000.0;
        const bool sensed = mode == 2;
        Scenario sc = paper_scenario(is_paper_controller(type) ? type
                                                               : ControllerType::computed_torque);
        if (!is_paper_controller(type)) {  // the laws of Slotine and Li, their K_D; ANFIS + PD
          sc.controller.type = type;
          sc.controller.kd = Eigen::Vector3d::Constant(250.0);
          sc.controller.anfis = anfis;
        }
        SimulationOptions o = sc.simulation;
        o.control_rate = control_rate;
        o.duration = 1.0;
        if (sensed) {
          o.sensors.position_resolution = 1e-6;
          o.sensors.position_noise = 1e-6;
          o.sensors.velocity = VelocitySensing::difference;
          o.sensors.velocity_cutoff = 100.0;
        }
        std::vector<LaneRun> runs;
        for (int l = 0; l < width; ++l) {
          LaneRun r;
          r.model = sc.robot;
          r.plant = sc.robot;
          r.plant.m4 += 0.05 * l;
          r.controller = sc.controller;
          r.model.coulomb = Eigen::Vector3d::Constant(2.0);
          r.controller.friction_compensation = true;
          r.friction.model = l % 3 == 0 ? FrictionModel::lugre : FrictionModel::stribeck;
          r.friction.coulomb = Eigen::Vector3d::Constant(2.0 + l);
          r.friction.breakaway = r.friction.coulomb * 1.5;
          if (l == 1) {
            r.controller.kp.setZero();
            r.controller.kd.setZero();
          }
          if (sensed) {
            r.actuators.time_constant = 2e-3;
            r.actuators.delay = 3e-4;
          }
          runs.push_back(r);
        }
        LaneSimulator sim(sc.trajectory, o, width);
        if (mode == 1) sim.set_recording(Recording::metrics);
        sim.start(runs.data(), width);
        sim.run();  // the first run may fault its pages in
        sim.start(runs.data(), width);
        g_allocations.store(0);
        g_counting.store(true);
        std::int64_t steps = 0;
        while (sim.step()) ++steps;
        g_counting.store(false);
        EXPECT_EQ(g_allocations.load(), 0)
            << "width " << width << " " << controller_name(type) << " " << control_rate
            << (sensed ? " with sensors, lag and delay" : "");
        EXPECT_EQ(steps, 10000);
        EXPECT_TRUE(sim.result(0).status.ok());
        if (width > 1 && type == ControllerType::pd) {
          EXPECT_FALSE(sim.result(1).status.ok());
        }
      }
    }
  }
}

// A law the loop does not know (its general path, virtual calls at every stage) on a plant whose
// robot differs from the law's model: nothing allocated either.
class ForwardingLaw final : public ControlLaw {
 public:
  ForwardingLaw(const Model& model, const ControllerParams& p) : inner_(model, p) {}
  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* terms,
                        Eigen::Vector3d& requested) override {
    return inner_.compute(t, ref, q, qd, terms, requested);
  }
  const Model* model() const override { return inner_.model(); }

 private:
  Controller inner_;
};

TEST(Allocation, GeneralLoopAllocatesNothing) {
  const Model model;
  RobotParams heavy;
  heavy.m4 += 1.0;
  for (ControllerType type : kAllControllers) {
    for (double control_rate : {0.0, 1000.0}) {
      const Scenario sc = paper_scenario(type);
      SimulationOptions o = sc.simulation;
      o.control_rate = control_rate;
      AnalyticPlant plant{Model(heavy)};
      ForwardingLaw law(model, sc.controller);
      Simulator sim(plant, law, sc.trajectory, o);
      EXPECT_FALSE(sim.shares_plant_terms());
      EXPECT_EQ(allocations_during_run(sim), 0) << controller_name(type) << " " << control_rate;
    }
  }
}

// The realistic plant: friction (both models), actuator lag and delay, sensors with noise,
// quantisation and velocity by difference, sampled and continuous control.
TEST(Allocation, RealisticPlantAllocatesNothing) {
  const Model model;
  RobotParams heavy;
  heavy.m4 += 1.0;
  for (FrictionModel fm : {FrictionModel::stribeck, FrictionModel::lugre}) {
    for (double control_rate : {0.0, 1000.0}) {
      const Scenario sc = paper_scenario(ControllerType::computed_torque);
      FrictionParams f;
      f.model = fm;
      f.coulomb = {3, 3, 4};
      f.breakaway = {4, 4, 5};
      f.viscous = {10, 10, 12};
      ActuatorParams a;
      a.time_constant = 2e-3;
      a.delay = 1e-3;
      SimulationOptions o = sc.simulation;
      o.control_rate = control_rate;
      if (control_rate > 0.0) {
        o.sensors.position_resolution = 1e-6;
        o.sensors.position_noise = 1e-6;
        o.sensors.velocity = VelocitySensing::difference;
        o.sensors.velocity_cutoff = 200.0;
      }
      AnalyticPlant plant(Model(heavy), f);
      Controller law(model, sc.controller);
      Simulator sim(plant, law, sc.trajectory, o, a);
      sim.run();
      EXPECT_EQ(allocations_during_run(sim), 0) << friction_model_name(fm) << " " << control_rate;
      EXPECT_TRUE(sim.result().status.ok()) << sim.result().status.message();
    }
  }
}

// An identified model (base parameters A, B, C, E and friction) with friction compensation at
// either velocity, on a plant with a heavier tool and friction, continuous and sampled with
// sensors: nothing allocated.
TEST(Allocation, FrictionCompensationOnABaseParameterModelAllocatesNothing) {
  RobotParams identified;
  identified.base = DynamicBaseParameters{2.39, 0.1, 7.9, 46.9};
  identified.viscous = {10, 10, 12};
  identified.coulomb = {3, 3, 4};
  const Model model(identified);
  RobotParams heavy;
  heavy.m4 = 1.3;
  FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = {4, 4, 5};
  f.viscous = {10, 10, 12};
  for (ControllerType type : kAllControllers) {
    for (FrictionVelocity v : {FrictionVelocity::desired, FrictionVelocity::measured}) {
      for (double control_rate : {0.0, 1000.0}) {
        const Scenario sc = paper_scenario(type);
        ControllerParams p = sc.controller;
        p.friction_compensation = true;
        p.friction_velocity = v;
        SimulationOptions o = sc.simulation;
        o.control_rate = control_rate;
        if (control_rate > 0.0) {
          o.sensors.position_resolution = 1e-6;
          o.sensors.velocity = VelocitySensing::difference;
        }
        AnalyticPlant plant(Model(heavy), f);
        Controller law(model, p);
        Simulator sim(plant, law, sc.trajectory, o);
        sim.run();
        EXPECT_EQ(allocations_during_run(sim), 0)
            << controller_name(type) << " " << friction_velocity_name(v) << " " << control_rate;
        EXPECT_TRUE(sim.result().status.ok()) << sim.result().status.message();
      }
    }
  }
}

// anfis_pd (control/anfis.hpp): 27 rules per joint evaluated at every control step, built by
// make_control_law as every runner builds it; continuous and 1 kHz held control.
// The forces at the passive joints (dynamics/joint_forces.hpp), with their peaks, on the states
// of a run.
TEST(Allocation, JointForcesAllocateNothing) {
  const Model model;
  KinematicsData kin;
  JointForces f;
  JointForcePeaks peaks;
  int ok = 0;
  g_allocations.store(0);
  g_counting.store(true);
  for (int k = 0; k < 100; ++k) {
    const double t = 0.04 * k;
    const Eigen::Vector3d q(0.425 + 0.175 * std::cos(t), 0.425 + 0.175 * std::sin(t), 0.3);
    const Eigen::Vector3d qd(-0.175 * std::sin(t), 0.175 * std::cos(t), 0.0);
    const Eigen::Vector3d qdd(-0.175 * std::cos(t), -0.175 * std::sin(t), 0.0);
    if (joint_forces(model, q, qd, qdd, Eigen::Vector3d(1.0, 2.0, -30.0), kin, f) ==
        KinematicsStatus::ok) {
      ++ok;
    }
    peaks.add(t, f);
  }
  g_counting.store(false);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(ok, 100);
  EXPECT_GT(peaks.A[0].peak, 0.0);
}

TEST(Allocation, AnfisPdAllocatesNothing) {
  const std::shared_ptr<const AnfisFeedforward> ff = test_anfis_feedforward();
  for (double control_rate : {0.0, 1000.0}) {
    Scenario sc = paper_scenario(ControllerType::pd);
    sc.controller.type = ControllerType::anfis_pd;
    sc.controller.anfis = ff;
    SimulationOptions o = sc.simulation;
    o.control_rate = control_rate;
    Simulator sim(Model(sc.robot), sc.trajectory, sc.controller, o);
    sim.run();
    EXPECT_EQ(allocations_during_run(sim), 0) << control_rate;
    EXPECT_TRUE(sim.result().status.ok()) << sim.result().status.message();
  }
}

#if defined(CPMSIM_WITH_MUJOCO)
// The MuJoCo plant's calls into MuJoCo go through the guard against MuJoCo's errors
// (mujoco_guarded_call): on the normal path it allocates nothing either.
TEST(Allocation, MujocoPlantRunsAllocateNothingAfterSetUp) {
  for (ControllerType type : {ControllerType::pd, ControllerType::computed_torque}) {
    const Scenario sc = paper_scenario(type);
    const Model model(sc.robot);
    SimulationOptions o = sc.simulation;
    o.duration = 0.1;
    MjcfOptions mo;
    mo.timestep = o.dt;
    mo.max_force = 120.0;
    MujocoPlant plant(model, sc.trajectory.at(0.0).q, mo);
    Controller law(model, sc.controller);
    Simulator sim(plant, law, sc.trajectory, o);
    sim.run();  // the first run may fault its pages in
    EXPECT_EQ(allocations_during_run(sim), 0) << controller_name(type);
    EXPECT_TRUE(sim.result().status.ok()) << sim.result().status.message();
  }
}
#endif

// The adaptive law (its estimates integrated with the RK4 stages, or by Euler over each hold)
// and sliding mode, on the plant with a tool and friction, continuous and sampled.
TEST(Allocation, AdaptiveAndSlidingModeAllocateNothing) {
  const Model model;
  RobotParams heavy;
  heavy.m4 = 1.3;
  FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = f.coulomb;
  f.viscous = {10, 10, 12};
  for (ControllerType type : {ControllerType::adaptive, ControllerType::sliding_mode}) {
    for (double control_rate : {0.0, 1000.0}) {
      ControllerParams p;
      p.type = type;
      SimulationOptions o;
      o.control_rate = control_rate;
      AnalyticPlant plant(Model(heavy), f);
      std::unique_ptr<ControlLaw> law = make_control_law(model, p);
      Simulator sim(plant, *law, CircleTrajectory{}, o);
      sim.run();
      EXPECT_EQ(allocations_during_run(sim), 0) << controller_name(type) << " " << control_rate;
      EXPECT_TRUE(sim.result().status.ok()) << sim.result().status.message();
      // The simulator that owns its plant and law.
      Simulator own(model, CircleTrajectory{}, p, o);
      own.run();
      EXPECT_EQ(allocations_during_run(own), 0) << controller_name(type) << " owned";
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
