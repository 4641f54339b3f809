// Internal to the lane engine: the kernel, one source for every width. A kernel file defines
// CPMSIM_LANE_NS (its namespace, so that each instruction set's code has names of its own and
// the linker can never mix them) and, for a SIMD width, CPMSIM_LANE_ARCH (an xsimd architecture
// tag), then includes this file once. Compiled with -ffp-contract=off.
//
// Each function mirrors one of the scalar path, operation for operation and in the same order:
// solve_limb and inverse_kinematics (kinematics.cpp), dynamics_terms and gravity_terms
// (dynamics.cpp), forward_dynamics_from_terms, Controller::compute and reference_model
// (controller.cpp), saturate and ActuatorDynamics' begin, force_half, force_end and end
// (actuators.hpp), Sensors::measure (sensors.cpp; its noise drawn by the driver), AnalyticPlant's
// evaluate, stage and advance_with, and the loop's control and stop bookkeeping
// (simulation.cpp), SlidingModeController::compute and AdaptiveController::compute with
// slotine_li_reference and slotine_li_regressor (regressor.cpp, gamma_dot of kinematics.cpp),
// and the loop's integration of the adaptive estimates (Simulator::law_state_before / after),
// and AnfisPdLaw::compute (its networks the driver's callback, lane by lane).
// Where the scalar code uses
// Eigen's 3x3 matrix-vector product (M q_d'' and M v of the laws), the order is Eigen's own for
// Matrix3d * Vector3d at the library's flags: rows 0 and 1 (a + b) + c (its packet path), row 2
// a + (b + c) (its unrolled reduction); for the regressor's Y theta (3 x 10) rows 0 and 1 from
// the first column on, row 2 by halves, and Y^T s and Gamma^T x (a + b) + c on every row;
// sim/lanes_test checks the whole run bit for bit. The Stribeck friction's exp and tanh are
// SLEEF's deterministic FMA functions over the whole register (AVX-512F:
// Sleef_finz_*d8_u10avx512f, AVX2: Sleef_finz_*d4_u10avx2), which give the bits of the scalar
// code's friction_exp4 and friction_tanh4 (dynamics/friction.hpp; the AVX2 kernel runs only
// where the CPU has FMA too); the scalar kernel takes those through the driver's callbacks. No
// other transcendental is computed here: LuGre's friction, the compensation's tanh and ANFIS's
// feedforward are the driver's callbacks (Block::cb), which call the scalar functions lane by
// lane, and the lag's decays are ActuatorDynamics' own, copied into the Block.
//
// A lane that stops is masked: its stop is recorded once, at the first failing check in the
// scalar order (state, reach, singularity, law, acceleration), its state is no longer updated,
// and the arithmetic still done on it (harmless, never read) is not counted.

#include <cstdint>
#include <limits>

#include "lane_block.hpp"

#if defined(CPMSIM_LANE_ARCH)
#include <sleef.h>
#include <xsimd/xsimd.hpp>
#else
#include <cmath>
#endif

namespace cpmsim::lanes::CPMSIM_LANE_NS {

namespace {

#if defined(CPMSIM_LANE_ARCH)
using V = xsimd::batch<double, CPMSIM_LANE_ARCH>;
using Mask = xsimd::batch_bool<double, CPMSIM_LANE_ARCH>;
constexpr int W = static_cast<int>(V::size);
inline V load(const Row& r) { return V::load_aligned(r.v); }
inline void store(Row& r, const V& x) { x.store_aligned(r.v); }
inline V vsqrt(const V& x) { return xsimd::sqrt(x); }
inline V vabs(const V& x) { return xsimd::abs(x); }  // clears the sign, as std::abs
inline V vtrunc(const V& x) { return xsimd::trunc(x); }  // exact, as std::trunc
inline V sel(const Mask& m, const V& a, const V& b) { return xsimd::select(m, a, b); }
#if defined(__AVX512F__)  // the AVX-512F kernel
inline V vexp(const V& x) { return V(Sleef_finz_expd8_u10avx512f(x)); }
inline V vtanh(const V& x) { return V(Sleef_finz_tanhd8_u10avx512f(x)); }
#else  // the AVX2 kernel
inline V vexp(const V& x) { return V(Sleef_finz_expd4_u10avx2(x)); }
inline V vtanh(const V& x) { return V(Sleef_finz_tanhd4_u10avx2(x)); }
#endif
// Bit l set when lane l's is: AVX-512's mask register itself, AVX2's sign bits.
inline unsigned bits(const Mask& m) {
#if defined(__AVX512F__)  // the AVX-512F kernel
  return static_cast<unsigned>(static_cast<__mmask8>(m));
#else  // the AVX2 kernel
  return static_cast<unsigned>(_mm256_movemask_pd(static_cast<__m256d>(m)));
#endif
}
#else
using V = double;
using Mask = bool;
constexpr int W = 1;
inline V load(const Row& r) { return r.v[0]; }
inline void store(Row& r, V x) { r.v[0] = x; }
inline V vsqrt(V x) { return std::sqrt(x); }
inline V vabs(V x) { return std::fabs(x); }
inline V vtrunc(V x) { return std::trunc(x); }
inline V sel(Mask m, V a, V b) { return m ? a : b; }
inline unsigned bits(Mask m) { return m ? 1u : 0u; }
#endif
static_assert(W <= kMaxWidth, "a kernel's width fits the Block");

inline V splat(double x) { return V(x); }

struct V3 {
  V c[3];
};
inline V3 load3(const Vec& v) { return {{load(v.c[0]), load(v.c[1]), load(v.c[2])}}; }
inline void store3(Vec& v, const V3& x) {
  for (int i = 0; i < 3; ++i) store(v.c[i], x.c[i]);
}
inline V3 splat3(const double* x) { return {{splat(x[0]), splat(x[1]), splat(x[2])}}; }
inline V3 select3(const Mask& m, const V3& a, const V3& b) {
  return {{sel(m, a.c[0], b.c[0]), sel(m, a.c[1], b.c[1]), sel(m, a.c[2], b.c[2])}};
}
// Eigen's allFinite: x - x is 0 exactly when x is finite.
inline Mask finite3(const V3& x) {
  const V zero = splat(0.0);
  return ((x.c[0] - x.c[0]) == zero) & ((x.c[1] - x.c[1]) == zero) &
         ((x.c[2] - x.c[2]) == zero);
}

// std::round (halfway cases away from zero) in exact operations: t = trunc(x) and x - t are
// exact (x - t is x's fraction), t +- 1 is exact where |x| < 2^52, and from 2^52 on x is a whole
// number (fraction 0). The signs follow std::round's: -0.3 gives -0, +-inf and NaN themselves.
inline V round_half_away(const V& x) {
  const V t = vtrunc(x);
  const V up = sel(x < splat(0.0), splat(-1.0), splat(1.0));
  return sel(vabs(x - t) >= splat(0.5), t + up, t);
}

struct Limb {
  V e1x, e1y, e2x, e2y, s12, c12, inv_s12, gu, gv;
};
struct Kin {
  Limb limb[3];
};
// M (symmetric, all nine entries), G q', K.
struct Terms {
  V M[3][3];
  V Gqd[3];
  V K[3];
};

// solve_limb (kinematics.cpp); the lanes that cannot reach (u, v).
inline Mask solve_limb(const ModelRows& m, const V& u, const V& v, const V& sigma, Limb& s) {
  const V r2 = u * u + v * v;
  const V p = splat(0.5) * (r2 + load(m.c));
  const V hr2 = load(m.L1sq) * r2 - p * p;
  const V zero = splat(0.0);
  const Mask fail = (!(r2 > zero)) | (!(hr2 >= zero)) |
                    (!(hr2 < splat(std::numeric_limits<double>::infinity())));
  const V root = vsqrt(hr2);
  const V hr = sigma * root;
  const V inv_r2 = splat(1.0) / r2;
  const V inv_hr = sigma / root;
  const V k1 = load(m.inv_L1) * inv_r2;
  const V e1x = (p * u - hr * v) * k1;
  const V e1y = (p * v + hr * u) * k1;
  const V L1 = load(m.L1);
  const V inv_L2 = load(m.inv_L2);
  s.e1x = e1x;
  s.e1y = e1y;
  s.e2x = (u - L1 * e1x) * inv_L2;
  s.e2y = (v - L1 * e1y) * inv_L2;
  s.s12 = hr * load(m.inv_L1L2);
  s.inv_s12 = load(m.L1L2) * inv_hr;
  s.c12 = e1x * s.e2x + e1y * s.e2y;
  const V g = load(m.minus_L2) * inv_hr;
  s.gu = g * s.e2x;
  s.gv = g * s.e2y;
  return fail;
}

// inverse_kinematics: the lanes whose first failing limb is 0, 1, 2.
inline void inverse_kinematics(const ModelRows& m, const V3& q, Kin& k, Mask fail[3]) {
  const V x = q.c[0], y = q.c[1], z = q.c[2];
  const V L = load(m.L);
  const Mask f0 = solve_limb(m, y - L, z, load(m.sigma.c[0]), k.limb[0]);
  const Mask f1 = solve_limb(m, z, x - L, load(m.sigma.c[1]), k.limb[1]);
  const Mask f2 = solve_limb(m, x, load(m.D_minus_L) - y, load(m.sigma.c[2]), k.limb[2]);
  fail[0] = f0;
  fail[1] = f1 & !f0;
  fail[2] = f2 & !f0 & !f1;
}

// detail::limb_gamma_dot_qd.
inline V limb_gamma_dot_qd(const ModelRows& m, const Limb& s, const V& wu, const V& wv) {
  const V ka = s.inv_s12 * load(m.inv_L1);
  const V th1d = -(s.e2x * wu + s.e2y * wv) * ka;
  const V th2d = (s.e1x * wu + s.e1y * wv) * (s.inv_s12 * load(m.inv_L2));
  return -(load(m.L1) * s.c12 * th1d * th1d + load(m.L2) * th2d * th2d) * ka;
}

// Gamma's entries (inverse_kinematics): G01 = gu0, G02 = gv0, G10 = gv1, G12 = gu1, G20 = gu2,
// G21 = -gv2.
// gravity_terms: K0 + Gamma^T (mm n_0, mm n_1, mm n_2), n_i = along_link1_normal(g, limb i).
inline void gravity_terms(const ModelRows& m, const Kin& k, V K[3]) {
  const V gx = load(m.gravity.c[0]), gy = load(m.gravity.c[1]), gz = load(m.gravity.c[2]);
  const V mm = load(m.minus_moment);
  const Limb& l0 = k.limb[0];
  const Limb& l1 = k.limb[1];
  const Limb& l2 = k.limb[2];
  const V n0 = gy * (-l0.e1y) + gz * l0.e1x;
  const V n1 = gz * (-l1.e1y) + gx * l1.e1x;
  const V n2 = gx * (-l2.e1y) - gy * l2.e1x;
  const V w0 = mm * n0, w1 = mm * n1, w2 = mm * n2;
  const V G01 = l0.gu, G02 = l0.gv, G10 = l1.gv, G12 = l1.gu, G20 = l2.gu, G21 = -l2.gv;
  K[0] = load(m.K0.c[0]) + (G10 * w1 + G20 * w2);
  K[1] = load(m.K0.c[1]) + (G01 * w0 + G21 * w2);
  K[2] = load(m.K0.c[2]) + (G02 * w0 + G12 * w1);
}

// dynamics_terms.
inline void dynamics_terms(const ModelRows& m, const Kin& k, const V3& qd, Terms& T) {
  const V twoA = load(m.twoA), twoB = load(m.twoB);
  const V gd0 = limb_gamma_dot_qd(m, k.limb[0], qd.c[1], qd.c[2]);
  const V gd1 = limb_gamma_dot_qd(m, k.limb[1], qd.c[2], qd.c[0]);
  const V gd2 = limb_gamma_dot_qd(m, k.limb[2], qd.c[0], -qd.c[1]);
  const V G01 = k.limb[0].gu, G02 = k.limb[0].gv, G10 = k.limb[1].gv, G12 = k.limb[1].gu,
          G20 = k.limb[2].gu, G21 = -k.limb[2].gv;
  const V g0u = G01, g0v = G02, g1v = G10, g1u = G12, g2u = G20, g2v = -G21;
  T.M[0][0] = twoA + twoB * (g1v * g1v + g2u * g2u);
  T.M[1][1] = twoA + twoB * (g0u * g0u + g2v * g2v);
  T.M[2][2] = twoA + twoB * (g0v * g0v + g1u * g1u);
  T.M[0][1] = T.M[1][0] = -twoB * (g2u * g2v);
  T.M[0][2] = T.M[2][0] = twoB * (g1v * g1u);
  T.M[1][2] = T.M[2][1] = twoB * (g0u * g0v);
  const V w0 = twoB * gd0, w1 = twoB * gd1, w2 = twoB * gd2;
  T.Gqd[0] = G10 * w1 + G20 * w2;
  T.Gqd[1] = G01 * w0 + G21 * w2;
  T.Gqd[2] = G02 * w0 + G12 * w1;
  gravity_terms(m, k, T.K);
}

// Eigen's Matrix3d * Vector3d at the library's flags (see the file's comment).
inline V3 times(const V M[3][3], const V3& v) {
  return {{(M[0][0] * v.c[0] + M[0][1] * v.c[1]) + M[0][2] * v.c[2],
           (M[1][0] * v.c[0] + M[1][1] * v.c[1]) + M[1][2] * v.c[2],
           M[2][0] * v.c[0] + (M[2][1] * v.c[1] + M[2][2] * v.c[2])}};
}

// forward_dynamics_from_terms, then qdd's finiteness (AnalyticPlant::accelerate): the lanes that
// fail.
inline Mask accelerate(const Terms& T, const V3& f, V3& qdd) {
  const V(&M)[3][3] = T.M;
  const V b0 = (f.c[0] - T.Gqd[0]) - T.K[0];
  const V b1 = (f.c[1] - T.Gqd[1]) - T.K[1];
  const V b2 = (f.c[2] - T.Gqd[2]) - T.K[2];
  const V c00 = M[1][1] * M[2][2] - M[1][2] * M[1][2];
  const V c01 = M[0][2] * M[1][2] - M[0][1] * M[2][2];
  const V c02 = M[0][1] * M[1][2] - M[0][2] * M[1][1];
  const V c11 = M[0][0] * M[2][2] - M[0][2] * M[0][2];
  const V c12 = M[0][1] * M[0][2] - M[0][0] * M[1][2];
  const V c22 = M[0][0] * M[1][1] - M[0][1] * M[0][1];
  const V det = M[0][0] * c00 + M[0][1] * c01 + M[0][2] * c02;
  const V zero = splat(0.0);
  const Mask bad = (!(M[0][0] > zero)) | (!(c22 > zero)) | (!(det > zero));
  const V inv_det = splat(1.0) / det;
  qdd.c[0] = (c00 * b0 + c01 * b1 + c02 * b2) * inv_det;
  qdd.c[1] = (c01 * b0 + c11 * b1 + c12 * b2) * inv_det;
  qdd.c[2] = (c02 * b0 + c12 * b1 + c22 * b2) * inv_det;
  return bad | (!finite3(qdd));
}

// Records a stop in the lanes of m that still run (once, the first), and masks them.
inline void stop(Block& b, Mask& live, const Mask& m, int code, double t, const V3& q, int limb,
                 const V& measure) {
  const unsigned hit = bits(m & live);
  if (hit == 0) return;  // the common case: one mask test
  alignas(64) Row qs[3];
  alignas(64) Row ms;
  for (int i = 0; i < 3; ++i) store(qs[i], q.c[i]);
  store(ms, measure);
  for (int l = 0; l < W; ++l) {
    if (!(hit & (1u << l))) continue;
    b.stop_code[l] = code;
    b.stop_time[l] = t;
    b.stop_limb[l] = limb;
    b.stop_measure[l] = ms.v[l];
    for (int i = 0; i < 3; ++i) b.stop_position[i][l] = qs[i].v[l];
    b.live.v[l] = 0.0;
    ++b.stops;
  }
  live = live & !m;
}

// AnalyticPlant::evaluate: finite state, reach, singularity; the kinematics and terms of the
// plant at (q, qd).
inline void evaluate(Block& b, Mask& live, double t, const V3& q, const V3& qd, Kin& k,
                     Terms& T) {
  const V zero = splat(0.0);
  stop(b, live, !(finite3(q) & finite3(qd)), kNonFinite, t, q, -1, zero);
  Mask fail[3];
  inverse_kinematics(b.plant, q, k, fail);
  for (int i = 0; i < 3; ++i) stop(b, live, fail[i], kLeftWorkspace, t, q, i, zero);
  dynamics_terms(b.plant, k, qd, T);
  const V margin = splat(b.margin);
  for (int i = 0; i < 3; ++i) {
    const V s = k.limb[i].s12;
    const V measure = sel(s < zero, -s, s);  // singularity_measure
    stop(b, live, measure < margin, kSingular, t, q, i, measure);
  }
}

// Controller::reference_model for the shared reference: the controller's model at q_d (K alone,
// or all terms with q_d'), kept until the reference changes.
inline void reference_model(Block& b, const Ref& ref, bool with_velocity) {
  if (b.ref_valid && ref.q[0] == b.ref_q[0] && ref.q[1] == b.ref_q[1] && ref.q[2] == b.ref_q[2] &&
      (!with_velocity ||
       (ref.qd[0] == b.ref_qd[0] && ref.qd[1] == b.ref_qd[1] && ref.qd[2] == b.ref_qd[2]))) {
    return;
  }
  Kin k;
  Mask fail[3];
  inverse_kinematics(b.ctrl, splat3(ref.q), k, fail);
  const Mask unreachable = fail[0] | fail[1] | fail[2];
  store(b.ref_unreachable, sel(unreachable, splat(1.0), splat(0.0)));
  if (with_velocity) {
    Terms T;
    dynamics_terms(b.ctrl, k, splat3(ref.qd), T);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) store(b.ref_M[i].c[j], T.M[i][j]);
      store(b.ref_Gqd.c[i], T.Gqd[i]);
      store(b.ref_K.c[i], T.K[i]);
    }
  } else {
    V K[3];
    gravity_terms(b.ctrl, k, K);
    for (int i = 0; i < 3; ++i) store(b.ref_K.c[i], K[i]);
  }
  for (int i = 0; i < 3; ++i) {
    b.ref_q[i] = ref.q[i];
    b.ref_qd[i] = ref.qd[i];
  }
  b.ref_valid = true;
}

// The laws of Slotine and Li: slotine_li_reference (slotine_li.hpp) and slotine_li_regressor
// (regressor.cpp) from the controller's kinematics at q: s, and Y(q, q', q_r', q_r'') with its
// zero entries (their products enter Y theta and Y^T s as the scalar code's do).
struct SlotineLi {
  V s[3];
  V Y[3][kParams];
};

inline void slotine_li(const Block& b, const Kin& k, const V3& e, const V3& edot, const V3& qd,
                       const V3& rqd, const V3& rqdd, SlotineLi& out) {
  const V zero = splat(0.0), one = splat(1.0);
  V3 qr_d, qr_dd;
  for (int i = 0; i < 3; ++i) {
    const V lam = load(b.lambda.c[i]);
    out.s[i] = edot.c[i] + lam * e.c[i];
    qr_d.c[i] = rqd.c[i] + lam * e.c[i];
    qr_dd.c[i] = rqdd.c[i] + lam * edot.c[i];
  }
  const Limb& l0 = k.limb[0];
  const Limb& l1 = k.limb[1];
  const Limb& l2 = k.limb[2];
  // Gamma (inverse_kinematics' comma initialiser).
  const V G[3][3] = {{zero, l0.gu, l0.gv}, {l1.gv, zero, l1.gu}, {l2.gu, -l2.gv, zero}};
  // gamma_dot (kinematics.cpp): row i from limb i's plane rate w and its map (du, dv).
  V Gd[3][3];
  const V L1 = load(b.ctrl.L1), L2 = load(b.ctrl.L2);
  static constexpr double du[3][3] = {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}};
  static constexpr double dv[3][3] = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}};
  const V wu[3] = {qd.c[1], qd.c[2], qd.c[0]};
  const V wv[3] = {qd.c[2], qd.c[0], -qd.c[1]};
  for (int i = 0; i < 3; ++i) {
    const Limb& l = k.limb[i];
    const V L1s = L1 * l.s12;
    const V th1d = -(l.e2x * wu[i] + l.e2y * wv[i]) / L1s;
    const V th2d = (l.e1x * wu[i] + l.e1y * wv[i]) / (L2 * l.s12);
    const V n2x = -l.e2y, n2y = l.e2x;
    const V rate = th1d - th2d;
    const V L1ss = L1s * l.s12;
    for (int j = 0; j < 3; ++j) {
      const V u = splat(du[i][j]), v = splat(dv[i][j]);
      const V p_e2 = l.e2x * u + l.e2y * v;
      const V p_n2 = n2x * u + n2y * v;
      Gd[i][j] = (-p_n2) * th2d / L1s + p_e2 * l.c12 * rate / L1ss;
    }
  }
  // v = Gamma q_r'' + Gamma' q_r' (each product in Eigen's order), then the columns.
  const V3 a = times(G, qr_dd), c = times(Gd, qr_d);
  const V3 v = {{a.c[0] + c.c[0], a.c[1] + c.c[1], a.c[2] + c.c[2]}};
  // w_i = -along_link1_normal(g_hat, limb i) (link_normal.hpp).
  const V gx = load(b.g_hat.c[0]), gy = load(b.g_hat.c[1]), gz = load(b.g_hat.c[2]);
  const V w0 = -(gy * (-l0.e1y) + gz * l0.e1x);
  const V w1 = -(gz * (-l1.e1y) + gx * l1.e1x);
  const V w2 = -(gx * (-l2.e1y) - gy * l2.e1x);
  const V ghat[3] = {gx, gy, gz};
  const V two = splat(2.0);
  for (int i = 0; i < 3; ++i) {
    V(&Y)[kParams] = out.Y[i];
    // Gamma^T x: (G0i x0 + G1i x1) + G2i x2 on every row (Eigen's order for the transpose).
    Y[0] = two * qr_dd.c[i];
    Y[1] = two * ((G[0][i] * v.c[0] + G[1][i] * v.c[1]) + G[2][i] * v.c[2]);
    Y[2] = (G[0][i] * w0 + G[1][i] * w1) + G[2][i] * w2;
    Y[3] = -ghat[i];
    const V x = qd.c[i];
    const V sign = sel(x > zero, one, sel(x < zero, -one, zero));
    for (int m = 0; m < 3; ++m) {
      Y[4 + m] = m == i ? x : zero;
      Y[7 + m] = m == i ? sign : zero;
    }
  }
}

// Y theta (3 x 10 times 10) in Eigen's order at the library's flags: rows 0 and 1 summed from
// the first column on, row 2 by halves ((2 + 3) + (2 + 3), each 3 as 1 + 2).
inline V3 regressor_times(const V (&Y)[3][kParams], const V (&theta)[kParams]) {
  V3 r;
  for (int i = 0; i < 2; ++i) {
    V acc = Y[i][0] * theta[0];
    for (int j = 1; j < kParams; ++j) acc = acc + Y[i][j] * theta[j];
    r.c[i] = acc;
  }
  V p[kParams];
  for (int j = 0; j < kParams; ++j) p[j] = Y[2][j] * theta[j];
  r.c[2] = ((p[0] + p[1]) + (p[2] + (p[3] + p[4]))) + ((p[5] + p[6]) + (p[7] + (p[8] + p[9])));
  return r;
}

// The projection's clamp of a state set from outside (AdaptiveController::set_state).
inline V clamp_box(const V& x, const V& lower, const V& upper) {
  return sel(x < lower, lower, sel(x > upper, upper, x));
}

// The adaptive law's state before an evaluation (Simulator::law_state_before): RK4's stage state
// x0 + c k, or at a tick the Euler update over the hold just ended; clamped into the box.
inline void adaptive_state_before(Block& b) {
  if (b.law_rk4) {
    if (b.law_stage >= 1 && b.law_stage <= 3) {
      const V c = splat(b.law_stage == 3 ? b.dt : 0.5 * b.dt);
      for (int j = 0; j < kParams; ++j) {
        store(b.theta[j], clamp_box(load(b.law_x0[j]) + c * load(b.law_k[j]), load(b.lower[j]),
                                    load(b.upper[j])));
      }
    }
    return;
  }
  if (b.law_pending) {
    const V c = splat(static_cast<double>(b.law_step - b.law_tick_step) * b.dt);
    for (int j = 0; j < kParams; ++j) {
      store(b.theta[j], clamp_box(load(b.theta[j]) + c * load(b.law_k[j]), load(b.lower[j]),
                                  load(b.upper[j])));
    }
    b.law_pending = false;
  }
}

// ... and after it (Simulator::law_state_after): RK4's sum of the stages' derivatives and at the
// fourth the step's new state, or the derivative kept for the next tick's Euler update.
inline void adaptive_state_after(Block& b) {
  for (int j = 0; j < kParams; ++j) b.law_k[j] = b.theta_dot[j];
  if (!b.law_rk4) {
    b.law_tick_step = b.law_step;
    b.law_pending = true;
    return;
  }
  if (b.law_stage == 0) {
    for (int j = 0; j < kParams; ++j) {
      b.law_x0[j] = b.theta[j];
      b.law_sum[j] = b.law_k[j];
    }
    b.law_stage = 1;
  } else if (b.law_stage <= 3) {
    const V c = splat(b.law_stage == 3 ? 1.0 : 2.0);
    for (int j = 0; j < kParams; ++j) {
      store(b.law_sum[j], load(b.law_sum[j]) + c * load(b.law_k[j]));
    }
    if (b.law_stage == 3) {
      const V h6 = splat(b.dt / 6.0);
      for (int j = 0; j < kParams; ++j) {
        store(b.theta[j], clamp_box(load(b.law_x0[j]) + h6 * load(b.law_sum[j]),
                                    load(b.lower[j]), load(b.upper[j])));
      }
      b.law_stage = 0;
    } else {
      ++b.law_stage;
    }
  }
}

// The loop's control(): the law (Controller::compute), the safe command or the saturation, the
// counts, the stops. plant: the plant's terms at (q, qd).
inline void control(Block& b, Mask& live, double t, const Ref& ref, const V3& q, const V3& qd,
                    const Kin& plant_kin, const Terms& plant) {
  const V zero = splat(0.0);
  const V3 rq = splat3(ref.q), rqd = splat3(ref.qd), rqdd = splat3(ref.qdd);
  // inputs_finite.
  Mask inputs_ok = Mask(true);
  for (int i = 0; i < 3; ++i) {
    const V s = (q.c[i] - q.c[i]) + (qd.c[i] - qd.c[i]) + (rq.c[i] - rq.c[i]) +
                (rqd.c[i] - rqd.c[i]) + (rqdd.c[i] - rqdd.c[i]);
    inputs_ok = inputs_ok & (s == zero);
  }
  V3 e, edot, pd, req;
  for (int i = 0; i < 3; ++i) {
    e.c[i] = rq.c[i] - q.c[i];
    edot.c[i] = rqd.c[i] - qd.c[i];
    pd.c[i] = load(b.kp.c[i]) * e.c[i] + load(b.kd.c[i]) * edot.c[i];
  }
  Mask unreachable = Mask(false);
  Mask law_bad = Mask(false);  // the adaptive law's theta_hat or theta_hat' not finite
  switch (b.law) {
    case kPd:
      req = pd;
      break;
    case kPdGravity:
      reference_model(b, ref, false);
      unreachable = load(b.ref_unreachable) != zero;
      for (int i = 0; i < 3; ++i) req.c[i] = pd.c[i] + load(b.ref_K.c[i]);
      break;
    case kPdFeedforward: {
      reference_model(b, ref, true);
      unreachable = load(b.ref_unreachable) != zero;
      V M[3][3];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) M[i][j] = load(b.ref_M[i].c[j]);
      }
      req = times(M, rqdd);
      for (int i = 0; i < 3; ++i) {
        req.c[i] = req.c[i] + ((load(b.ref_Gqd.c[i]) + load(b.ref_K.c[i])) + pd.c[i]);
      }
      break;
    }
    case kSlidingMode:
    case kAdaptive: {
      // SlidingModeController::compute, AdaptiveController::compute: the law's own kinematics
      // at q (the plant's where every lane's model is the plant's: the same bits).
      Kin own;
      const Kin* kin = &plant_kin;
      if (!b.all_share) {
        Mask fail[3];
        inverse_kinematics(b.ctrl, q, own, fail);
        unreachable = fail[0] | fail[1] | fail[2];
        kin = &own;
      }
      SlotineLi sl;
      slotine_li(b, *kin, e, edot, qd, rqd, rqdd, sl);
      if (b.law == kAdaptive) adaptive_state_before(b);
      V theta[kParams];
      for (int j = 0; j < kParams; ++j) theta[j] = load(b.theta[j]);
      req = regressor_times(sl.Y, theta);
      if (b.law == kSlidingMode) {
        for (int i = 0; i < 3; ++i) {
          const V s = sl.s[i];
          const V phi = load(b.sm_phi.c[i]);
          const V x = s / phi;
          const V one = splat(1.0);
          const V layer = sel(x > one, one, sel(x < -one, -one, x));
          const V sign = sel(s > zero, one, sel(s < zero, -one, zero));
          const V sat = sel(phi > zero, layer, sign);
          req.c[i] = req.c[i] + (load(b.kd.c[i]) * s + load(b.sm_k.c[i]) * sat);
        }
        break;
      }
      for (int i = 0; i < 3; ++i) req.c[i] = req.c[i] + load(b.kd.c[i]) * sl.s[i];
      // The dead zone's weight max(0, 1 - delta / |s|) where delta > 0, else 1.
      const V dz = load(b.dead_zone);
      const V n =
          vsqrt((sl.s[0] * sl.s[0] + sl.s[1] * sl.s[1]) + sl.s[2] * sl.s[2]);
      const V w = sel(dz > zero, sel(n > dz, splat(1.0) - dz / n, zero), splat(1.0));
      Mask finite = Mask(true);
      for (int j = 0; j < kParams; ++j) {
        const V yts = (sl.Y[0][j] * sl.s[0] + sl.Y[1][j] * sl.s[1]) + sl.Y[2][j] * sl.s[2];
        const V td = w * load(b.gain[j]) * yts;
        const V th = theta[j];
        const Mask hold =
            ((th <= load(b.lower[j])) & (td < zero)) | ((th >= load(b.upper[j])) & (td > zero));
        const V out = sel(hold, zero, td);
        store(b.theta_dot[j], out);
        finite = finite & ((out - out) == zero) & ((th - th) == zero);
      }
      law_bad = !finite;
      break;
    }
    case kAnfisPd: {
      // AnfisPdLaw::compute: the feedforward at q_d (the driver's, lane by lane) + Kp e + Kd e'.
      alignas(64) Vec ff;
      b.cb.anfis_feedforward(b, ref, ff);
      for (int i = 0; i < 3; ++i) {
        req.c[i] = (load(ff.c[i]) + load(b.kp.c[i]) * e.c[i]) + load(b.kd.c[i]) * edot.c[i];
      }
      break;
    }
    case kComputedTorque:
    default: {
      Terms own;
      const Terms* d = &plant;
      if (!b.all_share) {
        // The law's own model at the state where a lane does not share the plant's (the
        // shared lanes' terms would be the same bits).
        Kin k;
        Mask fail[3];
        inverse_kinematics(b.ctrl, q, k, fail);
        const Mask share = load(b.share) != zero;
        unreachable = (fail[0] | fail[1] | fail[2]) & !share;
        dynamics_terms(b.ctrl, k, qd, own);
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) own.M[i][j] = sel(share, plant.M[i][j], own.M[i][j]);
          own.Gqd[i] = sel(share, plant.Gqd[i], own.Gqd[i]);
          own.K[i] = sel(share, plant.K[i], own.K[i]);
        }
        d = &own;
      }
      V3 v;
      for (int i = 0; i < 3; ++i) {
        v.c[i] = rqdd.c[i] + load(b.kd.c[i]) * edot.c[i] + load(b.kp.c[i]) * e.c[i];
      }
      req = times(d->M, v);
      for (int i = 0; i < 3; ++i) req.c[i] = req.c[i] + (d->Gqd[i] + d->K[i]);
      break;
    }
  }
  if (b.compensate) {
    alignas(64) Vec vv, th;
    const V3& vel = b.measured_velocity ? qd : rqd;
    store3(vv, vel);
    b.cb.compensation_tanh(b, vv, th);
    for (int i = 0; i < 3; ++i) {
      req.c[i] = req.c[i] + (load(b.fv.c[i]) * vel.c[i] + load(b.fc.c[i]) * load(th.c[i]));
    }
  }
  // The first failing status in Controller::compute's order.
  const Mask bad_input = !inputs_ok;
  const Mask model_fail = unreachable & inputs_ok;
  const Mask bad_output = ((!finite3(req)) | law_bad) & inputs_ok & (!unreachable);
  const Mask failed = bad_input | model_fail | bad_output;
  // saturate(), or the safe command (no force).
  const V fmax = load(b.fmax);
  V3 force, sat;
  Mask any_sat = Mask(false);
  for (int i = 0; i < 3; ++i) {
    const V f = req.c[i];
    const Mask s = ((f > fmax) | (f < -fmax)) & !failed;
    any_sat = any_sat | s;
    force.c[i] = sel(failed, zero, sel(s, sel(f > zero, fmax, -fmax), f));
    req.c[i] = sel(failed, zero, f);
    sat.c[i] = sel(s, splat(1.0), zero);
  }
  store3(b.requested, req);
  store3(b.commanded, force);
  store3(b.saturated, sat);
  // The loop's counts over the lanes that run (whole numbers, exact in a double up to 2^53).
  const V one = splat(1.0);
  store(b.evaluations, load(b.evaluations) + sel(live, one, zero));
  store(b.saturated_evaluations, load(b.saturated_evaluations) + sel(live & any_sat, one, zero));
  const V a0 = vabs(req.c[0]), a1 = vabs(req.c[1]), a2 = vabs(req.c[2]);
  const V peak = sel(a1 > a0, a1, a0);
  const V peak3 = sel(a2 > peak, a2, peak);
  const V old = load(b.peak_requested);
  store(b.peak_requested, sel(live & (peak3 > old), peak3, old));
  stop(b, live, model_fail, kLeftWorkspace, t, q, -1, zero);
  stop(b, live, bad_input | bad_output, kNonFinite, t, q, -1, zero);
  // The state's bookkeeping after the evaluation (a lane whose law failed has stopped).
  if (b.law == kAdaptive) adaptive_state_after(b);
}

// stribeck_force (dynamics/friction.hpp) of slider i in every lane, its exponential and tanh
// SLEEF's (above; the scalar kernel: the driver's callbacks), computed over the register and
// taken in the lanes where the scalar code takes them. As there, without a Stribeck peak
// (F_brk = F_C, the scenarios' default) e is not computed (1 stands in for it).
inline V stribeck(const Block& b, int i, const V& v) {
  const V zero = splat(0.0);
  const V fc = load(b.st_fc.c[i]);
  const V peak_force = load(b.st_peak.c[i]);
  const V x = v / load(b.st_vst.c[i]);
  const V y = v / load(b.st_vc.c[i]);
  const Mask with_exp = vabs(x) < splat(8.5);
  const Mask with_tanh = vabs(y) < splat(19.5);
  const Mask exp_needed = with_exp & (peak_force != zero);
  V e = splat(1.0), th = zero;
#if defined(CPMSIM_LANE_ARCH)
  if (bits(exp_needed) != 0u) e = sel(exp_needed, vexp(-x * x), e);
  if (bits(with_tanh) != 0u) th = sel(with_tanh, vtanh(y), zero);
#else
  alignas(64) Row in, out;
  if (const unsigned lanes = bits(exp_needed)) {
    store(in, -x * x);
    b.cb.exp_lanes(in, lanes, W, out);
    e = sel(exp_needed, load(out), e);
  }
  if (const unsigned lanes = bits(with_tanh)) {
    store(in, y);
    b.cb.tanh_lanes(in, lanes, W, out);
    th = sel(with_tanh, load(out), zero);
  }
#endif
  const V peak = sel(with_exp, peak_force * e * x, zero);
  const V coulomb = sel(with_tanh, fc * th, sel(y > zero, fc, -fc));
  return peak + coulomb + load(b.st_fv.c[i]) * v;
}

// The plants' friction at velocity qd, s seconds into the step (AnalyticPlant::friction_force):
// Stribeck in the kernel, LuGre (its bristles) lane by lane in the driver; 0 where a lane's
// plant has none.
inline V3 friction(const Block& b, const V3& qd, double s) {
  if (b.lugre) {
    alignas(64) Vec v, ff;
    store3(v, qd);
    b.cb.friction(b, v, s, ff);
    return load3(ff);
  }
  const V zero = splat(0.0);
  const Mask has = load(b.has_friction) != zero;
  return {{sel(has, stribeck(b, 0, qd.c[0]), zero), sel(has, stribeck(b, 1, qd.c[1]), zero),
           sel(has, stribeck(b, 2, qd.c[2]), zero)}};
}

// The force less the friction where a lane's plant has some (AnalyticPlant's apply and stage).
inline V3 net_force(const Block& b, const V3& f, const V3& ff) {
  const Mask has = load(b.has_friction) != splat(0.0);
  return {{sel(has, f.c[0] - ff.c[0], f.c[0]), sel(has, f.c[1] - ff.c[1], f.c[1]),
           sel(has, f.c[2] - ff.c[2], f.c[2])}};
}

// Sensors::measure at a tick of the plant at (q, qd) (the noise drawn by the driver into
// b.noise): the sensed position and velocity the law reads, kept in the lanes that run.
inline void sense(Block& b, const Mask& live, const V3& q, const V3& qd, V3& sq, V3& sqd) {
  sq = q;
  if (b.sense_noise) {
    const V sigma = splat(b.noise_sigma);
    for (int i = 0; i < 3; ++i) sq.c[i] = sq.c[i] + sigma * load(b.noise.c[i]);
  }
  if (b.sense_quantise) {
    const V r = splat(b.resolution);
    for (int i = 0; i < 3; ++i) sq.c[i] = r * round_half_away(sq.c[i] / r);
  }
  if (!b.sense_difference) {
    sqd = qd;
  } else if (b.sense_first) {
    sqd = splat3(b.qd0);
  } else {
    const V period = splat(b.sense_period);
    const V alpha = splat(b.sense_alpha);
    const V3 previous = load3(b.sense_previous);
    const V3 estimate = load3(b.sensed_qd);
    for (int i = 0; i < 3; ++i) {
      const V v = (sq.c[i] - previous.c[i]) / period;
      sqd.c[i] = b.sense_filter ? estimate.c[i] + alpha * (v - estimate.c[i]) : v;
    }
  }
  store3(b.sense_previous, select3(live, sq, load3(b.sense_previous)));
  b.sense_first = false;
}

// ActuatorDynamics::begin: the command now leaving each lane's delay line (the command itself
// without one), and the force at the step's start (the lag's, or that command).
inline V3 actuators_begin(Block& b, const Mask& live, const V3& command) {
  V3 u = command;
  if (b.any_delay) {
    alignas(64) Vec c;
    store3(c, command);
    const unsigned run = bits(live);
    for (int l = 0; l < W; ++l) {
      const std::int64_t n = b.delay_length[l];
      if (n == 0 || !(run & (1u << l))) continue;
      double* slot = b.delay_line[l] + 3 * b.delay_next[l];
      for (int i = 0; i < 3; ++i) {
        const double leaving = slot[i];
        slot[i] = c.c[i].v[l];
        c.c[i].v[l] = leaving;
      }
      b.delay_next[l] = b.delay_next[l] + 1 == n ? 0 : b.delay_next[l] + 1;
    }
    u = load3(c);
  }
  const Mask lag = load(b.lag) != splat(0.0);
  const V3 f0 = select3(lag, load3(b.act_f0), u);
  store3(b.act_u, select3(live, u, load3(b.act_u)));
  store3(b.act_f0, select3(live, f0, load3(b.act_f0)));
  return f0;
}

// ActuatorDynamics::force_half / force_end (decay e_half / e_full): u + (F0 - u) e with a lag,
// u without.
inline V3 lag_force(const Block& b, const Row& decay) {
  const Mask lag = load(b.lag) != splat(0.0);
  const V e = load(decay);
  const V3 u = load3(b.act_u), f0 = load3(b.act_f0);
  V3 f;
  for (int i = 0; i < 3; ++i) f.c[i] = sel(lag, u.c[i] + (f0.c[i] - u.c[i]) * e, u.c[i]);
  return f;
}

// AnalyticPlant::stage: evaluate, the stage's force (the law at the stage, or the held one),
// friction, q''.
inline void stage(Block& b, Mask& live, bool stages, double t, double s, bool end,
                  const Ref& ref, const V3& q, const V3& qd, V3& qdd) {
  Kin k;
  Terms T;
  evaluate(b, live, t, q, qd, k, T);
  V3 f;
  if (stages) {
    control(b, live, t, ref, q, qd, k, T);
    f = load3(b.commanded);
  } else if (b.dynamic) {
    f = lag_force(b, end ? b.e_full : b.e_half);
  } else {
    f = load3(b.held);
  }
  if (b.any_friction) f = net_force(b, f, friction(b, qd, s));
  stop(b, live, accelerate(T, f, qdd), kNonFinite, t, q, -1, splat(0.0));
}

bool begin_step(Block& b, double t, bool tick, const Ref& ref) {
  Mask live = load(b.live) != splat(0.0);
  const V3 q = load3(b.q), qd = load3(b.qd);
  Kin k;
  Terms T;
  evaluate(b, live, t, q, qd, k, T);  // observe()
  for (int i = 0; i < 3; ++i) {
    store(b.e1x.c[i], k.limb[i].e1x);
    store(b.e1y.c[i], k.limb[i].e1y);
    store(b.e2x.c[i], k.limb[i].e2x);
    store(b.e2y.c[i], k.limb[i].e2y);
  }
  V3 ff = load3(b.ff);
  if (b.any_friction) {
    ff = friction(b, qd, 0.0);
    store3(b.ff, select3(live, ff, load3(b.ff)));
  }
  if (tick) {
    b.law_stage = 0;  // the adaptive law's RK4 starts at the step's first stage
    if (b.sensing) {
      V3 sq, sqd;
      sense(b, live, q, qd, sq, sqd);
      store3(b.sensed_q, select3(live, sq, load3(b.sensed_q)));
      store3(b.sensed_qd, select3(live, sqd, load3(b.sensed_qd)));
      control(b, live, t, ref, sq, sqd, k, T);
    } else {
      store3(b.sensed_q, select3(live, q, load3(b.sensed_q)));
      store3(b.sensed_qd, select3(live, qd, load3(b.sensed_qd)));
      control(b, live, t, ref, q, qd, k, T);
    }
  }
  const V3 command = load3(b.commanded);
  const V3 force = b.dynamic ? actuators_begin(b, live, command) : command;
  store3(b.force, force);
  store3(b.held, force);  // apply()
  V3 k1v;
  const V3 f = b.any_friction ? net_force(b, force, ff) : force;
  stop(b, live, accelerate(T, f, k1v), kNonFinite, t, q, -1, splat(0.0));
  store3(b.k1v, select3(live, k1v, load3(b.k1v)));
  return bits(live) != 0;
}

void advance(Block& b, std::int64_t k, double h, bool stages, const Ref& mid, const Ref& end) {
  Mask live = load(b.live) != splat(0.0);
  const double t_mid = (static_cast<double>(k) + 0.5) * h;
  const double t_end = static_cast<double>(k + 1) * h;
  const V3 q = load3(b.q), qd = load3(b.qd), k1v = load3(b.k1v);
  const V hh = splat(0.5 * h), hf = splat(h);
  V3 k2v, k3v, k4v, qs, k2q, k3q, k4q;
  const V3& k1q = qd;
  for (int i = 0; i < 3; ++i) {
    qs.c[i] = q.c[i] + hh * k1q.c[i];
    k2q.c[i] = qd.c[i] + hh * k1v.c[i];
  }
  stage(b, live, stages, t_mid, 0.5 * h, false, mid, qs, k2q, k2v);
  for (int i = 0; i < 3; ++i) {
    qs.c[i] = q.c[i] + hh * k2q.c[i];
    k3q.c[i] = qd.c[i] + hh * k2v.c[i];
  }
  stage(b, live, stages, t_mid, 0.5 * h, false, mid, qs, k3q, k3v);
  for (int i = 0; i < 3; ++i) {
    qs.c[i] = q.c[i] + hf * k3q.c[i];
    k4q.c[i] = qd.c[i] + hf * k3v.c[i];
  }
  stage(b, live, stages, t_end, h, true, end, qs, k4q, k4v);
  const V h6 = splat(h / 6.0), two = splat(2.0);
  V3 dq, qn, qdn;
  for (int i = 0; i < 3; ++i) {
    dq.c[i] = h6 * (k1q.c[i] + two * k2q.c[i] + two * k3q.c[i] + k4q.c[i]);
    qn.c[i] = q.c[i] + dq.c[i];
    qdn.c[i] = qd.c[i] + h6 * (k1v.c[i] + two * k2v.c[i] + two * k3v.c[i] + k4v.c[i]);
  }
  store3(b.q, select3(live, qn, q));
  store3(b.qd, select3(live, qdn, qd));
  if (b.dynamic) {  // ActuatorDynamics::end: the lag's force at the step's end
    const Mask lag = (load(b.lag) != splat(0.0)) & live;
    store3(b.act_f0, select3(lag, lag_force(b, b.e_full), load3(b.act_f0)));
  }
  if (b.lugre) {
    alignas(64) Vec d;
    store3(d, dq);
    b.cb.lugre_end(b, d, h);
  }
  store(b.steps, load(b.steps) + sel(live, splat(1.0), splat(0.0)));
}

const Kernel kKernel{W, &begin_step, &advance};

}  // namespace

}  // namespace cpmsim::lanes::CPMSIM_LANE_NS
