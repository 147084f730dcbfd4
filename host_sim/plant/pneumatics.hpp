// Pneumatics of the three chambers: a regulated supply, one 3-port inflate valve per chamber
// (energised: supply -> chamber; released: chamber -> its exhaust port) with a 2-port exhaust
// valve on that port (open: exhaust port -> atmosphere). Valves are solenoids driven by PWM,
// each with a response delay; flow through every opening follows ISO 6358 (sonic conductance
// C, critical ratio b). Chambers are isothermal: p V(q) = m R T, V growing with bending.
// Each chamber's line has a restrictor (a fixed orifice between the 3-port valve and the
// chamber) in series with the valve, for inflation and exhaust alike: the valves alone pass too
// much air in their shortest opening for the DIP chamber (docs/tuning.md, fifth round).
// Faults: a leak from every chamber to atmosphere; loss of the supply (line at ambient).
#pragma once

#include <array>
#include <cstdint>

#include "params.hpp"
#include "statics.hpp"

namespace exo::plant {

struct OrificeParams {
  double conductance_m3_per_s_pa = 0.0;  // ISO 6358 C
  double critical_ratio = 0.3;           // ISO 6358 b
};

// Mass flow (kg/s, >= 0) from p_up to p_down (absolute Pa) through one orifice, gas at t_k.
// Linear in (p_up - p_down) within `laminar_band` of ratio 1, where the ISO curve is vertical.
double iso6358_mass_flow(const OrificeParams& o, double p_up, double p_down, double t_k,
                         double laminar_band);

// The same through two orifices in series (the node between them holds no air: the flows
// through both are equal; its pressure is solved by bisection). An orifice with C = 0 is absent
// (the restrictor of a line without one), not closed.
double series_mass_flow(const OrificeParams& first, const OrificeParams& second, double p_up,
                        double p_down, double t_k, double laminar_band);

struct PneumaticParams {
  double atmosphere_pa, supply_gauge_pa, temperature_k, gas_constant;
  Vec3 volume_m3, volume_per_rad_m3;
  std::array<OrificeParams, 3> inflate, exhaust, restrictor;  // restrictor C = 0: none
  OrificeParams leak;
  double delay_on_s, delay_off_s, laminar_band;
  bool pwm_compare_buffered = false;  // the board's double-buffered compare (PwmOutput)
  static PneumaticParams from_params(const Params& p);
};

// The valve drive as hal_pwm_set leaves it: channels 0..2 inflate, 3..5 exhaust.
struct ValveDrive {
  std::array<uint16_t, 6> duty{};  // 0.01 % units, 0..10000
  uint16_t freq_hz = 50;
};

// One solenoid: follows its PWM command after the pull-in / drop-out delay.
struct Solenoid {
  bool commanded = false, open = false;
  double switch_at_s = 0.0;
  void update(double t_s, bool command, double delay_on_s, double delay_off_s);
};

// One timer output as the board's hal/avr drives it (fast PWM, TOP in ICRn): the compare value
// is double-buffered, so a duty written during a period takes effect at the next one (BOTTOM);
// 0 % and 100 % take the pin off the timer and act at once.
struct PwmOutput {
  uint16_t written = 0, active = 0;  // last in-between duty written; the one in force
  int64_t period_index = -1;
  bool high(uint16_t duty, uint16_t freq_hz, double t_s);
};

class Pneumatics {
 public:
  explicit Pneumatics(const PneumaticParams& p);
  void reset(const Vec3& q = Vec3::Zero());  // chambers at ambient at pose q, valves closed
  // Advances dt from virtual time t with the joints at q (volumes).
  void step(double t_s, double dt_s, const ValveDrive& drive, const Vec3& q);

  Vec3 gauge_pa(const Vec3& q) const;
  double supply_abs_pa() const;
  bool inflate_open(int chamber) const { return valves_[chamber].open; }
  bool exhaust_open(int chamber) const { return valves_[3 + chamber].open; }
  void set_leak(bool on) { leak_ = on; }
  void set_supply_lost(bool lost) { supply_lost_ = lost; }
  const PneumaticParams& params() const { return p_; }

 private:
  double volume(int chamber, double q) const;
  double chamber_abs_pa(int chamber, double q) const;
  double net_inflow(int chamber, double p_abs) const;  // kg/s
  PneumaticParams p_;
  Vec3 mass_kg_ = Vec3::Zero();
  std::array<Solenoid, 6> valves_{};
  std::array<PwmOutput, 6> pwm_{};
  bool leak_ = false, supply_lost_ = false;
};

// Whether a PWM output is high at t (period counted from t = 0, the same phase on every channel).
bool pwm_high(uint16_t duty, uint16_t freq_hz, double t_s);

}  // namespace exo::plant
