// Telemetry paired on its own time stamp. A frame reports what the firmware measured in the
// step that sent it; it reaches the PC when its bytes are through the UART: natively within that
// step's lock-step exchange, on the AVR image at 250000 baud (89 wire bytes, 3.6 ms, sent ~3.5 ms
// into a 5 ms step) one or two ticks later. Pairing a frame with the world's state at its arrival
// compared the firmware's q with where the finger was a tick or two later. Here each frame goes
// with the world's state at the tick its step measured: the tick in which its t_us (firmware
// clock) falls, once the firmware's clock is put onto the world's with the run's offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace exo::sim {

// When a frame came: its own time stamp and the ticks (session loop iterations, 0-based) in which
// its start byte and its last byte arrived.
struct FrameArrival {
  uint32_t t_us = 0;  // firmware clock (hal_micros at the frame's status read), wraps at 2^32
  size_t start_tick = 0, end_tick = 0;
};

class PairingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The firmware clock minus the world's (us), from the frames of one run, as the pairing uses it.
// A frame's start byte leaves after its step read t_us, so the step's tick is the start byte's
// tick or one before it: every frame allows only offsets above t_us - world_end(start_tick).
// The least offset all frames allow pairs each with the latest tick its start byte permits; it
// is set by the frame that read its clock latest in its tick and still got its start byte out
// in it (natively every frame: the bytes go in the step's own exchange; on the AVR image most:
// a heavy step's frame starts in the next tick). The true offset lies above it by a tick less
// that frame's work: every frame is paired right whose step read its clock no more than a
// tick earlier in its tick than that one, and no more than the margin (a tenth of a tick)
// later. tick_us[k]: the world's time at tick k.
// Throws PairingError without frames or when a frame's ticks are not in tick_us.
int64_t clock_offset_us(const std::vector<FrameArrival>& frames, const std::vector<uint64_t>& tick_us);

// For each frame, the tick whose world state its step measured: the last tick that starts at or
// before t_us - offset, never later than the tick its last byte came in (nor before tick 0).
std::vector<size_t> sample_ticks(const std::vector<FrameArrival>& frames, const std::vector<uint64_t>& tick_us,
                                 int64_t offset_us);

// t_us unwrapped across the 32-bit clock's wrap (every 71.6 min), frames in arrival order.
std::vector<int64_t> unwrapped_t_us(const std::vector<FrameArrival>& frames);

}  // namespace exo::sim
