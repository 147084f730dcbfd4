// The double-precision twin against independent checks: virtual work by finite differences,
// the paper's printed entries, closed forms, and the laws closing the loop.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "exo_model.hpp"

using namespace exo::model;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

const ExoModel& model() {
  static const ExoModel m = ExoModel::from_params(exo::Params::load_default());
  return m;
}

// Contact point j and its normal for a chain of arcs (len) and blocks (2 d), built directly.
void contact(const Vector3d& len, const Vector3d& d, const Vector3d& q, int j, Eigen::Vector2d& c,
             Eigen::Vector2d& n) {
  Eigen::Vector2d base(0, 0);
  double phi = 0;
  for (int i = 0; i <= j; ++i) {
    const int steps = 20000;  // integrate the arc: exact for constant curvature up to O(h^2)
    Eigen::Vector2d end = base;
    for (int s = 0; s < steps; ++s) {
      const double a = phi + q[i] * (s + 0.5) / steps;
      end += len[i] / steps * Eigen::Vector2d(std::cos(a), std::sin(a));
    }
    phi += q[i];
    const Eigen::Vector2d t(std::cos(phi), std::sin(phi));
    if (i == j) {
      c = end + d[i] * t;
      n = Eigen::Vector2d(-t[1], t[0]);
      return;
    }
    base = end + 2 * d[i] * t;
  }
}

Matrix3d virtual_work_jacobian_t(const Vector3d& len, const Vector3d& d, const Vector3d& q) {
  Matrix3d e = Matrix3d::Zero();
  const double h = 1e-5;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i <= j; ++i) {
      Eigen::Vector2d cp, cm, n, dummy;
      Vector3d qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      contact(len, d, qp, j, cp, dummy);
      contact(len, d, qm, j, cm, dummy);
      contact(len, d, q, j, cm.size() ? dummy : dummy, n);
      e(i, j) = (cp - cm).dot(n) / (2 * h);
    }
  return e;
}

std::vector<Vector3d> workspace_grid(int n) {
  std::vector<Vector3d> out;
  const ExoModel& m = model();
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        Vector3d f(a + 0.5, b + 0.5, c + 0.5);
        out.push_back(m.q_min + (m.q_max - m.q_min).cwiseProduct(f / n));
      }
  return out;
}

}  // namespace

TEST(ExoModel, ReadsTheParameterFile) {
  const ExoModel& m = model();
  EXPECT_NEAR(m.l[0], 0.028, 1e-12);
  EXPECT_GT(m.rp_ap.minCoeff(), 0.0);
  EXPECT_EQ(m.tau[0].den.size(), 1u);
}

TEST(ExoModel, RejectsBadParameters) {
  exo::Params p = exo::Params::load_default();
  p.set("exo.soft_length_m", "-1");
  EXPECT_THROW(ExoModel::from_params(p), exo::ParamError);
}

TEST(Kinematics, IkInvertsFkOverTheWorkspace) {
  for (const Vector3d& q : workspace_grid(9)) {
    Vector3d back;
    ASSERT_TRUE(ik(model(), fk(model(), q), back));
    EXPECT_LT((back - q).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
  }
}

TEST(Kinematics, IkRefusesPosesOutOfReach) {
  Vector3d q(0.1, 0.2, 0.3);
  EXPECT_FALSE(ik(model(), Vector3d(0.5, 0.0, 0.0), q));
  EXPECT_FALSE(ik(model(), Vector3d(NAN, 0.0, 0.0), q));
  EXPECT_EQ(q, Vector3d(0.1, 0.2, 0.3));
}

TEST(Kinematics, OutputJacobianIsTheDerivativeOfFk) {
  const Vector3d q(0.3, 0.7, 0.4);
  const Matrix3d j = output_jacobian(model(), q);
  for (int c = 0; c < 3; ++c) {
    Vector3d hi = q, lo = q;
    hi[c] += 1e-6;
    lo[c] -= 1e-6;
    EXPECT_LT(((fk(model(), hi) - fk(model(), lo)) / 2e-6 - j.col(c)).norm(), 1e-8);
  }
}

TEST(StarJacobians, MatchVirtualWorkOfTheContactForces) {
  const ExoModel& m = model();
  for (const Vector3d& q : {Vector3d(0.3, 0.7, 0.4), Vector3d(1.2, 0.1, 1.0), Vector3d(0.02, 1.5, 0.03)}) {
    EXPECT_LT((jr_star_t(m, q) - virtual_work_jacobian_t(m.l_soft, m.d, q)).cwiseAbs().maxCoeff(), 1e-7)
        << q.transpose();
    EXPECT_LT((jh_star_t(m, q) - virtual_work_jacobian_t(Vector3d::Zero(), m.l, q)).cwiseAbs().maxCoeff(),
              1e-7);
  }
}

TEST(StarJacobians, MatchThePapersPrintedDiagonalAndE23) {
  const ExoModel& m = model();
  const Vector3d q(0.4, 0.6, 0.5);
  const Matrix3d e = jr_star_t(m, q);
  const auto& L = m.l_soft;
  const auto& d = m.d;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(e(i, i), L[i] / (q[i] * q[i]) * (1 - std::cos(q[i])) + d[i], 1e-12);
  const double q2 = q[1], q3 = q[2];
  const double e23 = (d[2] * q2 * q2 * q3 + L[1] * q3 * std::cos(q3) + L[2] * q2 * q2 * std::sin(q3) -
                      L[1] * q3 * std::cos(q2 + q3) - L[1] * q2 * q3 * std::sin(q3) +
                      2 * d[1] * q2 * q2 * q3 * std::cos(q3)) / (q2 * q2 * q3);
  EXPECT_NEAR(e(1, 2), e23, 1e-12);
  const Matrix3d h = jh_star_t(m, q);
  EXPECT_NEAR(h(0, 2), m.l[2] + 2 * m.l[1] * std::cos(q3) + 2 * m.l[0] * std::cos(q2 + q3), 1e-12);
}

TEST(StarJacobians, SeriesAreContinuousAndFiniteAtZero) {
  const ExoModel& m = model();
  const Matrix3d at0 = jr_star_t(m, Vector3d::Zero());
  ASSERT_TRUE(at0.allFinite());
  EXPECT_NEAR(at0(0, 0), m.l_soft[0] / 2 + m.d[0], 1e-15);
  EXPECT_NEAR(at0(0, 1), m.l_soft[0] / 2 + 2 * m.d[0] + m.l_soft[1] + m.d[1], 1e-15);
  for (double q : {1e-9, 1e-4, 0.049, 0.0501, 0.2}) {
    const Matrix3d e = jr_star_t(m, Vector3d::Constant(q));
    const Matrix3d ref = virtual_work_jacobian_t(m.l_soft, m.d, Vector3d::Constant(q));
    EXPECT_LT((e - ref).cwiseAbs().maxCoeff(), 1e-7) << q;
  }
  for (double q : {1e-8, 0.01, 0.0499}) {
    const double thr = m.series_threshold_rad;
    const double half = std::sin(q / 2) / q;  // (1 - cos q)/q^2 = 2 sin^2(q/2)/q^2, no cancellation
    EXPECT_NEAR(one_minus_cos_over_sq(q, thr), 2 * half * half, 1e-15) << q;
    EXPECT_NEAR(sinc(q, thr), std::sin(q) / q, 1e-15) << q;
  }
}

TEST(Balance, EquilibriumSolvesEq10AndActuationTorqueBalancesKh) {
  const ExoModel& m = model();
  const Vector3d tau_seg(1e-3, -5e-4, 2e-4);
  for (const Vector3d& q_true : workspace_grid(4)) {
    const Vector3d p = equilibrium_pressure(m, q_true, tau_seg);
    EXPECT_LT(balance_residual(m, q_true, p, tau_seg).norm(), 1e-14);
    EXPECT_LT((actuation_joint_torque(m, q_true, p, tau_seg) - m.k_h.cwiseProduct(q_true)).norm(), 1e-13);
    Vector3d q = q_true + Vector3d(0.1, -0.1, 0.1);
    ASSERT_TRUE(equilibrium(m, p, tau_seg, q)) << q_true.transpose();
    EXPECT_LT((q - q_true).norm(), 1e-9);
  }
}

TEST(Balance, EquilibriumRejectsNonFiniteInputAndLeavesTheGuess) {
  Vector3d q(0.1, 0.2, 0.3);
  EXPECT_FALSE(equilibrium(model(), Vector3d(NAN, 0, 0), Vector3d::Zero(), q));
  EXPECT_EQ(q, Vector3d(0.1, 0.2, 0.3));
}

TEST(LieDerivatives, DeterminantClosedFormMatchesTheMatrix) {
  for (const Vector3d& q : workspace_grid(5)) {
    const double det = lg_h(model(), q).determinant();
    EXPECT_NEAR(det_lg_h(model(), q), det, 1e-9 * std::fabs(det)) << q.transpose();
  }
  EXPECT_EQ(det_lg_h(model(), Vector3d(0.5, 0.0, 0.5)), 0.0);  // the q2 = 0 singularity
}

TEST(PaperLaw, PressuresSatisfyEq19) {
  const ExoModel& m = model();
  LawInput in;
  in.q = Vector3d(0.3, 0.8, 0.4);
  in.y_d_now = fk(m, Vector3d(0.32, 0.78, 0.41));
  in.y_d_next = fk(m, Vector3d(0.33, 0.79, 0.42));
  in.kv = Vector3d(0.4, 0.5, 0.6);
  const LawOutput out = law_paper(m, in);
  const Vector3d z = fk(m, in.q) - in.y_d_now;
  const Vector3d v = (Vector3d::Ones() - in.kv).cwiseProduct(z);
  EXPECT_LT((lf_h(m, in.q) + lg_h(m, in.q) * out.p - (v + in.y_d_next)).norm(), 1e-12);
  EXPECT_FALSE(out.singular);
}

// Regulation to a fixed pose on the discrete model: exact law against the quasi-static plant
// (Eq. 10 solved each step), paper law against Eq. 12 (f and G at x_k).
class ClosedLoop : public ::testing::TestWithParam<double> {};

TEST_P(ClosedLoop, ExactLawErrorDecaysAtTheRateKvSets) {
  const ExoModel& m = model();
  const double kv = GetParam();
  const Vector3d goal = fk(m, Vector3d(0.5, 0.9, 0.6));
  Vector3d q(0.3, 0.6, 0.3);
  LawInput in;
  in.kv = Vector3d::Constant(kv);
  in.y_d_now = in.y_d_next = goal;
  double prev = (fk(m, q) - goal).norm();
  for (int k = 0; k < 8; ++k) {
    in.q = q;
    const LawOutput out = law_exact(m, in);
    ASSERT_TRUE(equilibrium(m, out.p, Vector3d::Zero(), q));
    const double err = (fk(m, q) - goal).norm();
    if (prev > 1e-9) EXPECT_NEAR(err / prev, 1.0 - kv, 1e-5) << k;
    prev = err;
  }
}

TEST_P(ClosedLoop, PaperLawErrorDecaysAtTheRateKvSetsOnEq12) {
  const ExoModel& m = model();
  const double kv = GetParam();
  const Vector3d goal = fk(m, Vector3d(0.5, 0.9, 0.6));
  Vector3d q(0.49, 0.91, 0.59);
  LawInput in;
  in.kv = Vector3d::Constant(kv);
  in.y_d_now = in.y_d_next = goal;
  double prev = (fk(m, q) - goal).norm();
  for (int k = 0; k < 6; ++k) {
    in.q = q;
    const LawOutput out = law_paper(m, in);
    q = f_field(m, q) + g_matrix(m, q) * out.p;  // Eq. 12
    const double err = (fk(m, q) - goal).norm();
    if (prev > 1e-9) EXPECT_NEAR(err / prev, 1.0 - kv, 0.02 + 0.01 * (1 - kv)) << k;
    prev = err;
  }
}

TEST_P(ClosedLoop, PaperLawConvergesOnTheQuasiStaticPlant) {
  // M and tau_s at x_k instead of x*: not the (1 - kv) rate, but the loop still converges.
  const ExoModel& m = model();
  const Vector3d goal = fk(m, Vector3d(0.5, 0.9, 0.6));
  Vector3d q(0.4, 0.8, 0.5);
  LawInput in;
  in.kv = Vector3d::Constant(GetParam());
  in.y_d_now = in.y_d_next = goal;
  double prev = (fk(m, q) - goal).norm(), worst_ratio = 0.0;
  for (int k = 0; k < 30; ++k) {
    in.q = q;
    ASSERT_TRUE(equilibrium(m, law_paper(m, in).p, Vector3d::Zero(), q)) << k;
    const double err = (fk(m, q) - goal).norm();
    worst_ratio = std::max(worst_ratio, err / prev);
    prev = err;
  }
  EXPECT_LT(worst_ratio, 1.0);  // the error shrinks every tick
  std::cout << "paper law on the quasi-static plant, kv " << GetParam() << ": error ratio per tick <= "
            << worst_ratio << " (Eq. 12 rate " << 1 - GetParam() << ")\n";
}

INSTANTIATE_TEST_SUITE_P(Gains, ClosedLoop, ::testing::Values(0.25, 0.5, 0.8));

TEST(ExactLaw, ProjectsATargetOutOfReachAndStaysFinite) {
  LawInput in;
  in.q = Vector3d::Zero();
  in.y_d_now = in.y_d_next = Vector3d(0.2, 0.0, 0.0);
  const LawOutput out = law_exact(model(), in);
  EXPECT_TRUE(out.singular);
  EXPECT_TRUE(out.p.allFinite());
  EXPECT_NEAR(out.q_target[1], 0.0, 1e-12);
}

TEST(PaperLaw, DampsAtTheQ2Singularity) {
  LawInput in;
  in.q = Vector3d(0.2, 0.0, 0.1);
  in.y_d_now = fk(model(), in.q);
  in.y_d_next = fk(model(), Vector3d(0.25, 0.1, 0.1));
  const LawOutput out = law_paper(model(), in);
  EXPECT_TRUE(out.singular);
  EXPECT_TRUE(out.p.allFinite());
}

TEST(Trajectory, PaperTrajectoryStaysInRangeAndPressuresWithin0To100kPa) {
  const ExoModel& m = model();
  Vector3d p_max = Vector3d::Zero();
  for (double t = 0.0; t <= 15.0; t += 0.05) {
    Vector3d q;
    ASSERT_TRUE(ik(m, paper_trajectory_pose(t), q)) << t;
    EXPECT_TRUE((q.array() >= m.q_min.array()).all() && (q.array() <= m.q_max.array()).all()) << t;
    LawInput in;
    in.q = q;
    in.y_d_now = paper_trajectory_pose(t);
    in.y_d_next = paper_trajectory_pose(t + 0.004);
    for (Law which : {Law::Paper, Law::Exact}) {
      const Vector3d p = law(m, which, in).p;
      EXPECT_TRUE((p.array() >= 0.0).all() && (p.array() <= 100e3).all()) << t << ' ' << p.transpose();
      p_max = p_max.cwiseMax(p);
    }
  }
  EXPECT_GT(p_max.minCoeff(), 5e3);  // the actuators do work along the path
}

TEST(Trajectory, DefaultGeometryKeepsThePaperTrajectoryReachableFor20s) {
  const ExoModel& m = model();
  for (double t = 0.0; t <= 20.0; t += 0.01) {
    Vector3d q;
    ASSERT_TRUE(ik(m, paper_trajectory_pose(t), q)) << t;
    EXPECT_TRUE((q.array() >= m.q_min.array()).all() && (q.array() <= m.q_max.array()).all()) << t;
  }
  Vector3d q0;
  ASSERT_TRUE(ik(m, paper_trajectory_pose(0.0), q0));  // REFERENCE.md: (2.6, 33.2, 0.2) deg
  EXPECT_NEAR(q0[0] * 180 / M_PI, 2.6, 0.1);
  EXPECT_NEAR(q0[1] * 180 / M_PI, 33.1, 0.15);
  EXPECT_NEAR(q0[2] * 180 / M_PI, 0.24, 0.1);
}
