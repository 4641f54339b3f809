#pragma once
/// \file numeric.hpp
/// Arithmetic that every layer shares (with error.hpp, the floor of the tree: it includes no
/// other header of the project).

#include <cstdint>
#include <optional>

namespace cpmsim {

/// Integer ratio a / b when it is one within a relative 1e-9, else std::nullopt (also for a or b
/// not finite and > 0, and for a ratio above 9e15, beyond exact integers in a double).
std::optional<std::int64_t> integer_ratio(double a, double b);

}  // namespace cpmsim
