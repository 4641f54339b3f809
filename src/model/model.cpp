#include "cpmsim/model/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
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

bool operator==(const DynamicBaseParameters& a, const DynamicBaseParameters& b) {
  return a.A == b.A && a.B == b.B && a.C == b.C && a.E == b.E;
}

bool operator==(const RobotParams& a, const RobotParams& b) {
  const bool masses = a.base ? true
                             : a.m1 == b.m1 && a.m2 == b.m2 && a.m3 == b.m3 && a.m4 == b.m4;
  return a.L == b.L && a.L1 == b.L1 && a.L2 == b.L2 && a.D == b.D && a.base == b.base &&
         masses && a.gravity == b.gravity && a.posture == b.posture && a.viscous == b.viscous &&
         a.coulomb == b.coulomb && a.stroke_min == b.stroke_min && a.stroke_max == b.stroke_max &&
         a.design_margin == b.design_margin;
}

bool has_stroke(const RobotParams& p) {
  return p.stroke_min.array().isFinite().any() || p.stroke_max.array().isFinite().any();
}

DynamicBaseParameters base_parameters_of(const RobotParams& p) {
  if (p.base) return *p.base;
  const double g = p.gravity.norm();
  DynamicBaseParameters b;
  b.A = 0.5 * (p.m1 + 2.0 * p.m2 + p.m3 + p.m4);
  b.B = (p.m1 / 6.0 + p.m2 / 4.0) * p.L1 * p.L1;
  b.C = 0.5 * (p.m1 + p.m2) * p.L1 * g;
  b.E = 2.0 * b.A * g;
  return b;
}

namespace {

// The base parameters of a model given by them: A, B > 0, C and E finite, and the derived
// inertias 2A, 2B finite. Gravity only gives the direction of the weight.
void set_from_base(const RobotParams& params, double& A, double& B, double& C, double& E,
                   double& link_moment, Eigen::Vector3d& K0) {
  const DynamicBaseParameters& b = *params.base;
  require_positive("A", b.A, "[kg]");
  require_positive("B", b.B, "[kg m^2]");
  for (const auto& [name, value] : {std::pair<const char*, double>{"C", b.C}, {"E", b.E}}) {
    if (!std::isfinite(value)) {
      throw InputError(fmt::format("robot.{} = {}: must be a finite number {}", name, value,
                                   name[0] == 'C' ? "[N m]" : "[N]"),
                       std::string("robot.") + name);
    }
  }
  for (const auto& [name, value] : {std::pair<const char*, double>{"A", b.A}, {"B", b.B}}) {
    if (!std::isfinite(2.0 * value)) {
      throw InputError(fmt::format("robot.{} = {}: the mass matrix 2{} overflows; it must be "
                                   "physical, far below 1e300",
                                   name, value, name),
                       std::string("robot.") + name);
    }
  }
  const double g = params.gravity.norm();
  if (!std::isfinite(g)) {
    throw InputError(fmt::format("robot.gravity = [{}, {}, {}]: its magnitude overflows",
                                 params.gravity.x(), params.gravity.y(), params.gravity.z()),
                     "robot.gravity");
  }
  if (g == 0.0 && (b.C != 0.0 || b.E != 0.0)) {
    throw InputError(fmt::format("robot.gravity = [0, 0, 0]: with base parameters gravity gives "
                                 "the direction of the weight (C = {} N m, E = {} N carry its "
                                 "magnitude); zero gravity has none: give a direction, or C = E = 0",
                                 b.C, b.E),
                     "robot.gravity");
  }
  A = b.A;
  B = b.B;
  C = b.C;
  E = b.E;
  link_moment = g > 0.0 ? b.C / g : 0.0;
  K0 = g > 0.0 ? Eigen::Vector3d(-(b.E / g) * params.gravity) : Eigen::Vector3d::Zero();
}

void require_friction(const char* name, const Eigen::Vector3d& v, const char* unit) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0) {
      throw InputError(fmt::format("robot.{}[{}] = {}: must be a finite number >= 0 {}", name, i,
                                   v[i], unit),
                       fmt::format("robot.{}[{}]", name, i));
    }
  }
}

}  // namespace

Model::Model(const RobotParams& params) : params_(params) {
  require_positive("L", params.L, "[m]");
  require_positive("L1", params.L1, "[m]");
  require_positive("L2", params.L2, "[m]");
  require_positive("D", params.D, "[m]");
  if (!params.base) {
    require_positive("m1", params.m1, "[kg]");
    require_positive("m2", params.m2, "[kg]");
    require_positive("m3", params.m3, "[kg]");
    require_positive("m4", params.m4, "[kg]");
  }
  require_friction("viscous", params.viscous, "[N s/m]");
  require_friction("coulomb", params.coulomb, "[N]");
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
  for (int i = 0; i < 3; ++i) {
    const double lo = params.stroke_min[i], hi = params.stroke_max[i];
    if (std::isnan(lo) || std::isnan(hi) || !(lo < hi) || lo == std::numeric_limits<double>::infinity() ||
        hi == -std::numeric_limits<double>::infinity()) {
      throw InputError(fmt::format("robot.stroke[{}] = [{}, {}]: must be [min, max] with min < max "
                                   "[m]",
                                   i, lo, hi),
                       fmt::format("robot.stroke[{}]", i));
    }
  }
  if (params.design_margin && !(*params.design_margin >= 0.0 && *params.design_margin < 1.0)) {
    throw InputError(fmt::format("robot.design_margin = {}: must be in [0, 1): |sin(th_i1 - th_i2)| "
                                 "never exceeds 1",
                                 *params.design_margin),
                     "robot.design_margin");
  }
  for (const auto& [name, value] : {std::pair<const char*, double>{"L1", params.L1}, {"L2", params.L2}}) {
    if (!std::isfinite(value * value)) {
      throw InputError(fmt::format("robot.{} = {}: its square overflows; lengths must be physical, "
                                   "well below 1e150 m",
                                   name, value),
                       std::string("robot.") + name);
    }
  }
  inv_L1_ = 1.0 / params.L1;
  inv_L2_ = 1.0 / params.L2;
  L1_squared_ = params.L1 * params.L1;
  L1sq_minus_L2sq_ = L1_squared_ - params.L2 * params.L2;
  for (std::size_t i = 0; i < 3; ++i) sigma_[i] = static_cast<double>(params.posture[i]);
  if (params.base) {
    set_from_base(params, A_, B_, C_, E_, link_moment_, K0_);
    axis_mass_ = platform_mass_ = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  A_ = 0.5 * (params.m1 + 2.0 * params.m2 + params.m3 + params.m4);
  B_ = (params.m1 / 6.0 + params.m2 / 4.0) * params.L1 * params.L1;
  link_moment_ = 0.5 * (params.m1 + params.m2) * params.L1;
  axis_mass_ = params.m1 + 0.5 * params.m2 + params.m3;
  platform_mass_ = 1.5 * params.m2 + params.m4;
  // Each mass is finite, but a sum or product of them may not be (m2 = 1e308 makes 2 m2 = inf,
  // m4 = 1.7e308 a weight m4 g = inf): name the largest.
  K0_ = -(axis_mass_ + platform_mass_) * params.gravity;
  if (!std::isfinite(A_) || !std::isfinite(B_) || !std::isfinite(link_moment_) ||
      !std::isfinite(axis_mass_) || !std::isfinite(platform_mass_) || !K0_.allFinite() ||
      !(link_moment_ * params.gravity).allFinite()) {
    const std::array<std::pair<const char*, double>, 4> masses{
        {{"m1", params.m1}, {"m2", params.m2}, {"m3", params.m3}, {"m4", params.m4}}};
    const auto largest = *std::max_element(
        masses.begin(), masses.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    throw InputError(fmt::format("robot.{} = {}: the robot's masses, inertias or weights overflow "
                                 "(m1 + 2 m2 + m3 + m4 = {}, (m1/6 + m2/4) L1^2 = {}, weight {} "
                                 "N); masses must be physical, far below 1e300 kg",
                                 largest.first, largest.second, 2.0 * A_, B_,
                                 2.0 * A_ * params.gravity.norm()),
                     std::string("robot.") + largest.first);
  }
  const double g = params.gravity.norm();
  C_ = link_moment_ * g;
  E_ = translational_mass() * g;
}

}  // namespace cpmsim
