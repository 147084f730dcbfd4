// The firmware's UART as a pseudo-terminal, so that pc_bridge (or a terminal) can attach to a
// running simulation: `--pty-link PATH` makes PATH a symlink to the pty's slave side.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace exo::sim {

class PtyLink {
 public:
  explicit PtyLink(const std::string& link_path);  // throws std::runtime_error
  ~PtyLink();
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;
  void write(const std::vector<uint8_t>& bytes);  // never blocks; drops what does not fit
  std::vector<uint8_t> read();                    // what the other side sent, never blocks

 private:
  int master_ = -1;
  std::string link_;
};

}  // namespace exo::sim
