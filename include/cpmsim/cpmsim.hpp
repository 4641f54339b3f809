#pragma once
/// \file cpmsim.hpp
/// Everything of the cpmsim library: model, kinematics, dynamics, trajectories, controllers,
/// simulation, scenario files, the paper's experiment and output helpers.

#include "cpmsim/controller.hpp"
#include "cpmsim/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io.hpp"
#include "cpmsim/kinematics.hpp"
#include "cpmsim/model.hpp"
#include "cpmsim/paper.hpp"
#include "cpmsim/scenario.hpp"
#include "cpmsim/simulation.hpp"
#include "cpmsim/trajectory.hpp"
