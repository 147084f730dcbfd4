/* Integral action on the joint error; see integral.h. Integer arithmetic on table angles and
 * pressures: a soft-float operation is a library call on the AVR. */
#include "control/integral.h"

#include <string.h>

void ctl_integral_reset(ctl_integral_t *it) { memset(it, 0, sizeof *it); }

uint16_t ctl_integral_gain_q16(float gain) {
  const int32_t g = ctl_fixed(ctl_clamp_0_max(gain, 0.5f), 17); /* rounded to Q16 below */
  return (uint16_t)((g + 1) >> 1);
}

#define LIMIT ((ctl_angle_t)(CTL_INTEGRAL_LIMIT_RAD * CTL_ANGLE_PER_RAD))

void ctl_integral_step(ctl_integral_t *it, uint16_t gain_q16, const ctl_angle_t q[3],
                       const ctl_angle_t q_d_now[3], const ctl_angle_t q_d_next[3],
                       ctl_angle_t q_next[3]) {
  for (uint8_t i = 0; i < 3; ++i) {
    /* the error in 2^-8 angle units (+-0.78 rad, saturated: the shift's clamp is 0.35 rad),
     * a 16 x 16-bit product, back by a byte shift */
    const int32_t e = ctl_angle_add(ctl_angle_sub(q_d_now[i], q[i]), 128) >> 8; /* rounded */
    const int16_t e16 = (int16_t)(e > 32767 ? 32767 : (e < -32767 ? -32767 : e));
    const int32_t step = ctl_mul_s16_u16(e16, gain_q16) >> 8;
    /* more flexion wanted (step > 0) needs more pressure: not while the chamber sits at
     * p_max (sat +1); less flexion not while it sits at 0 (sat -1) */
    const int8_t dir = step == 0 ? 0 : (step < 0 ? -1 : 1);
    if (dir != 0 && dir != it->sat[i]) {
      const int32_t s = it->shift[i] + step; /* |shift| <= LIMIT, |step| < 2^23: no overflow */
      it->shift[i] = s > LIMIT ? LIMIT : (s < -LIMIT ? -LIMIT : s);
    }
    q_next[i] = ctl_angle_add(q_d_next[i], it->shift[i]);
  }
}

void ctl_integral_note_output(ctl_integral_t *it, const int32_t p_cmd_q9[3], int32_t p_max_q9) {
  for (uint8_t i = 0; i < 3; ++i) /* the pressure loop's clamp returns exactly 0 or p_max */
    it->sat[i] = (int8_t)(p_cmd_q9[i] == p_max_q9 ? 1 : (p_cmd_q9[i] == 0 ? -1 : 0));
}
