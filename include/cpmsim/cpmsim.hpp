#pragma once
/// \file cpmsim.hpp
/// Everything of the cpmsim library: model, kinematics, dynamics, trajectories, controllers,
/// simulation, scenario files, the paper's experiment, output helpers and HTML reports.

#include "cpmsim/batch.hpp"
#include "cpmsim/controller.hpp"
#include "cpmsim/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/feasibility.hpp"
#include "cpmsim/io.hpp"
#include "cpmsim/kinematics.hpp"
#include "cpmsim/mjcf.hpp"
#include "cpmsim/model.hpp"
#include "cpmsim/paper.hpp"
#include "cpmsim/report.hpp"
#include "cpmsim/scenario.hpp"
#include "cpmsim/simulation.hpp"
#include "cpmsim/trajectory.hpp"
#include "cpmsim/tuning.hpp"
#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/mujoco_check.hpp"
#endif
