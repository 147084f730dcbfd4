/* The paper law's singular band (kinematics.h, ctl_paper_band): the hook the wrist solve's kernel
 * calls with |det| once a step. Its own file: the kernel's check (tests/control/kernels_avr.c)
 * links kinematics.c and puts a double of this hook in its place. */
#include "control/kinematics.h"

#include "control/law.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define POS_PER_M 4294967296.0 /* 2^CTL_POS_SHIFT */
#define C_ANG (33554432.0 / 3.14159265358979323846) /* ctl_angle_t units per rad: 2^25 / pi */
/* |sin q2| below CTL_PAPER_DAMPING_SIN, as det in Q32 m^2 */
#define DET_EPS ((int32_t)(CTL_PAPER_DAMPING_SIN * 4.0 * L1 * L2 * POS_PER_M))
_Static_assert(CTL_PAPER_REC_NUM == (uint32_t)(C_ANG * 64.0 + 0.5) &&
                   CTL_PAPER_QUARTER_PI_Q16 == (uint16_t)(3.14159265358979323846 / 4.0 * 65536.0 + 0.5),
               "ctl_paper_solve's constants (control/kinematics.h)");
_Static_assert(DET_EPS >= 16384L, "ctl_paper_solve's reciprocal needs |det| >= 2^14 outside the band");

/* In the singular band the paper law's 1/D becomes D/(D^2 + eps^2), the reciprocal of
 * D + eps^2 / D: the band is rare (a straight finger), float is fine there. The reciprocal as
 * the kernel takes it outside the band (dn clamped to 2^14: only a det that is nearly 0, the
 * step saturates). */
static __attribute__((noinline)) ctl_paper_rec_t damped_reciprocal(uint32_t ad) {
  const float df = (float)ad, eps = (float)DET_EPS;
  const float d = df + eps * eps / (df > 1.0f ? df : 1.0f);
  const uint32_t dq = d < 2.0e9f ? (uint32_t)d : 2000000000UL;
  const uint8_t e = ctl_shifts_below_2_15(dq);
  uint16_t dn = (uint16_t)ctl_shr32(dq, e);
  if (dn < 0x4000) dn = 0x4000;
  const ctl_paper_rec_t r = {ctl_div_q16(CTL_PAPER_REC_NUM, dn), (int8_t)e, 1};
  return r;
}

/* one compare a step: the float path is a call of its own (no register saves here) */
ctl_paper_rec_t ctl_paper_band(uint32_t ad) {
  if (ad >= (uint32_t)DET_EPS) {
    const ctl_paper_rec_t outside = {0, 0, 0};
    return outside;
  }
  return damped_reciprocal(ad);
}
