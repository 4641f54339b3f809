// MuJoCo on the CPM exported by cpmsim (export_mjcf: the paper's lumped link 2, RK4,
// dt = 1e-4 s, four connect equalities closing the loops, solref (2e-4, 1)): mj_step and
// mj_forward, in the same binary as cpmsim's own kernels (kernels_bench.cpp) so that their ratio
// is measured in one run.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/study/paper.hpp"

namespace {

struct Plant {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int qadr[3] = {0, 0, 0};  // the slider joints d1, d2, d3: the platform's x, y, z
  int vadr[3] = {0, 0, 0};
  int motor[3] = {0, 0, 0};

  explicit Plant(const std::string& xml) {
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    const char* name = "cpm.xml";
    if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(xml.size())) != 0) {
      throw std::runtime_error("MuJoCo VFS");
    }
    std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name)], xml.data(), xml.size());
    char error[1024] = {0};
    m = mj_loadXML(name, &vfs, error, sizeof(error));
    mj_deleteVFS(&vfs);
    if (m == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error);
    d = mj_makeData(m);
    const char* sliders[3] = {"d1", "d2", "d3"};
    for (int i = 0; i < 3; ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, sliders[i]);
      qadr[i] = m->jnt_qposadr[j];
      vadr[i] = m->jnt_dofadr[j];
      motor[i] = mj_name2id(m, mjOBJ_ACTUATOR, cpmsim::motor_names()[static_cast<std::size_t>(i)]);
    }
  }
  ~Plant() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  Eigen::Vector3d q() const { return {d->qpos[qadr[0]], d->qpos[qadr[1]], d->qpos[qadr[2]]}; }
  Eigen::Vector3d qd() const { return {d->qvel[vadr[0]], d->qvel[vadr[1]], d->qvel[vadr[2]]}; }
};

std::string paper_xml() {
  const cpmsim::Model model{cpmsim::RobotParams{}};
  const cpmsim::CircleTrajectory circle;
  cpmsim::MjcfOptions o;  // lumped link 2, RK4, timestep 1e-4 s, motors limited to 120 N
  return cpmsim::export_mjcf(model, circle.at(0.0).q, o);
}

// One mj_step of the closed chain tracking the paper's circle: the computed-torque controller
// (cpmsim's, about 0.1% of the time) reads the sliders and commands the motors before each step,
// as `cpmsim simulate --plant mujoco` does; after 4 s the run starts again.
void BM_MujocoStep(benchmark::State& state) {
  Plant p(paper_xml());
  const cpmsim::Model model{cpmsim::RobotParams{}};
  const cpmsim::Scenario sc = cpmsim::paper_scenario(cpmsim::ControllerType::computed_torque);
  cpmsim::Controller c(model, sc.controller);
  const double dt = p.m->opt.timestep;
  std::int64_t k = 0;
  std::int64_t iterations = 0;
  for (auto _ : state) {
    cpmsim::ActuatorOutput u;
    c.compute(static_cast<double>(k) * dt, sc.trajectory.at(static_cast<double>(k) * dt), p.q(),
              p.qd(), nullptr, u.requested);
    cpmsim::saturate(sc.actuators, u);
    for (int i = 0; i < 3; ++i) p.d->ctrl[p.motor[i]] = u.force[i];
    mj_step(p.m, p.d);
    iterations += p.d->solver_iter;
    if (++k == 40000) {
      mj_resetData(p.m, p.d);
      k = 0;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["solver_iterations"] =
      static_cast<double>(iterations) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_MujocoStep);

// mj_forward at states along the same run (the first 1024 steps' states, cycled).
void BM_MujocoForward(benchmark::State& state) {
  Plant p(paper_xml());
  const cpmsim::Model model{cpmsim::RobotParams{}};
  const cpmsim::Scenario sc = cpmsim::paper_scenario(cpmsim::ControllerType::computed_torque);
  cpmsim::Controller c(model, sc.controller);
  const int nq = p.m->nq;
  const int nv = p.m->nv;
  std::vector<double> qpos, qvel, ctrl;
  for (int k = 0; k < 1024; ++k) {
    const double t = static_cast<double>(k) * p.m->opt.timestep;
    cpmsim::ActuatorOutput u;
    c.compute(t, sc.trajectory.at(t), p.q(), p.qd(), nullptr, u.requested);
    cpmsim::saturate(sc.actuators, u);
    for (int i = 0; i < 3; ++i) p.d->ctrl[p.motor[i]] = u.force[i];
    qpos.insert(qpos.end(), p.d->qpos, p.d->qpos + nq);
    qvel.insert(qvel.end(), p.d->qvel, p.d->qvel + nv);
    ctrl.insert(ctrl.end(), p.d->ctrl, p.d->ctrl + p.m->nu);
    mj_step(p.m, p.d);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    std::memcpy(p.d->qpos, qpos.data() + k * nq, sizeof(double) * nq);
    std::memcpy(p.d->qvel, qvel.data() + k * nv, sizeof(double) * nv);
    std::memcpy(p.d->ctrl, ctrl.data() + k * p.m->nu, sizeof(double) * p.m->nu);
    mj_forward(p.m, p.d);
    benchmark::DoNotOptimize(p.d->qacc);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MujocoForward);

}  // namespace

const char* mujoco_bench_version() { return mj_versionString(); }
