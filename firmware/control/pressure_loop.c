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

void ctl_loop_gains(const settings_t *s, ctl_loop_gains_t *g) {
  g->p_cmd_max_pa = ctl_p_max(s) * CTL_P_CMD_SHARE;
  g->p_cmd_max_q9 = ctl_fixed(g->p_cmd_max_pa, 9);
  uint32_t b; /* gain > 0 ? gain : 0 on the bits (NaN too gives 0) */
  memcpy(&b, &s->pressure_gain_per_pa, sizeof b);
  g->gain_per_pa = ((b >> 31) || b > 0x7f800000UL) ? 0.0f : s->pressure_gain_per_pa;
}

void ctl_pressure_loop_q9(const ctl_loop_gains_t *g, const int32_t p_law_q9[3], const float p_meas[3],
                          ctrl_output_t *out) {
  for (uint8_t i = 0; i < 3; ++i) {
    const int32_t q = p_law_q9[i];
    float p;
    if (q > g->p_cmd_max_q9) { /* exactly the limit (the integral's anti-windup compares it) */
      p = g->p_cmd_max_pa;
      out->flags |= CTRL_FLAG_CLAMPED;
    } else if (q < 0) {
      p = 0.0f;
      out->flags |= CTRL_FLAG_CLAMPED;
    } else {
      p = ctl_float(q, 9);
    }
    out->p_cmd_pa[i] = p;
    out->valve_demand[i] = ctl_clamp_unit(g->gain_per_pa * (p - p_meas[i]));
  }
}

void ctl_pressure_loop(const settings_t *s, const float p_law[3], const float p_meas[3],
                       ctrl_output_t *out) {
  ctl_loop_gains_t g;
  ctl_loop_gains(s, &g);
  int32_t q[3];
  for (uint8_t i = 0; i < 3; ++i) q[i] = ctl_fixed(p_law[i], 9);
  ctl_pressure_loop_q9(&g, q, p_meas, out);
}

void ctl_vent(ctrl_output_t *out) {
  for (int i = 0; i < 3; ++i) {
    out->p_cmd_pa[i] = 0.0f;
    out->valve_demand[i] = -1.0f;
  }
}
