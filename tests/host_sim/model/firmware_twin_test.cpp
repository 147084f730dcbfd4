// The float32 firmware model and laws (firmware/control) against the double twin, and the
// controller's robustness: no non-finite output whatever comes in.
#include <algorithm>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>

#include "exo_model.hpp"

extern "C" {
#include "control/controller.h"
#include "control/kinematics.h"
#include "control/ctl_math.h"
#include "control/law.h"
#include "control/model.h"
#include "control/model_tables.h"
#include "control/pressure_loop.h"
}

using namespace exo::model;
using Eigen::Vector3d;

namespace {

const ExoModel& twin() {
  static const ExoModel m = ExoModel::from_params(exo::Params::load_default());
  return m;
}

// Settings as the tests need them (the firmware's settings_defaults() lives in core/).
settings_t test_settings(uint8_t law) {
  settings_t s{};
  s.law = law;
  s.feedforward = 1;
  s.kv[0] = s.kv[1] = s.kv[2] = 0.5f;
  s.pressure_gain_per_pa = 5e-5f;
  s.p_max_pa = 100000.0f;
  return s;
}

void to_float(const Vector3d& v, float out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(v[i]);
}

Vector3d to_double(const float v[3]) { return Vector3d(v[0], v[1], v[2]); }
Vector3d p_cmd_pa(const ctrl_output_t& out) {
  return Vector3d(ctrl_p_cmd_pa(&out, 0), ctrl_p_cmd_pa(&out, 1), ctrl_p_cmd_pa(&out, 2));
}

// Pressure agreement required by the issue: 1e-3 relative or 0.05 kPa absolute.
void expect_pressures_close(const Vector3d& fw, const Vector3d& ref, const std::string& what) {
  for (int i = 0; i < 3; ++i)
    EXPECT_LE(std::fabs(fw[i] - ref[i]), std::max(1e-3 * std::fabs(ref[i]), 50.0))
        << what << " joint " << i << ": fw " << fw[i] << " twin " << ref[i];
}

std::vector<Vector3d> grid(int n, double lo_pad = 0.0) {
  std::vector<Vector3d> out;
  const ExoModel& m = twin();
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b)
      for (int c = 0; c <= n; ++c) {
        const Vector3d f = Vector3d(a, b, c) / n;
        out.push_back(m.q_min - Vector3d::Constant(lo_pad) + (m.q_max - m.q_min).cwiseProduct(f));
      }
  return out;
}

ctl_kin_t kin(const Vector3d& q) {
  float qf[3];
  to_float(q, qf);
  ctl_kin_t k;
  ctl_kin_from_q(qf, &k);
  return k;
}

}  // namespace

TEST(FirmwareMath, SincosMatchesLibm) {
  for (double x = -20.0; x <= 20.0; x += 0.00731) {
    float s, c;
    ctl_sincos(static_cast<float>(x), &s, &c);
    const double xf = static_cast<float>(x);
    EXPECT_NEAR(s, std::sin(xf), 5e-6) << x;
    EXPECT_NEAR(c, std::cos(xf), 5e-6) << x;
  }
  float s, c;
  ctl_sincos(std::numeric_limits<float>::quiet_NaN(), &s, &c);
  EXPECT_TRUE(std::isfinite(s) && std::isfinite(c));
}

TEST(FirmwareMath, Atan2MatchesLibmInEveryQuadrant) {
  for (double a = -M_PI + 1e-4; a < M_PI; a += 0.00917)
    for (double r : {1e-3, 1.0, 250.0}) {
      const float y = static_cast<float>(r * std::sin(a)), x = static_cast<float>(r * std::cos(a));
      EXPECT_NEAR(ctl_atan2(y, x), std::atan2(y, x), 1.5e-6) << a;
    }
  EXPECT_EQ(ctl_atan2(0.0f, 0.0f), 0.0f);
  EXPECT_NEAR(ctl_atan2(0.0f, -1.0f), M_PI, 1e-6);
  EXPECT_EQ(ctl_atan2(std::numeric_limits<float>::quiet_NaN(), 1.0f), 0.0f);
}

TEST(FirmwareMath, BitClampsMatchFloatClamps) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (float x : {-inf, -3.0f, -1.0f, -0.5f, -1e-30f, -0.0f, 0.0f, 1e-30f, 0.25f, 1.0f, 1.5f, 7e4f, 2e5f, inf}) {
    EXPECT_EQ(ctl_clamp_unit(x), std::min(1.0f, std::max(-1.0f, x))) << x;
    EXPECT_EQ(ctl_clamp_0_max(x, 1e5f), std::min(1e5f, std::max(0.0f, x))) << x;
  }
  EXPECT_EQ(ctl_clamp_unit(nan), 1.0f);
  EXPECT_EQ(ctl_clamp_0_max(nan, 5.0f), 5.0f);
  EXPECT_EQ(ctl_clamp_0_max(-nan, 5.0f), 5.0f);
}

TEST(FirmwareModel, KinematicsJacobiansAndTorqueMatchTheTwin) {
  for (const Vector3d& q : grid(6)) {
    const ctl_kin_t k = kin(q);
    float y[3], tau[3];
    ctl_fk(&k, y);
    EXPECT_LT((to_double(y) - fk(twin(), q)).cwiseAbs().maxCoeff(), 1e-6);
    ctl_soft_torque(k.q, tau);
    EXPECT_LT((to_double(tau) - soft_torque(twin(), q)).cwiseAbs().maxCoeff(), 2e-6);  // table: 3 Pa
    ctl_upper_t e;
    ctl_jr_star_t(&k, e);
    const Eigen::Matrix3d r = jr_star_t(twin(), q);
    const double ref[6] = {r(0, 0), r(0, 1), r(0, 2), r(1, 1), r(1, 2), r(2, 2)};
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(e[i], ref[i], 3e-6) << q.transpose() << " entry " << i;  // m
    const double det = det_lg_h(twin(), q);
    EXPECT_NEAR(ctl_det_lgh(&k), det, 2e-4 * std::fabs(det) + 1e-30);  // table sin: 5e-6
  }
}

// Every row of the per-joint tables (Q30 integers: an entry out of range would wrap, which
// no compiler reports), at grid points and between them, each joint over the whole table.
TEST(FirmwareModel, EveryTableRowMatchesTheTwin) {
  const double step = CTL_TABLE_STEP_RAD / 2.0;
  const double lo = CTL_TABLE_Q0_STEPS * CTL_TABLE_STEP_RAD, hi = lo + CTL_TABLE_ROWS * CTL_TABLE_STEP_RAD;
  double worst = 0.0;
  for (int joint = 0; joint < 3; ++joint)
    for (double x = lo; x <= hi + 1e-9; x += step) {
      Vector3d q(0.4, 0.7, 0.3);
      q[joint] = x;
      const ctl_kin_t k = kin(q);
      const Vector3d qf(k.q[0], k.q[1], k.q[2]);
      ctl_upper_t e;
      float tau[3];
      ctl_jr_star_t(&k, e);
      ctl_soft_torque(k.q, tau);
      const Eigen::Matrix3d r = jr_star_t(twin(), qf);
      const double ref[6] = {r(0, 0), r(0, 1), r(0, 2), r(1, 1), r(1, 2), r(2, 2)};
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(e[i], ref[i], 3e-6) << "joint " << joint << " q " << x << " entry " << i;  // m
        worst = std::max(worst, std::fabs(e[i] - ref[i]));
      }
      // tau_s is clamped at the ends of its fit interval: a table interval across that kink
      // interpolates it (outside the joint range plus margin), so two rows each side are left out
      const SoftTorqueFit& fit = twin().tau[joint];
      if (std::fabs(x - fit.q_lo) > 2 * CTL_TABLE_STEP_RAD && std::fabs(x - fit.q_hi) > 2 * CTL_TABLE_STEP_RAD)
        EXPECT_NEAR(tau[joint], soft_torque(twin(), qf)[joint], 2e-6) << "joint " << joint << " q " << x;
    }
  std::cout << "tables: largest |(J_R*)^T float - double| = " << worst << " m\n";
}

TEST(FirmwareModel, SeriesLimitsAtZeroAndAroundTheThreshold) {
  for (double q : {0.0, 1e-7, 1e-4, 0.1, 0.2499, 0.2501, 0.4}) {
    for (const Vector3d& qq : {Vector3d(Vector3d::Constant(q)), Vector3d(q, 0.8, q), Vector3d(0.5, q, 0.3)}) {
      const ctl_kin_t k = kin(qq);
      ctl_upper_t e;
      ctl_jr_star_t(&k, e);
      const Eigen::Matrix3d r = jr_star_t(twin(), Vector3d(k.q[0], k.q[1], k.q[2]));
      const double ref[6] = {r(0, 0), r(0, 1), r(0, 2), r(1, 1), r(1, 2), r(2, 2)};
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(e[i], ref[i], 3e-6) << qq.transpose() << " entry " << i;
    }
  }
}

// The fixed-point step's building blocks (control/kinematics.h, ctl_model_fx) against the twin.
ctl_angle_t angle_of(double q) { return ctl_angle(static_cast<float>(q)); }
double rad_of(ctl_angle_t a) { return a / static_cast<double>(CTL_ANGLE_PER_RAD); }
// A draw in [lo, hi) from a 32-bit LCG: the same cases on every platform
double lcg_uniform(uint32_t& seed, double lo, double hi) {
  seed = seed * 1664525u + 1013904223u;
  return lo + (hi - lo) * ((seed >> 8) / 16777216.0);
}

TEST(FirmwareFixedPoint, ConversionsScaleByTheExponentAndSaturate) {
  EXPECT_EQ(ctl_fixed(1.5f, 4), 24);
  EXPECT_EQ(ctl_fixed(-0.75f, 8), -192);
  EXPECT_EQ(ctl_fixed(3e-9f, 8), 0);                    // below one unit
  EXPECT_EQ(ctl_fixed(1e20f, 16), 0x7fffffff);          // saturated
  EXPECT_EQ(ctl_fixed(-std::numeric_limits<float>::infinity(), 0), -0x7fffffff);
  EXPECT_EQ(ctl_fixed(std::numeric_limits<float>::quiet_NaN(), 9), 0);
  EXPECT_EQ(ctl_float(24, 4), 1.5f);
  EXPECT_EQ(ctl_float(-192, 8), -0.75f);
  EXPECT_EQ(ctl_float(0, 30), 0.0f);
  for (double x = -20.0; x <= 20.0; x += 0.0173) {  // Q15 trig from the same table
    int16_t s, c;
    ctl_sincos_q15(angle_of(x), &s, &c);
    const double xf = static_cast<float>(x);
    EXPECT_NEAR(s / 32768.0, std::sin(xf), 4e-5) << x;
    EXPECT_NEAR(c / 32768.0, std::cos(xf), 4e-5) << x;
  }
}

TEST(FirmwareFixedPoint, KinematicsAndModelMatchTheTwin) {
  double worst_pos = 0.0, worst_jr = 0.0;
  for (const Vector3d& q : grid(6)) {
    const ctl_angle_t a[3] = {angle_of(q[0]), angle_of(q[1]), angle_of(q[2])};
    const Vector3d qa(rad_of(a[0]), rad_of(a[1]), rad_of(a[2]));
    ctl_pose_fx_t y;
    ctl_fk_fx(a, &y);
    const Vector3d ref = fk(twin(), qa);
    const double pos = std::max(std::fabs(y.x / 4294967296.0 - ref[0]), std::fabs(y.y / 4294967296.0 - ref[1]));
    EXPECT_LT(pos, 7.5e-7) << q.transpose();  // the three link tables: 0.11 m x 4.7e-6 + steps
    EXPECT_NEAR(rad_of(y.th), ref[2], 1e-7);
    worst_pos = std::max(worst_pos, pos);
    ctl_config_fx_t k;
    ctl_config_fx(a, &k);
    int16_t jr[6];
    int32_t tau[3];
    ctl_model_fx(&k, jr, tau);
    const Eigen::Matrix3d r = jr_star_t(twin(), qa);
    const double ref_jr[6] = {r(0, 0), r(0, 1), r(0, 2), r(1, 1), r(1, 2), r(2, 2)};
    const double scale[6] = {1 << 20, 1 << 18, 1 << 18, 1 << 20, 1 << 18, 1 << 20};  // Q20 diagonal, Q18 rest
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(jr[i] / scale[i], ref_jr[i], 6e-6) << q.transpose() << " entry " << i;
      worst_jr = std::max(worst_jr, std::fabs(jr[i] / scale[i] - ref_jr[i]));
    }
    const Vector3d ts = soft_torque(twin(), qa);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(tau[i] / 1073741824.0, ts[i], 2e-6);
  }
  std::cout << "fixed point: largest |FK - twin| = " << worst_pos << " m, |(J_R*)^T - twin| = " << worst_jr << " m\n";
}

// The exact law's IK for one kv: the second-order step from knot + keep (q - knot_now) against
// the twin's IK of w = h(knot) + keep (h(q) - h(knot_now)), when it accepts, within its bound's
// tolerance (2.4e-4 rad) plus the fixed point's; it declines near q2 = 0 and for large offsets.
TEST(FirmwareFixedPoint, SecondOrderStartIsTheIkWithinItsBound) {
  const ExoModel& m = twin();
  uint32_t seed = 12345u;
  auto uniform = [&seed](double lo, double hi) { return lcg_uniform(seed, lo, hi); };
  int accepted = 0, declined = 0;
  double worst = 0.0, worst_start = 0.0;
  for (int n = 0; n < 4000; ++n) {
    const Vector3d now(uniform(-0.35, 1.55), uniform(0.0, 2.5), uniform(-0.35, 1.55));
    const double ds = n % 3 == 0 ? 0.002 : (n % 3 == 1 ? 0.01 : 0.035), ls = n % 2 == 0 ? 0.005 : 0.04;
    const Vector3d d(uniform(-ds, ds), uniform(-ds, ds), uniform(-ds, ds));
    const Vector3d l(uniform(-ls, ls), uniform(-ls, ls), uniform(-ls, ls));
    const double kv = uniform(0.0, 1.0);
    const uint16_t keep = ctl_keep_q16(static_cast<float>(kv));
    const double k = keep / 65536.0;
    ctl_angle_t a_now[3], a_knot[3], a_q[3], x[3];
    for (int i = 0; i < 3; ++i) {
      a_now[i] = angle_of(now[i]);
      a_knot[i] = angle_of(now[i] + l[i]);
      a_q[i] = angle_of(now[i] + d[i]);
    }
    ctl_fk_terms_t t;
    ctl_fk_terms(a_knot, &t);
    if (ctl_ik_second_order(a_knot, &t, a_now, a_q, keep, x)) {
      ++declined;
      continue;
    }
    EXPECT_GE(std::fabs(std::sin(now[1] + l[1])), 0.249) << now.transpose();
    auto q_of = [](const ctl_angle_t* v) { return Vector3d(rad_of(v[0]), rad_of(v[1]), rad_of(v[2])); };
    const Vector3d w = fk(m, q_of(a_knot)) + k * (fk(m, q_of(a_q)) - fk(m, q_of(a_now)));
    Vector3d q_ref;
    ASSERT_TRUE(ik(m, w, q_ref)) << now.transpose();
    double err = 0.0;
    for (int i = 0; i < 3; ++i)
      err = std::max(err, std::fabs(std::remainder(rad_of(x[i]) - q_ref[i], 2.0 * M_PI)));
    EXPECT_LE(err, 2.44e-4 + 2e-5) << now.transpose() << " d " << d.transpose() << " l " << l.transpose() << " kv " << kv;
    worst = std::max(worst, err);
    // the correction matters: the first-order start alone is off by more
    const Vector3d start = q_of(a_knot) + k * (q_of(a_q) - q_of(a_now));
    worst_start = std::max(worst_start, (start - q_ref).cwiseAbs().maxCoeff());
    ++accepted;
  }
  EXPECT_GT(accepted, 1500);
  EXPECT_GT(declined, 300);
  std::cout << "second-order start: " << accepted << " accepted, " << declined << " declined; largest |x - IK(w)| = "
            << worst << " rad (the first-order start: " << worst_start << " rad)\n";
  EXPECT_GT(worst_start, 10.0 * worst);
  // declined: at q2 = 0 (the straight finger), across it, and for a tracking error beyond 0.1 rad
  const ctl_angle_t straight[3] = {angle_of(0.3), 0, angle_of(0.2)}, across[3] = {angle_of(0.9), angle_of(-0.6), angle_of(0.2)};
  for (const ctl_angle_t* kn : {straight, across}) {
    ctl_fk_terms_t t;
    ctl_fk_terms(kn, &t);
    ctl_angle_t x[3];
    EXPECT_EQ(ctl_ik_second_order(kn, &t, kn, kn, 32768, x), 1);
  }
  const ctl_angle_t kn[3] = {angle_of(0.3), angle_of(0.6), angle_of(0.2)}, far[3] = {angle_of(0.42), angle_of(0.6), angle_of(0.2)};
  ctl_fk_terms_t t;
  ctl_fk_terms(kn, &t);
  ctl_angle_t x[3];
  EXPECT_EQ(ctl_ik_second_order(kn, &t, kn, far, 32768, x), 1);
  EXPECT_EQ(ctl_ik_second_order(kn, &t, kn, kn, 32768, x), 0);  // no tracking error: x is the knot
  for (int i = 0; i < 3; ++i) EXPECT_EQ(x[i], kn[i]);
}

TEST(FirmwareFixedPoint, DeadBeatShortcutIsTheGeneralPathWithKvOne) {
  // kv = 1: the exact law takes the knot as its own IK; the general path (FK, Newton) agrees
  for (const Vector3d& q : grid(5)) {
    if (std::sin(q[1]) < 0.1) continue;
    ctl_law_in_t in{};
    static const uint16_t no_keep[3] = {0, 0, 0};
    in.keep = no_keep;
    for (int i = 0; i < 3; ++i) {
      in.q[i] = angle_of(q[i] + 0.02);
      in.knot[i] = angle_of(q[i]);
    }
    ctl_pose_fx_t y_now;
    ctl_fk_fx(in.knot, &y_now);
    in.knot_now = in.knot;
    in.y_now = &y_now;
    ctl_law_out_t fast, general;
    in.dead_beat = 1;
    ctl_law_exact(&in, &fast);
    in.dead_beat = 0;
    ctl_law_exact(&in, &general);
    EXPECT_EQ(general.ik_fallback, 0);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(fast.p_q9[i] / 512.0, general.p_q9[i] / 512.0, 1.0) << q.transpose() << " joint " << i;
  }
  // a knot with q2 < 0 (a straight finger's noise): the shortcut's mirrored elbow is the twin's
  // IK of the knot's pose (the float analytic IK of the general path is itself off by up to
  // 2e-3 rad this close to q2 = 0: c2 within 1e-5 of 1)
  for (double q2 : {-0.004, -0.05, -0.4}) {
    ctl_law_in_t in{};
    const double qk[3] = {0.3, q2, 0.2};
    for (int i = 0; i < 3; ++i) {
      in.q[i] = angle_of(qk[i]);
      in.knot[i] = angle_of(qk[i]);
    }
    ctl_pose_fx_t y_now;
    ctl_fk_fx(in.knot, &y_now);
    in.knot_now = in.knot;
    in.y_now = &y_now;
    ctl_law_out_t fast;
    in.dead_beat = 1;
    ctl_law_exact(&in, &fast);
    EXPECT_EQ(fast.y_next_valid, 0);  // the shortcut: no FK
    Vector3d q_ref;
    ASSERT_TRUE(ik(twin(), fk(twin(), Vector3d(rad_of(in.knot[0]), rad_of(in.knot[1]), rad_of(in.knot[2]))), q_ref));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rad_of(fast.q_target[i]), q_ref[i], 2e-5) << q2 << " joint " << i;
    EXPECT_GT(rad_of(fast.q_target[1]), 0.0);
  }
}

class LawAgreement : public ::testing::TestWithParam<int> {};

// 0: paper, 1: exact with kv per output (two Newton steps from the knot, the analytic IK where
// they decline), 2: exact with one kv (the second-order start)
TEST_P(LawAgreement, FloatLawMatchesTheDoubleTwinOverTheWorkspace) {
  const Law which = GetParam() == 0 ? Law::Paper : Law::Exact;
  int checked = 0, second_order = 0;  // exact: without the analytic IK
  double worst_pa = 0.0;
  for (const Vector3d& q : grid(7)) {
    if (std::fabs(std::sin(q[1])) < 0.05) continue;  // damped region compared separately
    LawInput in;
    in.q = Vector3d(static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2]));
    // the knots as the controller gets them (float angles), their poses for the twin
    float qf[3], kn[3], kx[3], ff[3];
    to_float(in.q, qf);
    to_float(q + Vector3d(0.01, -0.02, 0.015), kn);
    to_float(q + Vector3d(0.015, -0.01, 0.02), kx);
    in.y_d_now = fk(twin(), to_double(kn));
    in.y_d_next = fk(twin(), to_double(kx));
    in.kv = GetParam() == 2 ? Vector3d(0.5, 0.5, 0.5) : Vector3d(0.4, 0.5, 0.6);
    in.tau_ff = Vector3d(1e-3, -2e-3, 5e-4);
    to_float(in.tau_ff, ff);
    ctl_law_in_t fin;
    ctl_pose_fx_t y_now;
    int32_t ff_q30[3];
    uint16_t keep[3];
    fin.keep = keep;
    for (int i = 0; i < 3; ++i) {
      fin.q[i] = ctl_angle(qf[i]);
      fin.knot[i] = ctl_angle(kx[i]);
      keep[i] = ctl_keep_q16(static_cast<float>(in.kv[i]));
      ff_q30[i] = ctl_fixed(ff[i], 30);
    }
    ctl_angle_t a_now[3] = {ctl_angle(kn[0]), ctl_angle(kn[1]), ctl_angle(kn[2])};
    ctl_fk_fx(a_now, &y_now);
    fin.knot_now = a_now;
    fin.y_now = &y_now;
    fin.dead_beat = 0;
    fin.tau_ff = ff_q30;
    ctl_law_out_t out;
    if (which == Law::Paper)
      ctl_law_paper(&fin, &out);
    else
      ctl_law_exact(&fin, &out);
    const LawOutput ref = law(twin(), which, in);
    if (ref.singular) continue;
    const Vector3d p_fw = Vector3d(out.p_q9[0], out.p_q9[1], out.p_q9[2]) / double(1 << CTL_P_SHIFT);
    expect_pressures_close(p_fw, ref.p, "q " + std::to_string(q[0]) + "," +
                                                        std::to_string(q[1]) + "," + std::to_string(q[2]));
    worst_pa = std::max(worst_pa, (p_fw - ref.p).cwiseAbs().maxCoeff());
    ++checked;
    if (which == Law::Exact && !out.ik_fallback) ++second_order;
  }
  EXPECT_GT(checked, 300);
  if (GetParam() != 0) EXPECT_GT(second_order, checked * 3 / 4);  // the rest: |sin q2| < 0.25
  std::cout << (which == Law::Paper ? "paper" : (GetParam() == 1 ? "exact (kv per output)" : "exact (one kv)"))
            << " law: " << checked << " configurations (" << second_order
            << (GetParam() == 1 ? " by Newton steps" : " by the second-order start") << "), largest |p_float - p_double| = " << worst_pa << " Pa\n";
}

INSTANTIATE_TEST_SUITE_P(Laws, LawAgreement, ::testing::Values(0, 1, 2));

TEST(Controller, NeverEmitsNonFiniteValues) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const float qs[][3] = {{0, 0, 0}, {0.5f, 0, 0.3f}, {-3, 4, -2}, {100, -100, 50}, {1.5f, 1.7f, 1.2f},
                         {nan, 0, 0}, {0, inf, 0}, {1e30f, -1e30f, 0}};
  for (uint8_t law : {uint8_t(LAW_PAPER), uint8_t(LAW_EXACT)})
    for (const auto& q : qs)
      for (const auto& qd : qs) {
        settings_t s = test_settings(law);
        controller_t c;
        controller_init(&c, &s, nullptr);
        ctrl_measurement_t m{};
        reference_knot_t now{}, next{};
        for (int i = 0; i < 3; ++i) {
          m.q[i] = q[i];
          m.p_q9[i] = 20000 << 9;
          now.q_d[i] = qd[i];
          next.q_d[i] = qd[i] + 0.01f;
        }
        ctrl_output_t out;
        controller_step(&c, &s, &m, &now, &next, &out);
        for (int i = 0; i < 3; ++i) {
          EXPECT_GE(out.p_cmd_q9[i], 0);  // integers: finite by their type
          EXPECT_LE(ctrl_p_cmd_pa(&out, i), s.p_max_pa);
          EXPECT_GE(out.valve_demand_q15[i], -CTRL_DEMAND_FULL);
          EXPECT_LE(out.valve_demand_q15[i], CTRL_DEMAND_FULL);
        }
        const bool bad = !std::isfinite(q[0] + q[1] + q[2]) || !std::isfinite(qd[0] + qd[1] + qd[2]);
        EXPECT_EQ(bad, (out.flags & CTRL_FLAG_NONFINITE) != 0);
      }
}

TEST(Controller, NonFiniteInputVentsAndReportsIt) {
  settings_t s = test_settings(LAW_EXACT);
  controller_t c;
  controller_init(&c, &s, nullptr);
  ctrl_measurement_t m{};
  reference_knot_t now{}, next{};
  m.q[1] = std::numeric_limits<float>::quiet_NaN();
  ctrl_output_t out;
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_EQ(out.flags, CTRL_FLAG_NONFINITE);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(out.p_cmd_q9[i], 0);
    EXPECT_EQ(out.valve_demand_q15[i], -CTRL_DEMAND_FULL);
  }
  m.q[1] = 0.0f;
  next.tau_ff[2] = std::numeric_limits<float>::infinity();  // the stream's feed-forward
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_EQ(out.flags, CTRL_FLAG_NONFINITE);
  next.tau_ff[2] = 0.0f;
  s.kv[2] = std::numeric_limits<float>::infinity();
  settings_changed(&s);  // a write of the gains around the settings module
  m.q[1] = 0.0f;
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_EQ(out.flags, CTRL_FLAG_NONFINITE);
  s.kv[2] = 0.5f;  // fixed: the gains are converted again, the step runs
  settings_changed(&s);
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_EQ(out.flags & CTRL_FLAG_NONFINITE, 0);
}

// Two outputs equal field by field (memcmp would read the struct's padding).
bool same_output(const ctrl_output_t& a, const ctrl_output_t& b) {
  for (int i = 0; i < 3; ++i)
    if (a.p_cmd_q9[i] != b.p_cmd_q9[i] || a.valve_demand_q15[i] != b.valve_demand_q15[i]) return false;
  return a.flags == b.flags;
}

// A live write of the gains taken by controller_settings_changed (the console's part of the
// tick) leaves them current for the next step, which then steps as one that converted them.
TEST(Controller, SettingsChangedConvertsTheGainsBeforeTheStep) {
  settings_t s = test_settings(LAW_EXACT);
  ctrl_measurement_t m{};
  reference_knot_t now{}, next{};
  for (int i = 0; i < 3; ++i) {
    m.q[i] = 0.3f + 0.1f * i;
    m.p_q9[i] = 20000 << 9;
    now.q_d[i] = m.q[i] + 0.01f;
    next.q_d[i] = m.q[i] + 0.02f;
  }
  controller_t told, untold;
  controller_init(&told, &s, &now);
  controller_init(&untold, &s, &now);
  s.kv[1] = 0.25f;
  s.integral_gain = 0.05f;
  settings_changed(&s);
  controller_settings_changed(&told, &s);
  EXPECT_TRUE(told.gains_valid);
  EXPECT_EQ(told.gains_revision, s.revision);
  EXPECT_EQ(told.keep_q16[1], ctl_keep_q16(0.25f));
  EXPECT_EQ(told.gain_q16, ctl_integral_gain_q16(0.05f));
  EXPECT_NE(untold.gains_revision, s.revision);  // converts in its step
  ctrl_output_t a, b;
  controller_step(&told, &s, &m, &now, &next, &a);
  controller_step(&untold, &s, &m, &now, &next, &b);
  EXPECT_TRUE(same_output(a, b));
  EXPECT_EQ(untold.gains_revision, s.revision);
}

// controller_init with the first step's `now` (the app's RUN entry) converts it ahead: the
// step's outputs are those of a controller started without it, for that knot, for another
// one, and a non-finite `first` is not taken (the step checks its `now` and vents).
TEST(Controller, FirstKnotConvertedAtInitGivesTheSameSteps) {
  const settings_t s = test_settings(LAW_EXACT);
  ctrl_measurement_t m{};
  reference_knot_t other{};
  for (int i = 0; i < 3; ++i) {
    m.q[i] = 0.3f + 0.1f * i;
    m.p_q9[i] = 20000 << 9;
    other.q_d[i] = m.q[i] - 0.02f;
  }
  for (bool primed_with_now : {true, false}) {
    reference_knot_t now{}, next{};
    for (int i = 0; i < 3; ++i) {
      now.q_d[i] = m.q[i] + 0.05f;
      next.q_d[i] = m.q[i] + 0.06f;
    }
    const reference_knot_t first = primed_with_now ? now : other;
    controller_t plain, primed;
    controller_init(&plain, &s, nullptr);
    controller_init(&primed, &s, &first);
    for (int k = 0; k < 3; ++k) {  // the first step and two after it
      ctrl_output_t a, b;
      controller_step(&plain, &s, &m, &now, &next, &a);
      controller_step(&primed, &s, &m, &now, &next, &b);
      ASSERT_TRUE(same_output(a, b)) << k << " primed with now " << primed_with_now;
      now = next;
      next.q_d[0] += 0.01f;
    }
  }
  reference_knot_t bad{}, next{};
  bad.q_d[1] = std::numeric_limits<float>::quiet_NaN();
  controller_t c;
  controller_init(&c, &s, &bad);
  ctrl_output_t out;
  controller_step(&c, &s, &m, &bad, &next, &out);
  EXPECT_EQ(out.flags, CTRL_FLAG_NONFINITE);
}

// A finger held bent at a straight knot (the sweep's final rest): the integral does not wind
// the knot below q2 = 0, where the exact law's mirrored elbow would steer to +|shift| and hold
// the finger bent (it did: PIP 20 deg, the shift at its clamp).
TEST(Controller, IntegralDoesNotHoldAStraightKnotBent) {
  settings_t s = test_settings(LAW_EXACT);
  s.kv[0] = s.kv[1] = s.kv[2] = 1.0f;
  s.integral_gain = 0.03f;
  controller_t c;
  controller_init(&c, &s, nullptr);
  ctrl_measurement_t m{};
  m.q[1] = 0.35f;
  const reference_knot_t straight{};
  ctrl_output_t out;
  for (int k = 0; k < 400; ++k) controller_step(&c, &s, &m, &straight, &straight, &out);
  EXPECT_EQ(out.flags & CTRL_FLAG_NONFINITE, 0);
  EXPECT_EQ(c.integral.shift[1], 0);
  EXPECT_EQ(c.law.q_target[1], 0);
}

// The gains are converted by controller_init and again when the settings' revision moves: a
// live write (settings_changed, or another settings_t) gives the step a fresh controller's
// outputs; the same values written without it keep the cached gains.
TEST(Controller, GainsFollowTheSettingsRevision) {
  settings_t s = test_settings(LAW_EXACT);
  ctrl_measurement_t m{};
  reference_knot_t now{}, next{};
  const float q[3] = {0.3f, 0.6f, 0.4f};
  for (int i = 0; i < 3; ++i) {
    m.q[i] = q[i];
    m.p_q9[i] = 20000 << 9;
    now.q_d[i] = next.q_d[i] = q[i] + 0.05f;
  }
  auto step_of_fresh = [&](const settings_t& with) {
    controller_t f;
    controller_init(&f, &with, nullptr);
    ctrl_output_t o;
    controller_step(&f, &with, &m, &now, &next, &o);
    return o;
  };
  controller_t c;
  controller_init(&c, &s, nullptr);
  ctrl_output_t out, before = step_of_fresh(s);
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_TRUE(same_output(out, before));

  s.kv[0] = s.kv[1] = s.kv[2] = 1.0f;  // not recorded: the cached kv 0.5 stays
  s.pressure_gain_per_pa = 2e-4f;
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_TRUE(same_output(out, before));
  settings_changed(&s);
  const ctrl_output_t after = step_of_fresh(s);
  EXPECT_FALSE(same_output(after, before));
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_TRUE(same_output(out, after));

  settings_t other = test_settings(LAW_EXACT);  // another settings_t, whatever its revision
  other.revision = s.revision;
  controller_step(&c, &other, &m, &now, &next, &out);
  EXPECT_TRUE(same_output(out, before));
}

TEST(Controller, SingularityAtQ2ZeroIsFlaggedAndFinite) {
  settings_t s = test_settings(LAW_PAPER);
  controller_t c;
  controller_init(&c, &s, nullptr);
  ctrl_measurement_t m{};
  reference_knot_t now{}, next{};
  next.q_d[1] = 0.05f;
  ctrl_output_t out;
  controller_step(&c, &s, &m, &now, &next, &out);
  EXPECT_TRUE(out.flags & CTRL_FLAG_SINGULAR);
  EXPECT_FALSE(out.flags & CTRL_FLAG_NONFINITE);
}

TEST(PressureLoop, DemandFollowsTheErrorAndClampsAtPmax) {
  settings_t s = test_settings(LAW_EXACT);
  s.p_max_pa = 50000.0f;
  const float p_law[3] = {30000.0f, 80000.0f, -5000.0f};
  const float p_meas[3] = {20000.0f, 46500.0f, 10000.0f};
  ctrl_output_t out{};
  ctl_pressure_loop(&s, p_law, p_meas, &out);
  EXPECT_FLOAT_EQ(ctrl_p_cmd_pa(&out, 0), 30000.0f);
  // the demand is an integer product (the gain rounded to 16 bits) truncated to the valve
  // modulator's Q15 input: within two of its LSBs
  const float lsb = 1.0f / 32767.0f;
  EXPECT_NEAR(ctrl_valve_demand(&out, 0), 0.5f, 2 * lsb);   // 10 kPa * 5e-5 /Pa
  EXPECT_FLOAT_EQ(ctrl_p_cmd_pa(&out, 1), 47500.0f);         // clamped to CTL_P_CMD_SHARE p_max
  EXPECT_NEAR(ctrl_valve_demand(&out, 1), 0.05f, 2 * lsb);
  EXPECT_EQ(out.p_cmd_q9[2], 0);
  EXPECT_NEAR(ctrl_valve_demand(&out, 2), -0.5f, 2 * lsb);  // exhaust
  EXPECT_TRUE(out.flags & CTRL_FLAG_CLAMPED);
  s.p_max_pa = 1e9f;  // above the compiled ceiling
  EXPECT_FLOAT_EQ(ctl_p_max(&s), SETTINGS_P_MAX_CEILING_PA);
}

TEST(PressureLoop, IntegerDemandIsTheFloatProductWithinOneModulatorLsb) {
  // the demand's error budget: the gain's 16-bit rounding (<= 2^-16 relative: half an LSB of
  // the valve modulator's Q15 input at |d| = 1) and the truncation to that Q15 (one LSB), plus
  // the measured pressure's step of 2^-9 Pa times the gain (at the default 2e-4 /Pa: 4e-7)
  settings_t s = test_settings(LAW_EXACT);
  s.p_max_pa = 100000.0f;
  const float gains[] = {0.0f, 1e-12f, 3.3e-7f, 5e-5f, 2e-4f, 7.77e-4f, 0.01f, 1.0f, 1000.0f};
  uint32_t seed = 12345;
  for (float gain : gains) {
    s.pressure_gain_per_pa = gain;
    for (int k = 0; k < 2000; ++k) {
      float p_law[3], p_meas[3];
      for (int i = 0; i < 3; ++i) {
        seed = seed * 1664525u + 1013904223u;
        p_law[i] = (float)(seed >> 8) / 16777216.0f * 100000.0f - 5000.0f;
        seed = seed * 1664525u + 1013904223u;
        p_meas[i] = (float)(seed >> 8) / 16777216.0f * 110000.0f - 5000.0f;
      }
      ctrl_output_t out{};
      ctl_pressure_loop(&s, p_law, p_meas, &out);
      for (int i = 0; i < 3; ++i) {
        const double p = ctrl_p_cmd_pa(&out, i);
        const double d = std::clamp((double)gain * (p - p_meas[i]), -1.0, 1.0);
        ASSERT_NEAR(ctrl_valve_demand(&out, i), d, 1.5 / 32767 + gain / 512.0) << "gain " << gain << " p " << p
                                                          << " p_meas " << p_meas[i];
      }
    }
  }
  s.pressure_gain_per_pa = 2e-4f;  // saturated exactly, and no demand without an error
  const float p_law[3] = {90000.0f, 0.0f, 20000.0f}, p_meas[3] = {0.0f, 1e9f, 20000.0f};
  ctrl_output_t out{};
  ctl_pressure_loop(&s, p_law, p_meas, &out);
  EXPECT_EQ(out.valve_demand_q15[0], CTRL_DEMAND_FULL);
  EXPECT_EQ(out.valve_demand_q15[1], -CTRL_DEMAND_FULL);
  EXPECT_EQ(out.valve_demand_q15[2], 0);
}

TEST(Controller, FloatExactLawClosesTheLoopOnTheQuasiStaticPlant) {
  settings_t s = test_settings(LAW_EXACT);
  s.kv[0] = s.kv[1] = s.kv[2] = 0.5f;
  s.p_max_pa = 150000.0f;
  controller_t c;
  controller_init(&c, &s, nullptr);
  const Vector3d q_goal(0.5, 0.9, 0.6);
  Vector3d q(0.35, 0.7, 0.45);
  reference_knot_t knot{};
  to_float(q_goal, knot.q_d);
  const double initial = (fk(twin(), q) - fk(twin(), q_goal)).norm();
  double prev = initial;
  for (int k = 0; k < 12; ++k) {
    ctrl_measurement_t m{};
    to_float(q, m.q);
    ctrl_output_t out;
    controller_step(&c, &s, &m, &knot, &knot, &out);
    ASSERT_EQ(out.flags & ~CTRL_FLAG_CLAMPED, 0);
    ASSERT_TRUE(equilibrium(twin(), p_cmd_pa(out), Vector3d::Zero(), q));
    const double err = (fk(twin(), q) - fk(twin(), q_goal)).norm();
    // float model vs double plant: about 2 Pa, i.e. a pose floor of a few 1e-5; above it the
    // error halves each tick
    if (prev > 1e-3) EXPECT_NEAR(err / prev, 0.5, 0.02) << k << " err " << err;
    prev = err;
  }
  EXPECT_LT(prev, 1e-3 * initial);  // 0.5^12 = 2.4e-4 of the initial error
}

Vector3d shift_rad(const controller_t& c) {
  return Vector3d(rad_of(c.integral.shift[0]), rad_of(c.integral.shift[1]), rad_of(c.integral.shift[2]));
}

// With the integral on, each step's law is the twin's law for the shifted references: the target
// h(q_d,k+1 + s_k+1), and for the exact law the error against the pose the previous step aimed
// at, h(q_d,k + s_k) (for the paper law against h(q_d,k); docs/control.md, "The shifted
// reference"). With the other reference the pressures differ by keep J s dp/dq, several hundred
// Pa once the shift has grown.
TEST(Controller, IntegralShiftsTheReferenceTheErrorIsMeasuredAgainst) {
  for (uint8_t law_sel : {uint8_t(LAW_PAPER), uint8_t(LAW_EXACT)}) {
    settings_t s = test_settings(law_sel);
    s.feedforward = 0;
    s.integral_gain = 0.03f;
    s.p_max_pa = 150000.0f;
    controller_t c;
    controller_init(&c, &s, nullptr);
    const Vector3d lag(-0.02, 0.015, -0.012);  // a finger lagging its knots: the shift grows
    double worst_pa = 0.0, largest_shift = 0.0;
    reference_knot_t now{}, next{};
    to_float(Vector3d(0.40, 0.80, 0.50), now.q_d);
    for (int k = 0; k < 40; ++k) {
      to_float(to_double(now.q_d) + Vector3d(0.004, 0.003, 0.002), next.q_d);
      ctrl_measurement_t m{};
      to_float(to_double(now.q_d) + lag, m.q);
      const Vector3d s_now = law_sel == LAW_EXACT ? shift_rad(c) : Vector3d::Zero();
      ctrl_output_t out;
      controller_step(&c, &s, &m, &now, &next, &out);
      ASSERT_EQ(out.flags & ~CTRL_FLAG_CLAMPED, 0) << k;
      LawInput in;
      in.q = to_double(m.q);
      in.kv = Vector3d::Constant(0.5);
      set_shifted_references(twin(), to_double(now.q_d), s_now, to_double(next.q_d), shift_rad(c), in);
      const LawOutput ref = law(twin(), law_sel == LAW_PAPER ? Law::Paper : Law::Exact, in);
      const Vector3d p_fw = Vector3d(c.law.p_q9[0], c.law.p_q9[1], c.law.p_q9[2]) / double(1 << CTL_P_SHIFT);
      expect_pressures_close(p_fw, ref.p, "law " + std::to_string(law_sel) + " step " + std::to_string(k));
      worst_pa = std::max(worst_pa, (p_fw - ref.p).cwiseAbs().maxCoeff());
      largest_shift = std::max(largest_shift, shift_rad(c).cwiseAbs().maxCoeff());
      // the exact law: the pose this step aimed at is the next step's reference, cached
      if (law_sel == LAW_EXACT) EXPECT_TRUE(c.y_valid) << k;
      now = next;
    }
    EXPECT_GT(largest_shift, 0.01);  // the shift mattered: 0.01 rad is ~500 Pa here
    std::cout << (law_sel == LAW_PAPER ? "paper" : "exact") << " law with the integral: largest shift "
              << largest_shift << " rad, largest |p_fw - p_twin| " << worst_pa << " Pa\n";
  }
}

// The integral's outer loop on the quasi-static plant with a model error (the finger 3 % stiffer
// than the model): with the error measured against the shifted reference the inner loop keeps
// its rate (1 - kv) for the model error alone and the integral sees the shift one to one, so the
// two loops' poles are 1 - kv and 1 - ki, real: the error decays without changing sign even for a
// small kv. (Measured against the unshifted knot they are the roots of
// z^2 - (2 - kv - ki) z + (1 - kv): complex for kv 0.1, ki 0.03, an overshoot of ~40 %.)
TEST(Controller, IntegralRemovesAModelErrorWithoutOvershootAtSmallKv) {
  ExoModel plant = twin();
  plant.k_h *= 1.03;
  settings_t s = test_settings(LAW_EXACT);
  s.feedforward = 0;
  s.kv[0] = s.kv[1] = s.kv[2] = 0.1f;
  s.integral_gain = 0.03f;
  s.p_max_pa = 150000.0f;
  controller_t c;
  controller_init(&c, &s, nullptr);
  const Vector3d q_d(0.5, 0.9, 0.6);
  reference_knot_t knot{};
  to_float(q_d, knot.q_d);
  Vector3d q = q_d, peak = Vector3d::Zero(), overshoot = Vector3d::Zero();
  for (int k = 0; k < 400; ++k) {
    ctrl_measurement_t m{};
    to_float(q, m.q);
    ctrl_output_t out;
    controller_step(&c, &s, &m, &knot, &knot, &out);
    ASSERT_EQ(out.flags & ~CTRL_FLAG_CLAMPED, 0) << k;
    ASSERT_TRUE(equilibrium(plant, p_cmd_pa(out), Vector3d::Zero(), q)) << k;
    const Vector3d e = q - q_d;  // the stiffer finger lags: e < 0 while the integral catches up
    for (int i = 0; i < 3; ++i) {
      peak[i] = std::max(peak[i], -e[i]);
      overshoot[i] = std::max(overshoot[i], e[i]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(peak[i], 2e-3) << "joint " << i;  // the model error mattered
    EXPECT_LT(std::fabs(q[i] - q_d[i]), 2e-3 * peak[i] + 2e-5) << "joint " << i;  // removed
    EXPECT_LT(overshoot[i], 0.02 * peak[i]) << "joint " << i << " peak " << peak[i];
  }
  std::cout << "kv 0.1, ki 0.03, K_H x1.03: peak joint error " << peak.transpose() << " rad, overshoot "
            << overshoot.transpose() << " rad\n";
}

// The exact law with kv differing between the outputs: two Newton steps from the knot (the paper
// law's wrist solve) in place of the analytic IK, accepted when the second step is below 1.5e-3
// rad a joint. Every accepted target is checked against the twin's IK of w (the fixed-point
// floor, FK tables and J's 16-bit terms, is 5e-5 rad near |sin q2| = 0.3); one step from the
// knot (in double precision, i.e. without any rounding) misses the tolerance in a third of the
// cases, two steps from q or from the last knot in some.
namespace {
// The exact law, kv per output (keep), for a knot, the last knot (now) and q
ctl_law_out_t exact_law(const ctl_angle_t knot[3], const ctl_angle_t now[3], const ctl_angle_t q[3],
                        const uint16_t keep[3]) {
  ctl_law_in_t in{};
  for (int i = 0; i < 3; ++i) {
    in.knot[i] = knot[i];
    in.q[i] = q[i];
  }
  ctl_pose_fx_t y_now;
  ctl_fk_fx(now, &y_now);
  in.knot_now = now;
  in.y_now = &y_now;
  in.keep = keep;
  ctl_law_out_t out;
  ctl_law_exact(&in, &out);
  return out;
}
}  // namespace

TEST(FirmwareFixedPoint, NewtonFallbackIsTheIkOverTheWorkspace) {
  const ExoModel& m = twin();
  uint32_t seed = 777u;
  auto uniform = [&seed](double lo, double hi) { return lcg_uniform(seed, lo, hi); };
  auto q_of = [](const ctl_angle_t* v) { return Vector3d(rad_of(v[0]), rad_of(v[1]), rad_of(v[2])); };
  auto jacobian = [&m](const Vector3d& q) {
    Eigen::Matrix3d j;
    for (int c = 0; c < 3; ++c) {
      Vector3d dq = Vector3d::Zero();
      dq[c] = 1e-6;
      j.col(c) = (fk(m, q + dq) - fk(m, q - dq)) / 2e-6;
    }
    return j;
  };
  auto newton = [&](const Vector3d& from, const Vector3d& w, int steps) {
    Vector3d x = from;
    for (int s = 0; s < steps; ++s) x += jacobian(x).lu().solve(w - fk(m, x));
    return x;
  };
  auto angle_error = [](const Vector3d& a, const Vector3d& b) {
    double e = 0.0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::fabs(std::remainder(a[i] - b[i], 2.0 * M_PI)));
    return e;
  };
  const double tol = 1e-4;
  int newton_steps = 0, analytic = 0, one_step_misses = 0, from_q_misses = 0, from_now_misses = 0;
  double worst = 0.0;
  for (int n = 0; n < 3000; ++n) {
    const Vector3d knot(uniform(-0.35, 1.55), uniform(-0.3, 2.6), uniform(-0.35, 1.55));
    const double ds = n % 3 == 0 ? 0.004 : (n % 3 == 1 ? 0.02 : 0.06);
    const Vector3d d(uniform(-ds, ds), uniform(-ds, ds), uniform(-ds, ds));
    const Vector3d l(uniform(-0.04, 0.04), uniform(-0.04, 0.04), uniform(-0.04, 0.04));
    uint16_t keep[3];
    ctl_angle_t a_knot[3], a_now[3], a_q[3];
    for (int i = 0; i < 3; ++i) {
      a_knot[i] = angle_of(knot[i]);
      a_now[i] = angle_of(knot[i] - l[i]);
      a_q[i] = angle_of(knot[i] - l[i] + d[i]);
      keep[i] = ctl_keep_q16(static_cast<float>(n % 2 == 0 ? 0.4 + 0.1 * i : uniform(0.0, 1.0)));
    }
    const ctl_law_out_t out = exact_law(a_knot, a_now, a_q, keep);
    const Vector3d k(keep[0] / 65536.0, keep[1] / 65536.0, keep[2] / 65536.0);
    const Vector3d qk = q_of(a_knot), qq = q_of(a_q), qn = q_of(a_now);
    const Vector3d w = fk(m, qk) + k.cwiseProduct(fk(m, qq) - fk(m, qn));
    Vector3d q_ref;
    if (!ik(m, w, q_ref)) continue;
    if (out.ik_fallback) {
      ++analytic;
      continue;
    }
    ASSERT_GE(std::fabs(std::sin(knot[1])), 0.249) << knot.transpose();
    const double err = angle_error(q_of(out.q_target), q_ref);
    EXPECT_LE(err, tol) << "knot " << knot.transpose() << " d " << d.transpose();
    worst = std::max(worst, err);
    ++newton_steps;
    if (angle_error(newton(qk, w, 1), q_ref) > tol) ++one_step_misses;
    if (angle_error(newton(qq, w, 2), q_ref) > tol) ++from_q_misses;
    if (angle_error(newton(qn, w, 2), q_ref) > tol) ++from_now_misses;
  }
  std::cout << "Newton fallback: " << newton_steps << " by two steps, " << analytic
            << " by the analytic IK; largest |x - IK(w)| = " << worst << " rad; of the accepted, one step misses by > "
            << tol << " rad in " << one_step_misses << ", two from q in " << from_q_misses
            << ", two from the last knot in " << from_now_misses << "\n";
  EXPECT_GT(newton_steps, 1500);
  EXPECT_GT(analytic, 300);  // q2 near 0 or below it, and the largest tracking errors
  EXPECT_GT(one_step_misses, newton_steps / 10);
  EXPECT_GT(from_q_misses, 10);
  EXPECT_GT(from_now_misses, 10);
  // the edges: |sin q2| >= 0.25 at the knot (q2 = 0.25 rad: 0.247), a second step below 3.1e-3
  // rad (a tracking error of 0.1 rad on MCP and DIP at kv 0.4/0.5/0.6 needs more)
  auto fallback = [](double q2, double err) {
    const uint16_t keep[3] = {ctl_keep_q16(0.4f), ctl_keep_q16(0.5f), ctl_keep_q16(0.6f)};
    const double kn[3] = {0.3, q2, 0.2};
    ctl_angle_t a_knot[3], a_q[3];
    for (int i = 0; i < 3; ++i) {
      a_knot[i] = angle_of(kn[i]);
      a_q[i] = angle_of(kn[i] + (i == 1 ? 0.0 : err));
    }
    return exact_law(a_knot, a_knot, a_q, keep).ik_fallback;
  };
  EXPECT_EQ(fallback(0.26, 0.01), 0);
  EXPECT_EQ(fallback(0.25, 0.01), 1);
  EXPECT_EQ(fallback(0.0, 0.01), 1);
  EXPECT_EQ(fallback(-0.4, 0.01), 1);
  EXPECT_EQ(fallback(1.2, 0.01), 0);
  EXPECT_EQ(fallback(1.2, 0.1), 1);
}
