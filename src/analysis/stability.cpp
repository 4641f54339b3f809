#include "cpmsim/analysis/stability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/numeric.hpp"

namespace cpmsim {

namespace {

// Central-difference steps of the linearisation [m], [m/s].
constexpr double kStep = 1e-6;

using Mat = Eigen::MatrixXd;

// The plant and the lag in continuous time: x = (dq, dv[, F]), input u = the command.
struct ContinuousPlant {
  Mat A, B;
  int n = 0;
};

ContinuousPlant continuous_plant(const LinearLoop& loop, double tau) {
  ContinuousPlant p;
  p.n = tau > 0.0 ? 9 : 6;
  p.A = Mat::Zero(p.n, p.n);
  p.B = Mat::Zero(p.n, 3);
  p.A.block<3, 3>(0, 3).setIdentity();
  p.A.block<3, 3>(3, 0) = loop.A_q;
  p.A.block<3, 3>(3, 3) = loop.A_v;
  if (tau > 0.0) {
    p.A.block<3, 3>(3, 6) = loop.M_inv;
    p.A.block<3, 3>(6, 6) = -Eigen::Matrix3d::Identity() / tau;
    p.B.block<3, 3>(6, 0) = Eigen::Matrix3d::Identity() / tau;
  } else {
    p.B.block<3, 3>(3, 0) = loop.M_inv;
  }
  return p;
}

// The exact discretisation over h: x(h) = Phi x(0) + Gamma u for u held.
struct Discrete {
  Mat Phi, Gamma;
};

Discrete discretize(const ContinuousPlant& p, double h) {
  Mat aug = Mat::Zero(p.n + 3, p.n + 3);
  aug.topLeftCorner(p.n, p.n) = p.A * h;
  aug.topRightCorner(p.n, 3) = p.B * h;
  const Mat e = aug.exp();
  return {e.topLeftCorner(p.n, p.n), e.topRightCorner(p.n, 3)};
}

// The eigenvalues of A, false when none could be computed. Eigen's real Schur iteration can fail
// to converge on a loop with a repeated, defective eigenvalue (computed torque critically damped
// on every axis: -Kd / 2 six times, where it stalls on some rounding of the linearisation): then
// A's transpose, then A shifted by a hundredth of its largest entry (and the shift taken back),
// which have the same eigenvalues and other rounding.
bool eigenvalues(const Mat& A, Eigen::VectorXcd& out) {
  Eigen::EigenSolver<Mat> es;
  es.compute(A, false);
  if (es.info() == Eigen::Success) {
    out = es.eigenvalues();
    return true;
  }
  es.compute(A.transpose(), false);
  if (es.info() == Eigen::Success) {
    out = es.eigenvalues();
    return true;
  }
  const double shift = 0.01 * A.cwiseAbs().maxCoeff();
  Mat S = A;
  S.diagonal().array() += shift;
  es.compute(S, false);
  if (es.info() != Eigen::Success) return false;
  out = es.eigenvalues().array() - shift;
  return true;
}

double spectral_radius(const Mat& A) {
  Eigen::VectorXcd ev;
  if (!eigenvalues(A, ev)) return kNaN;
  return ev.cwiseAbs().maxCoeff();
}

bool finite_loop(const LinearLoop& l) {
  return l.M_inv.allFinite() && l.A_q.allFinite() && l.A_v.allFinite() && l.L_q.allFinite() &&
         l.L_v.allFinite();
}

// A delay D as m whole holds of T and a fraction f of one.
struct DelaySplit {
  int m = 0;
  double f = 0.0;
};

DelaySplit split_delay(double delay, double period) {
  DelaySplit s;
  const double r = delay / period;
  double m = std::floor(r + 1e-9);
  double f = delay - m * period;
  if (f < 1e-9 * period) f = 0.0;
  if (m > static_cast<double>(kMaxDelayCommands) + 1.0) m = kMaxDelayCommands + 2.0;  // too long
  s.m = static_cast<int>(m);
  s.f = f;
  return s;
}

int delay_commands(const DelaySplit& s) { return s.m + (s.f > 0.0 ? 1 : 0); }

// The plant with its sensing over one hold T, without a delay: the state y = (x_p, [q_prev,
// w]) (q_prev, w: the last sensed position and velocity estimate, with difference velocity),
// y_{k+1} = Phi y_k + Gamma u_k for the command u_k held over the period, and the law's command
// c_k = C y_k.
struct HeldLoop {
  ContinuousPlant plant;
  int ns = 0;  // sensing states
  Mat Phi, Gamma, C;
};

// `full`, when given, is the plant's discretisation over the period (discretize(continuous_plant(
// loop, tau), T)), which depends on the plant alone: the margins' searches, which change the
// law's gains only, compute it once.
HeldLoop held_loop(const LinearLoop& loop, const LoopTiming& timing,
                   const Discrete* plant_map = nullptr) {
  const double T = timing.period;
  HeldLoop h;
  h.plant = continuous_plant(loop, timing.time_constant);
  const int np = h.plant.n;
  const bool diff = timing.velocity == VelocitySensing::difference;
  h.ns = diff ? 6 : 0;
  const int n = np + h.ns;
  const Discrete full = plant_map != nullptr ? *plant_map : discretize(h.plant, T);
  h.Phi = Mat::Zero(n, n);
  h.Phi.topLeftCorner(np, np) = full.Phi;
  h.Gamma = Mat::Zero(n, 3);
  h.Gamma.topRows(np) = full.Gamma;
  h.C = Mat::Zero(3, n);
  h.C.leftCols(3) = loop.L_q;
  if (diff) {
    const double alpha =
        timing.velocity_cutoff > 0.0 ? 1.0 - std::exp(-2.0 * kPi * timing.velocity_cutoff * T)
                                     : 1.0;
    // The new estimate w_k = w_{k-1} + alpha ((dq_k - q_{k-1}) / T - w_{k-1}).
    Mat W = Mat::Zero(3, n);
    W.block<3, 3>(0, 0) = (alpha / T) * Eigen::Matrix3d::Identity();
    W.block<3, 3>(0, np) = -(alpha / T) * Eigen::Matrix3d::Identity();
    W.block<3, 3>(0, np + 3) = (1.0 - alpha) * Eigen::Matrix3d::Identity();
    h.C += loop.L_v * W;
    h.Phi.block<3, 3>(np, 0).setIdentity();  // q_prev' = dq_k
    h.Phi.middleRows(np + 3, 3) = W;         // w' = w_k
  } else {
    h.C.middleCols(3, 3) = loop.L_v;
  }
  return h;
}

// The one-period map of the sampled (or held) loop with a delay: z = (y, c_{k-1} ... c_{k-nb}).
Mat sampled_map(const LinearLoop& loop, const LoopTiming& timing, double delay,
                const Discrete* plant_map = nullptr) {
  const double T = timing.period;
  const HeldLoop h = held_loop(loop, timing, plant_map);
  const DelaySplit d = split_delay(delay, T);
  const int nb = delay_commands(d);
  const int ny = static_cast<int>(h.Phi.rows());
  const int np = h.plant.n;
  const int n = ny + 3 * nb;
  Mat A = Mat::Zero(n, n);
  A.topLeftCorner(ny, ny) = h.Phi;
  // The command of j periods ago (j = 0: this one) as a row block over z.
  const auto command = [&](int j) -> Mat {
    Mat r = Mat::Zero(3, n);
    if (j == 0) {
      r.leftCols(ny) = h.C;
    } else {
      r.block<3, 3>(0, ny + 3 * (j - 1)).setIdentity();
    }
    return r;
  };
  if (d.f == 0.0) {
    A.topRows(np) += h.Gamma.topRows(np) * command(d.m);
  } else {
    const Discrete first = discretize(h.plant, d.f);
    const Discrete rest = discretize(h.plant, T - d.f);
    A.topRows(np) += rest.Phi * first.Gamma * command(d.m + 1) + rest.Gamma * command(d.m);
  }
  if (nb > 0) {
    A.middleRows(ny, 3) = command(0);  // c_{k-1}' = c_k
    for (int j = 1; j < nb; ++j) A.block<3, 3>(ny + 3 * j, ny + 3 * (j - 1)).setIdentity();
  }
  return A;
}

// The smallest delay, in holds (real), at which an eigenvalue of the return ratio on the unit
// circle meets e^{j m theta}: where the loop with a delay of m holds first has a pole on the
// unit circle. The return ratio at the command is L(z) = C (zI - Phi)^-1 Gamma; with a delay of m
// holds the loop's poles are the roots of det(I - z^-m L(z)). +inf when no eigenvalue of L on
// the unit circle reaches modulus 1 (no delay destabilises the loop).
double crossing_delay(const HeldLoop& r) {
  // At most 15 states (plant 6, lag 3, sensing 6): fixed-capacity matrices, no allocation per
  // frequency.
  using CMat = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, 0, 15, 15>;
  using CGam = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, 3, 0, 15, 3>;
  const int n = static_cast<int>(r.Phi.rows());
  const CMat phi = r.Phi.cast<std::complex<double>>();
  const CGam gamma = r.Gamma.cast<std::complex<double>>();
  const Eigen::Matrix<std::complex<double>, 3, Eigen::Dynamic, 0, 3, 15> c =
      r.C.cast<std::complex<double>>();
  CMat zi(n, n);
  Eigen::ComplexEigenSolver<Eigen::Matrix3cd> es;
  const auto moduli = [&](double theta, Eigen::Vector3cd& mu) {
    const std::complex<double> z = std::polar(1.0, theta);
    zi = -phi;
    zi.diagonal().array() += z;
    const CGam resolvent = zi.partialPivLu().solve(gamma);
    const Eigen::Matrix3cd L = c * resolvent;
    es.compute(L, false);
    mu = es.eigenvalues();
    // Sorted by modulus, so that the k-th modulus is a continuous function of theta.
    std::sort(mu.data(), mu.data() + 3,
              [](const std::complex<double>& a, const std::complex<double>& b) {
                return std::abs(a) > std::abs(b);
              });
  };
  // 10 frequencies a decade over six decades below Nyquist (the loop of a rigid robot has no
  // resonance narrower than that); each crossing refined to 2^-25 of its interval.
  constexpr int kGrid = 60;
  const double lo = std::log(1e-6 * kPi);
  const double hi = std::log(kPi);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3cd prev_mu, mu;
  double prev_theta = std::exp(lo);
  moduli(prev_theta, prev_mu);
  const auto delay_at = [](const std::complex<double>& m, double theta) {
    double phase = std::arg(m);
    if (phase < 0.0) phase += 2.0 * kPi;
    return phase / theta;
  };
  for (int g = 1; g <= kGrid; ++g) {
    const double theta = g == kGrid ? kPi : std::exp(lo + (hi - lo) * g / kGrid);
    moduli(theta, mu);
    for (int i = 0; i < 3; ++i) {
      const double a = std::abs(prev_mu[i]) - 1.0;
      const double b = std::abs(mu[i]) - 1.0;
      if (a == 0.0) best = std::min(best, delay_at(prev_mu[i], prev_theta));
      if ((a < 0.0) == (b < 0.0)) continue;
      // Refine the crossing of the i-th modulus by bisection in theta.
      double t0 = prev_theta, t1 = theta;
      double f0 = a;
      Eigen::Vector3cd m;
      for (int it = 0; it < 25; ++it) {
        const double tm = 0.5 * (t0 + t1);
        moduli(tm, m);
        const double fm = std::abs(m[i]) - 1.0;
        if ((fm < 0.0) == (f0 < 0.0)) {
          t0 = tm;
          f0 = fm;
        } else {
          t1 = tm;
        }
      }
      const double tm = 0.5 * (t0 + t1);
      moduli(tm, m);
      best = std::min(best, delay_at(m[i], tm));
    }
    prev_mu = mu;
    prev_theta = theta;
  }
  return best;
}

LoopStability continuous_stability(const LinearLoop& loop, double dt) {
  LoopStability s;
  // Dynamic size: the one EigenSolver this file instantiates (a 6x6 one of its own doubled the
  // sanitizer build's time for this file).
  Mat A = Mat::Zero(6, 6);
  A.block<3, 3>(0, 3).setIdentity();
  A.block<3, 3>(3, 0) = loop.A_q + loop.M_inv * loop.L_q;
  A.block<3, 3>(3, 3) = loop.A_v + loop.M_inv * loop.L_v;
  Eigen::VectorXcd ev;
  const bool solved = eigenvalues(A, ev);
  s.states = 6;
  s.spectral_radius = kNaN;
  if (!solved) {
    s.max_real_part = kNaN;
    s.rk4_amplification = kNaN;
    return s;
  }
  s.max_real_part = -std::numeric_limits<double>::infinity();
  s.rk4_amplification = 0.0;
  for (int i = 0; i < 6; ++i) {
    const std::complex<double> l = ev[i];
    s.max_real_part = std::max(s.max_real_part, l.real());
    s.rk4_amplification = std::max(s.rk4_amplification, rk4_amplification(l * dt));
  }
  s.stable = s.max_real_part < 0.0 && s.rk4_amplification < 1.0;
  return s;
}

// A held loop whose delay line is too long for the exact map: stable without the delay, and the
// delay below the first crossing.
LoopStability long_delay_stability(const LinearLoop& loop, const LoopTiming& timing) {
  LoopTiming t = timing;
  t.delay = 0.0;
  LoopStability s = analyze_loop(loop, t);
  s.spectral_radius = kNaN;
  if (s.stable) {
    const double m = crossing_delay(held_loop(loop, timing));
    s.stable = timing.delay / timing.period < m;
  }
  s.states = -1;
  return s;
}

}  // namespace

const char* loop_timing_name(LoopTimingKind kind) {
  switch (kind) {
    case LoopTimingKind::continuous:
      return "continuous";
    case LoopTimingKind::held:
      return "held";
    case LoopTimingKind::sampled:
      return "sampled";
  }
  return "unknown";
}

LoopTiming loop_timing(const SimulationOptions& options, const ActuatorParams& actuators) {
  LoopTiming t;
  t.dt = options.dt;
  t.time_constant = actuators.time_constant;
  t.delay = actuators.delay;
  t.velocity = options.sensors.velocity;
  t.velocity_cutoff = options.sensors.velocity_cutoff;
  if (options.control_rate > 0.0) {
    t.kind = LoopTimingKind::sampled;
    t.period = 1.0 / options.control_rate;
  } else if (actuators.dynamic()) {
    t.kind = LoopTimingKind::held;
    t.period = options.dt;
  } else {
    t.kind = LoopTimingKind::continuous;
    t.period = options.dt;
  }
  return t;
}

double rk4_amplification(std::complex<double> z) {
  const std::complex<double> r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
  return std::abs(r);
}

namespace {

LoopStability analyze_loop(const LinearLoop& loop, const LoopTiming& timing,
                           const Discrete* plant_map) {
  if (!finite_loop(loop)) {
    LoopStability s;
    s.spectral_radius = s.max_real_part = s.rk4_amplification = kNaN;
    return s;
  }
  if (timing.kind == LoopTimingKind::continuous) return continuous_stability(loop, timing.dt);
  const DelaySplit d = split_delay(timing.delay, timing.period);
  if (delay_commands(d) > kMaxDelayCommands) {
    if (timing.kind == LoopTimingKind::held && d.f == 0.0) return long_delay_stability(loop, timing);
    throw InputError(fmt::format(
        "plant.actuators.delay = {} s: the stability analysis holds at most {} control periods "
        "of {} s of delay",
        timing.delay, kMaxDelayCommands, timing.period),
        "plant.actuators.delay");
  }
  LoopStability s;
  const Mat A = sampled_map(loop, timing, timing.delay, plant_map);
  s.states = static_cast<int>(A.rows());
  s.spectral_radius = spectral_radius(A);
  s.max_real_part = kNaN;
  s.rk4_amplification = kNaN;
  s.stable = s.spectral_radius < 1.0;
  return s;
}

}  // namespace

LoopStability analyze_loop(const LinearLoop& loop, const LoopTiming& timing) {
  return analyze_loop(loop, timing, nullptr);
}

LoopMargins loop_margins(const LinearLoop& plant, const LawJacobian& jacobian,
                         const LoopTiming& timing, const StabilityOptions& options) {
  LoopMargins out;
  // The plant's map over a period, the same for every gain tried.
  Discrete plant_map;
  const bool sampled = timing.kind != LoopTimingKind::continuous && finite_loop(plant);
  if (sampled) plant_map = discretize(continuous_plant(plant, timing.time_constant), timing.period);
  const auto stable_at = [&](double k, const LoopTiming& t) {
    LinearLoop l = plant;
    jacobian(k, l.L_q, l.L_v);
    return analyze_loop(l, t, sampled ? &plant_map : nullptr).stable;
  };
  // The gain margin.
  double lo, hi;
  if (stable_at(1.0, timing)) {
    lo = 1.0;
    hi = 2.0;
    while (stable_at(hi, timing)) {
      lo = hi;
      if (hi > options.max_gain) break;
      hi *= 2.0;
    }
    if (lo > options.max_gain) {
      out.gain_margin = std::nullopt;
    } else {
      while (hi - lo > options.gain_tolerance * lo) {
        const double mid = 0.5 * (lo + hi);
        (stable_at(mid, timing) ? lo : hi) = mid;
      }
      out.gain_margin = lo;
    }
  } else {
    hi = 1.0;
    lo = 0.5;
    while (!stable_at(lo, timing) && lo > 1e-6) {
      hi = lo;
      lo *= 0.5;
    }
    if (lo <= 1e-6) {
      out.gain_margin = 0.0;
    } else {
      while (hi - lo > options.gain_tolerance * lo) {
        const double mid = 0.5 * (lo + hi);
        (stable_at(mid, timing) ? lo : hi) = mid;
      }
      out.gain_margin = lo;
    }
  }
  // The delay margin: a continuous law with a delay is held over each step.
  LoopTiming held = timing;
  if (held.kind == LoopTimingKind::continuous) {
    held.kind = LoopTimingKind::held;
    held.period = timing.dt;
  }
  if (!stable_at(1.0, timing)) {
    out.delay_margin = 0.0;
    return out;
  }
  LinearLoop own = plant;
  jacobian(1.0, own.L_q, own.L_v);
  if (held.kind == LoopTimingKind::held) {
    // Whole steps: the first crossing of the return ratio, then the largest step count below it.
    LoopTiming t0 = held;
    t0.delay = 0.0;
    if (!analyze_loop(own, t0).stable) {
      out.delay_margin = 0.0;
      return out;
    }
    const double m = crossing_delay(held_loop(own, held));
    if (!std::isfinite(m)) {
      out.delay_margin = std::numeric_limits<double>::infinity();
      return out;
    }
    const double steps = std::ceil(m - 1e-9) - 1.0;
    out.delay_margin = std::max(0.0, steps * held.period - timing.delay);
    return out;
  }
  // Sampled: bisection on the extra delay, fractions of a period included.
  const double T = held.period;
  const auto stable_delay = [&](double extra) {
    LoopTiming t = held;
    t.delay = timing.delay + extra;
    return analyze_loop(own, t).stable;
  };
  const double cap = kMaxDelayCommands * T - timing.delay;
  double dlo = 0.0, dhi = T;
  for (;;) {
    if (dhi >= cap) {
      dhi = cap;
      if (!(cap > dlo) || stable_delay(cap)) {
        out.delay_margin = std::max(dlo, cap);
        out.delay_margin_capped = true;
        return out;
      }
      break;
    }
    if (!stable_delay(dhi)) break;
    dlo = dhi;
    dhi *= 2.0;
  }
  // Fractions of a period are exact here: no floor at dt.
  while (dhi - dlo > options.delay_tolerance * std::max(dlo, T)) {
    const double mid = 0.5 * (dlo + dhi);
    (stable_delay(mid) ? dlo : dhi) = mid;
  }
  out.delay_margin = dlo;
  return out;
}

ControllerParams scale_gains(const ControllerParams& controller, double k) {
  ControllerParams c = controller;
  c.kd *= k;
  if (c.type == ControllerType::adaptive || c.type == ControllerType::sliding_mode) {
    c.lambda *= k;
    c.kp *= k * k;
  } else {
    c.kp *= k;
  }
  return c;
}

namespace {

std::string at_time(double t, const Eigen::Vector3d& q) {
  return fmt::format("t = {:.6g} s, q_d = ({:.6g}, {:.6g}, {:.6g}) m", t, q.x(), q.y(), q.z());
}

}  // namespace

LinearLoop linearize_plant(const StabilityProblem& problem, double t) {
  const Model plant(problem.plant_robot);
  const TrajectoryPoint ref = problem.trajectory.at(t);
  DynamicsData data;
  Eigen::Vector3d f0;
  if (inverse_dynamics(plant, ref.q, ref.qd, ref.qdd, data, f0) != KinematicsStatus::ok) {
    throw InputError(fmt::format("stability: the plant's robot cannot reach the reference at {}",
                                 at_time(t, ref.q)),
                     "trajectory");
  }
  LinearLoop l;
  l.M_inv = data.terms.M.inverse();
  const Eigen::Vector3d& fv = problem.plant_friction.viscous;
  const auto id = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& v) {
    Eigen::Vector3d f;
    if (inverse_dynamics(plant, q, v, ref.qdd, data, f) != KinematicsStatus::ok) {
      throw InputError(fmt::format("stability: the plant's robot is singular near the reference "
                                   "at {}",
                                   at_time(t, ref.q)),
                       "trajectory");
    }
    return Eigen::Vector3d(f + fv.cwiseProduct(v));
  };
  Eigen::Matrix3d dq, dv;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h[j] = kStep;
    dq.col(j) = (id(ref.q + h, ref.qd) - id(ref.q - h, ref.qd)) / (2.0 * kStep);
    dv.col(j) = (id(ref.q, ref.qd + h) - id(ref.q, ref.qd - h)) / (2.0 * kStep);
  }
  l.A_q = -l.M_inv * dq;
  l.A_v = -l.M_inv * dv;
  return l;
}

namespace {

void law_jacobian(const Model& model, const ControllerParams& controller, const Trajectory& tr,
                  double t, double k, Eigen::Matrix3d& L_q, Eigen::Matrix3d& L_v) {
  const std::unique_ptr<ControlLaw> law = make_control_law(model, scale_gains(controller, k));
  law->reset();
  const TrajectoryPoint ref = tr.at(t);
  const auto force = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& v) {
    Eigen::Vector3d f;
    if (law->compute(t, ref, q, v, nullptr, f) != ControlStatus::ok) {
      throw InputError(fmt::format("stability: the {} law cannot be evaluated near the reference "
                                   "at {}",
                                   controller_name(controller.type), at_time(t, ref.q)),
                       "controller.type");
    }
    return f;
  };
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h[j] = kStep;
    L_q.col(j) = (force(ref.q + h, ref.qd) - force(ref.q - h, ref.qd)) / (2.0 * kStep);
    L_v.col(j) = (force(ref.q, ref.qd + h) - force(ref.q, ref.qd - h)) / (2.0 * kStep);
  }
}

}  // namespace

void linearize_law(const Model& model, const ControllerParams& controller,
                   const Trajectory& trajectory, double t, double k, Eigen::Matrix3d& L_q,
                   Eigen::Matrix3d& L_v) {
  law_jacobian(model, controller, trajectory, t, k, L_q, L_v);
}

double instability(const LoopStability& s, const LoopTiming& timing) {
  if (timing.kind == LoopTimingKind::continuous) {
    if (std::isnan(s.max_real_part) || std::isnan(s.rk4_amplification)) return 1.0;
    return std::max(s.max_real_part * timing.dt, s.rk4_amplification - 1.0);
  }
  if (std::isnan(s.spectral_radius)) return s.stable ? -1e-3 : 1.0;
  return s.spectral_radius - 1.0;
}

void linearize_law(const StabilityProblem& problem, double t, double k, Eigen::Matrix3d& L_q,
                   Eigen::Matrix3d& L_v) {
  law_jacobian(Model(problem.model), problem.controller, problem.trajectory, t, k, L_q, L_v);
}

StabilityReport analyze_stability(const StabilityProblem& problem,
                                  const StabilityOptions& options) {
  if (options.points < 1 || options.points > 100000) {
    throw InputError(fmt::format("--points = {}: must be a whole number in [1, 100000]",
                                 options.points),
                     "points");
  }
  const SimulationPlan plan = plan_simulation(problem.options, problem.trajectory.duration());
  validate(problem.actuators);
  validate(problem.controller);
  StabilityReport report;
  report.timing = loop_timing(problem.options, problem.actuators);
  report.margins = options.margins;
  const Model model(problem.model);
  const int n = options.points;
  report.results.resize(static_cast<std::size_t>(n));
  report.stable = true;
  double worst = -std::numeric_limits<double>::infinity();
  report.delay_margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    StabilityPoint& p = report.results[static_cast<std::size_t>(i)];
    p.time = n == 1 ? 0.0 : plan.duration * static_cast<double>(i) / static_cast<double>(n - 1);
    p.position = problem.trajectory.at(p.time).q;
    const LinearLoop plant = linearize_plant(problem, p.time);
    const LawJacobian jac = [&](double k, Eigen::Matrix3d& L_q, Eigen::Matrix3d& L_v) {
      law_jacobian(model, problem.controller, problem.trajectory, p.time, k, L_q, L_v);
    };
    LinearLoop own = plant;
    jac(1.0, own.L_q, own.L_v);
    p.loop = analyze_loop(own, report.timing);
    report.stable = report.stable && p.loop.stable;
    const double score = report.timing.kind == LoopTimingKind::continuous
                             ? p.loop.max_real_part
                             : (std::isnan(p.loop.spectral_radius) ? (p.loop.stable ? 0.0 : 2.0)
                                                                   : p.loop.spectral_radius);
    if (!(score <= worst)) {
      worst = score;
      report.worst = static_cast<std::size_t>(i);
    }
    if (options.margins) {
      p.margins = loop_margins(plant, jac, report.timing, options);
      const auto& g = p.margins.gain_margin;
      if (g && (!report.gain_margin || *g < *report.gain_margin)) {
        report.gain_margin = g;
        report.gain_limiting = static_cast<std::size_t>(i);
      }
      if (p.margins.delay_margin < report.delay_margin) {
        report.delay_margin = p.margins.delay_margin;
        report.delay_margin_capped = p.margins.delay_margin_capped;
        report.delay_limiting = static_cast<std::size_t>(i);
      }
    }
  }
  return report;
}

}  // namespace cpmsim
