#pragma once
/// \file cpmsim.hpp
/// Everything of the cpmsim library, in the order of the data flow (docs/architecture.md):
/// model, kinematics, dynamics, trajectories, control laws, plants, the closed loop, studies,
/// scenario files and outputs, and (with MuJoCo) the cross-validation.

#include "cpmsim/error.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/trajectory/trajectory.hpp"
#include "cpmsim/control/controller.hpp"
#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/control/sliding_mode.hpp"
#include "cpmsim/plant/actuators.hpp"
#include "cpmsim/plant/plant.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "cpmsim/plant/plant_spec.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/sim/chattering.hpp"
#include "cpmsim/sim/moves.hpp"
#include "cpmsim/analysis/stability.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/progress.hpp"
#include "cpmsim/study/tuning.hpp"
#include "cpmsim/study/feasibility.hpp"
#include "cpmsim/study/stability.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/warnings.hpp"
#include "cpmsim/study/uncertainty.hpp"
#include "cpmsim/study/study.hpp"
#include "cpmsim/identification/identify.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/io/json.hpp"
#include "cpmsim/io/documents.hpp"
#include "cpmsim/io/report.hpp"
#if defined(CPMSIM_WITH_MUJOCO)
#include "cpmsim/plant/mujoco_plant.hpp"
#include "cpmsim/validation/mujoco_validation.hpp"
#endif
