// Fusion accuracy on synthetic data: the exo-digit paper's Section 5.3 fingertip trajectory
// (REFERENCE.md), inverse kinematics of the planar finger of Eq. 1-2 (link lengths 2l1 = 56,
// 2l2 = 38 mm, tip at l3 = 16 mm), IMUs at mid-link seeing gravity plus the link accelerations,
// datasheet noise (gyro 0.005 deg/s/sqrt(Hz), accelerometer 400 ug/sqrt(Hz), 100 Hz bandwidth),
// gyro offsets up to +-20 deg/s, mounting misalignment; calibration while still, zeroing in the
// extended pose, then 20 s of motion. Target: <= 0.3 deg RMS per joint.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

extern "C" {
#include "core/fusion.h"
#include "exo_params.h"
}

namespace {

constexpr double kPi = M_PI;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = 9.80665;
constexpr double kRateHz = 200.0;
constexpr double kDt = 1.0 / kRateHz;
const double kLinkM[3] = {0.056, 0.038, 0.032};  // link lengths 2l_i
const double kTipM = 0.016;                      // Eq. 1-2: the tip is l3 from the DIP joint

using Vec3 = std::array<double, 3>;

// x in the fusion's fixed point of q fractional bits
int32_t fixed(double x, int q) { return (int32_t)std::lround(std::ldexp(x, q)); }

// The fingertip pose of Section 5.3 (mm, deg, s), mirrored to flexion-positive angles.
void tip_pose(double t, double* x_m, double* y_m, double* theta) {
  double x = 0.002002 * t * t * t - 0.1278 * t * t - 1.848 * t + 99.72;
  double y = 0.0002511 * x * x * x - 0.0407 * x * x + 2.728 * x - 150.5;
  *x_m = x * 1e-3;
  *y_m = -y * 1e-3;
  *theta = (4.0 * t + 36.0) * kDeg;
}

Vec3 inverse_kinematics(double x, double y, double theta) {
  double px = x - kTipM * std::cos(theta), py = y - kTipM * std::sin(theta);
  double a1 = kLinkM[0], a2 = kLinkM[1];
  double c2 = (px * px + py * py - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
  double q2 = std::acos(std::max(-1.0, std::min(1.0, c2)));
  double q1 = std::atan2(py, px) - std::atan2(a2 * std::sin(q2), a1 + a2 * std::cos(q2));
  return {q1, q2, theta - q1 - q2};
}

// Joint angles along the whole synthetic run: still (extended) for t < 2 s, a smooth move to
// the trajectory's start over 2 s, then the 20 s trajectory.
constexpr double kStill = 2.0, kMove = 2.0, kTraj = 20.0;
Vec3 joints_at(double t) {
  double x, y, th;
  if (t < kStill) return {0, 0, 0};
  if (t < kStill + kMove) {
    tip_pose(0.0, &x, &y, &th);
    Vec3 q0 = inverse_kinematics(x, y, th);
    double s = (t - kStill) / kMove;
    s = s * s * (3.0 - 2.0 * s);
    return {q0[0] * s, q0[1] * s, q0[2] * s};
  }
  tip_pose(t - kStill - kMove, &x, &y, &th);
  return inverse_kinematics(x, y, th);
}

constexpr double kBaseTilt = 8.0 * kDeg;  // the hand is not level
struct LinkState {
  double phi[4];     // absolute link angles
  double px[4], py[4];  // IMU positions (world: x distal, y dorsal; flexion turns towards -y)
};
LinkState links_at(double t) {
  Vec3 q = joints_at(t);
  LinkState s;
  s.phi[0] = kBaseTilt;
  s.px[0] = -0.02;
  s.py[0] = 0.0;
  double jx = 0.0, jy = 0.0;  // MCP joint at the origin
  for (int i = 0; i < 3; ++i) {
    s.phi[i + 1] = s.phi[i] + q[i];
    double ux = std::cos(s.phi[i + 1]), uy = -std::sin(s.phi[i + 1]);
    s.px[i + 1] = jx + 0.5 * kLinkM[i] * ux;
    s.py[i + 1] = jy + 0.5 * kLinkM[i] * uy;
    jx += kLinkM[i] * ux;
    jy += kLinkM[i] * uy;
  }
  return s;
}

struct Sensors {
  std::mt19937 rng{2024};
  std::normal_distribution<double> n{0.0, 1.0};
  const double gyro_sigma = 0.005 * kDeg * std::sqrt(100.0);
  const double accel_sigma = 400e-6 * kG * std::sqrt(100.0);
  const double bias[4] = {20.0 * kDeg, -20.0 * kDeg, 13.0 * kDeg, -17.0 * kDeg};
  const double mount[4] = {3.0 * kDeg, -2.0 * kDeg, 4.0 * kDeg, -1.5 * kDeg};

  void sample(double t, fusion_imu_t out[4]) {
    const double h = 1e-3;
    LinkState a = links_at(t - h), b = links_at(t), c = links_at(t + h);
    for (int i = 0; i < 4; ++i) {
      double rate = (c.phi[i] - a.phi[i]) / (2.0 * h);
      double ax = (c.px[i] - 2.0 * b.px[i] + a.px[i]) / (h * h);
      double ay = (c.py[i] - 2.0 * b.py[i] + a.py[i]) / (h * h);
      double fx = ax, fy = ay + kG;  // specific force a - g, g = (0, -g0)
      double ang = b.phi[i] + mount[i];
      double sx = std::cos(ang), sy = -std::sin(ang);   // sensor x
      double tx = -std::sin(ang), ty = -std::cos(ang);  // sensor y = z x x
      out[i].gyro_z = (float)(rate + bias[i] + gyro_sigma * n(rng));
      out[i].accel_x = (float)(fx * sx + fy * sy + accel_sigma * n(rng));
      out[i].accel_y = (float)(fx * tx + fy * ty + accel_sigma * n(rng));
    }
  }
};

}  // namespace

TEST(FusionSynthetic, TrajectoryStartsWhereTheReferenceSays) {
  double x, y, th;
  tip_pose(0.0, &x, &y, &th);
  Vec3 q = inverse_kinematics(x, y, th);
  EXPECT_NEAR(q[0] / kDeg, 2.6, 0.3);
  EXPECT_NEAR(q[1] / kDeg, 33.2, 0.3);
  EXPECT_NEAR(q[2] / kDeg, 0.2, 0.3);
  for (double t = 0; t <= kTraj; t += 0.5) {  // inside the anatomical ranges throughout
    tip_pose(t, &x, &y, &th);
    Vec3 qt = inverse_kinematics(x, y, th);
    for (int j = 0; j < 3; ++j) EXPECT_GE(qt[j], -0.01) << t;
  }
}

TEST(FusionSynthetic, Section53MotionWithin0p3DegRmsPerJoint) {
  fusion_t f;
  fusion_init(&f, (float)kDt, EXO_SENSORS_FUSION_TAU_S, EXO_SENSORS_FUSION_BIAS_TAU_S,
              EXO_SENSORS_FUSION_ACCEL_EVERY);
  Sensors sensors;
  fusion_imu_t in[4];
  int k = 0;
  auto t_of = [&](int i) { return (double)i * kDt; };
  fusion_calibrate_begin(&f, (uint16_t)(EXO_SENSORS_CALIB_TIME_S * kRateHz),
                         EXO_SENSORS_STILL_GYRO_RAD_S);
  fusion_calib_t c = FUSION_CALIB_BUSY;
  for (; c == FUSION_CALIB_BUSY; ++k) {
    sensors.sample(t_of(k), in);
    c = fusion_calibrate_add(&f, in);
  }
  ASSERT_EQ(c, FUSION_CALIB_DONE);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(fusion_link_bias(&f, i), sensors.bias[i], 0.002) << i;
  for (; t_of(k) < kStill; ++k) {
    sensors.sample(t_of(k), in);
    fusion_update(&f, in);
  }
  fusion_zero(&f);  // extended pose

  double sq[3] = {0, 0, 0}, worst[3] = {0, 0, 0};
  int n = 0;
  for (; t_of(k) < kStill + kMove + kTraj; ++k) {
    double t = t_of(k);
    sensors.sample(t, in);
    fusion_update(&f, in);
    if (t < kStill + kMove) continue;
    float q[3];
    fusion_joint_angles(&f, q);
    Vec3 truth = joints_at(t);
    for (int j = 0; j < 3; ++j) {
      double e = (double)q[j] - truth[j];
      sq[j] += e * e;
      worst[j] = std::max(worst[j], std::fabs(e));
    }
    ++n;
  }
  const char* names[3] = {"MCP", "PIP", "DIP"};
  std::printf("fusion, Section 5.3 motion, %d ticks at %.0f Hz, accel every %d ticks:\n", n,
              kRateHz, EXO_SENSORS_FUSION_ACCEL_EVERY);
  for (int j = 0; j < 3; ++j) {
    double rms = std::sqrt(sq[j] / n) / kDeg;
    std::printf("  %s RMS %.3f deg, max %.3f deg\n", names[j], rms, worst[j] / kDeg);
    EXPECT_LE(rms, 0.3) << names[j];
  }
}

TEST(Fusion, CalibrationRefusesMotion) {
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 20.0f, 4);
  fusion_calibrate_begin(&f, 100, 0.01f);
  fusion_imu_t in[4] = {};
  for (auto& s : in) s.accel_y = -9.8f;
  EXPECT_EQ(fusion_calibrate_add(&f, in), FUSION_CALIB_BUSY);
  in[2].gyro_z = 0.05f;
  EXPECT_EQ(fusion_calibrate_add(&f, in), FUSION_CALIB_NOT_STILL);
}

TEST(Fusion, OneAccelerometerCorrectionATickAtMost) {
  // With N = 4 each tick corrects exactly one link: a wrong accelerometer on one link moves
  // that link's angle on one tick in four only (bias tracking off, so the gyro path is still).
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 1e12f, 4);
  fusion_imu_t in[4] = {};
  for (auto& s : in) s.accel_y = -9.80665f;
  fusion_update(&f, in);  // starts from the accelerometer: all zero
  in[1].accel_x = -1.0f;   // link 1 now reads about 5.8 deg
  int moved = 0;
  for (int tick = 0; tick < 8; ++tick) {
    int32_t before = f.link[1].phi;
    fusion_update(&f, in);
    if (f.link[1].phi != before) ++moved;
    EXPECT_EQ(f.link[0].phi, 0);
  }
  EXPECT_EQ(moved, 2);
}

TEST(Fusion, AClippedAccelerometerNeitherTurnsTheLinkNorMovesItsBias) {
  // A reading at the end of the accelerometer's range (an impact, a motion faster than a
  // finger's) is not the specific force: the due link keeps its gyro angle and its bias, and
  // takes its correction at its next turn.
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 20.0f, 4);
  fusion_imu_t start[4] = {};
  for (auto& s : start) s.accel_y = -9.80665f;
  fusion_update(&f, start);  // starts from the accelerometer: all zero; next, link 1's turn
  fusion_fx_imu_t in[4];
  start[1].accel_x = -19.6133f;  // link 1 at -2 g along x: about 63 deg off
  fusion_to_fixed(start, 0x0F, in);
  in[1].accel_clipped = 1;
  ASSERT_EQ(fusion_accel_due(&f), 1 << 1);
  fusion_update_fx(&f, in);
  EXPECT_EQ(f.link[1].phi, 0);
  EXPECT_EQ(f.link[1].bias, 0);
  for (int tick = 0; tick < 3; ++tick) fusion_update_fx(&f, in);  // the other links' turns
  in[1].accel_clipped = 0;  // the same reading, unclipped: taken
  ASSERT_EQ(fusion_accel_due(&f), 1 << 1);
  fusion_update_fx(&f, in);
  EXPECT_GT(f.link[1].phi, 0);
  EXPECT_NE(f.link[1].bias, 0);
}

TEST(Fusion, AnUpdateSpansTheTicksSinceTheLastSamples) {
  // The gyro is integrated over whole control ticks (after an overrun more than one), clamped
  // to four ticks and to the 62.5 ms the 16-bit step holds; 1/dt for the tangential term too.
  auto turned = [](double dt_s, uint16_t ticks, double* inv_dt_hz) {
    fusion_t f;
    fusion_init(&f, (float)dt_s, 1e12f, 1e12f, 4);  // accelerometer corrections without gain
    fusion_imu_t in[4] = {};
    for (auto& s : in) s.accel_y = -9.80665f;
    fusion_update(&f, in);  // starts from the accelerometer: all zero
    for (auto& s : in) s.gyro_z = 1.0f;
    fusion_set_dt_ticks(&f, ticks);
    fusion_update(&f, in);
    *inv_dt_hz = f.inv_dt_q4 / 16.0;
    return std::ldexp((double)f.link[2].phi, -FUSION_ANGLE_Q);
  };
  double inv = 0.0;
  EXPECT_NEAR(turned(kDt, 1, &inv), kDt, 1e-6);
  EXPECT_NEAR(inv, kRateHz, 0.1);
  EXPECT_NEAR(turned(kDt, 0, &inv), kDt, 1e-6);  // no tick counted yet: one period
  EXPECT_NEAR(turned(kDt, 3, &inv), 3 * kDt, 3e-6);
  EXPECT_NEAR(inv, kRateHz / 3, 0.1);
  EXPECT_NEAR(turned(kDt, 9, &inv), 4 * kDt, 4e-6);
  EXPECT_NEAR(turned(0.02, 4, &inv), 0.0625, 1e-5);  // 50 Hz: the step's 16-bit limit
}

TEST(Fusion, AccelerometerDueRotatesOverTheLinks) {
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 20.0f, 4);
  EXPECT_EQ(fusion_accel_due(&f), 0x0F);  // not started: all four
  fusion_imu_t in[4] = {};
  for (auto& s : in) s.accel_y = -9.80665f;
  fusion_update(&f, in);
  for (int tick = 1; tick < 9; ++tick) {
    EXPECT_EQ(fusion_accel_due(&f), 1 << (tick % 4)) << tick;
    fusion_update(&f, in);
  }
  fusion_init(&f, (float)kDt, 0.5f, 20.0f, 2);
  fusion_update(&f, in);
  EXPECT_EQ(fusion_accel_due(&f), 0x0A);  // N = 2: links 1 and 3 on odd ticks
}

TEST(Fusion, EveryLinkIsReadAtEveryPhaseOfThePwmPeriod) {
  // The valves' PWM periods run on the control tick (200 Hz here): a period of 200 / f ticks,
  // the pattern of tick phases it and the tick share repeating every L = 200 / gcd(200, f). The
  // one-link-in-N pattern turned once every FUSION_TURN_ROUNDS rounds reads each link at every
  // one of those L phases, about as often (the old pattern, counted from the restart alone,
  // read a link at L / gcd(N, L) of them: at N = 4 and 50 Hz one), and keeps the gap between
  // a link's corrections at N ticks in all but one in FUSION_TURN_ROUNDS - 1 (docs/avr_hil.md).
  fusion_fx_imu_t in[FUSION_LINKS] = {};
  for (const int pwm_hz : {10, 25, 30, 40, 50, 75, 100}) {
    const int L = 200 / std::gcd(200, pwm_hz);
    for (const uint8_t n : {1, 2, 3, 4, 5, 8}) {
      fusion_t f;
      fusion_init(&f, (float)kDt, 0.5f, 20.0f, n);
      fusion_update_fx(&f, in);  // the start (every link, from the accelerometer) is tick 0
      std::vector<std::vector<int>> at_phase(FUSION_LINKS, std::vector<int>(L, 0));
      std::vector<int> last(FUSION_LINKS, -1), gaps(FUSION_LINKS, 0), gaps_of_n(FUSION_LINKS, 0);
      for (int tick = 1; tick <= 20000; ++tick) {
        const uint8_t due = fusion_accel_due(&f);
        for (int i = 0; i < FUSION_LINKS; ++i) {
          if (!(due & (1 << i))) continue;
          at_phase[i][tick % L]++;
          if (last[i] >= 0) {
            gaps[i]++;
            gaps_of_n[i] += tick - last[i] == n;
          }
          last[i] = tick;
        }
        fusion_update_fx(&f, in);
      }
      for (int i = 1; i < FUSION_LINKS; ++i) {  // the moving links
        const auto [lo, hi] = std::minmax_element(at_phase[i].begin(), at_phase[i].end());
        EXPECT_GE(*lo, 0.75 * *hi) << pwm_hz << " Hz, N " << int(n) << ", link " << i;
        EXPECT_GE(gaps_of_n[i], gaps[i] - gaps[i] / (int(FUSION_TURN_ROUNDS) - 1) - 1)
            << pwm_hz << " Hz, N " << int(n) << ", link " << i;
      }
    }
  }
}

// Any N up to 255: each link once in a round of N ticks, at its own phase, none twice (the
// index of the pattern's loop once wrapped at 8 bits: N = 254 read link 0 with link 2).
TEST(Fusion, ALongPatternReadsEachLinkOnceARound) {
  fusion_fx_imu_t in[FUSION_LINKS] = {};
  for (const int n : {5, 200, 253, 254, 255}) {
    fusion_t f;
    fusion_init(&f, (float)kDt, 0.5f, 20.0f, (uint8_t)n);
    fusion_update_fx(&f, in);  // the start
    std::vector<int> reads(FUSION_LINKS, 0);
    for (int tick = 1; tick <= n; ++tick) {
      const uint8_t due = fusion_accel_due(&f);
      EXPECT_LE(__builtin_popcount(due), 1) << "N " << n << ", tick " << tick;
      for (int i = 0; i < FUSION_LINKS; ++i) reads[i] += (due >> i) & 1;
      fusion_update_fx(&f, in);
    }
    for (int i = 0; i < FUSION_LINKS; ++i) EXPECT_EQ(reads[i], 1) << "N " << n << ", link " << i;
  }
}

TEST(Fusion, CorrectLinksReplacesThePatternUntilCleared) {
  // A calibration's links (fusion_correct_links): only they take the accelerometer, every
  // tick; the pattern's phase counts on and takes over again when cleared.
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 1e12f, 4);
  fusion_imu_t in[4] = {};
  for (auto& s : in) s.accel_y = -9.80665f;
  fusion_update(&f, in);  // started, all zero; the next tick is link 1's
  in[1].accel_x = in[2].accel_x = -1.0f;
  fusion_correct_links(&f, 0x04);
  for (int tick = 0; tick < 4; ++tick) {
    EXPECT_EQ(fusion_accel_due(&f), 0x04) << tick;
    const int32_t before = f.link[2].phi;
    fusion_update(&f, in);
    EXPECT_GT(f.link[2].phi, before) << tick;  // corrected every tick
    EXPECT_EQ(f.link[1].phi, 0) << tick;       // never
  }
  fusion_correct_links(&f, 0);
  EXPECT_EQ(fusion_accel_due(&f), 1 << 1);  // 1 + 4 ticks: link 1's turn again
  fusion_update(&f, in);
  EXPECT_GT(f.link[1].phi, 0);
}

TEST(Fusion, CalibrationStartsFromTheWindowsMeanAccelerometer) {
  // Still in a known pose, the accelerometers at datasheet noise: the angles the calibration
  // starts from (and that a zero right after it would store) are the window's mean, within
  // 0.05 deg, not the last sample's 0.2-0.3 deg of noise.
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 20.0f, 4);
  const uint16_t n = 200;
  fusion_calibrate_begin(&f, n, 0.05f);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 400e-6 * kG * std::sqrt(100.0));
  const double phi[4] = {0.0, 10.0 * kDeg, 45.0 * kDeg, 70.0 * kDeg};
  double last_sample_err = 0.0;
  fusion_calib_t c = FUSION_CALIB_BUSY;
  fusion_imu_t in[4];
  for (uint16_t k = 0; k < n && c == FUSION_CALIB_BUSY; ++k) {
    last_sample_err = 0.0;
    for (int i = 0; i < 4; ++i) {  // specific force of gravity: angle atan2(-f_x, -f_y) = phi
      in[i].gyro_z = 0.01f;
      in[i].accel_x = (float)(-kG * std::sin(phi[i]) + noise(rng));
      in[i].accel_y = (float)(-kG * std::cos(phi[i]) + noise(rng));
      const double e = std::atan2(-in[i].accel_x, -in[i].accel_y) - phi[i];
      last_sample_err = std::max(last_sample_err, std::fabs(e));
    }
    c = fusion_calibrate_add(&f, in);
  }
  ASSERT_EQ(c, FUSION_CALIB_DONE);
  EXPECT_GT(last_sample_err, 0.1 * kDeg);  // the noise a single sample would have left
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(fusion_link_angle(&f, i), phi[i], 0.05 * kDeg) << i;
}

TEST(Fusion, LinkAccelerationRemovalLeavesGravity) {
  // A planar chain (hand still, IMUs at the link centres of finger.link_half_length_m) moving
  // with joint rates and accelerations of a fast flexion: the readings carry each centre's
  // centripetal and tangential acceleration; once removed, every link's accelerometer angle is
  // its true angle again.
  const double half[3] = {EXO_FINGER_LINK_HALF_LENGTH_M_0, EXO_FINGER_LINK_HALF_LENGTH_M_1,
                          EXO_FINGER_LINK_HALF_LENGTH_M_2};
  const double q0[3] = {0.5, 0.8, 0.6}, qd[3] = {2.0, -1.5, 3.0}, qdd[3] = {15.0, -20.0, 30.0};
  const double h = 1e-4, dt = kDt;
  // Absolute link angles and centre positions (base frame: x along the straight finger,
  // y towards flexion) at time t around 0.
  auto state = [&](double t, double phi[4], double px[4], double py[4]) {
    phi[0] = px[0] = py[0] = 0.0;
    double a = 0.0, jx = 0.0, jy = 0.0;
    for (int i = 0; i < 3; ++i) {
      a += q0[i] + qd[i] * t + 0.5 * qdd[i] * t * t;
      phi[i + 1] = a;
      px[i + 1] = jx + half[i] * std::cos(a);
      py[i + 1] = jy + half[i] * std::sin(a);
      jx += 2.0 * half[i] * std::cos(a);
      jy += 2.0 * half[i] * std::sin(a);
    }
  };
  double phi[4], px[4], py[4], pa[4], pxa[4], pya[4], pb[4], pxb[4], pyb[4];
  state(0.0, phi, px, py);
  state(-h, pa, pxa, pya);
  state(h, pb, pxb, pyb);
  fusion_t f;
  fusion_init(&f, (float)dt, 0.5f, 20.0f, 1);
  f.started = true;
  fusion_set_dt_ticks(&f, 1);
  fusion_imu_t in[4];
  double removed_err = 0.0, raw_err = 0.0;
  // atan2(-f_x, -f_y) is phi + 90 deg in this frame (gravity along the straight finger)
  auto angle_err = [&](const fusion_imu_t& m, double truth) {
    return std::fabs(std::remainder(std::atan2(-m.accel_x, -m.accel_y) - truth - kPi / 2, 2 * kPi));
  };
  for (int i = 0; i < 4; ++i) {
    f.link[i].phi = fixed(phi[i], FUSION_ANGLE_Q);
    f.link[i].bias = fixed(0.01, FUSION_BIAS_Q);
    const double w = (pb[i] - pa[i]) / (2 * h);
    double alpha = 0.0;
    for (int k = 0; k < i; ++k) alpha += qdd[k];
    f.link[i].rate = fixed(w - alpha * dt, FUSION_RATE_Q);  // the previous update's rate
    in[i].gyro_z = (float)(w + 0.01);
    const double ax = (pxb[i] - 2 * px[i] + pxa[i]) / (h * h), ay = (pyb[i] - 2 * py[i] + pya[i]) / (h * h);
    const double fx = ax - kG, fy = ay;  // specific force a - g, gravity along +x (hand hanging)
    const double c = std::cos(phi[i]), s = std::sin(phi[i]);
    in[i].accel_x = (float)(c * fx + s * fy);
    in[i].accel_y = (float)(-s * fx + c * fy);
    raw_err = std::max(raw_err, angle_err(in[i], phi[i]));
  }
  fusion_remove_link_accel(&f, in, 0x0E);
  for (int i = 1; i < 4; ++i) removed_err = std::max(removed_err, angle_err(in[i], phi[i]));
  EXPECT_GT(raw_err, 1.0 * kDeg);        // the motion's accelerations: degrees of error
  EXPECT_LT(removed_err, 0.05 * kDeg);   // removed to the polynomial's and the difference's error
}

TEST(Fusion, AccelerometerAngleAllRoundWithin2e5Rad) {
  // The start from the accelerometer is the table atan2 itself: every octant, its edges and
  // both signs of zero, for readings of a few m/s^2 (a dropped octant fix-up is degrees off).
  double worst = 0.0;
  for (int k = -1440; k <= 1440; ++k) {
    const double phi = k * (kPi / 1440.0) + (k % 7) * 1e-4;
    const double g = 3.0 + std::abs(k % 5);
    fusion_t f;
    fusion_init(&f, (float)kDt, 0.5f, 20.0f, 4);
    fusion_imu_t in[4] = {};
    for (auto& s : in) {
      s.accel_x = (float)(-g * std::sin(phi));
      s.accel_y = (float)(-g * std::cos(phi));
    }
    fusion_update(&f, in);
    const double truth = std::atan2(-(double)in[1].accel_x, -(double)in[1].accel_y);
    worst = std::max(worst, std::fabs(std::remainder(fusion_link_angle(&f, 1) - truth, 2 * kPi)));
  }
  EXPECT_LT(worst, 2e-5);
  fusion_t f;
  fusion_init(&f, (float)kDt, 0.5f, 20.0f, 4);
  fusion_imu_t still[4] = {};  // no reading at all: angle 0, not NaN
  fusion_update(&f, still);
  EXPECT_EQ(f.link[1].phi, 0);
}
