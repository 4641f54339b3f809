#pragma once
/// \file chattering.hpp
/// How much a run's force chatters, next to the error metrics of sim/simulation.hpp. Defined as
/// the total variation of the applied force per second, per axis,
///   chattering_i = sum_k |F_i(t_k+1) - F_i(t_k)| / (t_last - t_first)   [N/s]
/// over the trace's samples with t >= from. For a smooth force sampled finely it is the mean of
/// |dF_i/dt| (the motion's own share: on the paper's circle its inverse dynamics vary by a few
/// N/s on x and y); a force that switches between +k and -k at every control tick of period T
/// adds about 2k/T (40000 N/s for k = 20 N at 1 kHz). With the trace sampled at the control rate
/// (1 kHz control, 1 kHz samples) every switch of a sampled controller is seen.

#include <Eigen/Core>

#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {

/// The total variation per second of trace.force, per axis, over the samples with t >= from
/// [N/s]; zero when fewer than two samples qualify.
Eigen::Vector3d chattering(const Trace& trace, double from = 0.0);

}  // namespace cpmsim
