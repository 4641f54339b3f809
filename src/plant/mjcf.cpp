#include "cpmsim/plant/mjcf.hpp"

#include <cmath>
#include <iterator>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

namespace {

// Index of limb i's first joint (its slider) in the tree order of tree_joint_names().
constexpr std::array<int, 3> kLimbFirstJoint{0, 4, 7};

// Unit vectors of limb i's plane axes u, v and its normal n = u x v in the base frame: the
// columns of the rotation from the limb-plane frame to the base frame.
Eigen::Matrix3d limb_frame(int limb) {
  Eigen::Matrix3d R;
  R.col(0) = limb_plane_to_base(limb, Eigen::Vector2d::UnitX());
  R.col(1) = limb_plane_to_base(limb, Eigen::Vector2d::UnitY());
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

std::string num(double v) { return fmt::format("{:.17g}", v); }

std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("{} {} {}", num(v.x()), num(v.y()), num(v.z()));
}

// MJCF quaternion "w x y z".
std::string quat(const Eigen::Quaterniond& q) {
  return fmt::format("{} {} {} {}", num(q.w()), num(q.x()), num(q.y()), num(q.z()));
}

Eigen::Quaterniond about_z(double angle) {
  return Eigen::Quaterniond(std::cos(0.5 * angle), 0.0, 0.0, std::sin(0.5 * angle));
}

const char* integrator_name(MjcfIntegrator integrator) {
  switch (integrator) {
    case MjcfIntegrator::euler:
      return "Euler";
    case MjcfIntegrator::rk4:
      return "RK4";
    case MjcfIntegrator::implicit:
      return "implicit";
  }
  return "RK4";
}

// "<inertial .../>" of a body of mass m whose centre sits at distance c along the local x axis,
// with principal inertias (Ixx, Iyy, Izz) about it.
std::string inertial(double m, double c, const Eigen::Vector3d& I) {
  return fmt::format(R"(<inertial pos="{} 0 0" mass="{}" diaginertia="{}"/>)", num(c), num(m),
                     vec(I));
}

}  // namespace

const char* link2_mass_name(Link2Mass link2) {
  return link2 == Link2Mass::rod ? "rod" : "lumped";
}

std::optional<Link2Mass> link2_mass_from_name(std::string_view name) {
  if (name == "lumped") return Link2Mass::lumped;
  if (name == "rod") return Link2Mass::rod;
  return std::nullopt;
}

const std::array<const char*, kTreeJoints>& tree_joint_names() {
  static const std::array<const char*, kTreeJoints> names{
      "d1", "th11", "th12r", "th13r", "d2", "th21", "th22r", "d3", "th31", "th32r"};
  return names;
}

const std::array<const char*, 3>& motor_names() {
  static const std::array<const char*, 3> names{"F1", "F2", "F3"};
  return names;
}

void validate(const MjcfOptions& o) {
  const auto fail = [](const std::string& what) { throw InputError(what); };
  if (!(o.timestep > 0.0) || !std::isfinite(o.timestep)) {
    fail(fmt::format("mujoco timestep = {}: must be a finite number > 0 [s]", o.timestep));
  }
  if (!(o.max_force > 0.0)) {
    fail(fmt::format("actuators.max_force = {}: must be > 0 [N] (inf: no limit)", o.max_force));
  }
  const auto check_solref = [&](const char* name, const std::array<double, 2>& r) {
    if (!(r[0] > 0.0) || !(r[1] > 0.0) || !std::isfinite(r[0]) || !std::isfinite(r[1])) {
      fail(fmt::format("{} = ({}, {}): time constant and damping ratio must be finite and > 0",
                       name, r[0], r[1]));
    }
  };
  const auto check_solimp = [&](const char* name, const std::array<double, 5>& s) {
    const bool ok = s[0] > 0.0 && s[0] < 1.0 && s[1] > 0.0 && s[1] < 1.0 && s[2] > 0.0 &&
                    std::isfinite(s[2]) && s[3] > 0.0 && s[3] < 1.0 && s[4] >= 1.0 &&
                    std::isfinite(s[4]);
    if (!ok) {
      fail(fmt::format("{} = ({}, {}, {}, {}, {}): need 0 < dmin, dmax < 1, width > 0, "
                       "0 < midpoint < 1, power >= 1",
                       name, s[0], s[1], s[2], s[3], s[4]));
    }
  };
  check_solref("solref", o.solref);
  if (!(o.axial_inertia_fraction > 0.0) || !(o.axial_inertia_fraction <= 2.0)) {
    fail(fmt::format("axial_inertia_fraction = {}: must be in (0, 2]", o.axial_inertia_fraction));
  }
  check_solimp("solimp", o.solimp);
  for (int i = 0; i < 3; ++i) {
    const double b = o.slider_damping[i];
    const double f = o.slider_frictionloss[i];
    if (!(b >= 0.0) || !std::isfinite(b)) {
      fail(fmt::format("slider_damping[{}] = {}: must be a finite number >= 0 [N s/m]", i, b));
    }
    if (!(f >= 0.0) || !std::isfinite(f)) {
      fail(fmt::format("slider_frictionloss[{}] = {}: must be a finite number >= 0 [N]", i, f));
    }
  }
  check_solref("friction_solref", o.friction_solref);
  check_solimp("friction_solimp", o.friction_solimp);
}

std::string export_mjcf(const Model& model, const Eigen::Vector3d& q0,
                        const MjcfOptions& options) {
  validate(options);
  if (model.from_base_parameters()) {
    throw InputError("robot.A: the MJCF model (and the mujoco plant) needs the masses m1-m4: a "
                     "robot given by its base parameters A, B, C, E has no mass distribution to "
                     "place on bodies",
                     "robot.A");
  }
  KinematicsData kin;
  if (!q0.allFinite() || inverse_kinematics(model, q0, kin) != KinematicsStatus::ok) {
    throw InputError(fmt::format("MJCF initial position ({}, {}, {}) m: outside the workspace",
                                 q0.x(), q0.y(), q0.z()));
  }
  for (int i = 0; i < 3; ++i) {
    if (singularity_measure(kin, i) < 1e-9) {
      throw InputError(fmt::format(
          "MJCF initial position ({}, {}, {}) m: limb {} is singular (links aligned)", q0.x(),
          q0.y(), q0.z(), i + 1));
    }
  }
  const RobotParams& p = model.params();
  const PassiveAngles ang = passive_angles(kin);
  const JointPositions jp = joint_positions(model, q0, kin);
  const double L = p.L;
  const bool limited = std::isfinite(options.max_force);
  const double axial = options.axial_inertia_fraction;
  constexpr double kSliderSide = 0.05;     // [m], a cube: the slider never rotates
  constexpr double kRadius = 0.01;         // [m], drawn links (geoms carry no mass)

  const double I1 = p.m1 * p.L1 * p.L1 / 12.0;
  const double I2 = options.link2 == Link2Mass::rod ? p.m2 * p.L2 * p.L2 / 12.0
                                                    : p.m2 * p.L2 * p.L2 / 4.0;
  const double Is = p.m3 * kSliderSide * kSliderSide / 6.0;
  const double Ip = p.m4 * (2.0 * L) * (2.0 * L) / 12.0;

  std::string x;
  auto out = std::back_inserter(x);
  fmt::format_to(out,
                 "<!-- cpmsim: 3-PRRR Cartesian Parallel Manipulator (Kim & Tsai; Elkady et al.) "
                 "at q0 = ({}, {}, {}) m, posture ({:+d}, {:+d}, {:+d}), link 2 {}. -->\n",
                 num(q0.x()), num(q0.y()), num(q0.z()), p.posture[0], p.posture[1],
                 p.posture[2], link2_mass_name(options.link2));
  fmt::format_to(out, "<mujoco model=\"cpm_3prrr\">\n");
  fmt::format_to(out, "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n");
  fmt::format_to(out,
                 "  <option timestep=\"{}\" integrator=\"{}\" gravity=\"{}\">\n"
                 "    <flag contact=\"disable\"/>\n  </option>\n",
                 num(options.timestep), integrator_name(options.integrator), vec(p.gravity));
  fmt::format_to(out,
                 "  <default>\n    <geom contype=\"0\" conaffinity=\"0\" rgba=\"0.6 0.6 0.7 1\"/>\n"
                 "    <equality solref=\"{} {}\" solimp=\"{} {} {} {} {}\"/>\n  </default>\n",
                 num(options.solref[0]), num(options.solref[1]), num(options.solimp[0]),
                 num(options.solimp[1]), num(options.solimp[2]), num(options.solimp[3]),
                 num(options.solimp[4]));
  fmt::format_to(out, "  <worldbody>\n");
  // Guides of the sliders, for the viewer.
  fmt::format_to(out,
                 "    <geom name=\"guide1\" type=\"capsule\" size=\"0.005\" fromto=\"0 0 0 1 0 0\" "
                 "rgba=\"0.3 0.3 0.3 1\"/>\n"
                 "    <geom name=\"guide2\" type=\"capsule\" size=\"0.005\" fromto=\"0 0 0 0 1 0\" "
                 "rgba=\"0.3 0.3 0.3 1\"/>\n"
                 "    <geom name=\"guide3\" type=\"capsule\" size=\"0.005\" fromto=\"0 {} 0 0 {} "
                 "1\" rgba=\"0.3 0.3 0.3 1\"/>\n",
                 num(p.D), num(p.D));

  for (int i = 0; i < 3; ++i) {
    const int n = i + 1;
    const Eigen::Matrix3d R0 = limb_frame(i);
    const Eigen::Quaterniond q_slider(R0);
    const Eigen::Vector3d slide_axis = R0.transpose() * Eigen::Vector3d::Unit(i);
    const double th1 = ang.theta1[i];
    const double th2 = ang.theta2[i];
    const std::string ind(4, ' ');
    fmt::format_to(out, "{}<body name=\"slider{}\" pos=\"{}\" quat=\"{}\">\n", ind, n,
                   vec(jp.A.col(i)), quat(q_slider));
    // Limb i's slider moves along axis i: its friction is component i.
    std::string friction;
    if (options.slider_damping[i] > 0.0) {
      friction += fmt::format(" damping=\"{}\"", num(options.slider_damping[i]));
    }
    if (options.slider_frictionloss[i] > 0.0) {
      const auto& r = options.friction_solref;
      const auto& m = options.friction_solimp;
      friction += fmt::format(
          " frictionloss=\"{}\" solreffriction=\"{} {}\" solimpfriction=\"{} {} {} {} {}\"",
          num(options.slider_frictionloss[i]), num(r[0]), num(r[1]), num(m[0]), num(m[1]),
          num(m[2]), num(m[3]), num(m[4]));
    }
    fmt::format_to(out, "{}  <joint name=\"d{}\" type=\"slide\" axis=\"{}\" ref=\"{}\"{}/>\n",
                   ind, n, vec(slide_axis), num(q0[i]), friction);
    fmt::format_to(out, "{}  <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"{} {} {}\"/>\n",
                   ind, num(p.m3), num(Is), num(Is), num(Is));
    fmt::format_to(out, "{}  <geom type=\"box\" size=\"{} {} {}\" rgba=\"0.8 0.5 0.2 1\"/>\n",
                   ind, num(kSliderSide / 2), num(kSliderSide / 2), num(kSliderSide / 2));
    // Link 1: local x along the link, z along the limb's axis.
    fmt::format_to(out, "{}  <body name=\"link1_{}\" pos=\"0 0 0\" quat=\"{}\">\n", ind, n,
                   quat(about_z(th1)));
    fmt::format_to(out, "{}    <joint name=\"th{}1\" type=\"hinge\" axis=\"0 0 1\" ref=\"{}\"/>\n",
                   ind, n, num(th1));
    fmt::format_to(out, "{}    {}\n", ind,
                   inertial(p.m1, 0.5 * p.L1, {axial * I1, I1, I1}));
    fmt::format_to(out,
                   "{}    <geom type=\"capsule\" size=\"{}\" fromto=\"0 0 0 {} 0 0\"/>\n", ind,
                   num(kRadius), num(p.L1));
    fmt::format_to(out, "{}    <body name=\"link2_{}\" pos=\"{} 0 0\" quat=\"{}\">\n", ind, n,
                   num(p.L1), quat(about_z(th2 - th1)));
    fmt::format_to(out,
                   "{}      <joint name=\"th{}2r\" type=\"hinge\" axis=\"0 0 1\" ref=\"{}\"/>\n",
                   ind, n, num(th2 - th1));
    fmt::format_to(out, "{}      {}\n", ind,
                   inertial(p.m2, 0.5 * p.L2, {axial * I2, I2, I2}));
    fmt::format_to(out,
                   "{}      <geom type=\"capsule\" size=\"{}\" fromto=\"0 0 0 {} 0 0\" "
                   "rgba=\"0.4 0.6 0.8 1\"/>\n",
                   ind, num(kRadius), num(p.L2));
    if (i == 0) {
      // The platform: world-aligned at P, turning about B_1's axis relative to link 2.
      const Eigen::Matrix3d R_link2 = R0 * Eigen::AngleAxisd(th2, Eigen::Vector3d::UnitZ());
      const Eigen::Vector3d pos = Eigen::Vector3d(p.L2, 0.0, 0.0) +
                                  R_link2.transpose() * (q0 - jp.B.col(0));
      const Eigen::Quaterniond qp(R_link2.transpose());
      const std::string ind2(10, ' ');
      fmt::format_to(out, "{}<body name=\"{}\" pos=\"{}\" quat=\"{}\">\n", ind2, kPlatformBody,
                     vec(pos), quat(qp));
      fmt::format_to(out,
                     "{}  <joint name=\"th13r\" type=\"hinge\" pos=\"{}\" axis=\"{}\" "
                     "ref=\"{}\"/>\n",
                     ind2, vec(jp.B.col(0) - q0), vec(R0.col(2)), num(-th2));
      fmt::format_to(out,
                     "{}  <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"{} {} {}\"/>\n", ind2,
                     num(p.m4), num(Ip), num(Ip), num(2.0 * Ip));
      fmt::format_to(out,
                     "{}  <geom type=\"box\" size=\"{} {} 0.005\" rgba=\"0.2 0.7 0.3 1\"/>\n",
                     ind2, num(L), num(L));
      fmt::format_to(out, "{}  <site name=\"P\" pos=\"0 0 0\" size=\"0.01\"/>\n", ind2);
      fmt::format_to(out, "{}</body>\n", ind2);
    }
    fmt::format_to(out, "{}    </body>\n{}  </body>\n{}</body>\n", ind, ind, ind);
  }
  fmt::format_to(out, "  </worldbody>\n");

  // Limbs 2 and 3: their last revolute joint (link 2 to platform, at B_i about n_i) closed by
  // two points on its axis, in link 2's frame.
  fmt::format_to(out, "  <equality>\n");
  for (int n = 2; n <= 3; ++n) {
    fmt::format_to(out,
                   "    <connect name=\"close{}a\" body1=\"link2_{}\" body2=\"{}\" "
                   "anchor=\"{} 0 0\"/>\n"
                   "    <connect name=\"close{}b\" body1=\"link2_{}\" body2=\"{}\" "
                   "anchor=\"{} 0 {}\"/>\n",
                   n, n, kPlatformBody, num(p.L2), n, n, kPlatformBody, num(p.L2), num(L));
  }
  fmt::format_to(out, "  </equality>\n");

  fmt::format_to(out, "  <actuator>\n");
  for (int n = 1; n <= 3; ++n) {
    if (limited) {
      fmt::format_to(out,
                     "    <motor name=\"F{}\" joint=\"d{}\" gear=\"1\" ctrllimited=\"true\" "
                     "ctrlrange=\"{} {}\" forcelimited=\"true\" forcerange=\"{} {}\"/>\n",
                     n, n, num(-options.max_force), num(options.max_force),
                     num(-options.max_force), num(options.max_force));
    } else {
      fmt::format_to(out,
                     "    <motor name=\"F{}\" joint=\"d{}\" gear=\"1\" ctrllimited=\"false\" "
                     "forcelimited=\"false\"/>\n",
                     n, n);
    }
  }
  fmt::format_to(out, "  </actuator>\n</mujoco>\n");
  return x;
}

KinematicsStatus tree_state(const Model& model, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                            KinematicsData& kin, TreeState& s) {
  const KinematicsStatus st = inverse_kinematics(model, q, kin);
  if (st != KinematicsStatus::ok) return st;
  const double L1 = model.L1();
  const double L2 = model.L2();
  s.A.setZero();
  for (int i = 0; i < 3; ++i) {
    const LimbSolution& l = kin.limb[static_cast<std::size_t>(i)];
    const int j = kLimbFirstJoint[static_cast<std::size_t>(i)];
    // In-plane rates: (u_dot, v_dot) = (U . q_dot, V . q_dot), A_i moving along the normal.
    const Eigen::Vector3d U = limb_plane_to_base(i, Eigen::Vector2d::UnitX());
    const Eigen::Vector3d V = limb_plane_to_base(i, Eigen::Vector2d::UnitY());
    const Eigen::Vector2d w(U.dot(qd), V.dot(qd));
    const Eigen::Vector2d wdd(U.dot(qdd), V.dot(qdd));
    // L1 e1' th1_dot + L2 e2' th2_dot = w with e' = (-sin, cos); dotting with e2 and e1, where
    // e2 . e1' = -s12 and e1 . e2' = s12:
    const Eigen::RowVector3d dth1 = -(l.e2.x() * U + l.e2.y() * V).transpose() / (L1 * l.s12);
    const Eigen::RowVector3d dth2 = (l.e1.x() * U + l.e1.y() * V).transpose() / (L2 * l.s12);
    const double th1d = dth1.dot(qd);
    const double th2d = dth2.dot(qd);
    // Differentiated once more: L1 e1' th1_dd + L2 e2' th2_dd = w_dot + L1 e1 th1d^2 + L2 e2 th2d^2.
    const Eigen::Vector2d b = wdd + L1 * th1d * th1d * l.e1 + L2 * th2d * th2d * l.e2;
    const double th1dd = -l.e2.dot(b) / (L1 * l.s12);
    const double th2dd = l.e1.dot(b) / (L2 * l.s12);
    const double th1 = std::atan2(l.e1.y(), l.e1.x());
    const double th2 = std::atan2(l.e2.y(), l.e2.x());

    s.qpos[j] = q[i];
    s.qvel[j] = qd[i];
    s.qacc[j] = qdd[i];
    s.A(j, i) = 1.0;
    s.qpos[j + 1] = th1;
    s.qvel[j + 1] = th1d;
    s.qacc[j + 1] = th1dd;
    s.A.row(j + 1) = dth1;
    s.qpos[j + 2] = th2 - th1;
    s.qvel[j + 2] = th2d - th1d;
    s.qacc[j + 2] = th2dd - th1dd;
    s.A.row(j + 2) = dth2 - dth1;
    if (i == 0) {
      // The platform joint undoes link 2's turn: the platform keeps its orientation.
      s.qpos[j + 3] = -th2;
      s.qvel[j + 3] = -th2d;
      s.qacc[j + 3] = -th2dd;
      s.A.row(j + 3) = -dth2;
    }
  }
  return st;
}

}  // namespace cpmsim
