#include "cpmsim/study/excitation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string_view>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <fmt/format.h>
#include <nlopt.h>
#include <toml++/toml.h>

#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/numeric.hpp"

namespace cpmsim {

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kRankTolerance = 1e-10;  // identify's threshold (solve_weighted)

// Condition of the used rows W (rows x 10) with columns scaled to unit norm.
RegressorCondition condition_of(Eigen::MatrixXd W, bool with_directions) {
  RegressorCondition c;
  c.rows = static_cast<std::size_t>(W.rows());
  if (W.rows() < kNumBaseParameters) {
    // Fewer rows than parameters: pad with zero rows (same singular values, plus zeros).
    const Eigen::Index r = W.rows();
    W.conservativeResize(kNumBaseParameters, Eigen::NoChange);
    W.bottomRows(kNumBaseParameters - r).setZero();
  }
  for (int j = 0; j < kNumBaseParameters; ++j) {
    const double n = W.col(j).norm();
    if (n > 0.0) W.col(j) /= n;
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(W);
  const Eigen::Matrix<double, kNumBaseParameters, kNumBaseParameters> R =
      qr.matrixQR().topRows<kNumBaseParameters>().triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::Matrix<double, kNumBaseParameters, kNumBaseParameters>> svd(
      R, with_directions ? Eigen::ComputeFullV : 0);
  const auto& s = svd.singularValues();
  const double smin = s[kNumBaseParameters - 1];
  c.condition_number = smin > 0.0 ? s[0] / smin : kInf;
  c.rank = 0;
  for (int k = 0; k < kNumBaseParameters; ++k) c.rank += s[k] > kRankTolerance * s[0];
  if (with_directions) {
    const auto& V = svd.matrixV();
    for (int j = 0; j < kNumBaseParameters; ++j) {
      bool involved = false;
      if (c.rank < kNumBaseParameters) {
        for (int k = c.rank; k < kNumBaseParameters; ++k) involved = involved || std::abs(V(j, k)) > 0.1;
      } else {
        involved = std::abs(V(j, kNumBaseParameters - 1)) > 0.3;
      }
      if (involved) c.weakest.push_back(j);
    }
  }
  return c;
}

double whole_periods_frequency(const ExcitationOptions& o, int& periods) {
  if (!std::isfinite(o.duration) || !(o.duration > 0.0)) {
    throw InputError(fmt::format("--duration = {} s: must be a finite number > 0", o.duration),
                     "duration");
  }
  if (o.base_frequency == 0.0) {
    periods = static_cast<int>(std::max(1.0, std::round(o.duration * 0.2)));
  } else {
    if (!std::isfinite(o.base_frequency) || !(o.base_frequency > 0.0)) {
      throw InputError(fmt::format("--base-frequency = {} Hz: must be a finite number > 0",
                                   o.base_frequency),
                       "base_frequency");
    }
    const double p = o.duration * o.base_frequency;
    if (p < 0.5 || std::abs(p - std::round(p)) > 1e-9 * std::max(1.0, p)) {
      throw InputError(fmt::format("--base-frequency = {} Hz: --duration = {} s holds {:.6g} "
                                   "periods; it must hold a whole number of them (>= 1), so that "
                                   "the motion ends at rest",
                                   o.base_frequency, o.duration, p),
                       "base_frequency");
    }
    periods = static_cast<int>(std::round(p));
  }
  if (periods > FourierTrajectory::kMaxPeriods) {
    throw InputError(fmt::format("--duration = {} s: {} periods, more than {}", o.duration, periods,
                                 FourierTrajectory::kMaxPeriods),
                     "duration");
  }
  return static_cast<double>(periods) / o.duration;
}

void check_options(const ExcitationOptions& o) {
  if (o.harmonics < 2 || o.harmonics > FourierTrajectory::kMaxHarmonics) {
    throw InputError(fmt::format("--harmonics = {}: expected 2 to {} (the start at rest fixes "
                                 "one sine and one cosine coefficient per axis)",
                                 o.harmonics, FourierTrajectory::kMaxHarmonics),
                     "harmonics");
  }
  if (o.samples_per_period < 0 || o.samples_per_period > 100000) {
    throw InputError(fmt::format("samples_per_period = {}: expected 0 (automatic) to 100000",
                                 o.samples_per_period),
                     "samples_per_period");
  }
  const auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v < hi; };
  if (!in(o.min_speed, 0.0, kInf)) {
    throw InputError(fmt::format("--min-speed = {} m/s: must be >= 0", o.min_speed), "min_speed");
  }
  if (!in(o.force_margin, 0.0, 1.0)) {
    throw InputError(fmt::format("--force-margin = {}: must be in [0, 1)", o.force_margin),
                     "force_margin");
  }
  if (!in(o.singularity_margin_extra, 0.0, 1.0)) {
    throw InputError(fmt::format("singularity_margin_extra = {}: must be in [0, 1)",
                                 o.singularity_margin_extra),
                     "singularity_margin_extra");
  }
  if (o.restarts < 0 || o.restarts > 100) {
    throw InputError(fmt::format("--restarts = {}: expected 0 to 100", o.restarts), "restarts");
  }
  if (o.max_evaluations < 1) {
    throw InputError(fmt::format("--max-evaluations = {}: must be >= 1", o.max_evaluations),
                     "max_evaluations");
  }
  if (!(o.max_time > 0.0)) {
    throw InputError(fmt::format("--max-time = {} s: must be > 0", o.max_time), "max_time");
  }
}

// The optimisation problem: x = (centre [3], then per axis a_i1..a_i,N-1, b_i1..b_i,N-1).
struct Problem {
  const Model* model = nullptr;
  const Model* plant = nullptr;  // null: the model is the plant's robot
  BaseParameters theta_plant = BaseParameters::Zero();
  double force_limit = kInf;
  double singularity_bound = 0.0;
  int harmonics = 2;
  double base_frequency = 0.2;
  int samples = 200;
  double min_speed = 0.01;
  int evaluations = 0;
  Eigen::MatrixXd W;  // reused rows
  KinematicsData kin, kin_plant;
};

int dimension(int harmonics) { return 3 + 6 * (harmonics - 1); }

FourierTrajectory decode(const Problem& p, const double* x, int periods) {
  const int n = p.harmonics;
  FourierTrajectory::Coefficients a(3, n), b(3, n);
  for (int i = 0; i < 3; ++i) {
    const double* xa = x + 3 + i * 2 * (n - 1);
    const double* xb = xa + (n - 1);
    double sa = 0.0, sb = 0.0;
    for (int l = 0; l + 1 < n; ++l) {
      a(i, l) = xa[l];
      b(i, l) = xb[l];
      sa += xa[l];
      sb += (l + 1) * xb[l];
    }
    a(i, n - 1) = -sa;
    b(i, n - 1) = -sb / n;
  }
  return FourierTrajectory(Eigen::Vector3d(x[0], x[1], x[2]), p.base_frequency, periods,
                           std::move(a), std::move(b));
}

struct Evaluation {
  double violation = 0.0;  // summed relative violations of the constraints
  Eigen::Vector3d peak_force = Eigen::Vector3d::Zero();
  double min_measure = kInf;
  Eigen::Index rows = 0;
};

// Samples one period at `samples` times: the used regressor rows into p.W, and the constraints.
Evaluation evaluate(Problem& p, const FourierTrajectory& f, int samples) {
  Evaluation e;
  p.W.resize(3 * samples, kNumBaseParameters);
  Regressor Y, Yp;
  const double T = f.period();
  for (int k = 0; k < samples; ++k) {
    const TrajectoryPoint tp = f.series_at(T * k / samples);
    // The sliders' strokes (the built machine's, [robot]'s): the excess relative to the stroke.
    const RobotParams& design = p.model->params();
    for (int i = 0; i < 3; ++i) {
      const double excess = std::max(design.stroke_min[i] - tp.q[i], tp.q[i] - design.stroke_max[i]);
      if (excess > 0.0) {
        const double width = design.stroke_max[i] - design.stroke_min[i];
        e.violation += excess / (std::isfinite(width) ? width : 1.0);
      } else if (std::isnan(tp.q[i])) {
        e.violation += 1.0;
      }
    }
    if (compute_regressor(*p.model, tp.q, tp.qd, tp.qdd, p.kin, Y) != KinematicsStatus::ok) {
      e.violation += 1.0;
      continue;
    }
    bool plant_ok = true;
    if (p.plant != nullptr) {
      plant_ok = compute_regressor(*p.plant, tp.q, tp.qd, tp.qdd, p.kin_plant, Yp) == KinematicsStatus::ok;
      if (!plant_ok) e.violation += 1.0;
    }
    for (int i = 0; i < 3; ++i) {
      double m = singularity_measure(p.kin, i);
      if (p.plant != nullptr && plant_ok) m = std::min(m, singularity_measure(p.kin_plant, i));
      e.min_measure = std::min(e.min_measure, m);
      if (m < p.singularity_bound) e.violation += (p.singularity_bound - m) / p.singularity_bound;
    }
    if (plant_ok) {
      const Eigen::Vector3d F = (p.plant != nullptr ? Yp : Y) * p.theta_plant;
      e.peak_force = e.peak_force.cwiseMax(F.cwiseAbs());
      if (std::isfinite(p.force_limit)) {
        for (int i = 0; i < 3; ++i) {
          const double excess = std::abs(F[i]) - p.force_limit;
          if (excess > 0.0) e.violation += excess / p.force_limit;
        }
      }
    }
    for (int i = 0; i < 3; ++i) {
      if (std::abs(tp.qd[i]) >= p.min_speed) p.W.row(e.rows++) = Y.row(i);
    }
  }
  return e;
}

double cost(Problem& p, const double* x) {
  ++p.evaluations;
  try {
    const FourierTrajectory f = decode(p, x, 1);
    const Evaluation e = evaluate(p, f, p.samples);
    if (e.violation > 0.0) return 1000.0 + e.violation;
    const RegressorCondition c = condition_of(p.W.topRows(e.rows), false);
    return std::min(100.0, std::log10(c.condition_number));
  } catch (...) {  // nothing may be thrown through NLopt's C code
    return 1e6;
  }
}

double nlopt_cost(unsigned, const double* x, double*, void* data) {
  return cost(*static_cast<Problem*>(data), x);
}

// Uniform in [-1, 1) from the raw 32-bit output (the same on every platform, unlike
// std::uniform_real_distribution).
double uniform(std::mt19937& rng) { return static_cast<double>(rng()) / 2147483648.0 - 1.0; }

}  // namespace

RegressorCondition regressor_condition(const Model& model, const Trajectory& trajectory,
                                       double t0, double t1, std::size_t samples,
                                       double min_speed) {
  if (samples < 1) throw InputError("regressor_condition: samples must be >= 1", "samples");
  Eigen::MatrixXd W(3 * static_cast<Eigen::Index>(samples), kNumBaseParameters);
  Eigen::Index rows = 0;
  KinematicsData kin;
  Regressor Y;
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = t0 + (t1 - t0) * static_cast<double>(k) / static_cast<double>(samples);
    const TrajectoryPoint p = trajectory.at(t);
    if (compute_regressor(model, p.q, p.qd, p.qdd, kin, Y) != KinematicsStatus::ok) {
      throw InputError(fmt::format("trajectory: q_d(t = {:.6g} s) = ({:.6g}, {:.6g}, {:.6g}) m is "
                                   "outside the workspace",
                                   t, p.q.x(), p.q.y(), p.q.z()),
                       "trajectory");
    }
    for (int i = 0; i < 3; ++i) {
      if (std::abs(p.qd[i]) >= min_speed) W.row(rows++) = Y.row(i);
    }
  }
  RegressorCondition c = condition_of(W.topRows(rows), true);
  c.samples = samples;
  return c;
}

ExcitationResult optimise_excitation(const Scenario& sc, const ExcitationOptions& options) {
  check_options(options);
  ExcitationResult r;
  r.base_frequency = whole_periods_frequency(options, r.periods);
  const Model model(sc.robot);
  const Model plant(sc.plant.robot_for(sc.robot));
  Problem p;
  p.model = &model;
  p.plant = sc.plant.robot ? &plant : nullptr;
  p.theta_plant = base_parameters(plant, sc.plant.friction);
  p.force_limit = (1.0 - options.force_margin) * sc.actuators.max_force;
  p.singularity_bound = sc.simulation.singularity_margin + options.singularity_margin_extra;
  p.harmonics = options.harmonics;
  p.base_frequency = r.base_frequency;
  p.samples = options.samples_per_period > 0 ? options.samples_per_period
                                             : std::max(200, 40 * options.harmonics);
  p.min_speed = options.min_speed;
  r.force_limit = p.force_limit;
  r.singularity_bound = p.singularity_bound;

  // The centre: the mean position of the scenario's own trajectory.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  {
    const int n = 1000;
    const double d = sc.trajectory.duration();
    for (int k = 0; k < n; ++k) centre += sc.trajectory.at(d * k / n).q / n;
  }
  const int n = options.harmonics;
  const int dim = dimension(n);
  const double w = kTwoPi * r.base_frequency;
  const double reach = 0.05;  // start: about 5 cm of motion per axis [m]
  // Coefficients of harmonic l scaled to a position amplitude of reach / N.
  const auto coefficient_scale = [&](int l) { return w * (l + 1) * reach / n; };
  std::vector<double> step(static_cast<std::size_t>(dim));
  for (int i = 0; i < 3; ++i) step[static_cast<std::size_t>(i)] = 0.01;
  for (int i = 0; i < 3; ++i) {
    for (int l = 0; l + 1 < n; ++l) {
      const double s = 0.5 * coefficient_scale(l);
      step[static_cast<std::size_t>(3 + i * 2 * (n - 1) + l)] = s;
      step[static_cast<std::size_t>(3 + i * 2 * (n - 1) + (n - 1) + l)] = s;
    }
  }

  const auto start_clock = std::chrono::steady_clock::now();
  std::vector<double> best_x;
  double best_cost = kInf;
  const int starts = 1 + options.restarts;
  for (int s = 0; s < starts; ++s) {
    // Start s: a fixed pattern (s = 0) or seeded uniform values, shrunk until feasible.
    std::mt19937 rng(static_cast<std::uint32_t>(s));
    std::vector<double> x(static_cast<std::size_t>(dim));
    x[0] = centre.x();
    x[1] = centre.y();
    x[2] = centre.z();
    for (int i = 0; i < 3; ++i) {
      for (int l = 0; l + 1 < n; ++l) {
        const double ua = s == 0 ? std::sin(1.0 + 2.1 * i + 1.3 * l) : uniform(rng);
        const double ub = s == 0 ? std::cos(0.4 + 1.7 * i + 2.9 * l) : uniform(rng);
        x[static_cast<std::size_t>(3 + i * 2 * (n - 1) + l)] = ua * coefficient_scale(l);
        x[static_cast<std::size_t>(3 + i * 2 * (n - 1) + (n - 1) + l)] = ub * coefficient_scale(l);
      }
    }
    double c = cost(p, x.data());
    for (int shrink = 0; shrink < 30 && c >= 1000.0; ++shrink) {
      for (int j = 3; j < dim; ++j) x[static_cast<std::size_t>(j)] *= 0.5;
      c = cost(p, x.data());
    }
    if (c >= 1000.0) continue;  // not even the centre at rest is feasible
    if (s == 0 || r.initial.samples == 0) {
      const FourierTrajectory f0 = decode(p, x.data(), 1);
      r.initial = regressor_condition(model, f0, 0.0, f0.period(),
                                      static_cast<std::size_t>(p.samples), p.min_speed);
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_clock).count();
    const double remaining = options.max_time - elapsed;
    if (remaining <= 0.0) {
      r.hit_time_limit = true;
      break;
    }
    nlopt_opt o = nlopt_create(NLOPT_LN_SBPLX, static_cast<unsigned>(dim));
    nlopt_set_min_objective(o, nlopt_cost, &p);
    nlopt_set_initial_step(o, step.data());
    nlopt_set_maxeval(o, options.max_evaluations);
    nlopt_set_maxtime(o, remaining);
    nlopt_set_ftol_abs(o, 1e-9);
    nlopt_set_xtol_rel(o, 1e-9);
    double f = c;
    const nlopt_result res = nlopt_optimize(o, x.data(), &f);
    nlopt_destroy(o);
    if (res == NLOPT_MAXTIME_REACHED) r.hit_time_limit = true;
    ++r.starts;
    if (f < best_cost) {
      best_cost = f;
      best_x = x;
      r.best_start = s;
    }
    if (r.hit_time_limit) break;
  }
  if (best_x.empty() || best_cost >= 1000.0) {
    throw InputError(fmt::format("excite: no feasible start: the mean position ({:.6g}, {:.6g}, "
                                 "{:.6g}) m of the scenario's trajectory is outside the workspace, "
                                 "outside a slider's stroke (robot.stroke), within {} of a "
                                 "singularity or beyond the force limit {} N at rest",
                                 centre.x(), centre.y(), centre.z(), p.singularity_bound,
                                 p.force_limit),
                     "trajectory");
  }
  r.evaluations = p.evaluations;
  r.trajectory = decode(p, best_x.data(), r.periods);
  r.condition = regressor_condition(model, r.trajectory, 0.0, r.trajectory.period(),
                                    static_cast<std::size_t>(p.samples), p.min_speed);
  const Evaluation fine = evaluate(p, r.trajectory, 10 * p.samples);
  r.peak_force = fine.peak_force;
  r.min_singularity_measure = fine.min_measure;
  return r;
}

namespace {

std::string toml_number(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string_view trim_blanks(std::string_view s) {
  const std::size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Smallest header line (1-based) below `after` of any table or array-of-tables element.
void next_header(const toml::table& t, std::uint32_t after, std::uint32_t& best) {
  for (auto&& [k, v] : t) {
    if (const toml::table* sub = v.as_table()) {
      if (!sub->is_inline()) {
        const std::uint32_t line = sub->source().begin.line;
        if (line > after && line < best) best = line;
        next_header(*sub, after, best);
      }
    } else if (const toml::array* a = v.as_array()) {
      for (const toml::node& e : *a) {
        if (const toml::table* sub = e.as_table(); sub != nullptr && !sub->is_inline()) {
          const std::uint32_t line = sub->source().begin.line;
          if (line > after && line < best) best = line;
          next_header(*sub, after, best);
        }
      }
    }
  }
}

}  // namespace

std::string fourier_trajectory_toml(const FourierTrajectory& f) {
  const auto rows = [&](const FourierTrajectory::Coefficients& c) {
    std::string s = "[";
    for (int i = 0; i < 3; ++i) {
      s += i == 0 ? "[" : ",\n     [";
      for (Eigen::Index l = 0; l < c.cols(); ++l) s += (l == 0 ? "" : ", ") + toml_number(c(i, l));
      s += "]";
    }
    return s + "]";
  };
  std::string s = "[trajectory]\n";
  s += "type = \"fourier\"\n";
  s += fmt::format("center = [{}, {}, {}]  # q_0, the mean position [m]\n",
                   toml_number(f.center().x()), toml_number(f.center().y()),
                   toml_number(f.center().z()));
  s += fmt::format("base_frequency = {}  # f_f [Hz]; period {} s\n", toml_number(f.base_frequency()),
                   f.period());
  s += fmt::format("periods = {}  # duration {} s\n", f.periods(), f.duration());
  s += "# q_i(t) = q_i0 + sum_l a_il / (w l) sin(w l t) - b_il / (w l) cos(w l t), w = 2 pi f_f;\n"
       "# rows x, y, z; column l - 1 for harmonic l [m/s]\n";
  s += "a = " + rows(f.a()) + "\n";
  s += "b = " + rows(f.b()) + "\n";
  return s;
}

std::string replace_trajectory(std::string_view text, const std::string& source,
                               const FourierTrajectory& trajectory, const std::string& header) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: invalid TOML: {}", source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  std::vector<std::string_view> lines;
  for (std::size_t b = 0; b <= text.size();) {
    const std::size_t e = text.find('\n', b);
    if (e == std::string_view::npos) {
      if (b < text.size()) lines.push_back(text.substr(b));
      break;
    }
    lines.push_back(text.substr(b, e - b));
    b = e + 1;
  }
  const std::string table = fourier_trajectory_toml(trajectory);
  std::string out = header;
  const toml::node* node = root.get("trajectory");
  if (node == nullptr) {
    for (std::string_view l : lines) out += std::string(l) + "\n";
    return out + "\n" + table;
  }
  const toml::table* t = node->as_table();
  const std::uint32_t line = node->source().begin.line;
  const bool header_table = t != nullptr && !t->is_inline() && line >= 1 && line <= lines.size() &&
                            trim_blanks(lines[line - 1]).substr(0, 1) == "[" &&
                            trim_blanks(lines[line - 1]).substr(0, 2) != "[[";
  if (!header_table) {
    throw InputError(fmt::format("{}:{}:{}: trajectory: excite replaces a [trajectory] table; "
                                 "write the trajectory as one (not inline or as dotted keys)",
                                 source, node->source().begin.line,
                                 node->source().begin.column),
                     "trajectory");
  }
  std::uint32_t end = static_cast<std::uint32_t>(lines.size()) + 1;  // first line after the table
  next_header(root, line, end);
  // Comment lines right before the next header belong to it.
  while (end - 1 > line && end - 1 <= lines.size() &&
         (trim_blanks(lines[end - 2]).empty() || trim_blanks(lines[end - 2]).substr(0, 1) == "#")) {
    --end;
  }
  for (std::uint32_t k = 1; k < line; ++k) out += std::string(lines[k - 1]) + "\n";
  out += table;
  if (end <= lines.size() && !trim_blanks(lines[end - 1]).empty()) out += "\n";
  for (std::uint32_t k = end; k <= lines.size(); ++k) out += std::string(lines[k - 1]) + "\n";
  return out;
}

TrajectoryCondition scenario_trajectory_condition(const Scenario& sc, const ExcitationOptions& opt,
                                                  const ExcitationResult& r) {
  const FourierTrajectory& f = r.trajectory;
  const std::size_t samples = static_cast<std::size_t>(std::clamp(
      std::ceil(sc.trajectory.duration() * r.condition.samples * f.base_frequency()), 10.0, 1e5));
  const Model model(sc.robot);
  TrajectoryCondition c;
  c.own = regressor_condition(model, sc.trajectory, 0.0, sc.trajectory.duration(), samples,
                              opt.min_speed);
  c.every_row = regressor_condition(model, sc.trajectory, 0.0, sc.trajectory.duration(), samples, 0.0);
  return c;
}

std::vector<std::string> excitation_warnings(const Scenario& sc, const ExcitationOptions& opt,
                                             const ExcitationResult& r) {
  const FourierTrajectory& f = r.trajectory;
  std::vector<std::string> warnings;
  if (r.hit_time_limit) {
    warnings.push_back(fmt::format("the search stopped at --max-time {} s: the result depends on "
                                   "the machine's speed (raise --max-time or lower "
                                   "--max-evaluations for a reproducible result)",
                                   opt.max_time));
  }
  if (sc.simulation.duration && *sc.simulation.duration != f.duration()) {
    warnings.push_back(fmt::format("{}: simulation.duration = {} s is kept, but the excitation "
                                   "lasts {} s",
                                   sc.source, *sc.simulation.duration, f.duration()));
  }
  if (sc.simulation.initial_position) {
    warnings.push_back(fmt::format("{}: simulation.initial_position is kept; the excitation "
                                   "starts at rest at q_d(0) = ({}, {}, {}) m",
                                   sc.source, f.at(0.0).q.x(), f.at(0.0).q.y(), f.at(0.0).q.z()));
  }
  return warnings;
}

}  // namespace cpmsim
