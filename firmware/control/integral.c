/* Integral action on the joint error; see integral.h. Integer arithmetic on table angles and
 * pressures: a soft-float operation is a library call on the AVR. */
#include "control/integral.h"

#include <stddef.h>
#include <string.h>

void ctl_integral_reset(ctl_integral_t *it) { memset(it, 0, sizeof *it); }

uint16_t ctl_integral_gain_q16(float gain) {
  const int32_t g = ctl_fixed(ctl_clamp_0_max(gain, 0.5f), 17); /* rounded to Q16 below */
  return (uint16_t)((g + 1) >> 1);
}

_Static_assert(CTL_INTEGRAL_LIMIT_ANGLE == (ctl_angle_t)(CTL_INTEGRAL_LIMIT_RAD * CTL_ANGLE_PER_RAD),
               "CTL_INTEGRAL_LIMIT_ANGLE is not CTL_INTEGRAL_LIMIT_RAD in table angle units");

_Static_assert(offsetof(ctl_integral_t, sat) == 12, "hal/avr/ctl_kernels.S reads sat[] 12 bytes into the state");

/* ctl_integral_step is a kernel (integral.h) */

void ctl_integral_note_output(ctl_integral_t *it, const int32_t p_cmd_q9[3], int32_t p_max_q9) {
  for (uint8_t i = 0; i < 3; ++i) /* the pressure loop's clamp returns exactly 0 or p_max */
    it->sat[i] = (int8_t)(p_cmd_q9[i] == p_max_q9 ? 1 : (p_cmd_q9[i] == 0 ? -1 : 0));
}
