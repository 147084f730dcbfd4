#include "pneumatics.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace exo::plant;

namespace {

const OrificeParams kValve{2e-10, 0.3};
constexpr double kT = 293.0, kBand = 1e-3;

PneumaticParams defaults() { return PneumaticParams::from_params(exo::Params::load_default()); }

ValveDrive drive(uint16_t inflate, uint16_t exhaust) {
  ValveDrive d;
  for (int i = 0; i < 3; ++i) {
    d.duty[i] = inflate;
    d.duty[3 + i] = exhaust;
  }
  return d;
}

Vec3 run(Pneumatics& pn, const ValveDrive& d, double seconds, const Vec3& q = Vec3::Zero()) {
  const double h = 2e-4;
  for (int i = 0; i < static_cast<int>(seconds / h); ++i) pn.step(i * h, h, d, q);
  return pn.gauge_pa(q);
}

}  // namespace

TEST(Iso6358, ChokedFlowIsIndependentOfDownstreamPressure) {
  const double p1 = 250e3;
  const double expect = 2e-10 * 1.185 * p1;  // C rho0 p1 sqrt(T0/T1), T1 = T0
  EXPECT_NEAR(iso6358_mass_flow(kValve, p1, 0.1 * p1, kT, kBand), expect, 1e-15);
  EXPECT_NEAR(iso6358_mass_flow(kValve, p1, 0.3 * p1, kT, kBand), expect, 1e-15);
}

TEST(Iso6358, SubsonicFollowsTheEllipseAndVanishesAtEqualPressure) {
  const double p1 = 200e3, r = 0.65;
  const double x = (r - 0.3) / 0.7;
  EXPECT_NEAR(iso6358_mass_flow(kValve, p1, r * p1, kT, kBand),
              2e-10 * 1.185 * p1 * std::sqrt(1 - x * x), 1e-15);
  EXPECT_EQ(iso6358_mass_flow(kValve, p1, p1, kT, kBand), 0.0);
  EXPECT_EQ(iso6358_mass_flow(kValve, p1 - 1, p1, kT, kBand), 0.0);  // never negative
  double prev = 1.0;
  for (double rr = 0.3; rr <= 1.0; rr += 0.01) {  // monotonic down to zero
    const double q = iso6358_mass_flow(kValve, p1, rr * p1, kT, kBand);
    EXPECT_LE(q, prev + 1e-18);
    prev = q;
  }
}

TEST(SeriesFlow, AnAbsentOrificeLeavesTheOtherAlone) {
  const OrificeParams none{0.0, 0.5};
  for (double p2 : {110e3, 180e3, 240e3}) {
    EXPECT_EQ(series_mass_flow(kValve, none, 250e3, p2, kT, kBand), iso6358_mass_flow(kValve, 250e3, p2, kT, kBand));
    EXPECT_EQ(series_mass_flow(none, kValve, 250e3, p2, kT, kBand), iso6358_mass_flow(kValve, 250e3, p2, kT, kBand));
  }
}

TEST(SeriesFlow, TheFlowIsTheSameThroughBothAndBelowEitherAlone) {
  const OrificeParams restrictor{5e-11, 0.5};
  for (double p2 : {102e3, 120e3, 150e3, 200e3, 245e3}) {
    const double p1 = 251e3;
    const double q = series_mass_flow(kValve, restrictor, p1, p2, kT, kBand);
    EXPECT_GT(q, 0.0);
    EXPECT_LT(q, iso6358_mass_flow(restrictor, p1, p2, kT, kBand));
    EXPECT_LT(q, iso6358_mass_flow(kValve, p1, p2, kT, kBand));
    // a node pressure exists at which each orifice alone passes q
    double lo = p2, hi = p1;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (iso6358_mass_flow(kValve, p1, mid, kT, kBand) > q ? lo : hi) = mid;
    }
    EXPECT_NEAR(iso6358_mass_flow(restrictor, 0.5 * (lo + hi), p2, kT, kBand), q, 1e-6 * q);
  }
}

TEST(SeriesFlow, AWideRestrictorIsTheValveAlone) {
  const OrificeParams wide{1e-6, 0.5};
  const double alone = iso6358_mass_flow(kValve, 251e3, 150e3, kT, kBand);
  EXPECT_NEAR(series_mass_flow(kValve, wide, 251e3, 150e3, kT, kBand), alone, 1e-3 * alone);
  EXPECT_EQ(series_mass_flow(kValve, wide, 150e3, 150e3, kT, kBand), 0.0);
  EXPECT_EQ(series_mass_flow(kValve, wide, 140e3, 150e3, kT, kBand), 0.0);  // never negative
}

TEST(Pneumatics, TheRestrictorSlowsInflationAndExhaust) {
  const exo::Params base = exo::Params::load_default();
  exo::Params open_line = base;
  open_line.apply_override("pneumatics.restrictor_conductance_m3_per_s_pa=*0");
  Pneumatics restricted(PneumaticParams::from_params(base)), free_line(PneumaticParams::from_params(open_line));
  const ValveDrive fill = drive(10000, 0);
  const Vec3 pr = run(restricted, fill, 0.02), pf = run(free_line, fill, 0.02);
  for (int i = 0; i < 3; ++i) EXPECT_LT(pr[i], 0.8 * pf[i]) << i;
  run(restricted, fill, 1.0);
  run(free_line, fill, 1.0);
  const ValveDrive vent = drive(0, 10000);
  const Vec3 vr = run(restricted, vent, 0.05), vf = run(free_line, vent, 0.05);
  for (int i = 0; i < 3; ++i) EXPECT_GT(vr[i], vf[i]) << i;
}

TEST(Pneumatics, ANegativeRestrictorIsRefused) {
  exo::Params p = exo::Params::load_default();
  p.apply_override("pneumatics.restrictor_conductance_m3_per_s_pa=*-1");
  EXPECT_THROW(PneumaticParams::from_params(p), std::invalid_argument);
}

TEST(Pwm, HighForTheDutyFractionOfEachPeriod) {
  int high = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) high += pwm_high(2500, 50, i * (1.0 / 50) / n * 7);  // 7 periods
  EXPECT_NEAR(high / double(n), 0.25, 1e-3);
  EXPECT_FALSE(pwm_high(0, 50, 0.0));
  EXPECT_TRUE(pwm_high(10000, 50, 0.0199));
}

TEST(Pwm, TheBoardsBufferedCompareActsFromTheNextPeriod) {
  PwmOutput out;  // 50 Hz: 20 ms periods
  EXPECT_FALSE(out.high(5000, 50, 0.001));  // written in period 0: period 0 keeps the old 0 %
  EXPECT_FALSE(out.high(5000, 50, 0.002));
  EXPECT_TRUE(out.high(5000, 50, 0.0201));  // period 1: 50 %, high for its first 10 ms
  EXPECT_TRUE(out.high(2500, 50, 0.0290));  // written mid-period: still 50 % here
  EXPECT_FALSE(out.high(2500, 50, 0.0310));
  EXPECT_TRUE(out.high(2500, 50, 0.0440));  // period 2: 25 %
  EXPECT_FALSE(out.high(2500, 50, 0.0460));
  EXPECT_FALSE(out.high(0, 50, 0.0401 + 0.02));       // 0 % acts at once
  EXPECT_TRUE(out.high(10000, 50, 0.0701));           // and 100 %
}

TEST(Solenoid, OpensAfterTheDelayAndSwallowsShortPulses) {
  Solenoid s;
  s.update(0.0, true, 0.006, 0.004);
  EXPECT_FALSE(s.open);
  s.update(0.0059, true, 0.006, 0.004);
  EXPECT_FALSE(s.open);
  s.update(0.006, true, 0.006, 0.004);
  EXPECT_TRUE(s.open);
  s.update(0.010, false, 0.006, 0.004);
  s.update(0.0139, false, 0.006, 0.004);
  EXPECT_TRUE(s.open);
  s.update(0.014, false, 0.006, 0.004);
  EXPECT_FALSE(s.open);
  s.update(0.020, true, 0.006, 0.004);  // a 3 ms pulse: never opens
  s.update(0.023, false, 0.006, 0.004);
  s.update(0.030, false, 0.006, 0.004);
  EXPECT_FALSE(s.open);
}

TEST(Pneumatics, InflateFillsToSupplyExhaustVentsClosedHolds) {
  Pneumatics pn(defaults());
  const double supply = pn.params().supply_gauge_pa;
  Vec3 p = run(pn, drive(10000, 0), 1.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], supply, 0.01 * supply);
  const Vec3 held = run(pn, drive(0, 0), 0.5);
  EXPECT_LT((held - p).norm(), 1e-6);  // sealed chamber, same volume
  p = run(pn, drive(0, 10000), 1.0);
  EXPECT_LT(p.cwiseAbs().maxCoeff(), 100.0);
}

TEST(Pneumatics, SealedChamberPressureFallsAsItBends) {
  Pneumatics pn(defaults());
  run(pn, drive(10000, 0), 0.05);
  run(pn, drive(0, 0), 0.02);
  const Vec3 straight = pn.gauge_pa(Vec3::Zero()), bent = pn.gauge_pa(Vec3(0.5, 0.5, 0.5));
  for (int i = 0; i < 3; ++i) EXPECT_LT(bent[i], straight[i]);
}

TEST(Pneumatics, PartialDutyGivesAnIntermediateFillRate) {
  Pneumatics full(defaults()), half(defaults());
  const Vec3 pf = run(full, drive(10000, 0), 0.03), ph = run(half, drive(5000, 0), 0.03);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(ph[i], 0.1 * pf[i]);
    EXPECT_LT(ph[i], 0.9 * pf[i]);
  }
}

TEST(Pneumatics, LeakAndSupplyLossBothVent) {
  Pneumatics pn(defaults());
  run(pn, drive(10000, 0), 0.5);
  pn.set_leak(true);
  const Vec3 p = run(pn, drive(0, 0), 2.0);
  EXPECT_LT(p.maxCoeff(), 5000.0);

  Pneumatics lost(defaults());
  run(lost, drive(10000, 0), 0.5);
  lost.set_supply_lost(true);
  EXPECT_LT(run(lost, drive(10000, 0), 1.0).maxCoeff(), 1000.0);  // supply line at ambient
}
