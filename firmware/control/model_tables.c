/* The per-joint model tables; see model_tables.h. Every entry is a constant expression in
 * double folded by the compiler (__builtin_sin/cos), so the table always matches
 * params/exo_digit.toml and nothing is copied by hand. avr-gcc 5.4's double is 32-bit: the
 * image's entries are folded in single precision and differ from the host build's in the
 * last bits, most in the steps next to q = 0 where the 0/0 forms cancel (up to 6.8e-6 m in
 * alpha's step a row); the pressures the image's tables give near q = 0 are within 0.2 Pa of
 * the host build's (docs/control.md, "The tables in the image"). */
#include "control/model_tables.h"

#include <stddef.h>
#include <stdint.h>

#include "exo_params.h"

#include "control/ctl_model_kernels.h"
#include "control/ctl_rom.h"
#include "control/integral.h"

#if EXO_ACTUATOR_TAU_NUM_MCP_LEN != 3 || EXO_ACTUATOR_TAU_DEN_MCP_LEN != 1 ||               \
    EXO_ACTUATOR_TAU_NUM_PIP_LEN != 3 || EXO_ACTUATOR_TAU_DEN_PIP_LEN != 1 ||               \
    EXO_ACTUATOR_TAU_NUM_DIP_LEN != 3 || EXO_ACTUATOR_TAU_DEN_DIP_LEN != 1
#error "tau_s fit orders changed in params/exo_digit.toml: update TAU() in model_tables.c"
#endif

/* The grid's top covers every angle a step can look up in RUN: the widest joint range, the
 * supervisor's margin beyond it (FAULT), the integral's shift and the exact law's kv < 1 step
 * (0.1 rad) on top; beyond, the tables clamp (as they did above 2.602 rad before). */
#define TAB_MAX2(a, b) ((a) > (b) ? (a) : (b))
#define TAB_Q_REACH                                                                             \
  (TAB_MAX2(TAB_MAX2(EXO_FINGER_JOINT_MAX_RAD_0, EXO_FINGER_JOINT_MAX_RAD_1), EXO_FINGER_JOINT_MAX_RAD_2) + \
   EXO_LOOP_JOINT_MARGIN_RAD + CTL_INTEGRAL_LIMIT_RAD + 0.1)
_Static_assert((long)(TAB_Q_REACH / ((CTL_TABLE_ROWS + CTL_TABLE_Q0_STEPS) * CTL_TABLE_STEP_RAD)) < 1L,
               "the model tables' grid ends below the joint range + margin + integral clamp + 0.1 rad");
_Static_assert(EXO_FINGER_JOINT_MAX_RAD_LEN == 3, "three joints");

/* grid point k, rad (double) */
#define QK(k) (((k) + CTL_TABLE_Q0_STEPS) * CTL_TABLE_STEP_RAD)

/* the 0/0 forms with their limits at q = 0 (in 64-bit double no cancellation at |q| >= 1/32;
 * the AVR's 32-bit folding loses digits there: above) */
#define SIN(q) __builtin_sin(q)
#define COS(q) __builtin_cos(q)
#define C1M(q) ((q) == 0.0 ? 0.5 : (1.0 - COS(q)) / ((q) * (q)))
#define SINC(q) ((q) == 0.0 ? 1.0 : SIN(q) / (q))
#define FA(q) ((q) == 0.0 ? 0.0 : (SIN(q) - (q) * COS(q)) / ((q) * (q)))
#define FB(q) ((q) == 0.0 ? 0.5 : (COS(q) + (q) * SIN(q) - 1.0) / ((q) * (q)))

#define E_(q, ls, d) ((ls) * C1M(q) + (d))
#define ALPHA_(q, ls, d) ((ls) * (FA(q) * SIN(q) + FB(q) * COS(q)) + 2.0 * (d))
#define BETA_(q, ls) ((ls) * (FA(q) * COS(q) - FB(q) * SIN(q)))
#define GAMMA_(q, ls, d) ((ls) * SINC(q) + (d))
#define NU_(q, ls) (-(ls) * (q) * C1M(q))

/* tau_s = q (a0 + a1 q + a2 q^2) / (1 + b1 q), q clamped into the fit interval */
#define CLAMP(q, lo, hi) ((q) < (lo) ? (lo) : ((q) > (hi) ? (hi) : (q)))
#define TAU_AT(q, N, D) ((q) * (N##_0 + (q) * (N##_1 + (q) * N##_2)) / (1.0 + (q) * D##_0))
#define TAU(q, N, D, i)                                                                      \
  TAU_AT(CLAMP(q, (double)EXO_FINGER_JOINT_MIN_RAD_##i - EXO_ACTUATOR_TAU_FIT_MARGIN_RAD,   \
               (double)EXO_FINGER_JOINT_MAX_RAD_##i + EXO_ACTUATOR_TAU_FIT_MARGIN_RAD),     \
         N, D)

/* the value at grid point k and its step: Q(bits) and Q(bits + 8), rounded; tau_s Q30 only.
 * The ranges (m): e < 2^-5, gamma < 0.027, |nu| < 0.012 (Q20); alpha - 2 d < 0.011, |beta| <
 * 0.0062 (Q21); steps below 2^-13 m (Q28) and 2^-14 m (Q29) per row (the largest: nu2
 * 1.0e-4, beta1 4.1e-5). The compiler does not report a wrapped constant, so
 * EveryTableRowMatchesTheTwin checks each row. */
#define FIX(v, bits) ((v) * (double)(1LL << (bits)) + ((v) < 0.0 ? -0.5 : 0.5))
#define PAIR(F, k, bits) (int16_t)FIX(F(QK(k)), bits), (int16_t)FIX(F(QK((k) + 1)) - F(QK(k)), (bits) + 8)
#define TORQUE(F, k) (int32_t)FIX(F(QK(k)), 30)

typedef struct {
  int16_t e, de, alpha, dalpha, beta, dbeta;
  int32_t tau;
} row1_t;
typedef struct {
  int16_t e, de, alpha, dalpha, beta, dbeta, gamma, dgamma, nu, dnu;
  int32_t tau;
} row2_t;
typedef struct {
  int16_t e, de, gamma, dgamma;
  int32_t tau;
} row3_t;

#define LS1 EXO_EXO_SOFT_LENGTH_M_0
#define LS2 EXO_EXO_SOFT_LENGTH_M_1
#define LS3 EXO_EXO_SOFT_LENGTH_M_2
#define D1 EXO_EXO_CONTACT_OFFSET_M_0
#define D2 EXO_EXO_CONTACT_OFFSET_M_1
#define D3 EXO_EXO_CONTACT_OFFSET_M_2

#define E1(q) E_(q, LS1, D1)
#define AL1(q) ALPHA_(q, LS1, D1)
#define BE1(q) BETA_(q, LS1)
#define TAU1(q) TAU(q, EXO_ACTUATOR_TAU_NUM_MCP, EXO_ACTUATOR_TAU_DEN_MCP, 0)
#define E2(q) E_(q, LS2, D2)
#define AL2(q) ALPHA_(q, LS2, D2)
#define BE2(q) BETA_(q, LS2)
#define GA2(q) GAMMA_(q, LS2, D2)
#define NU2(q) NU_(q, LS2)
#define TAU2(q) TAU(q, EXO_ACTUATOR_TAU_NUM_PIP, EXO_ACTUATOR_TAU_DEN_PIP, 1)
#define E3(q) E_(q, LS3, D3)
#define GA3(q) GAMMA_(q, LS3, D3)
#define TAU3(q) TAU(q, EXO_ACTUATOR_TAU_NUM_DIP, EXO_ACTUATOR_TAU_DEN_DIP, 2)

#define AL1D(q) (AL1(q) - 2.0 * D1)
#define AL2D(q) (AL2(q) - 2.0 * D2)
#define ROW1(k) {PAIR(E1, k, 20), PAIR(AL1D, k, 21), PAIR(BE1, k, 21), TORQUE(TAU1, k)}
#define ROW2(k) {PAIR(E2, k, 20), PAIR(AL2D, k, 21), PAIR(BE2, k, 21), PAIR(GA2, k, 20), PAIR(NU2, k, 20), TORQUE(TAU2, k)}
#define ROW3(k) {PAIR(E3, k, 20), PAIR(GA3, k, 20), TORQUE(TAU3, k)}

#if CTL_TABLES_FOLDED
#define R1(M, k) M(k),
#define R5(M, b) R1(M, b) R1(M, (b) + 1) R1(M, (b) + 2) R1(M, (b) + 3) R1(M, (b) + 4)
#define R25(M, b) R5(M, b) R5(M, (b) + 5) R5(M, (b) + 10) R5(M, (b) + 15) R5(M, (b) + 20)
#define R220(M)                                                                              \
  R25(M, 0) R25(M, 25) R25(M, 50) R25(M, 75) R25(M, 100) R25(M, 125) R25(M, 150) R25(M, 175) \
      R5(M, 200) R5(M, 205) R5(M, 210) R5(M, 215) R1(M, 220)
#if CTL_TABLE_ROWS != 220
#error "CTL_TABLE_ROWS changed: update R220"
#endif

/* CTL_TABLE_ROWS intervals, plus the end point (where q clamps at the top) */
static const CTL_ROM row1_t table1[CTL_TABLE_ROWS + 1] = {R220(ROW1)};
static const CTL_ROM row2_t table2[CTL_TABLE_ROWS + 1] = {R220(ROW2)};
static const CTL_ROM row3_t table3[CTL_TABLE_ROWS + 1] = {R220(ROW3)};
#define ENSURE_TABLES() ((void)0)
#else
/* A compiler that cannot fold __builtin_sin in an initialiser (clang, host builds only):
 * the same expressions, evaluated once at run time. */
static row1_t table1[CTL_TABLE_ROWS + 1];
static row2_t table2[CTL_TABLE_ROWS + 1];
static row3_t table3[CTL_TABLE_ROWS + 1];
static uint8_t tables_ready;
static void fill_tables(void) {
  for (int k = 0; k <= CTL_TABLE_ROWS; ++k) {
    table1[k] = (row1_t)ROW1(k);
    table2[k] = (row2_t)ROW2(k);
    table3[k] = (row3_t)ROW3(k);
  }
  tables_ready = 1;
}
#define ENSURE_TABLES() (tables_ready ? (void)0 : fill_tables())
#endif

/* A row as ctl_lerp_row reads it: (value, step) pairs, then tau (its step from the next row). */
#define ROW_PAIRS(T) ((sizeof(T) - sizeof(int32_t)) / (2 * sizeof(int16_t)))
_Static_assert(offsetof(row1_t, tau) == 4 * ROW_PAIRS(row1_t) && offsetof(row2_t, tau) == 4 * ROW_PAIRS(row2_t) &&
                   offsetof(row3_t, tau) == 4 * ROW_PAIRS(row3_t),
               "a model-table row is not (value, step) pairs followed by tau");

/* joints 1 and 2: e, alpha, beta (gamma, nu) are the struct's first fields, in the rows' order */
_Static_assert(offsetof(ctl_joint_fx_t, nu) == 4 * sizeof(int16_t), "ctl_joint_fx_t no longer starts with the five lengths");
#define FIELDS(t) ((int16_t *)(void *)(t))

static void joint1(ctl_angle_t q, ctl_joint_fx_t *t) {
  t->tau = ctl_lerp_row_at((const CTL_ROM int16_t *)table1, q, FIELDS(t), ROW_PAIRS(row1_t));
}

static void joint2(ctl_angle_t q, ctl_joint_fx_t *t) {
  t->tau = ctl_lerp_row_at((const CTL_ROM int16_t *)table2, q, FIELDS(t), ROW_PAIRS(row2_t));
}

static void joint3(ctl_angle_t q, ctl_joint_fx_t *t) {
  int16_t v[ROW_PAIRS(row3_t)];
  t->tau = ctl_lerp_row_at((const CTL_ROM int16_t *)table3, q, v, ROW_PAIRS(row3_t));
  t->e = v[0];
  t->gamma = v[1];
}

void ctl_all_joint_terms_fx(const ctl_angle_t a[3], ctl_joint_fx_t t[3]) {
  ENSURE_TABLES();
  joint1(a[0], &t[0]);
  joint2(a[1], &t[1]);
  joint3(a[2], &t[2]);
}

static void to_float_terms(const ctl_joint_fx_t *q, ctl_joint_terms_t *t) {
  t->e = ctl_float(q->e, 20);
  t->alpha = ctl_float(q->alpha, 21);
  t->beta = ctl_float(q->beta, 21);
  t->gamma = ctl_float(q->gamma, 20);
  t->nu = ctl_float(q->nu, 20);
  t->tau = ctl_float(q->tau, 30);
}

/* alpha's constant 2 d of each joint (joints 1, 2; joint 3 has no alpha) */
static const float alpha_offset[3] = {2.0f * D1, 2.0f * D2, 0.0f};

void ctl_joint_terms(int i, float q, ctl_joint_terms_t *t) {
  ctl_angle_t a[3] = {0, 0, 0};
  ctl_joint_fx_t j[3] = {{0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  a[i] = ctl_angle(q);
  ctl_all_joint_terms_fx(a, j);
  to_float_terms(&j[i], t); /* the terms a joint does not have stay 0 */
  t->alpha += alpha_offset[i];
}

void ctl_all_joint_terms(const ctl_angle_t a[3], ctl_joint_terms_t t[3]) {
  ctl_joint_fx_t j[3] = {{0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  ctl_all_joint_terms_fx(a, j);
  for (uint8_t i = 0; i < 3; ++i) {
    to_float_terms(&j[i], &t[i]);
    t[i].alpha += alpha_offset[i];
  }
}
