// One host-in-the-loop run: starts the native firmware under the lock-step server, plays the
// PC on its serial link (settings, reference stream with flow control), steps the world, and
// records what happened (telemetry rows with the plant's true state, fault responses).
#pragma once

#include <string>
#include <vector>

#include "faults.hpp"
#include "params.hpp"
#include "trajectory.hpp"

namespace exo::sim {

struct RunOptions {
  std::string trajectory = "paper";
  double duration_s = 0.0;  // 0: the trajectory's own
  uint64_t seed = 1;
  int law = -1;             // -1: the parameter file's controller.law
  int feedforward = -1;     // -1: controller.feedforward
  std::vector<std::string> sets;     // world parameters (plant, pneumatics, sensors)
  std::vector<std::string> console;  // extra console lines for the firmware ($name=value)
  std::vector<FaultSpec> faults;
  double realtime = 0.0;    // 0: as fast as possible; X: X times real time
  double lead_in_s = 2.0;   // rest -> start pose (min-jerk) and hold, before the trajectory
  // Two builds' runs on one clock: the PC's first line ($zero) not before start_at_s, $run not
  // before run_at_s (virtual time; 0: as soon as the firmware is ready).
  double start_at_s = 0.0, run_at_s = 0.0;
  double tail_s = 0.5;      // after the last knot
  std::string out_dir;
  std::string firmware;
  std::string pty_link;     // symlink to a pseudo-terminal on the firmware's UART
  bool accel_cal = true;    // the accelerometer calibration sweep before the run ($acal)
};

// One telemetry frame beside the world's state at the tick its step measured (pairing.hpp):
// t_s, q, pose and p_pa are the world's at that tick, arrived_s when the frame was complete.
struct Row {
  double t_s = 0.0, knot_t_s = -1.0;  // knot_t_s: time on the trajectory (-1: none)
  double arrived_s = 0.0;
  uint32_t t_us = 0;                  // the frame's own time stamp (firmware clock)
  int state = 0, fault = 0;
  Eigen::Vector3d q, q_d, q_fw, pose, pose_d, p_pa, p_fw_pa;
  std::array<uint16_t, 6> duty{};
  uint16_t loop_us = 0, ref_free = 0;
};

struct FaultOutcome {
  FaultSpec spec;
  double firmware_fault_s = -1.0;  // first telemetry in FAULT after the injection
  int fault_code = 0;
  double vented_s = -1.0;          // every chamber below 5 kPa (after the FAULT was seen)
  bool inflate_after_fault = false;
};

struct RunResult {
  std::vector<Row> rows;
  std::vector<FaultOutcome> faults;
  std::vector<std::string> console;
  double wall_s = 0.0, virtual_s = 0.0;
  uint64_t ticks = 0;
  int final_state = 0;
  int firmware_exit = 0;
  Eigen::Vector3d max_p_pa = Eigen::Vector3d::Zero();
  std::string trajectory_name;
  int law = 0, feedforward = 0;
  double lead_in_s = 0.0, duration_s = 0.0, tick_s = 0.0;
  double run_start_s = -1.0;  // when $run was sent (-1: never)
  std::string accel_cal;  // off, fitted, refused (old offsets kept), failed (a fault stopped it)
  int64_t clock_offset_us = 0;      // firmware clock minus the world's (pairing.hpp)
  std::vector<int> frames_late_by;  // [n]: frames complete n ticks after the tick they measured
};

class SessionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

RunResult run_session(const RunOptions& opt, const Params& params);

}  // namespace exo::sim
