#include "drivers/valves.h"

#include <stdbool.h>
#include <string.h>

#include "core/float_bits.h"
#include "drivers/valve_modulator.h"
#include "exo_params.h"

static uint16_t current[HAL_PWM_CHANNELS];
static bool known; /* current[] matches the hardware (false until the first safe state) */
static valve_mod_t modulator;      /* valves_modulate's pulses */
static uint16_t modulator_tick_hz; /* the tick it is set up for; 0: set it up at the next call */
static uint16_t pwm_hz;

/* Writes only changes: a PWM update costs a 32-bit division on the AVR. */
static void set(uint8_t channel, uint16_t duty) {
  if (known && current[channel] == duty) return;
  current[channel] = duty;
  hal_pwm_set(channel, duty);
}

/* Close first, then open: there is never a moment with both valves of a chamber open. */
static void set_chamber(uint8_t c, uint16_t inflate, uint16_t exhaust) {
  if (inflate == 0) {
    set(c, 0);
    set((uint8_t)(VALVES_CHAMBERS + c), exhaust);
  } else {
    set((uint8_t)(VALVES_CHAMBERS + c), 0);
    set(c, inflate);
  }
}

void valves_safe(void) {
  valve_mod_reset(&modulator); /* what was owed before the safe state is not delivered after */
  for (uint8_t c = 0; c < VALVES_CHAMBERS; ++c) set_chamber(c, 0, HAL_PWM_DUTY_FULL);
}

void valves_init(uint16_t pwm_freq_hz) {
  hal_pwm_init(pwm_freq_hz);
  pwm_hz = pwm_freq_hz < 10u ? 10u : pwm_freq_hz > 100u ? 100u : pwm_freq_hz; /* as the HAL clamps */
  modulator_tick_hz = 0;
  known = false; /* every channel is written once */
  valves_safe();
  known = true;
}

/* The demand is read from its IEEE-754 bits: for non-negative floats the order of the bit
 * patterns is the order of the values, and |d| < 1 in Q15 is the 24-bit mantissa shifted, so
 * no soft-float compare, multiply or conversion runs (the results are those of the float
 * expressions named in the comments, bit for bit). */
#define F32_EXP_ONE 127u /* biased exponent of 1.0 */


/* The shape in integers, worked out again only when the settings change it: a duty is then one
 * float -> Q15 conversion, a 16 x 32-bit multiply and a shift (the float form, with its
 * division, cost about 1,700 cycles a chamber on the AVR). */
#define Q15_ONE 32768u
typedef struct {
  valves_shape_t from;  /* the shape these were made from */
  bool valid;
  uint32_t deadband_bits; /* of max(deadband, 0) */
  uint16_t deadband_q15;
  uint16_t closed_below_q15; /* the deadband rounded up: m < it <=> m / 2^15 < deadband */
  uint16_t duty_min;    /* HAL units */
  uint16_t duty_max;    /* HAL units */
  uint32_t slope_q16;   /* HAL duty units per Q15 step above the deadband, Q16 */
} shape_int_t;

static shape_int_t shape_int;

static __attribute__((noinline)) uint16_t to_duty_units(float fraction) {
  if (!(fraction > 0.0f)) return 0;
  if (fraction >= 1.0f) return HAL_PWM_DUTY_FULL;
  return (uint16_t)(fraction * (float)HAL_PWM_DUTY_FULL + 0.5f);
}

/* (uint16_t)(fminf(m, 1) * 32768) for a non-negative, finite m given by its bits. */
static uint16_t q15_of(uint32_t abs_bits) {
  const uint8_t exp = (uint8_t)(abs_bits >> 23);
  if (exp >= F32_EXP_ONE) return Q15_ONE;
  if (exp < F32_EXP_ONE - 15u) return 0; /* below 2^-15 */
  const uint32_t mantissa = (abs_bits & 0x7FFFFFul) | 0x800000ul; /* m = mantissa 2^(exp-150) */
  return (uint16_t)(mantissa >> (uint8_t)(135u - exp));
}

static const shape_int_t *integer_shape(const valves_shape_t *shape) {
  shape_int_t *q = &shape_int;
  if (q->valid && memcmp(&q->from, shape, sizeof *shape) == 0) return q;
  q->from = *shape;
  q->valid = true;
  float db = shape->deadband < 0.0f ? 0.0f : shape->deadband;
  q->deadband_bits = float_bits(db);
  q->deadband_q15 = db >= 1.0f ? Q15_ONE : (uint16_t)(db * (float)Q15_ONE + 0.5f);
  const float closed_below = db >= 1.0f ? (float)Q15_ONE : db * (float)Q15_ONE;
  q->closed_below_q15 = (uint16_t)closed_below; /* rounded up: */
  if ((float)q->closed_below_q15 < closed_below) ++q->closed_below_q15;
  q->duty_min = to_duty_units(shape->duty_min);
  const uint16_t duty_max = to_duty_units(shape->duty_max);
  q->duty_max = duty_max;
  uint16_t rise = duty_max > q->duty_min ? (uint16_t)(duty_max - q->duty_min) : 0u;
  uint16_t span = (uint16_t)(Q15_ONE - q->deadband_q15);
  q->slope_q16 = span ? ((uint32_t)rise << 16) / span : 0u;
  return q;
}

/* rise x 2^16 <= 10000 x 2^16 < 2^32: the product below cannot overflow. abs_bits: a
 * non-negative, non-NaN magnitude. */
static uint16_t duty_of(uint32_t abs_bits, const shape_int_t *q) {
  if (abs_bits < q->deadband_bits) return 0; /* magnitude < deadband */
  uint16_t m = q15_of(abs_bits);
  uint16_t above = m > q->deadband_q15 ? (uint16_t)(m - q->deadband_q15) : 0u;
  uint32_t duty = q->duty_min + (((uint32_t)above * q->slope_q16 + 0x8000u) >> 16);
  return duty >= HAL_PWM_DUTY_FULL ? HAL_PWM_DUTY_FULL : (uint16_t)duty;
}

uint16_t valves_duty(float magnitude, const valves_shape_t *shape) {
  const uint32_t u = float_bits(magnitude);
  const uint32_t abs_bits = u & FLOAT_ABS_BITS;
  if (abs_bits > 0x7F800000ul) return 0;              /* NaN */
  if ((u & FLOAT_SIGN_BIT) && abs_bits != 0u) return 0;      /* negative: below any deadband */
  return duty_of(abs_bits, integer_shape(shape));
}

void valves_apply(const float demand[VALVES_CHAMBERS], const valves_shape_t *shape) {
  const shape_int_t *q = integer_shape(shape);
  const uint32_t huge = float_bits(1e30f);
  for (uint8_t c = 0; c < VALVES_CHAMBERS; ++c) {
    const uint32_t u = float_bits(demand[c]);
    const uint32_t abs_bits = u & FLOAT_ABS_BITS;
    if (abs_bits > huge) { /* |d| > 1e30, infinite or NaN: vent this chamber */
      set_chamber(c, 0, HAL_PWM_DUTY_FULL);
    } else if (!(u & FLOAT_SIGN_BIT) || abs_bits == 0u) { /* d >= 0 (-0 too) */
      set_chamber(c, duty_of(abs_bits, q), 0);
    } else {
      set_chamber(c, 0, duty_of(abs_bits, q));
    }
  }
}

/* ---- modulated drive (drivers/valve_modulator.h) ------------------------------------------- */

#define UNITS_OF(seconds) ((uint16_t)((seconds) * (float)VALVE_MOD_UNITS_PER_S + 0.5f))

static void configure_modulator(uint16_t tick_hz) {
  const valve_mod_config_t cfg = {
      .period = (uint16_t)(VALVE_MOD_UNITS_PER_S / pwm_hz),
      .tick = (uint16_t)(VALVE_MOD_UNITS_PER_S / tick_hz),
      .pull_in = UNITS_OF(EXO_VALVES_PULL_IN_S),
      .drop_out = UNITS_OF(EXO_VALVES_DROP_OUT_S),
      .min_open = UNITS_OF(EXO_VALVES_MIN_OPEN_S),
      .fire_at = UNITS_OF(EXO_VALVES_FIRE_AT_S),
  };
  valve_mod_init(&modulator, &cfg);
  modulator_tick_hz = tick_hz;
}

/* The demand inside the deadband as 0 (|d| < deadband on the Q15 value itself), -32768 as
 * -32767 (the modulator's range). */
static int16_t outside_deadband(int16_t demand_q15, const shape_int_t *q) {
  const uint16_t m = demand_q15 < 0 ? (uint16_t)-demand_q15 : (uint16_t)demand_q15;
  if (m < q->closed_below_q15) return 0;
  return demand_q15 == INT16_MIN ? -INT16_MAX : demand_q15;
}

void valves_modulate(const int16_t demand_q15[VALVES_CHAMBERS], const valves_shape_t *shape,
                     uint16_t tick_hz) {
  if (tick_hz == 0 || pwm_hz == 0) return;
  if (tick_hz != modulator_tick_hz) configure_modulator(tick_hz);
  const shape_int_t *q = integer_shape(shape);
  int16_t d[VALVES_CHAMBERS];
  for (uint8_t c = 0; c < VALVES_CHAMBERS; ++c) d[c] = outside_deadband(demand_q15[c], q);
  int16_t duty[VALVES_CHAMBERS];
  valve_mod_step(&modulator, d, hal_pwm_phase_us(), q->duty_max, duty);
  for (uint8_t c = 0; c < VALVES_CHAMBERS; ++c) {
    if (duty[c] == VALVE_MOD_KEEP) continue;
    set_chamber(c, duty[c] > 0 ? (uint16_t)duty[c] : 0u, duty[c] < 0 ? (uint16_t)-duty[c] : 0u);
  }
}

void valves_get(uint16_t duty[HAL_PWM_CHANNELS]) {
  for (uint8_t i = 0; i < HAL_PWM_CHANNELS; ++i) duty[i] = current[i];
}
