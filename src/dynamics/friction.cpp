#include "cpmsim/dynamics/friction.hpp"

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

const char* friction_model_name(FrictionModel model) {
  switch (model) {
    case FrictionModel::stribeck:
      return "stribeck";
    case FrictionModel::lugre:
      return "lugre";
  }
  return "unknown";
}

bool operator==(const FrictionParams& a, const FrictionParams& b) {
  return a.model == b.model && a.coulomb == b.coulomb && a.breakaway == b.breakaway &&
         a.viscous == b.viscous && a.breakaway_velocity == b.breakaway_velocity &&
         a.bristle_stiffness == b.bristle_stiffness && a.bristle_damping == b.bristle_damping;
}

void validate(const FrictionParams& p) {
  const auto check = [](const Eigen::Vector3d& v, const char* name, bool strict,
                        const char* unit) {
    for (int i = 0; i < 3; ++i) {
      const bool ok = std::isfinite(v[i]) && (strict ? v[i] > 0.0 : v[i] >= 0.0);
      if (!ok) {
        const std::string key = fmt::format("plant.friction.{}[{}]", name, i);
        throw InputError(fmt::format("{} = {}: must be a finite number {} 0 {}", key, v[i],
                                     strict ? ">" : ">=", unit),
                         key);
      }
    }
  };
  check(p.coulomb, "coulomb", false, "[N]");
  check(p.breakaway, "breakaway", false, "[N]");
  check(p.viscous, "viscous", false, "[N s/m]");
  check(p.breakaway_velocity, "breakaway_velocity", true, "[m/s]");
  for (int i = 0; i < 3; ++i) {
    if (p.breakaway[i] < p.coulomb[i]) {
      const std::string key = fmt::format("plant.friction.breakaway[{}]", i);
      throw InputError(fmt::format("{} = {} N: must be >= plant.friction.coulomb[{}] = {} N (the "
                                   "breakaway force is the peak, Coulomb the level it falls to; "
                                   "equal: no Stribeck peak)",
                                   key, p.breakaway[i], i, p.coulomb[i]),
                       key);
    }
  }
  if (p.model == FrictionModel::lugre) {
    check(p.bristle_stiffness, "bristle_stiffness", true, "[N/m]");
    check(p.bristle_damping, "bristle_damping", false, "[N s/m]");
  }
}

}  // namespace cpmsim
