#pragma once
/// \file cpmsim.hpp
/// Everything of the cpmsim library: model, kinematics, dynamics, trajectories, controllers,
/// simulation, scenario files, the paper's experiment, output helpers and HTML reports.

#include "cpmsim/study/batch.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/study/feasibility.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/io/report.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/trajectory/trajectory.hpp"
#include "cpmsim/study/tuning.hpp"
#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#endif
