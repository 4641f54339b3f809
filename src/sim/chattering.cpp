#include "cpmsim/sim/chattering.hpp"

namespace cpmsim {

Eigen::Vector3d chattering(const Trace& trace, double from) {
  Eigen::Vector3d tv = Eigen::Vector3d::Zero();
  std::size_t first = 0;
  while (first < trace.size() && trace.t[first] < from - 1e-12) ++first;
  if (first + 1 >= trace.size()) return tv;
  for (std::size_t k = first + 1; k < trace.size(); ++k) {
    tv += (trace.force[k] - trace.force[k - 1]).cwiseAbs();
  }
  return tv / (trace.t.back() - trace.t[first]);
}

}  // namespace cpmsim
