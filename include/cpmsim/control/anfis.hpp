#pragma once
/// \file anfis.hpp
/// ANFIS feedforward (Jang 1993, "ANFIS: adaptive-network-based fuzzy inference system") per
/// joint, and the control law `anfis_pd` that adds it to a PD term:
///   F_i = ANFIS_i(q_d, q_d', q_d'') + Kp_i e_i + Kd_i e_i'.
///
/// Each joint's network is a first-order Sugeno system with Gaussian memberships on a grid
/// partition of its premise inputs. With the inputs normalised, u_k = (x_k - offset_k) / scale_k,
///   mu_km(u_k) = exp(-(u_k - c_km)^2 / (2 sigma_km^2)),
///   w_r = prod_k mu_k,m_k(r)(u_k)      (one rule per combination of memberships),
///   y = sum_r (w_r / sum_s w_s) (p_r . [u, 1]).
/// Inputs with 0 memberships are consequent-only: they enter every rule's linear consequent but
/// do not split the input space (a single membership would cancel in the normalisation anyway).
/// The rule weights are formed in the log domain, shifted by their maximum, so that an input far
/// outside the training range falls back on its nearest rule instead of 0 / 0.
///
/// Training (hybrid learning): every epoch, (1) forward pass: premises fixed, the consequents p
/// are the least-squares solution, ridge-regularised towards the shared linear model (see
/// anfis_solve_consequents; Householder QR with column pivoting, exact for lambda = 0); (2) backward pass:
/// consequents fixed, the centres and widths take one gradient step of length kappa (in
/// normalised units) along -grad L / |grad L|, L = (1/2N) sum (y - t)^2, the gradient by
/// backpropagation. kappa follows Jang's rule: x1.1 after four consecutive decreases of the
/// training error, x0.9 after two consecutive increase-decrease alternations. Stopping: after
/// `epochs` premise steps, or when the validation RMS has not improved by a factor (1 - 1e-3)
/// for `patience` epochs; the network returned is the one with the lowest validation RMS (the
/// training RMS when nothing is held out). Training is deterministic (no random numbers).
///
/// The model file, the training data and the whole training of the three networks:
/// control/anfis_model.hpp.

#include <array>
#include <optional>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/dynamics/friction.hpp"

namespace cpmsim {

/// Number of motion signals an input can name: q (3), q' (3), q'' (3).
inline constexpr int kAnfisMotionSignals = 9;

/// "x", "y", "z", "x_dot", ..., "z_ddot" for signal index 0..8.
const char* anfis_signal_name(int index);

/// One first-order Sugeno network (see the file comment).
struct AnfisNetwork {
  std::vector<int> signal;          ///< per input: its index into (q, q', q'') [0, 9)
  Eigen::VectorXd offset, scale;    ///< normalisation u = (x - offset) / scale
  std::vector<Eigen::VectorXd> centres;  ///< per input, normalised; empty: consequent-only
  std::vector<Eigen::VectorXd> widths;   ///< per input, sigma > 0, normalised
  Eigen::MatrixXd consequents;      ///< rules x (inputs + 1): coefficients of u, then the constant

  int inputs() const { return static_cast<int>(signal.size()); }
  int rules() const;  ///< product of the premise inputs' membership counts (1 without any)
};

/// A grid partition for inputs (signal indices), normalised on the rows of X (one column per
/// input, raw units): offset = mean, scale = standard deviation (1 for a constant column);
/// memberships[k] Gaussians per input with centres evenly spread over the normalised range of
/// the data and widths making neighbours cross at 1/2; consequents zero. Throws InputError for
/// mismatched sizes or a membership count outside [0, 9].
AnfisNetwork anfis_grid(const std::vector<int>& signal, const std::vector<int>& memberships,
                        const Eigen::MatrixXd& X);

/// Evaluates a network without allocating or throwing (work arrays sized at construction).
/// The network must outlive the evaluator.
class AnfisEvaluator {
 public:
  explicit AnfisEvaluator(const AnfisNetwork& net);
  /// The output for raw inputs x (net.inputs() values, in the order of net.signal).
  double operator()(const double* x) noexcept;
  /// The output for the motion (q, q', q''): picks the network's inputs from it.
  double operator()(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                    const Eigen::Vector3d& qdd) noexcept;
  /// After operator(): the normalised inputs and the normalised rule weights w_r / sum w.
  const std::vector<double>& normalised_inputs() const { return u_; }
  const std::vector<double>& normalised_weights() const { return w_; }

 private:
  const AnfisNetwork* net_;
  std::vector<int> premise_;     // inputs with memberships
  std::vector<int> index_;       // mixed-radix rule counter, per premise input
  std::vector<double> u_, x_, logmu_, w_;
  std::vector<int> logmu_start_;
};

/// L = (1 / 2N) sum_s (y(X_s) - t_s)^2 over the rows of X (raw inputs).
double anfis_loss(const AnfisNetwork& net, const Eigen::MatrixXd& X, const Eigen::VectorXd& t);

/// Root mean square of y(X_s) - t_s.
double anfis_rms(const AnfisNetwork& net, const Eigen::MatrixXd& X, const Eigen::VectorXd& t);

/// Forward pass of the hybrid rule, premises fixed: with ridge lambda = 0 the least-squares
/// consequents (min |Phi p - t|^2); with lambda > 0 first the shared linear model p_0 (one
/// consequent for every rule, ordinary least squares), then the rules' deviations d_r from it
/// minimising (1/N) |Phi (p_0 + d) - t|^2 + lambda |d|^2: a rule that the data hardly reach stays
/// near the global linear fit instead of extrapolating wildly. Written into net.consequents.
void anfis_solve_consequents(AnfisNetwork& net, const Eigen::MatrixXd& X, const Eigen::VectorXd& t,
                             double ridge);

/// Gradient of anfis_loss with respect to the premises (consequents fixed), by
/// backpropagation; the same layout as net.centres / net.widths.
struct AnfisPremiseGradient {
  std::vector<Eigen::VectorXd> centres, widths;
};
AnfisPremiseGradient anfis_premise_gradient(const AnfisNetwork& net, const Eigen::MatrixXd& X,
                                            const Eigen::VectorXd& t);

struct AnfisTrainOptions {
  int epochs = 100;         ///< premise steps at most
  double ridge = 1e-3;      ///< lambda of the least squares (on normalised inputs)
  double step = 0.05;       ///< initial kappa [normalised units]
  int patience = 15;        ///< epochs without validation improvement before stopping
  double min_width = 0.05;  ///< widths are kept >= this [normalised units]
};

struct AnfisTrainResult {
  AnfisNetwork net;  ///< the best epoch's
  double training_rms = 0.0, validation_rms = 0.0;
  int best_epoch = 0, epochs_run = 0;
  std::vector<double> training_history, validation_history;  ///< RMS after each forward pass
};

/// Hybrid learning from `initial` (premises; its consequents are ignored) on (X, t), validation
/// on (Xv, tv) (may have no rows). Throws InputError for bad options or too few rows.
AnfisTrainResult train_anfis(const AnfisNetwork& initial, const Eigen::MatrixXd& X,
                             const Eigen::VectorXd& t, const Eigen::MatrixXd& Xv,
                             const Eigen::VectorXd& tv, const AnfisTrainOptions& options = {});

/// The inputs of each joint's network.
enum class AnfisInputs {
  positions,  ///< (x, y, z, q_i', q_i''), memberships on x, y, z and (velocity_memberships) q_i' (the default)
  joint,      ///< (q_i, q_i', q_i''), memberships on all three (the issue's choice)
};
const char* anfis_inputs_name(AnfisInputs inputs);
/// "positions" or "joint" as AnfisInputs; nullopt for any other name.
std::optional<AnfisInputs> anfis_inputs_from_name(const std::string& name);

/// Three networks, one per joint, and how they were made.
struct AnfisFeedforward {
  std::array<AnfisNetwork, 3> joint;
  AnfisInputs inputs = AnfisInputs::positions;
  int memberships = 2;
  int velocity_memberships = 2;
  double cutoff_hz = 20.0;
  std::string source;  ///< the training data
  Eigen::Vector3d training_rms = Eigen::Vector3d::Zero(), validation_rms = Eigen::Vector3d::Zero();
  std::array<int, 3> epochs_run{}, best_epoch{};
};

/// F = ANFIS_i(q_d, q_d', q_d'') + Kp e + Kd e' (no model of the robot). Allocation- and
/// exception-free compute().
class AnfisPdLaw final : public ControlLaw {
 public:
  /// Throws InputError (key controller.anfis_model) if model is null.
  AnfisPdLaw(std::shared_ptr<const AnfisFeedforward> model, const Eigen::Vector3d& kp,
             const Eigen::Vector3d& kd);
  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* model_terms,
                        Eigen::Vector3d& requested) override;
  /// The feedforward alone at a reference.
  Eigen::Vector3d feedforward(const TrajectoryPoint& ref);

 private:
  std::shared_ptr<const AnfisFeedforward> model_;
  Eigen::Vector3d kp_, kd_;
  std::array<AnfisEvaluator, 3> eval_;
};

}  // namespace cpmsim

namespace cpmsim {

/// A feedforward's error against a plant's inverse dynamics along a trajectory.
struct FeedforwardError {
  Eigen::Vector3d rms_error = Eigen::Vector3d::Zero();  ///< RMS of (feedforward - plant) [N]
  Eigen::Vector3d max_error = Eigen::Vector3d::Zero();  ///< max |feedforward - plant| [N]
  Eigen::Vector3d rms_force = Eigen::Vector3d::Zero();  ///< RMS of the plant's force [N]
  std::size_t samples = 0;
};

/// Samples t = 0, dt, ..., duration of the trajectory; the plant's force is its inverse dynamics
/// (plant_model, the real robot) plus the static friction curve stribeck_force(friction, i, q_i')
/// at the desired motion; `feedforward` gives the force to compare (false: skip the sample).
/// Throws InputError if the trajectory leaves the plant's workspace or dt <= 0.
FeedforwardError feedforward_error(
    const std::function<bool(const TrajectoryPoint&, Eigen::Vector3d&)>& feedforward,
    const Model& plant_model, const FrictionParams& friction, const Trajectory& trajectory,
    double duration, double dt);

}  // namespace cpmsim
