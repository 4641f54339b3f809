#include "cpmsim/identification/identify.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"

namespace cpmsim {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

struct Cell {
  std::string_view text;
  std::size_t column;  // 1-based character column of the cell's start
};

std::vector<Cell> split_line(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    cells.push_back({trim(line.substr(start, end - start)), start + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

// One 2nd-order section, transposed direct form II.
struct Biquad {
  double b0, b1, b2, a1, a2;
};

// 4th-order Butterworth low-pass by the bilinear transform with prewarping: two sections with
// Q = 1 / (2 cos(pi/8)) and 1 / (2 cos(3 pi/8)).
std::array<Biquad, 2> butterworth4(double cutoff_hz, double dt) {
  const double pi = 3.14159265358979323846;
  const double K = std::tan(pi * cutoff_hz * dt);
  std::array<Biquad, 2> s{};
  const double Qs[2] = {1.0 / (2.0 * std::cos(pi / 8.0)), 1.0 / (2.0 * std::cos(3.0 * pi / 8.0))};
  for (int k = 0; k < 2; ++k) {
    const double Q = Qs[k];
    const double norm = 1.0 / (1.0 + K / Q + K * K);
    s[static_cast<std::size_t>(k)] = {K * K * norm, 2.0 * K * K * norm, K * K * norm,
                                      2.0 * (K * K - 1.0) * norm, (1.0 - K / Q + K * K) * norm};
  }
  return s;
}

// Runs the sections over x in place, forward (step +1) or backward (-1), from rest at the first
// value seen (states set to their steady state for a constant input; DC gain 1).
void run_sections(const std::array<Biquad, 2>& sections, std::vector<double>& x, bool forward) {
  const std::size_t n = x.size();
  if (n == 0) return;
  for (const Biquad& b : sections) {
    const double x0 = forward ? x.front() : x.back();
    double z2 = (b.b2 - b.a2) * x0;
    double z1 = (b.b1 - b.a1) * x0 + z2;
    for (std::size_t j = 0; j < n; ++j) {
      double& v = x[forward ? j : n - 1 - j];
      const double in = v;
      const double y = b.b0 * in + z1;
      z1 = b.b1 * in - b.a1 * y + z2;
      z2 = b.b2 * in - b.a2 * y;
      v = y;
    }
  }
}

void check_cutoff(double cutoff_hz, double dt) {
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 / dt) || !std::isfinite(cutoff_hz)) {
    throw InputError(fmt::format("--cutoff = {} Hz: must be > 0 and below the Nyquist frequency "
                                 "{} Hz of the data (sampling period {} s)",
                                 cutoff_hz, 0.5 / dt, dt),
                     "cutoff");
  }
}

double rms(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return v.size() == 0 ? 0.0 : std::sqrt(v.squaredNorm() / static_cast<double>(v.size()));
}

// Rows of actuator i of a stacked vector (act[r]: the actuator of row r).
Eigen::VectorXd actuator_rows(const Eigen::VectorXd& v, const std::vector<int>& act, int i) {
  Eigen::VectorXd out(v.size());
  Eigen::Index n = 0;
  for (Eigen::Index r = 0; r < v.size(); ++r) {
    if (act[static_cast<std::size_t>(r)] == i) out[n++] = v[r];
  }
  return out.head(n);
}

struct Solved {
  BaseParameters theta;
  BaseParameters std;
  Eigen::VectorXd residual;
  double condition = 0.0;
};

// Least squares W theta = b with rows scaled by `row_weight` per actuator: column scaling to unit
// norm, Householder QR, SVD of R.
Solved solve_weighted(const Eigen::MatrixXd& W, const Eigen::VectorXd& b,
                      const std::vector<int>& act, const Eigen::Vector3d& row_weight) {
  const Eigen::Index rows = W.rows();
  Eigen::MatrixXd Ws(rows, kNumBaseParameters);
  Eigen::VectorXd bs(rows);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const double w = row_weight[act[static_cast<std::size_t>(r)]];
    Ws.row(r) = w * W.row(r);
    bs[r] = w * b[r];
  }
  BaseParameters scale;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double n = Ws.col(j).norm();
    scale[j] = n > 0.0 ? n : 1.0;
    Ws.col(j) /= scale[j];
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Ws);
  const Eigen::Matrix<double, kNumBaseParameters, kNumBaseParameters> R =
      qr.matrixQR().topRows<kNumBaseParameters>().triangularView<Eigen::Upper>();
  const Eigen::VectorXd qtb = qr.householderQ().adjoint() * bs;
  const Eigen::JacobiSVD<Eigen::Matrix<double, kNumBaseParameters, kNumBaseParameters>> svd(
      R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  Solved out;
  out.condition = s[kNumBaseParameters - 1] > 0.0 ? s[0] / s[kNumBaseParameters - 1]
                                                  : std::numeric_limits<double>::infinity();
  if (!(s[kNumBaseParameters - 1] > 1e-10 * s[0])) {
    // Name the parameters in the directions the rows leave undetermined.
    std::string names;
    for (int k = 0; k < kNumBaseParameters; ++k) {
      if (s[k] > 1e-10 * s[0]) continue;
      for (int j = 0; j < kNumBaseParameters; ++j) {
        if (std::abs(svd.matrixV()(j, k)) > 0.1 &&
            names.find(base_parameter_name(j)) == std::string::npos) {
          names += (names.empty() ? "" : ", ") + std::string(base_parameter_name(j));
        }
      }
    }
    throw InputError(fmt::format(
        "the motion does not determine every parameter (condition number {:.3g}): it cannot "
        "separate {}; an axis needs motion with velocity reversals for its friction, and A, B, "
        "C, E need motion along all three axes over the workspace",
        out.condition, names));
  }
  const Eigen::Matrix<double, kNumBaseParameters, 1> ts =
      svd.matrixV() * (svd.singularValues().cwiseInverse().asDiagonal() *
                       (svd.matrixU().transpose() * qtb.head<kNumBaseParameters>()));
  out.theta = ts.cwiseQuotient(scale);
  out.residual = b - W * out.theta;  // unweighted
  const Eigen::VectorXd wres = bs - Ws * ts;
  const double dof = static_cast<double>(rows - kNumBaseParameters);
  const double s2 = wres.squaredNorm() / dof;
  // cov(ts) = s2 V S^-2 V^T; theta = ts / scale.
  const Eigen::Matrix<double, kNumBaseParameters, kNumBaseParameters> VS =
      svd.matrixV() * svd.singularValues().cwiseInverse().asDiagonal();
  for (int j = 0; j < kNumBaseParameters; ++j) {
    out.std[j] = std::sqrt(s2 * VS.row(j).squaredNorm()) / scale[j];
  }
  return out;
}

void stack(const std::vector<Regressor>& Y, const std::vector<Eigen::Vector3d>& F,
           const std::vector<std::array<bool, 3>>* use, std::size_t begin, std::size_t end,
           Eigen::MatrixXd& W, Eigen::VectorXd& b, std::vector<int>& act) {
  Eigen::Index rows = 0;
  for (std::size_t k = begin; k < end; ++k) {
    for (int i = 0; i < 3; ++i) rows += (use == nullptr || (*use)[k][static_cast<std::size_t>(i)]);
  }
  W.resize(rows, kNumBaseParameters);
  b.resize(rows);
  act.clear();
  Eigen::Index r = 0;
  for (std::size_t k = begin; k < end; ++k) {
    for (int i = 0; i < 3; ++i) {
      if (use != nullptr && !(*use)[k][static_cast<std::size_t>(i)]) continue;
      W.row(r) = Y[k].row(i);
      b[r] = F[k][i];
      act.push_back(i);
      ++r;
    }
  }
}

std::string format_parameter(int j, double v, double s) {
  const char* unit = j == kParamA ? "kg" : j == kParamB ? "kg m^2" : j == kParamC ? "N m"
                   : j == kParamE ? "N" : j < kParamCoulomb ? "N s/m" : "N";
  return fmt::format("{} = {:.6g} +- {:.2g} {}", base_parameter_name(j), v, s, unit);
}

}  // namespace

Measurements parse_measurements_csv(std::string_view text, const std::string& source) {
  static const char* const wanted[7] = {"t", "x", "y", "z", "F_x", "F_y", "F_z"};
  Measurements m;
  m.source = source;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  std::array<std::size_t, 7> index{};
  std::size_t fields = 0;
  bool header = false;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<Cell> cells = split_line(line);
    if (!header) {
      header = true;
      fields = cells.size();
      std::string found;
      for (const Cell& c : cells) found += (found.empty() ? "" : ", ") + std::string(c.text);
      for (int w = 0; w < 7; ++w) {
        std::size_t hit = cells.size();
        for (std::size_t c = 0; c < cells.size(); ++c) {
          if (cells[c].text != wanted[w]) continue;
          if (hit != cells.size()) {
            throw InputError(fmt::format("{}:{}:{}: column '{}' appears twice in the header",
                                         source, line_no, cells[c].column, wanted[w]));
          }
          hit = c;
        }
        if (hit == cells.size()) {
          throw InputError(fmt::format(
              "{}:{}: the header has no column '{}': identify needs t, x, y, z, F_x, F_y, F_z "
              "(columns found: {})",
              source, line_no, wanted[w], found));
        }
        index[static_cast<std::size_t>(w)] = hit;
      }
      continue;
    }
    if (cells.size() != fields) {
      throw InputError(fmt::format("{}:{}: {} cells, the header has {}", source, line_no,
                                   cells.size(), fields));
    }
    double v[7];
    for (int w = 0; w < 7; ++w) {
      const Cell& c = cells[index[static_cast<std::size_t>(w)]];
      const std::string s(c.text);
      char* end = nullptr;
      errno = 0;
      const double d = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(d)) {
        throw InputError(fmt::format("{}:{}:{}: column '{}' = '{}': expected a finite number",
                                     source, line_no, c.column, wanted[w], s));
      }
      v[w] = d;
    }
    if (!m.t.empty()) {
      const double step = v[0] - m.t.back();
      const double first = m.t.size() >= 2 ? m.t[1] - m.t[0] : step;
      const Cell& c = cells[index[0]];
      if (!(step > 0.0)) {
        throw InputError(fmt::format("{}:{}:{}: t = {} does not increase (previous {})", source,
                                     line_no, c.column, v[0], m.t.back()));
      }
      if (std::abs(step - first) > 1e-3 * first) {
        throw InputError(fmt::format(
            "{}:{}:{}: t = {}: a step of {} s after {} s steps; identify needs uniform sampling "
            "(resample the data first)",
            source, line_no, c.column, v[0], step, first));
      }
    }
    m.t.push_back(v[0]);
    m.q.emplace_back(v[1], v[2], v[3]);
    m.force.emplace_back(v[4], v[5], v[6]);
  }
  if (!header) throw InputError(fmt::format("{}: empty: expected a CSV header and samples", source));
  if (m.t.size() < 3) {
    throw InputError(fmt::format("{}: {} samples: identify needs many more", source, m.t.size()));
  }
  m.dt = (m.t.back() - m.t.front()) / static_cast<double>(m.t.size() - 1);
  return m;
}

Measurements read_measurements_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) {
    throw InputError(fmt::format("{}: cannot read the file", path.string()));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_measurements_csv(ss.str(), path.string());
}

std::vector<double> zero_phase_lowpass(const std::vector<double>& x, double cutoff_hz, double dt) {
  check_cutoff(cutoff_hz, dt);
  const std::array<Biquad, 2> sections = butterworth4(cutoff_hz, dt);
  std::vector<double> y = x;
  run_sections(sections, y, true);
  run_sections(sections, y, false);
  return y;
}

IdentificationResult solve_identification(const std::vector<Regressor>& Y,
                                          const std::vector<Eigen::Vector3d>& force,
                                          double holdout,
                                          const std::vector<std::array<bool, 3>>* use) {
  if (!(holdout >= 0.0) || !(holdout < 1.0)) {
    throw InputError(fmt::format("--holdout = {}: must be in [0, 1)", holdout), "holdout");
  }
  const std::size_t n = std::min(Y.size(), force.size());
  const std::size_t n_val = static_cast<std::size_t>(std::floor(holdout * static_cast<double>(n)));
  const std::size_t n_fit = n - n_val;
  IdentificationResult r;
  r.fit_samples = n_fit;
  r.validation_samples = n_val;
  Eigen::MatrixXd W;
  Eigen::VectorXd b;
  std::vector<int> act;
  stack(Y, force, use, 0, n_fit, W, b, act);
  r.fit_rows = static_cast<std::size_t>(W.rows());
  if (W.rows() < 2 * kNumBaseParameters) {
    throw InputError(fmt::format("{} rows to fit (of {} samples): too few for {} parameters",
                                 W.rows(), n_fit, kNumBaseParameters));
  }
  const Solved ols = solve_weighted(W, b, act, Eigen::Vector3d::Ones());
  r.condition_number = ols.condition;
  r.ols.theta = ols.theta;
  r.ols.std = ols.std;
  Eigen::Vector3d sigma;
  for (int i = 0; i < 3; ++i) {
    r.ols.residual_rms[i] = rms(actuator_rows(ols.residual, act, i));
    sigma[i] = r.ols.residual_rms[i];
  }
  // Weights 1 / sigma_i, relative to the largest so that an exact fit stays well scaled.
  Eigen::Vector3d weight = Eigen::Vector3d::Ones();
  if (sigma.minCoeff() > 0.0) weight = sigma.maxCoeff() * sigma.cwiseInverse();
  const Solved wls = solve_weighted(W, b, act, weight);
  r.wls.theta = wls.theta;
  r.wls.std = wls.std;
  for (int i = 0; i < 3; ++i) r.wls.residual_rms[i] = rms(actuator_rows(wls.residual, act, i));
  if (n_val > 0) {
    Eigen::MatrixXd Wv;
    Eigen::VectorXd bv;
    std::vector<int> act_v;
    stack(Y, force, use, n_fit, n, Wv, bv, act_v);
    const Eigen::VectorXd res = bv - Wv * r.wls.theta;
    for (int i = 0; i < 3; ++i) {
      r.validation_rms[i] = rms(actuator_rows(res, act_v, i));
      r.validation_force_rms[i] = rms(actuator_rows(bv, act_v, i));
    }
  }
  const BaseParameters& th = r.wls.theta;
  const BaseParameters& sd = r.wls.std;
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const bool must_be_positive = j == kParamA || j == kParamB;
    if ((must_be_positive && !(th[j] > 0.0)) || (!must_be_positive && j >= kParamViscous &&
                                                  th[j] < 0.0)) {
      r.warnings.push_back(fmt::format(
          "{}: {} is physically meaningless (the data or the model of the friction may be at "
          "fault)",
          format_parameter(j, th[j], sd[j]), must_be_positive ? "not positive" : "negative"));
    }
  }
  return r;
}

IdentificationResult identify(const Model& model, const Measurements& data,
                              const IdentifyOptions& options) {
  const double dt = data.dt;
  check_cutoff(options.cutoff_hz, dt);
  if (!(options.min_speed >= 0.0) || !std::isfinite(options.min_speed)) {
    throw InputError(fmt::format("--min-speed = {} m/s: must be >= 0", options.min_speed),
                     "min_speed");
  }
  const std::size_t n = data.t.size();
  const std::size_t edge = static_cast<std::size_t>(std::ceil(6.0 / (options.cutoff_hz * dt))) + 2;
  if (n < 2 * edge + 10 * kNumBaseParameters) {
    throw InputError(fmt::format(
        "{}: {} samples ({} s): too short for the cut-off {} Hz, whose filter drops {} s at "
        "either end",
        data.source, n, dt * static_cast<double>(n - 1), options.cutoff_hz,
        dt * static_cast<double>(edge)));
  }
  const std::array<Biquad, 2> sections = butterworth4(options.cutoff_hz, dt);
  const auto filter = [&sections](std::vector<double>& x) {
    run_sections(sections, x, true);
    run_sections(sections, x, false);
  };
  // Filtered positions, then 5-point central differences.
  std::array<std::vector<double>, 3> qf;
  for (int i = 0; i < 3; ++i) {
    auto& v = qf[static_cast<std::size_t>(i)];
    v.resize(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = data.q[k][i];
    filter(v);
  }
  // The regressor's entries (30 signals) and the forces (3), then filtered alike.
  std::vector<std::vector<double>> y(3 * kNumBaseParameters, std::vector<double>(n, 0.0));
  std::array<std::vector<double>, 3> f;
  for (int i = 0; i < 3; ++i) {
    auto& v = f[static_cast<std::size_t>(i)];
    v.resize(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = data.force[k][i];
    if (options.zoh_forces) {
      // Held over [t_k, t_k+1): around t_k the force is the mean of the two holds.
      for (std::size_t k = n; k-- > 1;) v[k] = 0.5 * (v[k] + v[k - 1]);
    }
    filter(v);
  }
  KinematicsData kin;
  Regressor Yk;
  // Per actuator, whether the filtered speed is below min_speed (Coulomb friction undefined).
  std::vector<std::array<bool, 3>> slow(n, {true, true, true});
  const double inv12dt = 1.0 / (12.0 * dt);
  const double inv12dt2 = 1.0 / (12.0 * dt * dt);
  for (std::size_t k = 2; k + 2 < n; ++k) {
    Eigen::Vector3d q, qd, qdd;
    for (int i = 0; i < 3; ++i) {
      const auto& v = qf[static_cast<std::size_t>(i)];
      q[i] = v[k];
      qd[i] = (v[k - 2] - 8.0 * v[k - 1] + 8.0 * v[k + 1] - v[k + 2]) * inv12dt;
      qdd[i] = (-v[k - 2] + 16.0 * v[k - 1] - 30.0 * v[k] + 16.0 * v[k + 1] - v[k + 2]) * inv12dt2;
    }
    if (compute_regressor(model, q, qd, qdd, kin, Yk) != KinematicsStatus::ok) {
      throw InputError(fmt::format(
          "{}: the (filtered) position ({}, {}, {}) m at t = {} s is outside the workspace of "
          "the robot identified (its geometry and posture come from --scenario)",
          data.source, q.x(), q.y(), q.z(), data.t[k]));
    }
    for (int c = 0; c < kNumBaseParameters; ++c) {
      for (int i = 0; i < 3; ++i) y[static_cast<std::size_t>(3 * c + i)][k] = Yk(i, c);
    }
    for (int i = 0; i < 3; ++i) slow[k][static_cast<std::size_t>(i)] = std::abs(qd[i]) < options.min_speed;
  }
  for (auto& v : y) filter(v);
  // A row is used when no slow sample of its actuator lies within +-window (by 1 / f_c the
  // filter's impulse response has decayed to a few percent of its peak), so that the mismatch of the Coulomb
  // model near rest (sticking, tanh) does not leak into it through the filter.
  const std::size_t window = static_cast<std::size_t>(std::ceil(options.rest_window_cycles / (options.cutoff_hz * dt)));
  std::vector<std::array<bool, 3>> use_all(n, {true, true, true});
  for (int i = 0; i < 3; ++i) {
    const std::size_t ii = static_cast<std::size_t>(i);
    std::size_t since = window + 1;  // samples since the last slow one, forward
    for (std::size_t k = 0; k < n; ++k) {
      since = slow[k][ii] ? 0 : since + 1;
      if (since <= window) use_all[k][ii] = false;
    }
    since = window + 1;
    for (std::size_t k = n; k-- > 0;) {
      since = slow[k][ii] ? 0 : since + 1;
      if (since <= window) use_all[k][ii] = false;
    }
  }
  // Keep [edge, n - edge), decimated to about f_c.
  const int decimation = std::max(1, static_cast<int>(std::floor(1.0 / (options.decimation_per_cutoff * options.cutoff_hz * dt))));
  std::vector<Regressor> Ys;
  std::vector<Eigen::Vector3d> Fs;
  std::vector<std::array<bool, 3>> use;
  for (std::size_t k = edge; k + edge < n; k += static_cast<std::size_t>(decimation)) {
    use.push_back(options.min_speed > 0.0 ? use_all[k] : std::array<bool, 3>{true, true, true});
    Regressor Yd;
    for (int c = 0; c < kNumBaseParameters; ++c) {
      for (int i = 0; i < 3; ++i) Yd(i, c) = y[static_cast<std::size_t>(3 * c + i)][k];
    }
    Ys.push_back(Yd);
    Fs.emplace_back(f[0][k], f[1][k], f[2][k]);
  }
  IdentificationResult r;
  try {
    r = solve_identification(Ys, Fs, options.holdout, &use);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", data.source, e.what()), e.key());
  }
  r.decimation = decimation;
  r.dropped_edge = dt * static_cast<double>(edge);
  return r;
}

RobotParams identified_model(const RobotParams& robot, const BaseParameters& theta,
                             std::vector<std::string>& warnings) {
  for (const int j : {static_cast<int>(kParamA), static_cast<int>(kParamB)}) {
    if (!std::isfinite(theta[j]) || !(theta[j] > 0.0)) {
      throw InputError(fmt::format("robot.{} = {}: the identified {} must be a finite number > 0 "
                                   "to make a model (the data do not excite it, or are not of "
                                   "this robot)",
                                   base_parameter_name(j), theta[j], base_parameter_name(j)),
                       std::string("robot.") + base_parameter_name(j));
    }
  }
  RobotParams r = robot;
  r.base = DynamicBaseParameters{theta[kParamA], theta[kParamB], theta[kParamC], theta[kParamE]};
  for (int i = 0; i < 3; ++i) {
    for (const int j : {kParamViscous + i, kParamCoulomb + i}) {
      double v = theta[j];
      if (v < 0.0) {
        warnings.push_back(fmt::format("{} = {:.4g} is negative: the model's friction there is "
                                       "set to 0",
                                       base_parameter_name(j), v));
        v = 0.0;
      }
      (j < kParamCoulomb ? r.viscous : r.coulomb)[i] = v;
    }
  }
  return r;
}

}  // namespace cpmsim

