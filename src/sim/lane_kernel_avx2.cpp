// The lane kernel of width 4 (AVX2), compiled with -mavx2 -mfma -ffp-contract=off
// (CMakeLists.txt: FMA for the friction's SLEEF functions, which use it themselves; nothing here
// is contracted); lanes.cpp runs it only where the CPU has AVX2 and FMA.
#define CPMSIM_LANE_NS avx2
#define CPMSIM_LANE_ARCH xsimd::avx2
#include "lane_kernel_impl.hpp"

namespace cpmsim::lanes {

const Kernel* kernel_avx2() { return &avx2::kKernel; }

}  // namespace cpmsim::lanes
