// The AVX2 + FMA forms of friction_tanh4 and friction_exp4 (dynamics/friction.hpp): SLEEF's
// deterministic FMA functions (finz), compiled with -mavx2 -mfma -ffp-contract=off
// (CMakeLists.txt: the FMA is SLEEF's own; nothing here is contracted); friction.cpp calls them
// only where the CPU has AVX2 and FMA.
#include <immintrin.h>
#include <sleef.h>

namespace cpmsim {

void friction_tanh4_fma(const double x[4], double y[4]) {
  _mm256_storeu_pd(y, Sleef_finz_tanhd4_u10avx2(_mm256_loadu_pd(x)));
}

void friction_exp4_fma(const double x[4], double y[4]) {
  _mm256_storeu_pd(y, Sleef_finz_expd4_u10avx2(_mm256_loadu_pd(x)));
}

}  // namespace cpmsim

namespace cpmsim {

double friction_tanh1_fma(double x) { return Sleef_finz_tanhd1_u10purecfma(x); }

double friction_exp1_fma(double x) { return Sleef_finz_expd1_u10purecfma(x); }

}  // namespace cpmsim
