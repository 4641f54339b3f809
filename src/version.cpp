#include "cpmsim/version.hpp"

#ifndef CPMSIM_VERSION
#error "CPMSIM_VERSION is defined by CMakeLists.txt (the project's version)"
#endif

namespace cpmsim {

const char* version() { return CPMSIM_VERSION; }

}  // namespace cpmsim
