#include "cpmsim/model.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

Posture posture_from_index(int index) {
  if (index < 0 || index > 7) {
    throw InputError(fmt::format("posture index {}: must be in 0..7", index));
  }
  Posture p{};
  for (int i = 0; i < 3; ++i) p[static_cast<std::size_t>(i)] = (index >> i) & 1 ? -1 : +1;
  return p;
}

int posture_index(const Posture& posture) {
  int index = 0;
  for (int i = 0; i < 3; ++i) {
    if (posture[static_cast<std::size_t>(i)] < 0) index |= 1 << i;
  }
  return index;
}

namespace {

void require_positive(const char* name, double value, const char* unit) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw InputError(fmt::format("robot.{} = {}: must be a finite number > 0 {}", name, value, unit),
                     std::string("robot.") + name);
  }
}

}  // namespace

Model::Model(const RobotParams& params) : params_(params) {
  require_positive("L", params.L, "[m]");
  require_positive("L1", params.L1, "[m]");
  require_positive("L2", params.L2, "[m]");
  require_positive("D", params.D, "[m]");
  require_positive("m1", params.m1, "[kg]");
  require_positive("m2", params.m2, "[kg]");
  require_positive("m3", params.m3, "[kg]");
  require_positive("m4", params.m4, "[kg]");
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(params.gravity[i])) {
      throw InputError(fmt::format("robot.gravity[{}] = {}: must be finite", i, params.gravity[i]),
                       fmt::format("robot.gravity[{}]", i));
    }
    const int s = params.posture[static_cast<std::size_t>(i)];
    if (s != 1 && s != -1) {
      throw InputError(fmt::format("robot.posture[{}] = {}: must be +1 or -1", i, s),
                       fmt::format("robot.posture[{}]", i));
    }
  }
  A_ = 0.5 * (params.m1 + 2.0 * params.m2 + params.m3 + params.m4);
  B_ = (params.m1 / 6.0 + params.m2 / 4.0) * params.L1 * params.L1;
  link_moment_ = 0.5 * (params.m1 + params.m2) * params.L1;
  axis_mass_ = params.m1 + 0.5 * params.m2 + params.m3;
  platform_mass_ = 1.5 * params.m2 + params.m4;
  inv_L1_ = 1.0 / params.L1;
  inv_L2_ = 1.0 / params.L2;
  L1_squared_ = params.L1 * params.L1;
  L1sq_minus_L2sq_ = L1_squared_ - params.L2 * params.L2;
  for (std::size_t i = 0; i < 3; ++i) sigma_[i] = static_cast<double>(params.posture[i]);
  K0_ = -(axis_mass_ + platform_mass_) * params.gravity;
}

}  // namespace cpmsim
