/* The inner pressure loop; see pressure_loop.h. */
#include "control/pressure_loop.h"

#include <string.h>

#include "control/ctl_math.h"

float ctl_p_max(const settings_t *s) {
  /* on the bit patterns (a non-negative float orders like its bits; NaN above Inf): no
   * soft-float compare */
  uint32_t b, ceiling;
  const float c = SETTINGS_P_MAX_CEILING_PA;
  memcpy(&b, &s->p_max_pa, sizeof b);
  memcpy(&ceiling, &c, sizeof ceiling);
  if ((b >> 31) || b == 0 || b > 0x7f800000UL) return 0.0f; /* <= 0 (and -0), NaN */
  return b > ceiling ? SETTINGS_P_MAX_CEILING_PA : s->p_max_pa;
}

void ctl_pressure_loop(const settings_t *s, const float p_law[3], const float p_meas[3],
                       ctrl_output_t *out) {
  const float p_max = ctl_p_max(s) * CTL_P_CMD_SHARE;
  const float gain = s->pressure_gain_per_pa > 0.0f ? s->pressure_gain_per_pa : 0.0f;
  for (int i = 0; i < 3; ++i) {
    const float p = ctl_clamp_0_max(p_law[i], p_max);
    if (memcmp(&p, &p_law[i], sizeof p) != 0) out->flags |= CTRL_FLAG_CLAMPED; /* bitwise: no float compare */
    out->p_cmd_pa[i] = p;
    out->valve_demand[i] = ctl_clamp_unit(gain * (p - p_meas[i]));
  }
}

void ctl_vent(ctrl_output_t *out) {
  for (int i = 0; i < 3; ++i) {
    out->p_cmd_pa[i] = 0.0f;
    out->valve_demand[i] = -1.0f;
  }
}
