#include "faults.hpp"

#include <cmath>

namespace exo::sim {
namespace {

struct KindInfo {
  const char* kind;
  const char* default_target;  // "" for faults of the pneumatics
};

constexpr KindInfo kKinds[] = {
    {"unplug", "imu1"}, {"nack", "imu1"},     {"bus_low", "mux"},    {"freeze", "imu1"},
    {"mprls_integrity", "mprls1"}, {"leak", ""}, {"supply_loss", ""},
};

bool valid_device(const std::string& d) {
  return d == "mux" || d == "imu0" || d == "imu1" || d == "imu2" || d == "imu3" || d == "mprls1" ||
         d == "mprls2" || d == "mprls3";
}

}  // namespace

const std::vector<std::string>& fault_kinds() {
  static const std::vector<std::string> kinds = [] {
    std::vector<std::string> k;
    for (const auto& i : kKinds) k.push_back(i.kind);
    return k;
  }();
  return kinds;
}

FaultSpec parse_fault(const std::string& text) {
  const auto at = text.rfind('@');
  if (at == std::string::npos) throw FaultError("--fault " + text + ": expected kind[:device]@t_s");
  FaultSpec f;
  f.text = text;
  std::string head = text.substr(0, at);
  const std::string when = text.substr(at + 1);
  size_t used = 0;
  try {
    f.t_s = std::stod(when, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (when.empty() || used != when.size() || !std::isfinite(f.t_s) || f.t_s < 0.0)
    throw FaultError("--fault " + text + ": time '" + when + "' is not a number of seconds >= 0");
  const auto colon = head.find(':');
  f.kind = head.substr(0, colon);
  const KindInfo* info = nullptr;
  for (const auto& k : kKinds)
    if (f.kind == k.kind) info = &k;
  if (!info) {
    std::string all;
    for (const auto& k : kKinds) all += std::string(all.empty() ? "" : ", ") + k.kind;
    throw FaultError("--fault " + text + ": unknown kind '" + f.kind + "' (one of " + all + ")");
  }
  f.target = colon == std::string::npos ? info->default_target : head.substr(colon + 1);
  if (*info->default_target == '\0' && colon != std::string::npos)
    throw FaultError("--fault " + text + ": " + f.kind + " takes no device");
  if (*info->default_target != '\0' && !valid_device(f.target))
    throw FaultError("--fault " + text + ": unknown device '" + f.target +
                     "' (mux, imu0..imu3, mprls1..mprls3)");
  if (f.kind == "mprls_integrity" && f.target.rfind("mprls", 0) != 0)
    throw FaultError("--fault " + text + ": mprls_integrity needs an MPRLS (mprls1..mprls3)");
  return f;
}

}  // namespace exo::sim
