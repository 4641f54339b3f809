// The lane kernel of width 1 (any CPU), compiled with the library's flags and
// -ffp-contract=off (CMakeLists.txt).
#define CPMSIM_LANE_NS scalar

#include "lane_kernel_impl.hpp"

namespace cpmsim::lanes {

const Kernel* kernel_scalar() { return &scalar::kKernel; }

}  // namespace cpmsim::lanes
