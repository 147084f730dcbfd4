#include "session.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "accel_cal_routine.hpp"
#include "exo_model.hpp"
#include "feedforward.hpp"
#include "pairing.hpp"
#include "param_vec3.hpp"
#include "pc_link.hpp"
#include "pty_link.hpp"
#include "twin_statics.hpp"
#include "world.hpp"

namespace exo::sim {
namespace {

using plant::param_vec3;

constexpr int kStateIdle = 1, kStateRun = 2, kStateFault = 3;
constexpr double kBootTimeoutS = 10.0;
constexpr double kPrimeTimeoutS = 2.0;  // the first knots in the device's buffer, from REF_RESET
constexpr double kVentedPa = 5000.0;

struct Knot {
  reference_knot_t ref;
  Eigen::Vector3d q, pose;
  double traj_t;  // time on the trajectory, < 0 in the lead-in
};

// Min-jerk in joint space from q_from to q_to over t_move (held after it).
traj::Knot min_jerk(const traj::FingerGeometry& geo, const Eigen::Vector3d& q_from, const Eigen::Vector3d& q_to,
                    double t, double t_move) {
  const double tau = t_move > 0.0 ? std::min(1.0, t / t_move) : 1.0;
  const double b = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
  const double bd = t_move > 0.0 && tau < 1.0 ? 30 * tau * tau * (1 - tau) * (1 - tau) / t_move : 0.0;
  const double bdd = t_move > 0.0 && tau < 1.0 ? 60 * tau * (1 - tau) * (1 - 2 * tau) / (t_move * t_move) : 0.0;
  const Eigen::Vector3d dq = q_to - q_from;
  traj::Knot k;
  k.q = q_from + b * dq;
  k.qd = bd * dq;
  k.qdd = bdd * dq;
  k.pose = traj::pose_of(geo, k.q);
  return k;
}

reference_knot_t to_ref(const traj::Knot& k, FeedForward& ff, double t) {
  reference_knot_t r{};
  r.t_s = float(t);
  const Eigen::Vector3d tau_ff = ff.segment_torques(k.q, k.qd, k.qdd);
  for (int i = 0; i < 3; ++i) {
    r.q_d[i] = float(k.q[i]);
    r.qd_d[i] = float(k.qd[i]);
    r.qdd_d[i] = float(k.qdd[i]);
    r.tau_ff[i] = float(tau_ff[i]);  // the firmware adds it only with $feedforward=1
  }
  return r;
}

// The accelerometer calibration's sweep: rest -> pose -> rest (min-jerk, move_s each way), a
// hold at the pose and at the end.
std::vector<reference_knot_t> make_sweep(const traj::FingerGeometry& geo, FeedForward& ff, const Eigen::Vector3d& rest,
                                         const Eigen::Vector3d& pose, double move_s, double dt) {
  const double hold_s = 0.5 * move_s;
  const int n = int(std::llround((2.0 * move_s + 2.0 * hold_s) / dt));
  std::vector<reference_knot_t> out(n + 1);
  for (int s = 0; s <= n; ++s) {
    const double t = s * dt;
    const traj::Knot k = t < move_s + hold_s ? min_jerk(geo, rest, pose, t, move_s)
                                             : min_jerk(geo, pose, rest, t - move_s - hold_s, move_s);
    out[s] = to_ref(k, ff, t);
  }
  return out;
}

// Rest -> start in 3/4 of the lead-in (min-jerk in joint space), then hold.
std::vector<Knot> make_knots(const traj::Trajectory& tr, FeedForward& ff, const Eigen::Vector3d& q_from,
                             double lead_s, double duration_s, double dt) {
  const int n = int(std::llround((lead_s + duration_s) / dt));
  const traj::Knot start = tr.at(0.0);
  const double t_move = 0.75 * lead_s;
  std::vector<Knot> knots(n + 1);
  for (int s = 0; s <= n; ++s) {
    const double t = s * dt;
    const traj::Knot k = t < lead_s ? min_jerk(tr.geometry(), q_from, start.q, t, t_move) : tr.at(t - lead_s);
    Knot& out = knots[s];
    out.q = k.q;
    out.pose = k.pose;
    out.traj_t = t - lead_s;
    out.ref = to_ref(k, ff, t);
  }
  return knots;
}

Eigen::Vector3d vec(const float* f) { return Eigen::Vector3d(f[0], f[1], f[2]); }

// The knot whose q_d the firmware reported, searched near the expected index.
// The knot the firmware reports holding: the firmware takes one knot a control step and never
// goes back, so it lies between the last one matched and a few past the ticks run (a firmware
// that overran lags the tick count: an image that cannot keep 200 Hz is still matched).
int match_knot(const std::vector<Knot>& knots, const Eigen::Vector3d& q_d, int last, int ticks) {
  int best = -1;
  double best_err = 1e9;
  for (int s = std::max(0, last); s <= std::min<int>(knots.size() - 1, ticks + 8); ++s) {
    const double e = (knots[s].q - q_d).squaredNorm();
    if (e < best_err) {
      best_err = e;
      best = s;
    }
  }
  return best_err < 1e-8 ? best : -1;  // float rounding of q_d only
}

// The world's state at every tick of the run (the session loop's iteration k: index k).
struct WorldHistory {
  std::vector<uint64_t> t_us;
  std::vector<Eigen::Vector3d> q, p_pa;
  void record(const World& w) {
    t_us.push_back(w.now_us());
    q.push_back(w.plant().state().q);
    p_pa.push_back(w.plant().gauge_pa());
  }
};

// Each row beside the world's state at the tick its frame's step measured (pairing.hpp),
// replacing the state at the frame's arrival.
void pair_rows(RunResult& res, const std::vector<FrameArrival>& arrivals, const WorldHistory& h,
               const traj::FingerGeometry& geo) {
  if (res.rows.empty()) return;
  res.clock_offset_us = clock_offset_us(arrivals, h.t_us);
  const std::vector<size_t> ticks = sample_ticks(arrivals, h.t_us, res.clock_offset_us);
  for (size_t i = 0; i < res.rows.size(); ++i) {
    const size_t k = ticks[i], late = arrivals[i].end_tick - k;
    Row& r = res.rows[i];
    r.t_s = h.t_us[k] * 1e-6;
    r.q = h.q[k];
    r.pose = traj::pose_of(geo, r.q);
    r.p_pa = h.p_pa[k];
    if (res.frames_late_by.size() <= late) res.frames_late_by.resize(late + 1);
    ++res.frames_late_by[late];
  }
}

enum class Phase { Boot, Configure, Calibrate, CalibrateRefused, ResetRefs, Prime, Start, Run, Drain };
// A command refused during the calibration because the firmware had just faulted: its
// telemetry shows the FAULT within a few telemetry periods.
constexpr double kFaultReportGraceS = 0.5;

}  // namespace

RunResult run_session(const RunOptions& opt, const Params& params_in) {
  Params params = params_in;
  for (const std::string& s : opt.sets) params.apply_override(s);
  const traj::Trajectory tr = opt.trajectory == "paper" && opt.duration_s > 0.0
                                  ? traj::Trajectory::paper(params, opt.duration_s)
                                  : traj::Trajectory::load(opt.trajectory, params);
  RunResult res;
  res.trajectory_name = tr.name();
  res.duration_s = opt.duration_s > 0.0 ? std::min(opt.duration_s, tr.duration()) : tr.duration();
  res.lead_in_s = opt.lead_in_s;
  res.law = opt.law >= 0 ? opt.law : int(params.scalar("controller.law"));
  res.feedforward = opt.feedforward >= 0 ? opt.feedforward : int(params.scalar("controller.feedforward"));

  World world(params, std::make_shared<plant::TwinStatics>(params), opt.seed);
  for (const FaultSpec& f : opt.faults) {
    world.schedule(f);
    res.faults.push_back({f});
  }
  std::unique_ptr<PtyLink> pty;
  if (!opt.pty_link.empty()) pty = std::make_unique<PtyLink>(opt.pty_link);

  const std::string sock = opt.out_dir + "/lockstep.sock";
  LockstepServer server(sock, opt.firmware, opt.out_dir + "/firmware.log");
  server.send_world(world.message({}));

  FeedForward ff(params);
  PcLink link;
  Phase phase = Phase::Boot;
  // The bench routine: zero the mounting offsets with the finger straight (its rest pose here),
  // then the law and feed-forward, as an operator types them on the console.
  std::vector<std::string> config = {"$zero", "$law=" + std::to_string(res.law),
                                     "$feedforward=" + std::to_string(res.feedforward)};
  config.insert(config.end(), opt.console.begin(), opt.console.end());
  size_t config_next = 0;
  std::unique_ptr<AccelCalRoutine> accel_cal;
  int fw_state = 0;
  Eigen::Vector3d q_fw = Eigen::Vector3d::Zero();
  res.accel_cal = opt.accel_cal ? "failed" : "off";
  std::vector<Knot> knots;
  WorldHistory history;
  std::vector<FrameArrival> arrivals;  // one per row
  int next_send = 0, run_ticks = 0, last_knot = 0;
  double end_s = 0.0, refused_s = 0.0, primed_by_s = 0.0;
  bool fw_fault_seen = false;
  const double default_tick = 1.0 / params.scalar_or("loop.rate_hz", 200.0);
  const auto wall0 = std::chrono::steady_clock::now();
  // The trajectory's knots as far as the device's credit allows.
  const auto stream_knots = [&] {
    while (next_send < int(knots.size()) && link.try_send_knot(uint16_t(next_send), knots[next_send].ref))
      ++next_send;
  };

  for (;;) {
    const TickMsg tick = server.recv_tick();
    ++res.ticks;
    const double dt = tick.tick_rate_hz ? 1.0 / tick.tick_rate_hz : default_tick;
    res.tick_s = dt;
    link.receive(tick.uart_tx);
    if (pty) {
      pty->write(tick.uart_tx);
      link.forward(pty->read());
    }
    const double now = world.now_s();
    const plant::PlantState& st = world.plant().state();
    history.record(world);

    for (const ReceivedTelemetry& received : link.take_telemetry()) {
      const msg_telemetry_t& t = received.msg;
      arrivals.push_back(received.arrival);
      Row r;
      r.t_s = r.arrived_s = now;  // t_s, q, pose, p_pa: at the frame's own tick after the run (pair_rows)
      r.t_us = t.t_us;
      r.state = t.state;
      r.fault = t.fault;
      r.q = st.q;
      r.q_fw = vec(t.q);
      r.q_d = vec(t.q_d);
      r.pose = traj::pose_of(tr.geometry(), st.q);
      r.pose_d = traj::pose_of(tr.geometry(), r.q_d);
      r.p_pa = world.plant().gauge_pa();
      r.p_fw_pa = vec(t.p_pa);
      std::copy(t.duty, t.duty + 6, r.duty.begin());
      r.loop_us = t.loop_us;
      r.ref_free = t.ref_free;
      if (!knots.empty() && t.state == kStateRun) {
        const int s = match_knot(knots, r.q_d, last_knot, run_ticks);
        if (s >= 0) {
          last_knot = s;
          r.knot_t_s = knots[s].traj_t;
          r.q_d = knots[s].q;
          r.pose_d = knots[s].pose;
        }
      }
      res.final_state = fw_state = t.state;
      q_fw = r.q_fw;
      if (t.state == kStateRun && phase == Phase::Run) res.max_p_pa = res.max_p_pa.cwiseMax(r.p_pa);
      if (t.state == kStateFault && !fw_fault_seen) {
        // a fault counts once the world fired it (at its tick: now == t_s in exact arithmetic only)
        for (size_t i = 0; i < res.faults.size(); ++i)
          if (FaultOutcome& f = res.faults[i]; f.firmware_fault_s < 0.0 && world.faults()[i].fired) {
            f.firmware_fault_s = now;
            f.fault_code = t.fault;
          }
        fw_fault_seen = true;
      }
      if (phase == Phase::Boot && t.state == kStateIdle) {
        if (opt.accel_cal)
          accel_cal = std::make_unique<AccelCalRoutine>(
              make_sweep(tr.geometry(), ff, r.q_fw, param_vec3(params, "sensors.accel_cal_pose_rad"),
                         params.scalar("sensors.accel_cal_move_s"), dt),
              dt);
        else
          knots = make_knots(tr, ff, r.q_fw, opt.lead_in_s, res.duration_s, dt);
        phase = Phase::Configure;
      }
      res.rows.push_back(r);
    }

    if (fw_fault_seen)
      for (FaultOutcome& f : res.faults)
        if (f.firmware_fault_s >= 0.0) {
          for (int i = 0; i < 3; ++i) f.inflate_after_fault |= tick.duty[i] > 0;
          if (f.vented_s < 0.0 && world.plant().gauge_pa().maxCoeff() < kVentedPa) f.vented_s = now;
        }

    switch (phase) {
      case Phase::Boot:
        if (now > kBootTimeoutS) throw SessionError("the firmware never reported IDLE in its telemetry");
        break;
      case Phase::Configure:
        if (auto reply = link.take_reply(); reply && *reply != "ok")
          throw SessionError("firmware refused '" + config[config_next - 1] + "': " + *reply);
        if (link.awaiting_reply() || now < opt.start_at_s) break;
        if (config_next < config.size()) {
          link.send_line(config[config_next++]);
        } else if (accel_cal) {
          phase = Phase::Calibrate;
        } else {
          link.send_ref_reset();
          phase = Phase::ResetRefs;
        }
        break;
      case Phase::Calibrate:
        switch (accel_cal->step(link, now, fw_state)) {
          case AccelCalRoutine::Status::Busy: break;
          case AccelCalRoutine::Status::Done:
            res.accel_cal = accel_cal->fitted() ? "fitted" : "refused";
            knots = make_knots(tr, ff, q_fw, opt.lead_in_s, res.duration_s, dt);
            link.send_ref_reset();
            phase = Phase::ResetRefs;
            break;
          case AccelCalRoutine::Status::Failed:
            refused_s = now;
            phase = Phase::CalibrateRefused;
            break;
        }
        if (phase != Phase::CalibrateRefused) break;
        [[fallthrough]];
      case Phase::CalibrateRefused:
        if (fw_state == kStateFault) {
          // A fault during the calibration: the run's time still passes (as a run that faulted
          // goes on to its end), then the session ends.
          phase = Phase::Drain;
          end_s = now + opt.lead_in_s + res.duration_s + opt.tail_s;
        } else if (now - refused_s > kFaultReportGraceS) {
          throw SessionError(accel_cal->why());
        }
        break;
      case Phase::Drain: break;
      case Phase::ResetRefs:
        // The buffer primed before $run, as pc_bridge streams, so the first RUN step takes knot 0
        // however slow the line (at 250000 baud the AVR image took $run before its knots and
        // held the pose for a few ticks: its trajectory ran those ticks behind the native one's).
        if (link.have_flow() && link.flow().next_seq == 0) {
          stream_knots();
          primed_by_s = now + kPrimeTimeoutS;
          phase = Phase::Prime;
        }
        break;
      case Phase::Prime:
        // $run once the device holds the knots (its FLOW says so) and not before run_at_s: two
        // builds given the same run_at_s start the trajectory on the same tick of the world.
        if (link.flow().next_seq != uint16_t(next_send)) {
          if (now > primed_by_s)
            throw SessionError("the firmware took " + std::to_string(link.flow().next_seq) + " of the first " +
                               std::to_string(next_send) + " knots within " + std::to_string(kPrimeTimeoutS) + " s");
        } else if (now >= opt.run_at_s) {
          link.send_line("$run");
          res.run_start_s = now;
          phase = Phase::Start;
        }
        break;
      case Phase::Start:
        if (auto reply = link.take_reply()) {
          if (*reply != "ok") throw SessionError("firmware refused $run: " + *reply);
          phase = Phase::Run;
          end_s = now + opt.lead_in_s + res.duration_s + opt.tail_s;
        }
        break;
      case Phase::Run:
        ++run_ticks;
        break;
    }
    if (phase == Phase::Start || phase == Phase::Run) stream_knots();

    world.apply(tick);
    world.advance(dt);
    if ((phase == Phase::Run || phase == Phase::Drain) && world.now_s() >= end_s) break;
    if (opt.realtime > 0.0)
      std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(world.now_s() / opt.realtime));
    server.send_world(world.message(link.transmit(tick.uart_rx_cap)));
  }
  res.virtual_s = world.now_s();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.firmware_exit = server.finish(world.message({}));
  res.console = link.console_log();
  pair_rows(res, arrivals, history, tr.geometry());
  return res;
}

}  // namespace exo::sim
