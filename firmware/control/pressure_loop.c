/* The inner pressure loop; see pressure_loop.h. */
#include "control/pressure_loop.h"

#include <string.h>

#include "control/ctl_math.h"
#include "core/float_bits.h"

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

/* gain /Pa (>= 0, finite) as gain_m 2^-(demand_frac + 7), gain_m 2^15 .. 2^16 - 1 (rounded: 2^-16
 * relative) with demand_frac from the exponent; beyond demand_frac's range gain_m saturates
 * (above 512 /Pa the demand is +-1 at 2^-9 Pa of error) or loses bits (below 2^-37 /Pa it is
 * 0: under 2^-15 at any pressure) */
static void demand_gain(float gain, ctl_loop_gains_t *g) {
  const int16_t f = 135 - (int16_t)(float_bits(gain) >> 23); /* gain = 1.x 2^(8 - f) */
  const uint8_t frac = f < 0 ? 0 : (f > CTL_DEMAND_FRAC_MAX ? CTL_DEMAND_FRAC_MAX : (uint8_t)f);
  const int32_t m = (ctl_fixed(gain, frac + 8) + 1) >> 1;
  g->gain_m = m > 0xffff ? 0xffff : (uint16_t)m;
  g->demand_frac = frac;
}

void ctl_loop_gains(const settings_t *s, ctl_loop_gains_t *g) {
  g->p_cmd_max_q9 = ctl_fixed(ctl_p_max(s) * CTL_P_CMD_SHARE, 9);
  uint32_t b; /* gain > 0 ? gain : 0 on the bits (NaN too gives 0) */
  memcpy(&b, &s->pressure_gain_per_pa, sizeof b);
  demand_gain(((b >> 31) || b > 0x7f800000UL) ? 0.0f : s->pressure_gain_per_pa, g);
}

/* ctl_pressure_loop_q9 is a kernel (control/ctl_kernels.h): AVR assembly in the image, the C
 * twin in ctl_kernels.c. */

void ctl_pressure_loop(const settings_t *s, const float p_law[3], const float p_meas[3],
                       ctrl_output_t *out) {
  ctl_loop_gains_t g;
  ctl_loop_gains(s, &g);
  int32_t q[3], m[3];
  for (uint8_t i = 0; i < 3; ++i) {
    q[i] = ctl_fixed(p_law[i], 9);
    m[i] = ctl_fixed(p_meas[i], 9);
  }
  ctl_pressure_loop_q9(&g, q, m, out);
}

void ctl_vent(ctrl_output_t *out) {
  for (int i = 0; i < 3; ++i) {
    out->p_cmd_q9[i] = 0;
    out->valve_demand_q15[i] = -CTRL_DEMAND_FULL;
  }
}
