// The lane kernel of width 8 (AVX-512F), compiled with -mavx512f -ffp-contract=off
// (CMakeLists.txt); lanes.cpp runs it only where the CPU has AVX-512F.
// GCC 12's own _mm512_sqrt_pd and _mm512_roundscale_round_pd (xsimd::trunc) read
// _mm512_undefined_pd(), which -Wuninitialized and -Wmaybe-uninitialized flag (a false positive
// inside the compiler's header, at every inlined call).
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define CPMSIM_LANE_NS avx512
#define CPMSIM_LANE_ARCH xsimd::avx512f
#include "lane_kernel_impl.hpp"

namespace cpmsim::lanes {

const Kernel* kernel_avx512() { return &avx512::kKernel; }

}  // namespace cpmsim::lanes
