#include "world.hpp"

#include <cmath>

#include "param_vec3.hpp"

extern "C" {
#include "hal/sim/lockstep_wire.h"
}

namespace exo::sim {

using plant::param_vec3;

namespace {

uint8_t lockstep_flags(const bench_faults_t& f) {
  return uint8_t((f.absent ? LOCKSTEP_DEV_ABSENT : 0) | (f.data_nack ? LOCKSTEP_DEV_DATA_NACK : 0) |
                 (f.held_low ? LOCKSTEP_DEV_HELD_LOW : 0));
}

}  // namespace

SensorNoise SensorNoise::from_params(const Params& p) {
  SensorNoise n;
  n.gyro_density = p.scalar("plant.gyro_noise_rad_per_s_per_rthz");
  n.gyro_offset_max = p.scalar("plant.gyro_offset_max_rad_per_s");
  n.gyro_drift = p.scalar("plant.gyro_drift_rad_per_s_per_rts");
  n.accel_density = p.scalar("plant.accel_noise_m_per_s2_per_rthz");
  n.accel_offset_max = param_vec3(p, "plant.accel_offset_max_m_per_s2");
  n.pressure_pa = p.scalar("plant.pressure_noise_pa");
  return n;
}

World::World(const Params& params, std::shared_ptr<const plant::Statics> statics, uint64_t seed)
    : plant_(params, std::move(statics)), noise_(SensorNoise::from_params(params)), rng_(seed) {
  reset();
}

void World::reset() {
  plant_.reset(plant_.rest_pose());
  bench_rig_init(&rig_);
  drive_ = plant::ValveDrive{};
  now_us_ = 0;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 4; ++i)
    for (int a = 0; a < 3; ++a) {
      gyro_offset_(i, a) = noise_.gyro_offset_max * u(rng_);
      accel_offset_(i, a) = noise_.accel_offset_max[a] * u(rng_);
    }
  set_sensor_inputs(0.0, plant_.state().q);
  bench_rig_advance(&rig_, 0);
}

void World::apply(const TickMsg& tick) {
  drive_.duty = tick.duty;
  drive_.freq_hz = tick.pwm_freq_hz;
  for (const DeviceWrite& w : tick.writes) {
    const uint64_t at = now_us_ + w.at_us;
    if (w.device == 0) {  // the multiplexer (the backend routes; keep the bench in step)
      if (!w.bytes.empty()) rig_.bus.mux_control = w.bytes.back();
      continue;
    }
    if (w.device > rig_.bus.device_count) throw LockstepError("write to an unknown device");
    bench_device_t& d = rig_.bus.devices[w.device - 1];
    d.write(d.model, w.bytes.data(), uint8_t(w.bytes.size()), at);
  }
}

void World::set_sensor_inputs(double dt_s, const Eigen::Vector3d& q_before) {
  std::normal_distribution<double> n(0.0, 1.0);
  // white noise band-limited to the rate the inputs are refreshed at (the control tick)
  const double band = dt_s > 0.0 ? std::sqrt(0.5 / dt_s) : 0.0;
  const plant::PlantState& s = plant_.state();
  const Eigen::Vector2d g = plant_.body().gravity_m_per_s2;
  // The inputs hold for the whole tick while the models sample them: the gyros get the mean
  // rate over the tick, so what they integrate is exactly how far each link turned.
  const Eigen::Vector3d rate_mean = dt_s > 0.0 ? Eigen::Vector3d((s.q - q_before) / dt_s) : s.qd;
  // The joint rates the accelerometers take the links' velocities from: the dynamic plant's own;
  // the quasi-static plant jumps to each new balance within one plant step, so its qd is that
  // step's jump, and the tick's mean rate (what the gyros report) stands for it.
  const Eigen::Vector3d accel_rates = plant_.dynamics_on() ? s.qd : rate_mean;
  for (int i = 0; i < BENCH_IMUS; ++i) {
    double phi = 0.0, rate = 0.0;
    Eigen::Vector2d a = Eigen::Vector2d::Zero();
    if (i > 0) {
      const int link = i - 1;
      phi = s.q.head(i).sum();
      rate = rate_mean.head(i).sum();
      // The mean over the tick, as for the gyros: the plant's end-of-step acceleration rings
      // with every valve pulse, and one sample of it a tick, in step with the PWM, aliases.
      a = dt_s > 0.0 ? Eigen::Vector2d((plant::com_velocity(plant_.body(), s.q, accel_rates, link) -
                                        plant::com_velocity(plant_.body(), q_before, accel_rates_, link)) /
                                       dt_s)
                     : plant::com_acceleration(plant_.body(), s.q, s.qd, s.qdd, link);
    }
    const Eigen::Vector2d f = a - g;  // specific force, base frame
    const double c = std::cos(phi), sn = std::sin(phi);
    const Eigen::Vector3d f_sensor(c * f[0] + sn * f[1], -sn * f[0] + c * f[1], 0.0);
    const Eigen::Vector3d w_sensor(0.0, 0.0, rate);
    mpu6050_model_t& m = rig_.imu[i];
    for (int ax = 0; ax < 3; ++ax) {
      gyro_offset_(i, ax) += noise_.gyro_drift * std::sqrt(dt_s) * n(rng_);
      m.gyro_rad_s[ax] = w_sensor[ax] + gyro_offset_(i, ax) + noise_.gyro_density * band * n(rng_);
      m.accel_m_s2[ax] = f_sensor[ax] + accel_offset_(i, ax) + noise_.accel_density * band * n(rng_);
    }
    m.temp_c = 25.0;
  }
  const Eigen::Vector3d p = plant_.gauge_pa();
  for (int i = 0; i < BENCH_PRS; ++i) rig_.prs[i].pressure_pa = p[i] + noise_.pressure_pa * n(rng_);
  accel_rates_ = accel_rates;
}

void World::advance(double dt_s) {
  const Eigen::Vector3d q_before = plant_.state().q;
  plant_.advance(dt_s, drive_);
  now_us_ += uint64_t(std::llround(dt_s * 1e6));
  fire_due_faults();
  set_sensor_inputs(dt_s, q_before);
  bench_rig_advance(&rig_, now_us_);
}

bench_faults_t* World::device_faults(const std::string& name) {
  if (name == "mux") return &rig_.bus.mux_faults;
  if (name.rfind("imu", 0) == 0) return &rig_.imu[name[3] - '0'].faults;
  return &rig_.prs[name[5] - '1'].faults;
}

void World::fire(const FaultSpec& f) {
  if (f.kind == "leak") plant_.pneumatics().set_leak(true);
  else if (f.kind == "supply_loss") plant_.pneumatics().set_supply_lost(true);
  else if (f.kind == "mprls_integrity") rig_.prs[f.target[5] - '1'].integrity_fail = true;
  else {
    bench_faults_t* d = device_faults(f.target);
    if (f.kind == "unplug") d->absent = true;
    else if (f.kind == "nack") d->data_nack = true;
    else if (f.kind == "bus_low") d->held_low = true;
    else if (f.kind == "freeze") d->frozen = true;
  }
}

void World::fire_due_faults() {
  for (FaultEvent& e : faults_)
    if (!e.fired && now_s() >= e.spec.t_s - 1e-9) {
      fire(e.spec);
      e.fired = true;
    }
}

WorldMsg World::message(std::vector<uint8_t> uart_rx) const {
  WorldMsg w;
  w.now_us = now_us_;
  w.uart_rx = std::move(uart_rx);
  DeviceImage mux;
  mux.kind = LOCKSTEP_KIND_MUX;
  mux.addr = rig_.bus.mux_addr;
  mux.channel = LOCKSTEP_CHANNEL_DIRECT;
  mux.flags = lockstep_flags(rig_.bus.mux_faults);
  w.devices.push_back(mux);
  for (uint8_t i = 0; i < rig_.bus.device_count; ++i) {
    const bench_device_t& d = rig_.bus.devices[i];
    DeviceImage img;
    img.addr = d.addr;
    img.channel = d.channel < 0 ? LOCKSTEP_CHANNEL_DIRECT : uint8_t(d.channel);
    img.flags = lockstep_flags(*d.faults);
    bool is_imu = false;
    for (int k = 0; k < BENCH_IMUS; ++k) {
      const mpu6050_model_t& m = rig_.imu[k];
      if (d.model != &m) continue;
      is_imu = true;
      img.kind = LOCKSTEP_KIND_REGFILE;
      img.image = std::vector<uint8_t>(std::begin(m.regs), std::end(m.regs));
      img.image.at(0x75) = m.who_am_i;
    }
    if (!is_imu) {  // MPRLS: status + 24-bit output, as its read returns them now
      img.kind = LOCKSTEP_KIND_STREAM;
      img.image.resize(4);
      d.read(d.model, img.image.data(), 4, now_us_);
    }
    w.devices.push_back(std::move(img));
  }
  return w;
}

}  // namespace exo::sim
