/*
 * The arithmetic kernels of the fixed-point control step. Declarations only: the AVR build
 * links the assembly of firmware/hal/avr/ctl_kernels.S, every other build the portable C
 * twin of firmware/control/ctl_kernels.c (mk/avr.mk leaves the twin out of the image). The
 * two give the same bits for every input (tests/control/kernels_avr.c runs both on simavr).
 * avr-gcc 5.4 turns a 16 x 16-bit product in C into a call of libgcc's widening multiply and
 * a 32 x 16 one into two of them (62 and 164 cycles); the hardware MULs take 2 cycles each.
 */
#ifndef EXO_CTL_KERNELS_H
#define EXO_CTL_KERNELS_H

/* ctl_pressure_loop_q9 (declared in control/pressure_loop.h) is a kernel too: the assembly
 * reads its structs at these offsets and sets this flag (numbers only above __ASSEMBLER__;
 * asserted against control/controller.h in ctl_kernels.c) */
#define CTL_GAINS_P_MAX_OFFSET 0  /* ctl_loop_gains_t.p_cmd_max_q9 */
#define CTL_GAINS_GAIN_M_OFFSET 4 /* .gain_m */
#define CTL_GAINS_FRAC_OFFSET 6   /* .demand_frac */
#define CTL_OUT_P_CMD_OFFSET 0    /* ctrl_output_t.p_cmd_q9 */
#define CTL_OUT_DEMAND_OFFSET 12  /* .valve_demand_q15 */
#define CTL_OUT_FLAGS_OFFSET 18   /* .flags */
#define CTL_OUT_FLAG_CLAMPED 0x02 /* CTRL_FLAG_CLAMPED */

#ifndef __ASSEMBLER__
#include <stdbool.h>
#include <stdint.h>

#include "control/ctl_rom.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 16 x 16 -> 32 bit products. */
int32_t ctl_mul_s16_u16(int16_t a, uint16_t b);
uint32_t ctl_mul_u16_u16(uint16_t a, uint16_t b);
int32_t ctl_mul_s16_s16(int16_t a, int16_t b);
/* The top 32 bits of the 48-bit product a b, i.e. (a b) / 2^16 rounded down. */
int32_t ctl_mul_s32_u16(int32_t a, uint16_t b);
/* sum a_i b_i for i < n (0 for n = 0), modulo 2^32: a dot product without a call per term. */
int32_t ctl_dot_s16(const int16_t *a, const int16_t *b, uint8_t n);

/* x rad as a table angle (ctl_angle_t): (int32_t)(x * CTL_ANGLE_PER_RAD) exactly as IEEE-754
 * single precision computes it (the product rounded to nearest even, then truncated toward
 * zero), from the bits: a 24 x 24-bit integer product instead of the soft-float multiply and
 * conversion. 0 for |x| >= 100 rad and NaN (sin 0, cos 1: finite). */
int32_t ctl_angle(float x);
/* a[i] = ctl_angle(x[i]) for i < 3, and true when all three are finite (ctl_all_finite(x, 3)):
 * the step's conversions of q and of the next knot check their floats on the way. */
bool ctl_angles3(const float x[3], int32_t a[3]);

/* v >> d: arithmetic (toward -inf) and logical, for any d (32 and up: the sign, or 0); a variable
 * shift in C is a loop of single-bit shifts (7 cycles each), these cost one pass. */
int32_t ctl_asr32(int32_t v, uint8_t d);
/* The fewest right shifts n that bring m below 2^15 (max(0, bit length - 15)). */
uint8_t ctl_shifts_below_2_15(uint32_t m);
uint32_t ctl_shr32(uint32_t v, uint8_t d);

/* x 2^frac_bits as an integer (toward zero), saturated to +-(2^31 - 1), 0 for NaN and
 * |x 2^frac_bits| < 1: the exponent field does the scaling, no float multiply. */
int32_t ctl_fixed(float x, uint8_t frac_bits);
/* True when every one of n floats is finite (bit test: no libm, no FPU flags). */
bool ctl_all_finite(const float *v, uint8_t n);

/* n / d by 16 steps of shift and subtract (the library's 32-bit division takes 600 cycles):
 * the quotient's 16 bits when n < d 2^16 and d < 2^15; for other inputs the same steps
 * (the top bit of n shifted out each step). */
uint16_t ctl_div_q16(uint32_t n, uint16_t d);

/* sin and cos of a table angle (ctl_angle_t, control/ctl_math.h) in Q15 (cos 0 = 32767),
 * |error| < 2e-5: the quarter-wave sine table (control/ctl_tables.h) read forwards and
 * backwards, interpolated in Q31. */
void ctl_sincos_q15(int32_t a, int16_t *s, int16_t *c);
/* The forward kinematics' terms: L sin a and L cos a for L = 2 l1 (link 0), 2 l2 (link 1),
 * l3 (link 2), in units of 2^-32 m (CTL_POS_SHIFT), from tables scaled by L (no product at
 * run time); |error| < L 4.7e-6 + 2^-24 m (3.3e-7 m for 2 l1). */
void ctl_link_sincos(uint8_t link, int32_t a, int32_t *s, int32_t *c);

/* One row of a model table (control/model_tables.c) interpolated at f / 2^16 of its step:
 * `pairs` (value, step in 1/256 of the value's unit) int16 pairs, then an int32 value whose
 * step is the same field of the next row (4 pairs + 4 bytes further on).
 *   out[i] = v_i + (d_i f + 2^23) / 2^24, returns t + ((int16)((t_next - t) / 2^8) f) / 2^8
 * (divisions rounding down). */
int32_t ctl_lerp_row(const CTL_ROM int16_t *row, uint16_t f, int16_t *out, uint8_t pairs);

#ifdef __cplusplus
}
#endif

#endif /* __ASSEMBLER__ */

#endif /* EXO_CTL_KERNELS_H */
