#include "core/supervisor.h"

#include "control/ctl_rom.h" /* CTL_ROM: flash */
#include "core/float_bits.h"
#include "core/settings.h"
#include "exo_params.h"

/* A float's bits as an int32 that orders like the float (no soft-float compare, ~80 cycles on
 * the AVR): -0 and +0 meet at 0, a NaN lies beyond the infinity of its sign, so it fails every
 * range test below as it did with the float compares. */
static int32_t order_key(float x) {
  const uint32_t b = float_bits(x);
  return (b & FLOAT_SIGN_BIT) ? -(int32_t)(b & FLOAT_ABS_BITS) : (int32_t)b;
}

uint8_t supervisor_check_pressure(const float p_pa[3], float p_max_pa) {
  const int32_t ceiling = order_key(SETTINGS_P_MAX_CEILING_PA), set = order_key(p_max_pa);
  const int32_t limit = set < ceiling ? set : ceiling;
  for (uint8_t c = 0; c < 3; ++c) {
    if (order_key(p_pa[c]) > limit) return FAULT_OVERPRESSURE(c); /* also NaN */
  }
  return FAULT_NONE;
}

/* The joint limits +- margin as order keys, kept until the margin (a setting) changes: two soft
 * float operations a joint a tick saved (~800 cycles of a RUN step). */
static struct {
  uint32_t margin_bits; /* of the margin they were made for; a NaN pattern before the first */
  int32_t lo[3], hi[3];
} limits = {0xFFFFFFFFUL, {0, 0, 0}, {0, 0, 0}};

static const CTL_ROM float q_min[3] = EXO_FINGER_JOINT_MIN_RAD_INIT;
static const CTL_ROM float q_max[3] = EXO_FINGER_JOINT_MAX_RAD_INIT;

uint8_t supervisor_check_joints(const float q[3], float margin_rad) {
  if (float_bits(margin_rad) != limits.margin_bits) {
    limits.margin_bits = float_bits(margin_rad);
    for (uint8_t j = 0; j < 3; ++j) {
      limits.lo[j] = order_key(q_min[j] - margin_rad);
      limits.hi[j] = order_key(q_max[j] + margin_rad);
    }
  }
  for (uint8_t j = 0; j < 3; ++j) {
    const int32_t k = order_key(q[j]);
    if (k < limits.lo[j] || k > limits.hi[j]) return FAULT_JOINT_RANGE(j);
  }
  return FAULT_NONE;
}

void supervisor_clamp_to_range(float q[3]) {
  for (uint8_t j = 0; j < 3; ++j) {
    if (order_key(q[j]) < order_key(q_min[j])) q[j] = q_min[j];
    else if (order_key(q[j]) > order_key(q_max[j])) q[j] = q_max[j];
  }
}
