#pragma once
/// \file sensors.hpp
/// What a sampled controller measures of the plant ([sensors], for control_rate > 0): the
/// platform position through encoders (quantised to a resolution, with Gaussian noise), and its
/// velocity either exact or estimated from the sensed positions:
///   q_s = r round((q + n) / r),  n ~ N(0, sigma^2) per axis, independently at each tick
///   "difference":  v_k = (q_s,k - q_s,k-1) / T        (T = 1 / control_rate)
///   with velocity_cutoff = f_c > 0, low-passed:  w_k = w_k-1 + alpha (v_k - w_k-1),
///                                                alpha = 1 - exp(-2 pi f_c T)
///   (a first-order filter, exact for a signal held over each period). At the first tick the
/// previous sensed position is the first one and the estimate is the run's initial velocity.
/// The noise is drawn from a 64-bit Mersenne twister seeded with `seed` (a run is repeatable).
/// Default: exact sensing (the plant's state itself).

#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace cpmsim {

enum class VelocitySensing {
  exact,       ///< the plant's velocity
  difference,  ///< backward difference of the sensed positions, optionally low-passed
};

/// "exact" or "difference".
const char* velocity_sensing_name(VelocitySensing v);

struct SensorParams {
  double position_resolution = 0.0;  ///< encoder quantum [m]; 0: none
  double position_noise = 0.0;       ///< standard deviation [m]; 0: none
  std::uint64_t seed = 0;            ///< of the noise
  VelocitySensing velocity = VelocitySensing::exact;
  double velocity_cutoff = 0.0;  ///< low-pass of the difference [Hz]; 0: none

  /// Whether the controller sees the plant's state itself.
  bool exact() const {
    return position_resolution == 0.0 && position_noise == 0.0 &&
           velocity == VelocitySensing::exact;
  }
};

/// Throws InputError naming the key (sensors.position_resolution, ...) unless the values are
/// finite and >= 0, sensing other than exact comes with sampled control (control_rate > 0 [Hz]),
/// velocity_cutoff is set only with velocity = "difference" and is below the Nyquist frequency
/// control_rate / 2.
void validate(const SensorParams& params, double control_rate);

/// The sensors of one run. Allocation- and exception-free after construction.
class Sensors {
 public:
  Sensors() = default;
  /// For ticks every control_period [s] (0: continuous control, exact sensing only).
  Sensors(const SensorParams& params, double control_period);

  /// Back to the start of a run at the initial velocity qd0 (the noise from its seed again).
  void reset(const Eigen::Vector3d& qd0);
  /// The measurement at a control tick of the plant at (q, qd).
  void measure(const Eigen::Vector3d& q, const Eigen::Vector3d& qd);
  const Eigen::Vector3d& position() const { return q_; }
  const Eigen::Vector3d& velocity() const { return qd_; }
  /// The control period T [s] and the low-pass gain alpha (1 without a filter).
  double period() const { return period_; }
  double filter_gain() const { return alpha_; }

 private:
  SensorParams params_;
  double period_ = 0.0;
  double alpha_ = 1.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool first_ = true;
  Eigen::Vector3d q_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_ = Eigen::Vector3d::Zero();
};

}  // namespace cpmsim
