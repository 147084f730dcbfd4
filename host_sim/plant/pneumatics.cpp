#include "pneumatics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "param_vec3.hpp"

namespace exo::plant {
namespace {

constexpr double kRho0 = 1.185;  // ISO 6358 reference density, kg/m^3
constexpr double kT0 = 293.0;    // ISO 6358 reference temperature, K
constexpr uint16_t kDutyFull = 10000;

constexpr int kSeriesBisections = 40;  // the node pressure to 2^-40 of the drop

// Signed flow a -> b (kg/s) through one orifice.
double flow_between(const OrificeParams& o, double pa, double pb, double t_k, double band) {
  return pa >= pb ? iso6358_mass_flow(o, pa, pb, t_k, band) : -iso6358_mass_flow(o, pb, pa, t_k, band);
}

// The same through `near_a` then `near_b` in series.
double flow_between(const OrificeParams& near_a, const OrificeParams& near_b, double pa, double pb,
                    double t_k, double band) {
  return pa >= pb ? series_mass_flow(near_a, near_b, pa, pb, t_k, band)
                  : -series_mass_flow(near_b, near_a, pb, pa, t_k, band);
}

}  // namespace

double iso6358_mass_flow(const OrificeParams& o, double p_up, double p_down, double t_k,
                         double laminar_band) {
  if (!(p_up > p_down) || p_up <= 0.0) return 0.0;
  const double choked = o.conductance_m3_per_s_pa * kRho0 * p_up * std::sqrt(kT0 / t_k);
  const double b = o.critical_ratio;
  auto subsonic = [&](double r) {
    const double x = (r - b) / (1.0 - b);
    return choked * std::sqrt(std::max(0.0, 1.0 - x * x));
  };
  const double r = p_down / p_up;
  if (r <= b) return choked;
  const double r_lin = 1.0 - laminar_band;
  if (r > r_lin) return subsonic(r_lin) * (1.0 - r) / laminar_band;
  return subsonic(r);
}

double series_mass_flow(const OrificeParams& first, const OrificeParams& second, double p_up,
                        double p_down, double t_k, double laminar_band) {
  if (!(first.conductance_m3_per_s_pa > 0.0)) return iso6358_mass_flow(second, p_up, p_down, t_k, laminar_band);
  if (!(second.conductance_m3_per_s_pa > 0.0)) return iso6358_mass_flow(first, p_up, p_down, t_k, laminar_band);
  if (!(p_up > p_down)) return 0.0;
  // Through `first` the flow falls and through `second` it grows as the node pressure rises:
  // one crossing in [p_down, p_up].
  double lo = p_down, hi = p_up;
  for (int i = 0; i < kSeriesBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double excess = iso6358_mass_flow(first, p_up, mid, t_k, laminar_band) -
                          iso6358_mass_flow(second, mid, p_down, t_k, laminar_band);
    (excess > 0.0 ? lo : hi) = mid;
  }
  return iso6358_mass_flow(second, 0.5 * (lo + hi), p_down, t_k, laminar_band);
}

PneumaticParams PneumaticParams::from_params(const Params& p) {
  PneumaticParams q;
  q.atmosphere_pa = p.scalar("pneumatics.atmosphere_pa");
  q.supply_gauge_pa = p.scalar("pneumatics.supply_gauge_pa");
  q.temperature_k = p.scalar("pneumatics.gas_temperature_k");
  q.gas_constant = p.scalar("pneumatics.gas_constant_j_per_kg_k");
  q.volume_m3 = param_vec3(p, "pneumatics.chamber_volume_m3");
  q.volume_per_rad_m3 = param_vec3(p, "pneumatics.chamber_volume_per_rad_m3");
  const Vec3 ci = param_vec3(p, "pneumatics.inflate_conductance_m3_per_s_pa");
  const Vec3 bi = param_vec3(p, "pneumatics.inflate_critical_ratio");
  const Vec3 ce = param_vec3(p, "pneumatics.exhaust_conductance_m3_per_s_pa");
  const Vec3 be = param_vec3(p, "pneumatics.exhaust_critical_ratio");
  const Vec3 cr = param_vec3(p, "pneumatics.restrictor_conductance_m3_per_s_pa");
  const Vec3 br = param_vec3(p, "pneumatics.restrictor_critical_ratio");
  for (int i = 0; i < 3; ++i) {
    q.inflate[i] = {ci[i], bi[i]};
    q.exhaust[i] = {ce[i], be[i]};
    q.restrictor[i] = {cr[i], br[i]};
    if (!(cr[i] >= 0.0) || !(br[i] >= 0.0 && br[i] < 1.0))
      throw std::invalid_argument("pneumatics.restrictor_*: C >= 0 and b in [0, 1)");
  }
  q.leak = {p.scalar("pneumatics.leak_conductance_m3_per_s_pa"),
            p.scalar("pneumatics.leak_critical_ratio")};
  q.delay_on_s = p.scalar("pneumatics.valve_delay_on_s");
  q.delay_off_s = p.scalar("pneumatics.valve_delay_off_s");
  q.pwm_compare_buffered = p.scalar_or("pneumatics.pwm_compare_buffered", 0.0) != 0.0;
  q.laminar_band = p.scalar("pneumatics.laminar_ratio_band");
  if (!(q.laminar_band > 0.0 && q.laminar_band < 0.5))
    throw std::invalid_argument("pneumatics.laminar_ratio_band must be in (0, 0.5)");
  if (!(q.volume_m3.minCoeff() > 0.0)) throw std::invalid_argument("chamber volumes must be > 0");
  return q;
}

void Solenoid::update(double t_s, bool command, double delay_on_s, double delay_off_s) {
  if (command != commanded) {
    commanded = command;
    switch_at_s = t_s + (command ? delay_on_s : delay_off_s);
  }
  if (open != commanded && t_s >= switch_at_s) open = commanded;
}

bool pwm_high(uint16_t duty, uint16_t freq_hz, double t_s) {
  if (duty >= kDutyFull) return true;  // a pin held high needs no period
  if (duty == 0 || freq_hz == 0) return false;
  const double period = 1.0 / freq_hz;
  const double phase = std::fmod(t_s, period);
  return phase < period * duty / kDutyFull;
}

bool PwmOutput::high(uint16_t duty, uint16_t freq_hz, double t_s) {
  if (duty >= kDutyFull) return true;  // 0 % and 100 % take the pin off the timer at once
  if (freq_hz == 0) return false;
  const double period = 1.0 / freq_hz;
  const int64_t k = int64_t(std::floor(t_s / period));
  if (k != period_index) {  // BOTTOM: the buffered compare value takes over
    period_index = k;
    active = written;
  }
  if (duty == 0) return false;
  if (duty >= kDutyFull) return true;
  written = duty;
  return pwm_high(active, freq_hz, t_s);
}

Pneumatics::Pneumatics(const PneumaticParams& p) : p_(p) { reset(); }

void Pneumatics::reset(const Vec3& q) {
  for (int i = 0; i < 3; ++i)
    mass_kg_[i] = p_.atmosphere_pa * volume(i, q[i]) / (p_.gas_constant * p_.temperature_k);
  valves_ = {};
  pwm_ = {};
}

double Pneumatics::volume(int chamber, double q) const {
  // never below a fifth of the rest volume (a chamber cannot fold flat)
  return std::max(0.2 * p_.volume_m3[chamber], p_.volume_m3[chamber] + p_.volume_per_rad_m3[chamber] * q);
}

double Pneumatics::chamber_abs_pa(int chamber, double q) const {
  return mass_kg_[chamber] * p_.gas_constant * p_.temperature_k / volume(chamber, q);
}

double Pneumatics::supply_abs_pa() const {
  return supply_lost_ ? p_.atmosphere_pa : p_.atmosphere_pa + p_.supply_gauge_pa;
}

double Pneumatics::net_inflow(int i, double p_abs) const {
  double in = 0.0;
  if (valves_[i].open)  // energised 3-port valve: chamber on the supply, exhaust port shut
    in += flow_between(p_.inflate[i], p_.restrictor[i], supply_abs_pa(), p_abs, p_.temperature_k,
                       p_.laminar_band);
  else if (valves_[3 + i].open)  // released: chamber on the exhaust port, 2-port valve open
    in -= flow_between(p_.restrictor[i], p_.exhaust[i], p_abs, p_.atmosphere_pa, p_.temperature_k,
                       p_.laminar_band);
  if (leak_) in -= flow_between(p_.leak, p_abs, p_.atmosphere_pa, p_.temperature_k, p_.laminar_band);
  return in;
}

void Pneumatics::step(double t_s, double dt_s, const ValveDrive& drive, const Vec3& q) {
  for (int ch = 0; ch < 6; ++ch)
    valves_[ch].update(t_s,
                       p_.pwm_compare_buffered ? pwm_[ch].high(drive.duty[ch], drive.freq_hz, t_s)
                                               : pwm_high(drive.duty[ch], drive.freq_hz, t_s),
                       p_.delay_on_s, p_.delay_off_s);
  for (int i = 0; i < 3; ++i)
    mass_kg_[i] = std::max(1e-12, mass_kg_[i] + dt_s * net_inflow(i, chamber_abs_pa(i, q[i])));
}

Vec3 Pneumatics::gauge_pa(const Vec3& q) const {
  Vec3 g;
  for (int i = 0; i < 3; ++i) g[i] = chamber_abs_pa(i, q[i]) - p_.atmosphere_pa;
  return g;
}

}  // namespace exo::plant
