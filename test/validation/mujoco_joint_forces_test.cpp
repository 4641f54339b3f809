// The forces at the passive joints (dynamics/joint_forces.hpp) against MuJoCo's own rigid-body
// computation on the exported model (plant/mjcf.hpp), with no cpmsim dynamics in the oracle:
// on the open tree (constraints disabled) at the tree state of the motion, mj_inverse gives the
// generalised forces tau the tree needs; the closed mechanism supplies them as the sliders'
// forces plus the loop-closing forces lambda of limbs 2 and 3 (two `connect` points each):
// tau = S^T F + J_c^T lambda, solved in the least-squares sense (its null space is the
// indeterminate part: the split along the pin's axis between the two points and the couples
// normal to the pins, which hold no net force). Then, with those forces applied to the open tree
// (F on the sliders, lambda on link 2 and -lambda on the platform at the points),
// mj_rnePostConstraint's cfrc_int, the force each body receives from its
// parent, is F_Ai (link1_i from slider i), F_Mi (link2_i from link1_i) and F_B1 (the platform
// from link2_1); F_B2 and F_B3 are -(lambda_a + lambda_b) of their limb. The exported link 2
// ("lumped") is one body of mass m2 at its middle with inertia m2 L2^2 / 4: the two points m2/2.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/dynamics/joint_forces.hpp"
#include "cpmsim/plant/mjcf.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace mujoco_joint_forces_test {

struct Mj {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  ~Mj() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

void load(const std::string& xml, Mj& out) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("cpmsim_mujoco_jf_test_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(path) << xml;
  char error[1024] = {0};
  out.m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  std::filesystem::remove(path);
  ASSERT_NE(out.m, nullptr) << error;
  out.m->opt.disableflags |= mjDSBL_CONSTRAINT;  // the open tree
  out.d = mj_makeData(out.m);
}

Eigen::Vector3d body_point(const mjData* d, int body, const mjtNum* local) {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * body);
  return R * Eigen::Map<const Eigen::Vector3d>(local) + Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body);
}

// The linear part of cfrc_int (rotation:translation) of a body: the force from its parent.
Eigen::Vector3d from_parent(const Mj& mj, const char* body) {
  const int id = mj_name2id(mj.m, mjOBJ_BODY, body);
  EXPECT_GE(id, 0) << body;
  return Eigen::Map<const Eigen::Vector3d>(mj.d->cfrc_int + 6 * id + 3);
}

struct MujocoForces {
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  JointForces joints;
  double residual = 0.0;  // |mj_inverse with the forces applied| / |tau|
};

MujocoForces mujoco_joint_forces(Mj& mj, const Model& model, const Eigen::Vector3d& q,
                                 const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd) {
  mjModel* m = mj.m;
  mjData* d = mj.d;
  const int nv = m->nv;
  KinematicsData kin;
  TreeState tree;
  EXPECT_EQ(tree_state(model, q, qd, qdd, kin, tree), KinematicsStatus::ok);
  std::vector<int> vadr(kTreeJoints);
  for (int j = 0; j < kTreeJoints; ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, tree_joint_names()[static_cast<std::size_t>(j)]);
    d->qpos[m->jnt_qposadr[id]] = tree.qpos[j];
    d->qvel[m->jnt_dofadr[id]] = tree.qvel[j];
    d->qacc[m->jnt_dofadr[id]] = tree.qacc[j];
    vadr[static_cast<std::size_t>(j)] = m->jnt_dofadr[id];
  }
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  mju_zero(d->qfrc_applied, nv);
  mj_inverse(m, d);
  const Eigen::VectorXd tau = Eigen::Map<const Eigen::VectorXd>(d->qfrc_inverse, nv);
  // [S^T  J_c^T] x = tau, x = (F, lambda of close2a, close2b, close3a, close3b).
  const char* eqs[4] = {"close2a", "close2b", "close3a", "close3b"};
  Eigen::MatrixXd Aeq = Eigen::MatrixXd::Zero(nv, 3 + 12);
  const int slider_joint[3] = {0, 4, 7};  // d1, d2, d3 in tree_joint_names()
  for (int i = 0; i < 3; ++i) Aeq(vadr[static_cast<std::size_t>(slider_joint[i])], i) = 1.0;
  std::vector<mjtNum> j1(3 * static_cast<std::size_t>(nv)), j2(3 * static_cast<std::size_t>(nv));
  Eigen::Vector3d p1[4], p2[4];
  int b1[4], b2[4];
  for (int k = 0; k < 4; ++k) {
    const int eq = mj_name2id(m, mjOBJ_EQUALITY, eqs[k]);
    EXPECT_GE(eq, 0) << eqs[k];
    b1[k] = m->eq_obj1id[eq];
    b2[k] = m->eq_obj2id[eq];
    p1[k] = body_point(d, b1[k], m->eq_data + mjNEQDATA * eq);
    p2[k] = body_point(d, b2[k], m->eq_data + mjNEQDATA * eq + 3);
    EXPECT_LT((p1[k] - p2[k]).norm(), 1e-9) << "the tree state closes the loops";
    mj_jac(m, d, j1.data(), nullptr, p1[k].data(), b1[k]);
    mj_jac(m, d, j2.data(), nullptr, p2[k].data(), b2[k]);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < nv; ++c) {
        const std::size_t e = static_cast<std::size_t>(r * nv + c);
        Aeq(c, 3 + 3 * k + r) = j1[e] - j2[e];
      }
    }
  }
  const Eigen::VectorXd x = Aeq.completeOrthogonalDecomposition().solve(tau);
  MujocoForces out;
  out.F = x.head<3>();
  // The forces applied to the open tree: F on the sliders, lambda on link 2 at its point and
  // -lambda on the platform at its own (xfrc_applied: force, torque about the body's centre).
  for (int i = 0; i < 3; ++i) d->qfrc_applied[vadr[static_cast<std::size_t>(slider_joint[i])]] = out.F[i];
  const auto apply = [&](int body, const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
    const Eigen::Vector3d c = Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * body);
    Eigen::Map<Eigen::Vector3d>(d->xfrc_applied + 6 * body) += f;
    Eigen::Map<Eigen::Vector3d>(d->xfrc_applied + 6 * body + 3) += (p - c).cross(f);
  };
  Eigen::Vector3d FB[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d lambda = x.segment<3>(3 + 3 * k);
    apply(b1[k], p1[k], lambda);
    apply(b2[k], p2[k], -lambda);
    FB[k / 2] -= lambda;
  }
  out.residual = (Aeq * x - tau).norm() / tau.norm();
  mj_rnePostConstraint(m, d);
  const char* link1[3] = {"link1_1", "link1_2", "link1_3"};
  const char* link2[3] = {"link2_1", "link2_2", "link2_3"};
  for (int i = 0; i < 3; ++i) {
    out.joints.A.col(i) = from_parent(mj, link1[i]);
    out.joints.M.col(i) = from_parent(mj, link2[i]);
  }
  out.joints.B.col(0) = from_parent(mj, kPlatformBody);
  out.joints.B.col(1) = FB[0];
  out.joints.B.col(2) = FB[1];
  return out;
}

TEST(MujocoJointForces, NineJointForcesAgreeWithMujocosRigidBodies) {
  std::mt19937 rng(2626);
  int checked = 0;
  for (int k = 0; k < 8; ++k) {
    RobotParams p;
    p.posture = posture_from_index(k);
    if (k % 2 == 1) {
      p.m1 = 1.3;
      p.m2 = 0.9;
      p.m3 = 0.45;
      p.m4 = 1.1;
      p.gravity = test::random_vector(rng, 10.0);
    }
    const Model model(p);
    const std::vector<Eigen::Vector3d> points = test::random_reachable_points(model, 12, 2600 + k, 0.1);
    ASSERT_FALSE(points.empty());
    MjcfOptions opt;
    opt.link2 = Link2Mass::lumped;
    Mj mj;
    load(export_mjcf(model, points.front(), opt), mj);
    ASSERT_NE(mj.d, nullptr);
    for (const Eigen::Vector3d& q : points) {
      const Eigen::Vector3d qd = test::random_vector(rng, 0.5);
      const Eigen::Vector3d qdd = test::random_vector(rng, 3.0);
      DynamicsData d;
      Eigen::Vector3d F;
      ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, d, F), KinematicsStatus::ok);
      JointForces ours;
      joint_forces_from_kinematics(model, d.kin, qd, qdd, F, ours);
      const MujocoForces mjf = mujoco_joint_forces(mj, model, q, qd, qdd);
      // The sliders' and loops' forces supply exactly what the open tree needs.
      EXPECT_LT(mjf.residual, 1e-9);
      double scale = F.norm();
      for (int i = 0; i < 3; ++i) {
        scale = std::max({scale, ours.A.col(i).norm(), ours.M.col(i).norm(), ours.B.col(i).norm()});
      }
      // Both are exact rigid-body computations in double precision on the same bodies: they
      // agree to rounding (measured: 2e-15 of the largest force over these 96 states, and a
      // link 1 centre's acceleration off by 20% in joint_forces makes it 0.08); 1e-10 leaves
      // room for the least squares' conditioning near the limbs' 0.1 singularity margin.
      const double tol = 1e-10 * scale;
      EXPECT_LT((mjf.F - F).norm(), tol) << "actuator forces, posture " << k;
      for (int i = 0; i < 3; ++i) {
        EXPECT_LT((mjf.joints.A.col(i) - ours.A.col(i)).norm(), tol) << "A" << i + 1 << " posture " << k;
        EXPECT_LT((mjf.joints.M.col(i) - ours.M.col(i)).norm(), tol) << "M" << i + 1 << " posture " << k;
        EXPECT_LT((mjf.joints.B.col(i) - ours.B.col(i)).norm(), tol) << "B" << i + 1 << " posture " << k;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 60);
}

}  // namespace mujoco_joint_forces_test
}  // namespace cpmsim
