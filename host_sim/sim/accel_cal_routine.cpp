#include "accel_cal_routine.hpp"

#include <cmath>
#include <cstdlib>

namespace exo::sim {
namespace {
constexpr int kStateBoot = 0, kStateIdle = 1, kStateFault = 3;
constexpr double kEndAfterSweepS = 0.3;  // the last knot reached and held before $acal_end
constexpr double kSettleS = 1.0;         // vented finger back at rest before the gyro window
// $cal goes on the next whole half second of virtual time after the settle: the gyro
// calibration restarts the fusion, and with it the tick its one-link-in-N accelerometer
// pattern counts from, i.e. which phase of the valves' PWM period (4 ticks at 50 Hz) each link's
// accelerometer reads (and the valve ringing it aliases). Two builds whose replies come a few
// ticks apart (the AVR image answers the sweep's commands up to 6 ticks after the native
// firmware) then restart their fusion on the same tick, as --start-at / --run-at put their
// $zero and $run on one (docs/hil.md).
constexpr double kCalGridS = 0.5;
double next_on_grid(double t_s) { return std::ceil(t_s / kCalGridS - 1e-9) * kCalGridS; }
}  // namespace

AccelCalRoutine::AccelCalRoutine(std::vector<reference_knot_t> sweep, double tick_s, int cal_shift_ticks)
    : sweep_(std::move(sweep)), tick_s_(tick_s), cal_shift_ticks_(cal_shift_ticks < 0 ? 0 : cal_shift_ticks) {}

int AccelCalRoutine::cal_shift_from_env() {
  const char* v = std::getenv("EXO_HIL_CAL_SHIFT_TICKS");
  return v ? std::atoi(v) : 0;
}

AccelCalRoutine::Status AccelCalRoutine::send_and_wait(PcLink& link, const std::string& line, Step next,
                                                       bool refusal_fails) {
  if (!sent_) {
    if (link.awaiting_reply()) return Status::Busy;
    link.send_line(line);
    sent_ = true;
    return Status::Busy;
  }
  auto reply = link.take_reply();
  if (!reply) return Status::Busy;
  sent_ = false;
  last_reply_ = *reply;
  if (*reply != "ok" && refusal_fails) {
    why_ = "firmware refused '" + line + "': " + *reply;
    return Status::Failed;
  }
  step_ = next;
  return Status::Busy;
}

AccelCalRoutine::Status AccelCalRoutine::step(PcLink& link, double now_s, int state) {
  if (state == kStateFault) {
    why_ = "the firmware faulted during the calibration";
    return Status::Failed;
  }
  if (step_ >= Step::Run && step_ <= Step::End)  // RUN: the sweep's knots under flow control
    while (next_knot_ < sweep_.size() && link.try_send_knot(uint16_t(next_knot_), sweep_[next_knot_]))
      ++next_knot_;
  switch (step_) {
    case Step::ResetRefs:
      if (!sent_) {
        link.send_ref_reset();
        sent_ = true;
      } else if (link.have_flow() && link.flow().next_seq == 0) {
        sent_ = false;
        step_ = Step::Run;
      }
      return Status::Busy;
    case Step::Run: return send_and_wait(link, "$run", Step::Begin);
    case Step::Begin: {
      const Status s = send_and_wait(link, "$acal", Step::Sweep);
      if (step_ == Step::Sweep) until_s_ = now_s + double(sweep_.size()) * tick_s_ + kEndAfterSweepS;
      return s;
    }
    case Step::Sweep:
      if (now_s >= until_s_) step_ = Step::End;
      return Status::Busy;
    case Step::End: {
      // A refused fit (a link that did not turn enough) keeps the old offsets: noted, not fatal.
      const Status st = send_and_wait(link, "$acal_end", Step::Idle, false);
      if (step_ == Step::Idle) fitted_ = last_reply_ == "ok";
      return st;
    }
    case Step::Idle: {
      const Status s = send_and_wait(link, "$idle", Step::Settle);
      if (step_ == Step::Settle) {  // a shift lands half a tick before its tick: no rounding moves it
        until_s_ = next_on_grid(now_s + kSettleS);
        if (cal_shift_ticks_ > 0) until_s_ += (cal_shift_ticks_ - 0.5) * tick_s_;
      }
      return s;
    }
    case Step::Settle:
      if (now_s < until_s_) return Status::Busy;
      step_ = Step::Gyro;  // and $cal on this very tick
      [[fallthrough]];
    case Step::Gyro: return send_and_wait(link, "$cal", Step::WaitIdle);
    case Step::WaitIdle:
      seen_boot_ |= state == kStateBoot;
      if (seen_boot_ && state == kStateIdle) step_ = Step::Zero;
      return Status::Busy;
    case Step::Zero: return send_and_wait(link, "$zero", Step::List);
    case Step::List: return send_and_wait(link, "$$", Step::Done);  // the offsets into console.log
    case Step::Done:
    default: return Status::Done;
  }
}

}  // namespace exo::sim
