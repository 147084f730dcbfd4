#include "lockstep.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

extern "C" {
#include "hal/sim/lockstep_wire.h"
}

namespace exo::sim {
namespace {

constexpr int kConnectTimeoutMs = 10000;
constexpr int kTickTimeoutMs = 10000;  // a firmware tick that takes this long has hung

void put16(std::vector<uint8_t>& b, uint16_t v) {
  b.push_back(uint8_t(v));
  b.push_back(uint8_t(v >> 8));
}
void put32(std::vector<uint8_t>& b, uint32_t v) {
  put16(b, uint16_t(v));
  put16(b, uint16_t(v >> 16));
}

class Reader {
 public:
  explicit Reader(const std::vector<uint8_t>& b) : b_(b) {}
  uint8_t u8() { need(1); return b_[i_++]; }
  uint16_t u16() { need(2); const uint16_t v = uint16_t(b_[i_] | (b_[i_ + 1] << 8)); i_ += 2; return v; }
  uint32_t u32() { const uint32_t lo = u16(); return lo | (uint32_t(u16()) << 16); }
  std::vector<uint8_t> bytes(size_t n) {
    need(n);
    std::vector<uint8_t> v(b_.begin() + i_, b_.begin() + i_ + n);
    i_ += n;
    return v;
  }
  bool done() const { return i_ == b_.size(); }

 private:
  void need(size_t n) const {
    if (i_ + n > b_.size()) throw LockstepError("TICK message truncated");
  }
  const std::vector<uint8_t>& b_;
  size_t i_ = 0;
};

void wait_readable(int fd, int timeout_ms, const char* what) {
  pollfd p{fd, POLLIN, 0};
  int r;
  do r = poll(&p, 1, timeout_ms);
  while (r < 0 && errno == EINTR);
  if (r == 0) throw LockstepError(std::string("timed out waiting for ") + what);
  if (r < 0) throw LockstepError(std::string("poll: ") + std::strerror(errno));
}

void io_all(int fd, uint8_t* buf, size_t len, bool sending) {
  size_t done = 0;
  while (done < len) {
    if (!sending) wait_readable(fd, kTickTimeoutMs, "the firmware");
    const ssize_t n = sending ? send(fd, buf + done, len - done, MSG_NOSIGNAL) : recv(fd, buf + done, len - done, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) throw LockstepError("the firmware closed the socket (exited?)");
    if (n < 0) throw LockstepError(std::string("socket: ") + std::strerror(errno));
    done += size_t(n);
  }
}

}  // namespace

std::vector<uint8_t> encode_world(const WorldMsg& w) {
  std::vector<uint8_t> b;
  b.reserve(64 + w.uart_rx.size() + 140 * w.devices.size());
  put32(b, uint32_t(w.now_us));
  put32(b, uint32_t(w.now_us >> 32));
  put16(b, w.ticks_elapsed);
  b.push_back(w.quit ? 1 : 0);
  if (w.uart_rx.size() > LOCKSTEP_MAX_UART) throw LockstepError("too many UART bytes for one tick");
  put16(b, uint16_t(w.uart_rx.size()));
  b.insert(b.end(), w.uart_rx.begin(), w.uart_rx.end());
  if (w.devices.size() > LOCKSTEP_MAX_DEVICES) throw LockstepError("too many devices");
  b.push_back(uint8_t(w.devices.size()));
  for (const DeviceImage& d : w.devices) {
    if (d.image.size() > LOCKSTEP_MAX_IMAGE) throw LockstepError("device image too large");
    b.insert(b.end(), {d.kind, d.addr, d.channel, d.flags});
    put16(b, uint16_t(d.image.size()));
    b.insert(b.end(), d.image.begin(), d.image.end());
  }
  return b;
}

TickMsg decode_tick(const std::vector<uint8_t>& payload) {
  Reader r(payload);
  TickMsg t;
  for (auto& d : t.duty) d = r.u16();
  t.pwm_freq_hz = r.u16();
  t.tick_rate_hz = r.u16();
  t.uart_rx_cap = r.u16();
  t.uart_tx = r.bytes(r.u16());
  const uint16_t n = r.u16();
  for (uint16_t i = 0; i < n; ++i) {
    DeviceWrite w;
    w.device = r.u8();
    w.at_us = r.u16();
    w.bytes = r.bytes(r.u8());
    t.writes.push_back(std::move(w));
  }
  t.i2c_transactions = r.u32();
  if (!r.done()) throw LockstepError("TICK message has trailing bytes");
  return t;
}

LockstepServer::LockstepServer(const std::string& socket_path, const std::string& firmware,
                               const std::string& log_path)
    : path_(socket_path) {
  sockaddr_un sa{};
  if (socket_path.size() >= sizeof sa.sun_path) throw LockstepError("socket path too long: " + socket_path);
  sa.sun_family = AF_UNIX;
  std::memcpy(sa.sun_path, socket_path.c_str(), socket_path.size() + 1);
  ::unlink(socket_path.c_str());
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0 || ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 ||
      ::listen(listen_fd_, 1) != 0)
    throw LockstepError("cannot listen on " + socket_path + ": " + std::strerror(errno));
  if (::access(firmware.c_str(), X_OK) != 0) throw LockstepError("firmware not found: " + firmware);

  child_ = ::fork();
  if (child_ < 0) throw LockstepError("fork failed");
  if (child_ == 0) {
    const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) {
      ::dup2(log, 1);
      ::dup2(log, 2);
    }
    ::setenv("EXO_SIM_SOCKET", socket_path.c_str(), 1);
    ::execl(firmware.c_str(), firmware.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  wait_readable(listen_fd_, kConnectTimeoutMs, "the firmware to connect");
  fd_ = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd_ < 0) throw LockstepError(std::string("accept: ") + std::strerror(errno));
  const std::vector<uint8_t> hello = recv_msg(LOCKSTEP_MSG_HELLO);
  Reader r(hello);
  if (r.u32() != LOCKSTEP_MAGIC || r.u16() != LOCKSTEP_VERSION)
    throw LockstepError("the firmware speaks another lock-step protocol version");
}

LockstepServer::~LockstepServer() {
  if (fd_ >= 0) ::close(fd_);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  if (child_ > 0) {
    ::kill(child_, SIGKILL);
    ::waitpid(child_, nullptr, 0);
  }
  ::unlink(path_.c_str());
}

void LockstepServer::send_msg(uint8_t type, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> head;
  put32(head, uint32_t(payload.size()));
  head.push_back(type);
  io_all(fd_, head.data(), head.size(), true);
  io_all(fd_, const_cast<uint8_t*>(payload.data()), payload.size(), true);
}

std::vector<uint8_t> LockstepServer::recv_msg(uint8_t want_type) {
  uint8_t head[5];
  io_all(fd_, head, sizeof head, false);
  const uint32_t len = head[0] | (head[1] << 8) | (head[2] << 16) | (uint32_t(head[3]) << 24);
  if (head[4] != want_type || len > 65536)
    throw LockstepError("unexpected message " + std::to_string(head[4]) + " from the firmware");
  std::vector<uint8_t> payload(len);
  if (len) io_all(fd_, payload.data(), len, false);
  return payload;
}

void LockstepServer::send_world(const WorldMsg& w) { send_msg(LOCKSTEP_MSG_WORLD, encode_world(w)); }

TickMsg LockstepServer::recv_tick() { return decode_tick(recv_msg(LOCKSTEP_MSG_TICK)); }

int LockstepServer::finish(WorldMsg last) {
  last.quit = true;
  try {
    send_world(last);
  } catch (const LockstepError&) {
    // already gone: reap below
  }
  int status = -1;
  for (int i = 0; i < 200 && child_ > 0; ++i) {  // up to 2 s to exit(0) by itself
    const pid_t r = ::waitpid(child_, &status, WNOHANG);
    if (r == child_) {
      child_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    ::usleep(10000);
  }
  return -1;
}

}  // namespace exo::sim
