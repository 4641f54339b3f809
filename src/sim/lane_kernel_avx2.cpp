// The lane kernel of width 4 (AVX2), compiled with -mavx2 -ffp-contract=off (CMakeLists.txt);
// lanes.cpp runs it only where the CPU has AVX2.
#define CPMSIM_LANE_NS avx2
#define CPMSIM_LANE_ARCH xsimd::avx2
#include "lane_kernel_impl.hpp"

namespace cpmsim::lanes {

const Kernel* kernel_avx2() { return &avx2::kKernel; }

}  // namespace cpmsim::lanes
