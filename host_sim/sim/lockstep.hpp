// The world's side of the lock-step protocol (firmware/hal/sim/lockstep_wire.h): a Unix socket
// server that starts the native firmware, then trades one TICK for one WORLD per control tick.
// The firmware blocks in hal_tick_wait() until the WORLD arrives, so host_sim owns virtual time.
#pragma once

#include <sys/types.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::sim {

class LockstepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DeviceWrite {
  uint8_t device = 0;  // index into the WORLD's device list
  uint16_t at_us = 0;  // when, in microseconds after the tick's start
  std::vector<uint8_t> bytes;
};

struct TickMsg {
  std::array<uint16_t, 6> duty{};
  uint16_t pwm_freq_hz = 0;
  uint16_t tick_rate_hz = 0;
  uint16_t uart_rx_cap = 0;
  std::vector<uint8_t> uart_tx;
  std::vector<DeviceWrite> writes;
  uint32_t i2c_transactions = 0;
};

struct DeviceImage {
  uint8_t kind = 0, addr = 0, channel = 0, flags = 0;
  std::vector<uint8_t> image;
};

struct WorldMsg {
  uint64_t now_us = 0;
  uint16_t ticks_elapsed = 1;
  bool quit = false;
  std::vector<uint8_t> uart_rx;
  std::vector<DeviceImage> devices;
};

std::vector<uint8_t> encode_world(const WorldMsg& w);
TickMsg decode_tick(const std::vector<uint8_t>& payload);  // throws LockstepError

class LockstepServer {
 public:
  // Listens on socket_path, starts `firmware` with $EXO_SIM_SOCKET set, and waits (bounded)
  // for its HELLO. The firmware's stdout/stderr go to log_path.
  LockstepServer(const std::string& socket_path, const std::string& firmware,
                 const std::string& log_path);
  ~LockstepServer();
  LockstepServer(const LockstepServer&) = delete;
  LockstepServer& operator=(const LockstepServer&) = delete;

  void send_world(const WorldMsg& w);
  // The next TICK; throws LockstepError when the firmware died or spoke out of turn.
  TickMsg recv_tick();
  // Sends a final WORLD with quit set and reaps the firmware; returns its exit status.
  int finish(WorldMsg last);

 private:
  void send_msg(uint8_t type, const std::vector<uint8_t>& payload);
  std::vector<uint8_t> recv_msg(uint8_t want_type);
  std::string path_;
  int listen_fd_ = -1, fd_ = -1;
  pid_t child_ = -1;
};

}  // namespace exo::sim
