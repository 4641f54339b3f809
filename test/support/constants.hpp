#pragma once
// Constants the test files share. They are declared here once, and each file names them with
// `using` (which may repeat), so that the files of one unity batch (test/unit/CMakeLists.txt)
// do not define the same constant twice.

#include <limits>

namespace cpmsim::test_constants {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace cpmsim::test_constants
