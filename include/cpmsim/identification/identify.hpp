#pragma once
/// \file identify.hpp
/// Identification of the base parameters theta (regressor.hpp) from measured positions and
/// applied forces, by least squares on the stacked regressor.
///
/// Processing (Gautier's parallel filtering):
/// 1. velocities and accelerations from the positions alone: a zero-phase low-pass (a 4th-order
///    Butterworth run forward and backward, so 8th order in magnitude with no phase lag and
///    |H(f_c)| = 1/2), then 5-point central differences (error O((2 pi f dt)^4), negligible
///    below f_c at 1 kHz);
/// 2. the regressor Y(q_f, q_f', q_f'') at every sample; its 30 entries and the three forces go
///    through the same zero-phase filter, so that filtered forces and filtered columns stay
///    consistent (the filter is linear; what it removes from one it removes from the other);
/// 3. rows near rest are left out (IdentifyOptions::min_speed); 6 / f_c seconds at either end
///    are dropped (the filter's transients decay to about 1e-6 there) and the rest is decimated
///    to f_c, so that the residuals of consecutive rows are nearly uncorrelated and the standard
///    deviations stay honest;
/// 4. ordinary least squares (Householder QR of the column-scaled matrix, SVD of R) on the first
///    1 - holdout of the rows; covariance s^2 (W^T W)^-1 with s^2 the residual variance; then
///    weighted least squares with each actuator's rows weighted by 1 / (its OLS residual RMS).
/// The held-out last part of the rows gives the cross-validation residual.
/// Cut-off default 20 Hz: it should be several times the motion's highest frequency and below
/// the noise; with 1 um encoders at 1 kHz the acceleration noise after it is about 1e-3 m/s^2.

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/model/model.hpp"

namespace cpmsim {

/// Uniformly sampled measurements: time [s], positions q [m], applied forces F [N].
struct Measurements {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> q;
  std::vector<Eigen::Vector3d> force;
  double dt = 0.0;  ///< sampling period [s]
  std::string source = "<memory>";
};

/// Parses CSV text whose header names the columns t, x, y, z, F_x, F_y, F_z (any order; other
/// columns ignored). Throws InputError "SOURCE:LINE:COL: ..." for a missing column, a
/// non-numeric or non-finite cell, a wrong number of cells, a time that does not increase
/// uniformly (steps within 0.1% of the mean step), or fewer than 3 samples.
Measurements parse_measurements_csv(std::string_view text, const std::string& source);

/// parse_measurements_csv of a file. Throws InputError for an unreadable file.
Measurements read_measurements_csv(const std::filesystem::path& path);

/// Zero-phase low-pass: a 4th-order Butterworth (cut-off f_c [Hz], sampling period dt [s]) run
/// forward, then backward, each pass started at rest on the first value it sees.
/// Throws InputError unless 0 < f_c < 0.5 / dt.
std::vector<double> zero_phase_lowpass(const std::vector<double>& x, double cutoff_hz, double dt);

struct IdentifyOptions {
  double cutoff_hz = 20.0;  ///< of the zero-phase low-pass [Hz]
  double holdout = 0.2;     ///< fraction of the rows, at the end, kept for cross-validation
  /// Rows of actuator i within rest_window_cycles / f_c of a sample where |q_i'| < min_speed are not used: near
  /// rest a slider's Coulomb friction is not F_C sign(v) (it sticks, or follows the plant's
  /// tanh), and the filter would spread that mismatch over its neighbours [m/s]. 0: use all.
  double min_speed = 0.01;
  double rest_window_cycles = 1.0;     ///< the window near rest, in periods 1 / f_c
  /// Rows kept at this many times f_c: at 1 (the default) consecutive rows' residuals are
  /// nearly uncorrelated and the standard deviations honest (test: over 30 noisy records the RMS
  /// of (estimate - truth) / std is within [0.7, 1.4] for every parameter; at 2.5 it is 1.5).
  double decimation_per_cutoff = 1.0;
  /// The forces were held from each sample to the next (a sampled controller at the sample
  /// rate): F[k] acts on [t_k, t_k+1), so the force at t_k is taken as (F[k-1] + F[k]) / 2
  /// (without it such data bias A by about 0.1% and viscous friction by about 1%).
  bool zoh_forces = false;
};

/// One least-squares solution.
struct LeastSquaresFit {
  BaseParameters theta = BaseParameters::Zero();
  BaseParameters std = BaseParameters::Zero();  ///< standard deviations
  Eigen::Vector3d residual_rms = Eigen::Vector3d::Zero();  ///< per actuator, fit rows [N]
};

struct IdentificationResult {
  LeastSquaresFit ols;
  LeastSquaresFit wls;  ///< weighted by 1 / (OLS residual RMS) per actuator: the estimate
  /// Condition number of the stacked regressor with its columns scaled to unit norm.
  double condition_number = 0.0;
  /// Residual RMS per actuator of the WLS estimate on the held-out rows, and the RMS of the
  /// held-out forces [N]; zero when nothing is held out.
  Eigen::Vector3d validation_rms = Eigen::Vector3d::Zero();
  Eigen::Vector3d validation_force_rms = Eigen::Vector3d::Zero();
  std::size_t fit_samples = 0;         ///< samples (3 rows each) in the fit
  std::size_t validation_samples = 0;  ///< held out
  std::size_t fit_rows = 0;            ///< rows (actuator equations) in the fit
  int decimation = 1;                  ///< every n-th filtered sample kept
  double dropped_edge = 0.0;           ///< time dropped at either end [s]
  /// Physically meaningless results (negative A, B, viscous or Coulomb friction).
  std::vector<std::string> warnings;
};

/// Least squares on regressor rows and forces as given (no filtering, no decimation); the last
/// `holdout` fraction of the samples is held out; `use` (one flag per sample and actuator, or
/// null for all) selects the rows. Throws InputError if fewer samples than
/// parameters remain or if the rows do not determine theta (a singular value below 1e-10 of the
/// largest): the message names the parameters the motion cannot separate.
IdentificationResult solve_identification(const std::vector<Regressor>& Y,
                                          const std::vector<Eigen::Vector3d>& force,
                                          double holdout,
                                          const std::vector<std::array<bool, 3>>* use = nullptr);

/// The controller's model an identification gives: `robot`'s lengths, posture and gravity
/// (its direction), the base parameters A, B, C, E of theta (RobotParams::base) and its
/// viscous and Coulomb friction (RobotParams::viscous, coulomb). A negative friction estimate
/// (not physical; noise on a slider that barely moves) is set to 0 with a sentence in
/// `warnings`. Throws InputError (key "robot.A" or "robot.B") if A or B is not a finite number
/// > 0: such an estimate is no model to control with.
RobotParams identified_model(const RobotParams& robot, const BaseParameters& theta,
                             std::vector<std::string>& warnings);

/// The whole processing above on measurements, for the model's geometry, posture and gravity.
/// Throws InputError for bad options, a position outside the workspace, too short a record or
/// unidentifiable data.
IdentificationResult identify(const Model& model, const Measurements& data,
                              const IdentifyOptions& options = {});

}  // namespace cpmsim
