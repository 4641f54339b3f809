#pragma once
/// \file numeric.hpp
/// Arithmetic that every layer shares (with error.hpp, the floor of the tree: it includes no
/// other header of the project).

#include <cstdint>
#include <limits>
#include <optional>

namespace cpmsim {

/// pi, and the IEEE infinity and quiet NaN, under the names the library's sources use.
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Integer ratio a / b when it is one within a relative 1e-9, else std::nullopt (also for a or b
/// not finite and > 0, and for a ratio above 9e15, beyond exact integers in a double).
std::optional<std::int64_t> integer_ratio(double a, double b);

}  // namespace cpmsim
