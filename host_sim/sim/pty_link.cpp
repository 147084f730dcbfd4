#include "pty_link.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace exo::sim {

PtyLink::PtyLink(const std::string& link_path) : link_(link_path) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error(std::string("pseudo-terminal: ") + std::strerror(errno));
  const char* slave = ::ptsname(master_);
  termios t{};
  const int s = ::open(slave, O_RDWR | O_NOCTTY);
  if (s >= 0) {  // raw bytes: the link carries binary frames
    if (::tcgetattr(s, &t) == 0) {
      ::cfmakeraw(&t);
      ::tcsetattr(s, TCSANOW, &t);
    }
    ::close(s);
  }
  ::unlink(link_path.c_str());
  if (::symlink(slave, link_path.c_str()) != 0)
    throw std::runtime_error("cannot link " + link_path + " -> " + slave + ": " + std::strerror(errno));
}

PtyLink::~PtyLink() {
  if (master_ >= 0) ::close(master_);
  ::unlink(link_.c_str());
}

void PtyLink::write(const std::vector<uint8_t>& bytes) {
  if (!bytes.empty()) (void)!::write(master_, bytes.data(), bytes.size());
}

std::vector<uint8_t> PtyLink::read() {
  std::vector<uint8_t> v(4096);
  const ssize_t n = ::read(master_, v.data(), v.size());
  v.resize(n > 0 ? size_t(n) : 0);
  return v;
}

}  // namespace exo::sim
