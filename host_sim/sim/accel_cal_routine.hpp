// The operator's accelerometer calibration before a run (docs/hil.md, "The PC's part"): the
// exo-digit flexes the finger slowly and back in RUN while the firmware fits its IMUs' zero-g
// offsets ($acal ... $acal_end, core/accel_cal.h), then the finger is vented, held still for a
// new gyro calibration ($cal, which restarts the angles with the new offsets) and zeroed at rest
// ($zero). Nothing here knows the world's offsets: the firmware finds them.
#pragma once

#include <string>
#include <vector>

#include "pc_link.hpp"

namespace exo::sim {

class AccelCalRoutine {
 public:
  enum class Status { Busy, Done, Failed };
  // sweep: the knots of the motion (one per control tick, from rest and back to it).
  // cal_shift_ticks: $cal that many ticks after its half-second grid point, a diagnostic of the
  // fusion's correction pattern against the valves' PWM (tools/avr/phase_table.py); by default
  // from $EXO_HIL_CAL_SHIFT_TICKS, else 0.
  AccelCalRoutine(std::vector<reference_knot_t> sweep, double tick_s, int cal_shift_ticks = cal_shift_from_env());
  static int cal_shift_from_env();
  // One control tick: drives the console and the knot stream; `state` is the firmware's latest
  // telemetry state. Failed: the firmware refused a step or faulted (why() says which).
  Status step(PcLink& link, double now_s, int state);
  bool fitted() const { return fitted_; }  // $acal_end answered ok
  const std::string& why() const { return why_; }

 private:
  enum class Step { ResetRefs, Run, Begin, Sweep, End, Idle, Settle, Gyro, WaitIdle, Zero, List, Done };
  Status send_and_wait(PcLink& link, const std::string& line, Step next, bool refusal_fails = true);
  std::vector<reference_knot_t> sweep_;
  double tick_s_;
  int cal_shift_ticks_;
  Step step_ = Step::ResetRefs;
  bool sent_ = false, seen_boot_ = false, fitted_ = false;
  size_t next_knot_ = 0;
  double until_s_ = 0.0;
  std::string why_, last_reply_;
};

}  // namespace exo::sim
