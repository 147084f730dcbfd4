#include "core/supervisor.h"

#include "core/settings.h"
#include "exo_params.h"

uint8_t supervisor_check_pressure(const float p_pa[3], float p_max_pa) {
  float limit = p_max_pa < SETTINGS_P_MAX_CEILING_PA ? p_max_pa : SETTINGS_P_MAX_CEILING_PA;
  for (uint8_t c = 0; c < 3; ++c) {
    if (!(p_pa[c] <= limit)) return FAULT_OVERPRESSURE(c); /* also NaN */
  }
  return FAULT_NONE;
}

uint8_t supervisor_check_joints(const float q[3], float margin_rad) {
  static const float q_min[3] = EXO_FINGER_JOINT_MIN_RAD_INIT;
  static const float q_max[3] = EXO_FINGER_JOINT_MAX_RAD_INIT;
  for (uint8_t j = 0; j < 3; ++j) {
    if (!(q[j] >= q_min[j] - margin_rad && q[j] <= q_max[j] + margin_rad)) {
      return FAULT_JOINT_RANGE(j);
    }
  }
  return FAULT_NONE;
}
