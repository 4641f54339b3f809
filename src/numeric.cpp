#include "cpmsim/numeric.hpp"

#include <cmath>

namespace cpmsim {

std::optional<std::int64_t> integer_ratio(double a, double b) {
  if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b)) return std::nullopt;
  const double r = a / b;
  if (r > 9.0e15) return std::nullopt;
  const double n = std::round(r);
  if (n < 1.0 || std::abs(r - n) > 1e-9 * n) return std::nullopt;
  return static_cast<std::int64_t>(n);
}

}  // namespace cpmsim
