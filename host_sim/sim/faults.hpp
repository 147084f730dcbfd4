// Fault injection for a run: `--fault kind[:target]@t_s`.
//   unplug[:dev]          the device stops acknowledging its address        (default imu1)
//   nack[:dev]            it acknowledges, then refuses every data byte     (default imu1)
//   bus_low[:dev]         it holds SDA low while routed                     (default mux: the
//                         whole bus)
//   freeze[:dev]          its output registers stop updating                (default imu1)
//   mprls_integrity[:dev] MPRLS status reports a memory-integrity failure   (default mprls1)
//   leak                  every chamber leaks to atmosphere
//   supply_loss           the supply line drops to ambient
// Devices: mux, imu0 (base), imu1..imu3 (proximal, middle, distal), mprls1..mprls3 (MCP, PIP, DIP).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace exo::sim {

struct FaultSpec {
  std::string kind, target, text;
  double t_s = 0.0;
};

class FaultError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

FaultSpec parse_fault(const std::string& text);  // throws FaultError
const std::vector<std::string>& fault_kinds();

}  // namespace exo::sim
