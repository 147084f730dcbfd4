#include "pairing.hpp"

#include <algorithm>
#include <climits>
#include <string>

namespace exo::sim {
namespace {

// The margin above the least causal offset: a tenth of a tick (pairing.hpp).
constexpr int64_t kMarginDivisor = 10;

// When tick k ends: the next tick's start (the last tick lasts as long as the one before it).
uint64_t tick_end_us(const std::vector<uint64_t>& tick_us, size_t k) {
  if (k + 1 < tick_us.size()) return tick_us[k + 1];
  return tick_us[k] + (tick_us[k] - tick_us[k - 1]);
}

void check_ticks(const std::vector<FrameArrival>& frames, const std::vector<uint64_t>& tick_us) {
  if (tick_us.size() < 2) throw PairingError("pairing needs the world's time at two ticks at least");
  for (const FrameArrival& f : frames)
    if (f.start_tick > f.end_tick || f.end_tick >= tick_us.size())
      throw PairingError("a telemetry frame arrived at tick " + std::to_string(f.end_tick) + " (started " +
                         std::to_string(f.start_tick) + "), outside the " + std::to_string(tick_us.size()) +
                         " ticks recorded");
}

}  // namespace

std::vector<int64_t> unwrapped_t_us(const std::vector<FrameArrival>& frames) {
  std::vector<int64_t> out;
  out.reserve(frames.size());
  for (const FrameArrival& f : frames)
    out.push_back(out.empty() ? int64_t(f.t_us) : out.back() + int32_t(f.t_us - uint32_t(out.back())));
  return out;
}

int64_t clock_offset_us(const std::vector<FrameArrival>& frames, const std::vector<uint64_t>& tick_us) {
  if (frames.empty()) throw PairingError("no telemetry frame to find the firmware clock's offset from");
  check_ticks(frames, tick_us);
  const std::vector<int64_t> t = unwrapped_t_us(frames);
  // Frame i allows only offsets above t - end(start_tick): bound[i]. The bound of a time stamp
  // read far ahead of its tick (a clock glitch) is left out: over two ticks above the median.
  std::vector<int64_t> bound(frames.size());
  int64_t tick = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const size_t k = frames[i].start_tick;
    bound[i] = t[i] - int64_t(tick_end_us(tick_us, k));
    tick = std::max(tick, int64_t(tick_end_us(tick_us, k) - tick_us[k]));
  }
  std::vector<int64_t> sorted = bound;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const int64_t ceiling = sorted[sorted.size() / 2] + 2 * tick;
  int64_t least = INT64_MIN;
  for (const int64_t b : bound)
    if (b <= ceiling) least = std::max(least, b);
  return least + 1 + tick / kMarginDivisor;
}

std::vector<size_t> sample_ticks(const std::vector<FrameArrival>& frames, const std::vector<uint64_t>& tick_us,
                                 int64_t offset_us) {
  check_ticks(frames, tick_us);
  const std::vector<int64_t> t = unwrapped_t_us(frames);
  std::vector<size_t> out(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const int64_t world_us = t[i] - offset_us;
    const auto after = std::upper_bound(tick_us.begin(), tick_us.end(), world_us,
                                        [](int64_t w, uint64_t tick) { return w < int64_t(tick); });
    const size_t k = after == tick_us.begin() ? 0 : size_t(after - tick_us.begin()) - 1;
    out[i] = std::min(k, frames[i].end_tick);
  }
  return out;
}

}  // namespace exo::sim
