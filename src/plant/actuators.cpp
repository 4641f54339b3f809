#include "cpmsim/plant/actuators.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

void validate(const ActuatorParams& params) {
  if (std::isnan(params.max_force) || !(params.max_force > 0.0)) {
    throw InputError(fmt::format("actuators.max_force = {}: must be > 0 [N] (inf disables the "
                                 "limit)",
                                 params.max_force),
                     "actuators.max_force");
  }
}

}  // namespace cpmsim
