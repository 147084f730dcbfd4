// host_sim playing the PC on the firmware's serial link (docs/protocol.md): console lines with
// send-response, binary frames both ways (the link's own C codec, firmware/link/frame.h and
// messages.h), and the reference stream under the device's credit-based flow control.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

extern "C" {
#include "link/frame.h"
#include "link/messages.h"
}

#include "pairing.hpp"

namespace exo::sim {

// A telemetry frame and when it came (ticks counted in receive() calls, one per control tick).
struct ReceivedTelemetry {
  msg_telemetry_t msg;
  FrameArrival arrival;
};

class PcLink {
 public:
  PcLink();
  // Bytes the firmware sent during one tick (call it once every tick, with or without bytes).
  void receive(const std::vector<uint8_t>& bytes);
  // Up to cap bytes for the firmware this tick.
  std::vector<uint8_t> transmit(size_t cap);
  // Bytes from elsewhere (a pc_bridge on the pseudo-terminal) to pass on unchanged.
  void forward(const std::vector<uint8_t>& bytes);

  // ---- console: one line at a time, each waits for its ok / error ----
  void send_line(const std::string& line);
  bool awaiting_reply() const { return awaiting_; }
  // The reply to the last line ("ok" or "error:..."), once it came.
  std::optional<std::string> take_reply();
  const std::vector<std::string>& console_log() const { return log_; }

  // ---- frames ----
  void send_ref_reset();
  // Sends knot number `seq` if the device's credit allows; false otherwise.
  bool try_send_knot(uint16_t seq, const reference_knot_t& k);
  bool have_flow() const { return have_flow_; }
  const msg_flow_t& flow() const { return flow_; }
  // Telemetry frames decoded since the last call.
  std::vector<ReceivedTelemetry> take_telemetry();
  uint32_t frame_errors() const;

 private:
  void queue_frame(uint8_t type, uint16_t seq, const uint8_t* payload, uint8_t len);
  void on_console_byte(uint8_t b);
  frame_decoder_t dec_;
  std::deque<uint8_t> out_;
  std::string line_;
  std::vector<std::string> log_;
  std::optional<std::string> reply_;
  bool awaiting_ = false;
  bool have_flow_ = false;
  msg_flow_t flow_{};
  uint16_t reset_seq_ = 0;
  std::vector<ReceivedTelemetry> telemetry_;
  size_t receive_calls_ = 0;  // the tick of the bytes being read
  size_t frame_start_ = 0;    // the tick the current frame's start byte came in
};

}  // namespace exo::sim
