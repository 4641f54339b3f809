#pragma once
// The input check every control law opens with. Internal to the library; allocation-free, never
// throws.

#include <Eigen/Core>

#include "cpmsim/trajectory/trajectory.hpp"

namespace cpmsim::detail {

/// All fifteen inputs finite, in one test: x - x is 0 for a finite x and NaN otherwise, and a sum
/// with a NaN is NaN. Always inlined: as a function of its own (GCC keeps an inline function with
/// external linkage out of line here) it cost every law evaluation a call, 42 instructions of its
/// own, and split Controller::compute into a wrapper and a part (33 more instructions a call).
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline bool inputs_finite(const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                          const Eigen::Vector3d& qd) {
  const Eigen::Vector3d z =
      (q - q) + (qd - qd) + (ref.q - ref.q) + (ref.qd - ref.qd) + (ref.qdd - ref.qdd);
  return z.x() == 0.0 && z.y() == 0.0 && z.z() == 0.0;
}

}  // namespace cpmsim::detail
