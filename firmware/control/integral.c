/* Integral action on the joint error; see integral.h. Compares on float bit patterns: a
 * soft-float compare is a library call on the AVR, and flash is tight. */
#include "control/integral.h"

#include <string.h>

static uint32_t bits(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof b);
  return b;
}

void ctl_integral_reset(ctl_integral_t *it) { memset(it, 0, sizeof *it); }

#define SIGN_BIT 0x80000000UL

void ctl_integral_step(ctl_integral_t *it, float gain, const float q[3], const float q_d_now[3],
                       const float q_d_next[3], float q_next[3]) {
  const uint32_t limit = bits(CTL_INTEGRAL_LIMIT_RAD);
  for (uint8_t i = 0; i < 3; ++i) {
    const float step = gain * (q_d_now[i] - q[i]);
    const uint32_t b = bits(step);
    /* more flexion wanted (step > 0) needs more pressure: not while the chamber sits at
     * p_max (sat +1); less flexion not while it sits at 0 (sat -1) */
    const int8_t dir = (b << 1) == 0 ? 0 : ((b & SIGN_BIT) ? -1 : 1);
    if (dir != 0 && dir != it->sat[i]) {
      uint32_t s = bits(it->shift_rad[i] + step);
      if ((s & ~SIGN_BIT) > limit) s = (s & SIGN_BIT) | limit; /* clamp to +-limit */
      memcpy(&it->shift_rad[i], &s, sizeof s);
    }
    q_next[i] = q_d_next[i] + it->shift_rad[i];
  }
}

void ctl_integral_note_output(ctl_integral_t *it, const float p_cmd_pa[3], float p_max_pa) {
  for (uint8_t i = 0; i < 3; ++i) {
    const uint32_t b = bits(p_cmd_pa[i]); /* the pressure loop's clamp returns exactly 0 or p_max */
    it->sat[i] = (int8_t)(b == bits(p_max_pa) ? 1 : ((b << 1) == 0 ? -1 : 0));
  }
}
