// The virtual bench: the plant (finger dynamics + pneumatics) wired to the register-level
// device models of host_sim/bench (TCA9548A, four MPU6050, three MPRLS) with datasheet noise,
// offsets and drift, and the faults of a run. It answers the lock-step exchange: the
// firmware's outputs of one tick in, the world one control period later out.
//
// IMU frames: on every link x points along the link (distal), y towards flexion, z along the
// flexion axis; the base IMU is fixed to the hand. Gyro z = the link's absolute angular rate;
// the accelerometer reads the specific force (a - g) of the link's centre in that frame; both
// are the means over the control tick the inputs hold for.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "faults.hpp"
#include "lockstep.hpp"
#include "plant.hpp"

extern "C" {
#include "bench_rig.h"
}

namespace exo::sim {

struct SensorNoise {
  double gyro_density, gyro_offset_max, gyro_drift, accel_density, pressure_pa;
  Eigen::Vector3d accel_offset_max;
  static SensorNoise from_params(const Params& p);
};

struct FaultEvent {
  FaultSpec spec;
  bool fired = false;
};

class World {
 public:
  World(const Params& params, std::shared_ptr<const plant::Statics> statics, uint64_t seed);

  // Starts at rest: the plant at its rest pose, chambers at ambient, time 0.
  void reset();
  void schedule(const FaultSpec& f) { faults_.push_back({f, false}); }
  // The firmware's outputs for the tick that started at now_us(): valve drive and device writes.
  void apply(const TickMsg& tick);
  // One control period: plant, faults due, sensor inputs, device models.
  void advance(double dt_s);
  WorldMsg message(std::vector<uint8_t> uart_rx) const;

  uint64_t now_us() const { return now_us_; }
  double now_s() const { return now_us_ * 1e-6; }
  const plant::Plant& plant() const { return plant_; }
  plant::Plant& plant() { return plant_; }
  const plant::ValveDrive& drive() const { return drive_; }
  const std::vector<FaultEvent>& faults() const { return faults_; }
  // For the tests: the bench models and the gyro offsets drawn for the seed.
  const bench_rig_t& rig() const { return rig_; }
  const Eigen::Matrix<double, 4, 3>& gyro_offsets() const { return gyro_offset_; }

 private:
  void fire_due_faults();
  void fire(const FaultSpec& f);
  bench_faults_t* device_faults(const std::string& name);
  void set_sensor_inputs(double dt_s, const Eigen::Vector3d& q_before);

  plant::Plant plant_;
  SensorNoise noise_;
  std::mt19937_64 rng_;
  bench_rig_t rig_;
  plant::ValveDrive drive_;
  std::vector<FaultEvent> faults_;
  Eigen::Matrix<double, 4, 3> gyro_offset_, accel_offset_;
  Eigen::Vector3d accel_rates_ = Eigen::Vector3d::Zero();  // the joint rates the accelerometers last read
  uint64_t now_us_ = 0;
};

}  // namespace exo::sim
