#include "cpmsim/control/anfis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/QR>
#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

namespace {

constexpr const char* kSignalNames[kAnfisMotionSignals] = {
    "x", "y", "z", "x_dot", "y_dot", "z_dot", "x_ddot", "y_ddot", "z_ddot"};

// Rule weights and outputs of every row of X: W (rows x rules) normalised weights, U the
// normalised inputs (rows x inputs).
void forward_all(const AnfisNetwork& net, const Eigen::MatrixXd& X, Eigen::MatrixXd& W,
                 Eigen::MatrixXd& U) {
  AnfisEvaluator ev(net);
  const Eigen::Index n = X.rows();
  W.resize(n, net.rules());
  U.resize(n, net.inputs());
  std::vector<double> x(static_cast<std::size_t>(net.inputs()));
  for (Eigen::Index s = 0; s < n; ++s) {
    for (int k = 0; k < net.inputs(); ++k) x[static_cast<std::size_t>(k)] = X(s, k);
    ev(x.data());
    for (int r = 0; r < net.rules(); ++r) W(s, r) = ev.normalised_weights()[static_cast<std::size_t>(r)];
    for (int k = 0; k < net.inputs(); ++k) U(s, k) = ev.normalised_inputs()[static_cast<std::size_t>(k)];
  }
}

// Rule outputs g_r = p_r . [u, 1] for every row: rows x rules.
Eigen::MatrixXd rule_outputs(const AnfisNetwork& net, const Eigen::MatrixXd& U) {
  const int n = net.inputs();
  Eigen::MatrixXd G = U * net.consequents.leftCols(n).transpose();
  G.rowwise() += net.consequents.col(n).transpose();
  return G;
}

Eigen::VectorXd outputs(const AnfisNetwork& net, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd W, U;
  forward_all(net, X, W, U);
  return (W.cwiseProduct(rule_outputs(net, U))).rowwise().sum();
}


}  // namespace

const char* anfis_signal_name(int index) {
  return index >= 0 && index < kAnfisMotionSignals ? kSignalNames[index] : "unknown";
}

const char* anfis_inputs_name(AnfisInputs inputs) {
  return inputs == AnfisInputs::joint ? "joint" : "positions";
}

std::optional<AnfisInputs> anfis_inputs_from_name(const std::string& name) {
  if (name == "positions") return AnfisInputs::positions;
  if (name == "joint") return AnfisInputs::joint;
  return std::nullopt;
}

int AnfisNetwork::rules() const {
  int r = 1;
  for (const Eigen::VectorXd& c : centres) {
    if (c.size() > 0) r *= static_cast<int>(c.size());
  }
  return r;
}

AnfisNetwork anfis_grid(const std::vector<int>& signal, const std::vector<int>& memberships,
                        const Eigen::MatrixXd& X) {
  if (signal.size() != memberships.size() || static_cast<Eigen::Index>(signal.size()) != X.cols()) {
    throw InputError(fmt::format("anfis_grid: {} inputs, {} membership counts, {} data columns",
                                 signal.size(), memberships.size(), X.cols()));
  }
  if (X.rows() < 2) throw InputError("anfis_grid: at least 2 rows of data are needed");
  AnfisNetwork net;
  net.signal = signal;
  const int n = static_cast<int>(signal.size());
  net.offset.resize(n);
  net.scale.resize(n);
  net.centres.resize(static_cast<std::size_t>(n));
  net.widths.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    if (signal[kk] < 0 || signal[kk] >= kAnfisMotionSignals) {
      throw InputError(fmt::format("anfis_grid: signal {} of input {}: expected 0..8", signal[kk], k));
    }
    const int m = memberships[kk];
    if (m < 0 || m > 9) {
      throw InputError(fmt::format("membership = {}: expected 0 to 9 memberships per input", m),
                       "membership");
    }
    const Eigen::VectorXd col = X.col(k);
    const double mean = col.mean();
    const double sd = std::sqrt((col.array() - mean).square().sum() / static_cast<double>(col.size()));
    net.offset[k] = mean;
    net.scale[k] = sd > 1e-12 * std::max(1.0, std::abs(mean)) ? sd : 1.0;
    if (m == 0) continue;
    const double lo = (col.minCoeff() - mean) / net.scale[k];
    const double hi = (col.maxCoeff() - mean) / net.scale[k];
    net.centres[kk].resize(m);
    net.widths[kk].resize(m);
    // Neighbours cross at 1/2: exp(-(d/2)^2 / (2 s^2)) = 1/2, s = d / (2 sqrt(2 ln 2)).
    const double spacing = m > 1 ? (hi - lo) / (m - 1) : std::max(hi - lo, 1.0);
    for (int j = 0; j < m; ++j) {
      net.centres[kk][j] = m > 1 ? lo + spacing * j : 0.5 * (lo + hi);
      net.widths[kk][j] = std::max(spacing, 1e-3) / 2.3548200450309493;
    }
  }
  net.consequents = Eigen::MatrixXd::Zero(net.rules(), n + 1);
  return net;
}

AnfisEvaluator::AnfisEvaluator(const AnfisNetwork& net) : net_(&net) {
  const int n = net.inputs();
  int total = 0;
  for (int k = 0; k < n; ++k) {
    const int m = static_cast<int>(net.centres[static_cast<std::size_t>(k)].size());
    if (m > 0) {
      premise_.push_back(k);
      logmu_start_.push_back(total);
      total += m;
    }
  }
  index_.assign(premise_.size(), 0);
  u_.assign(static_cast<std::size_t>(n), 0.0);
  x_.assign(static_cast<std::size_t>(n), 0.0);
  logmu_.assign(static_cast<std::size_t>(total), 0.0);
  w_.assign(static_cast<std::size_t>(net.rules()), 0.0);
}

double AnfisEvaluator::operator()(const double* x) noexcept {
  const AnfisNetwork& net = *net_;
  const int n = net.inputs();
  for (int k = 0; k < n; ++k) {
    u_[static_cast<std::size_t>(k)] = (x[k] - net.offset[k]) / net.scale[k];
  }
  const std::size_t p = premise_.size();
  for (std::size_t j = 0; j < p; ++j) {
    const int k = premise_[j];
    const Eigen::VectorXd& c = net.centres[static_cast<std::size_t>(k)];
    const Eigen::VectorXd& s = net.widths[static_cast<std::size_t>(k)];
    for (Eigen::Index m = 0; m < c.size(); ++m) {
      const double d = (u_[static_cast<std::size_t>(k)] - c[m]) / s[m];
      logmu_[static_cast<std::size_t>(logmu_start_[j] + m)] = -0.5 * d * d;
    }
  }
  // Log weights over the grid, the last premise input varying fastest.
  const int rules = static_cast<int>(w_.size());
  std::fill(index_.begin(), index_.end(), 0);
  double top = -std::numeric_limits<double>::infinity();
  for (int r = 0; r < rules; ++r) {
    double lw = 0.0;
    for (std::size_t j = 0; j < p; ++j) lw += logmu_[static_cast<std::size_t>(logmu_start_[j] + index_[j])];
    w_[static_cast<std::size_t>(r)] = lw;
    top = std::max(top, lw);
    for (std::size_t j = p; j-- > 0;) {
      const int m = static_cast<int>(net.centres[static_cast<std::size_t>(premise_[j])].size());
      if (++index_[j] < m) break;
      index_[j] = 0;
    }
  }
  double sum = 0.0;
  for (double& w : w_) {
    w = std::exp(w - top);
    sum += w;
  }
  double y = 0.0;
  for (int r = 0; r < rules; ++r) {
    double& w = w_[static_cast<std::size_t>(r)];
    w /= sum;
    double g = net.consequents(r, n);
    for (int k = 0; k < n; ++k) g += net.consequents(r, k) * u_[static_cast<std::size_t>(k)];
    y += w * g;
  }
  return y;
}

double AnfisEvaluator::operator()(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                  const Eigen::Vector3d& qdd) noexcept {
  const int n = net_->inputs();
  for (int k = 0; k < n; ++k) {
    const int s = net_->signal[static_cast<std::size_t>(k)];
    x_[static_cast<std::size_t>(k)] = s < 3 ? q[s] : s < 6 ? qd[s - 3] : qdd[s - 6];
  }
  return (*this)(x_.data());
}

double anfis_loss(const AnfisNetwork& net, const Eigen::MatrixXd& X, const Eigen::VectorXd& t) {
  if (X.rows() == 0) return 0.0;
  return 0.5 * (outputs(net, X) - t).squaredNorm() / static_cast<double>(X.rows());
}

double anfis_rms(const AnfisNetwork& net, const Eigen::MatrixXd& X, const Eigen::VectorXd& t) {
  return std::sqrt(2.0 * anfis_loss(net, X, t));
}

void anfis_solve_consequents(AnfisNetwork& net, const Eigen::MatrixXd& X, const Eigen::VectorXd& t,
                             double ridge) {
  Eigen::MatrixXd W, U;
  forward_all(net, X, W, U);
  const int n = net.inputs(), rules = net.rules(), per = n + 1;
  const Eigen::Index rows = X.rows(), cols = static_cast<Eigen::Index>(rules) * per;
  // The shared linear model first (every rule the same consequent: the network is then that
  // linear function, the weights summing to 1); with ridge > 0 the rules' deviations from it are
  // what the penalty shrinks, so that a rule the data hardly reach stays near the global fit.
  Eigen::VectorXd shared = Eigen::VectorXd::Zero(per);
  Eigen::VectorXd b = t;
  if (ridge > 0.0) {
    Eigen::MatrixXd L(rows, per);
    L.leftCols(n) = U;
    L.col(n).setOnes();
    shared = L.colPivHouseholderQr().solve(t);
    b = t - L * shared;
  }
  const Eigen::Index extra = ridge > 0.0 ? cols : 0;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows + extra, cols);
  b.conservativeResize(rows + extra);
  b.tail(extra).setZero();
  for (Eigen::Index s = 0; s < rows; ++s) {
    for (int r = 0; r < rules; ++r) {
      for (int k = 0; k < n; ++k) A(s, r * per + k) = W(s, r) * U(s, k);
      A(s, r * per + n) = W(s, r);
    }
  }
  if (extra > 0) {
    A.bottomRows(extra).diagonal().setConstant(std::sqrt(ridge * static_cast<double>(rows)));
  }
  const Eigen::VectorXd p = A.colPivHouseholderQr().solve(b);
  for (int r = 0; r < rules; ++r) {
    net.consequents.row(r) = (p.segment(r * per, per) + shared).transpose();
  }
}

AnfisPremiseGradient anfis_premise_gradient(const AnfisNetwork& net, const Eigen::MatrixXd& X,
                                            const Eigen::VectorXd& t) {
  Eigen::MatrixXd W, U;
  forward_all(net, X, W, U);
  const Eigen::MatrixXd G = rule_outputs(net, U);
  const Eigen::VectorXd y = (W.cwiseProduct(G)).rowwise().sum();
  AnfisPremiseGradient grad;
  const int n = net.inputs();
  grad.centres.resize(static_cast<std::size_t>(n));
  grad.widths.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    grad.centres[kk] = Eigen::VectorXd::Zero(net.centres[kk].size());
    grad.widths[kk] = Eigen::VectorXd::Zero(net.widths[kk].size());
  }
  // Rule r's membership index on each input (the last premise input varying fastest).
  const int rules = net.rules();
  std::vector<std::vector<int>> mf(static_cast<std::size_t>(rules), std::vector<int>(static_cast<std::size_t>(n), -1));
  {
    std::vector<int> idx(static_cast<std::size_t>(n), 0);
    for (int r = 0; r < rules; ++r) {
      for (int k = 0; k < n; ++k) {
        if (net.centres[static_cast<std::size_t>(k)].size() > 0) mf[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)] = idx[static_cast<std::size_t>(k)];
      }
      for (int k = n; k-- > 0;) {
        const int m = static_cast<int>(net.centres[static_cast<std::size_t>(k)].size());
        if (m == 0) continue;
        if (++idx[static_cast<std::size_t>(k)] < m) break;
        idx[static_cast<std::size_t>(k)] = 0;
      }
    }
  }
  // dL/dy_s = (y_s - t_s) / N; dy/dw_r (through the normalisation) = (g_r - y) / sum w, and
  // dw_r/dc = w_r (u - c) / sigma^2, dw_r/dsigma = w_r (u - c)^2 / sigma^3: the sum w cancels.
  const double inv_n = 1.0 / static_cast<double>(std::max<Eigen::Index>(1, X.rows()));
  for (Eigen::Index s = 0; s < X.rows(); ++s) {
    const double dy = (y[s] - t[s]) * inv_n;
    for (int r = 0; r < rules; ++r) {
      const double a = dy * W(s, r) * (G(s, r) - y[s]);
      if (a == 0.0) continue;
      for (int k = 0; k < n; ++k) {
        const int m = mf[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)];
        if (m < 0) continue;
        const std::size_t kk = static_cast<std::size_t>(k);
        const double c = net.centres[kk][m], sg = net.widths[kk][m];
        const double d = U(s, k) - c;
        grad.centres[kk][m] += a * d / (sg * sg);
        grad.widths[kk][m] += a * d * d / (sg * sg * sg);
      }
    }
  }
  return grad;
}

AnfisTrainResult train_anfis(const AnfisNetwork& initial, const Eigen::MatrixXd& X,
                             const Eigen::VectorXd& t, const Eigen::MatrixXd& Xv,
                             const Eigen::VectorXd& tv, const AnfisTrainOptions& options) {
  if (options.epochs < 0) {
    throw InputError(fmt::format("epochs = {}: must be >= 0", options.epochs), "epochs");
  }
  if (!(options.ridge >= 0.0) || !std::isfinite(options.ridge)) {
    throw InputError(fmt::format("ridge = {}: must be a finite number >= 0", options.ridge), "ridge");
  }
  if (!(options.step > 0.0) || !std::isfinite(options.step)) {
    throw InputError(fmt::format("step = {}: must be a finite number > 0", options.step), "step");
  }
  if (options.patience < 1) {
    throw InputError(fmt::format("patience = {}: must be >= 1", options.patience), "patience");
  }
  if (!(options.min_width > 0.0)) {
    throw InputError(fmt::format("min_width = {}: must be > 0", options.min_width), "min_width");
  }
  const Eigen::Index params = static_cast<Eigen::Index>(initial.rules()) * (initial.inputs() + 1);
  if (X.rows() < params && options.ridge == 0.0) {
    throw InputError(fmt::format("{} training samples for {} consequent parameters: too few "
                                 "(fewer memberships, or a longer record)",
                                 X.rows(), params));
  }
  AnfisTrainResult res;
  AnfisNetwork net = initial;
  double kappa = options.step;
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  std::vector<double> loss_history;
  for (int epoch = 0;; ++epoch) {
    anfis_solve_consequents(net, X, t, options.ridge);
    const double train = anfis_rms(net, X, t);
    const double val = Xv.rows() > 0 ? anfis_rms(net, Xv, tv) : train;
    res.training_history.push_back(train);
    res.validation_history.push_back(val);
    res.epochs_run = epoch;
    if (val < best * (1.0 - 1e-3)) since_best = 0;
    else ++since_best;
    if (val < best) {
      best = val;
      res.net = net;
      res.best_epoch = epoch;
      res.training_rms = train;
      res.validation_rms = val;
    }
    if (epoch >= options.epochs || since_best >= options.patience) break;
    // Jang's step-size rule on the training error.
    loss_history.push_back(train);
    const std::size_t h = loss_history.size();
    if (h >= 5) {
      bool down4 = true;
      for (std::size_t i = h - 4; i < h; ++i) down4 = down4 && loss_history[i] < loss_history[i - 1];
      const bool alternate = (loss_history[h - 4] > loss_history[h - 5]) &&
                             (loss_history[h - 3] < loss_history[h - 4]) &&
                             (loss_history[h - 2] > loss_history[h - 3]) &&
                             (loss_history[h - 1] < loss_history[h - 2]);
      if (down4) kappa *= 1.1;
      else if (alternate) kappa *= 0.9;
    }
    const AnfisPremiseGradient g = anfis_premise_gradient(net, X, t);
    double norm2 = 0.0;
    for (std::size_t k = 0; k < g.centres.size(); ++k) {
      norm2 += g.centres[k].squaredNorm() + g.widths[k].squaredNorm();
    }
    if (!(norm2 > 0.0) || !std::isfinite(norm2)) break;  // nothing left to move
    const double f = kappa / std::sqrt(norm2);
    for (std::size_t k = 0; k < g.centres.size(); ++k) {
      net.centres[k] -= f * g.centres[k];
      net.widths[k] -= f * g.widths[k];
      net.widths[k] = net.widths[k].cwiseMax(options.min_width);
    }
  }
  return res;
}

namespace {

std::shared_ptr<const AnfisFeedforward> required(std::shared_ptr<const AnfisFeedforward> m) {
  if (!m) {
    throw InputError("controller.anfis_model: anfis_pd needs a model file written by cpmsim "
                     "train-anfis",
                     "controller.anfis_model");
  }
  return m;
}

}  // namespace

AnfisPdLaw::AnfisPdLaw(std::shared_ptr<const AnfisFeedforward> model, const Eigen::Vector3d& kp,
                       const Eigen::Vector3d& kd)
    : model_(required(std::move(model))),
      kp_(kp),
      kd_(kd),
      eval_{AnfisEvaluator(model_->joint[0]), AnfisEvaluator(model_->joint[1]),
            AnfisEvaluator(model_->joint[2])} {}

Eigen::Vector3d AnfisPdLaw::feedforward(const TrajectoryPoint& ref) {
  return {eval_[0](ref.q, ref.qd, ref.qdd), eval_[1](ref.q, ref.qd, ref.qdd),
          eval_[2](ref.q, ref.qd, ref.qdd)};
}

ControlStatus AnfisPdLaw::compute(double /*t*/, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                                  const Eigen::Vector3d& qd, const DynamicsTerms* /*model_terms*/,
                                  Eigen::Vector3d& requested) {
  if (!(q.allFinite() && qd.allFinite() && ref.q.allFinite() && ref.qd.allFinite() &&
        ref.qdd.allFinite())) {
    return ControlStatus::non_finite_input;
  }
  requested = feedforward(ref) + kp_.cwiseProduct(ref.q - q) + kd_.cwiseProduct(ref.qd - qd);
  return requested.allFinite() ? ControlStatus::ok : ControlStatus::non_finite_output;
}

}  // namespace cpmsim

namespace cpmsim {

FeedforwardError feedforward_error(
    const std::function<bool(const TrajectoryPoint&, Eigen::Vector3d&)>& feedforward,
    const Model& plant_model, const FrictionParams& friction, const Trajectory& trajectory,
    double duration, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError(fmt::format("dt = {}: must be > 0", dt));
  FeedforwardError out;
  DynamicsData data;
  Eigen::Array3d sum_e2 = Eigen::Array3d::Zero(), sum_f2 = Eigen::Array3d::Zero();
  const long steps = static_cast<long>(std::floor(duration / dt + 1e-9));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const TrajectoryPoint p = trajectory.at(t);
    Eigen::Vector3d plant;
    if (inverse_dynamics(plant_model, p.q, p.qd, p.qdd, data, plant) != KinematicsStatus::ok) {
      throw InputError(fmt::format("the trajectory at t = {} s, ({}, {}, {}) m, is outside the "
                                   "plant's workspace",
                                   t, p.q.x(), p.q.y(), p.q.z()));
    }
    for (int i = 0; i < 3; ++i) plant[i] += stribeck_force(friction, i, p.qd[i]);
    Eigen::Vector3d ff;
    if (!feedforward(p, ff)) continue;
    const Eigen::Array3d e = (ff - plant).array();
    sum_e2 += e.square();
    sum_f2 += plant.array().square();
    out.max_error = out.max_error.cwiseMax(e.abs().matrix());
    ++out.samples;
  }
  if (out.samples > 0) {
    const double n = static_cast<double>(out.samples);
    out.rms_error = (sum_e2 / n).sqrt().matrix();
    out.rms_force = (sum_f2 / n).sqrt().matrix();
  }
  return out;
}

}  // namespace cpmsim
