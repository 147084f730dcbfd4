/*
 * Accelerometer offset calibration from a slow flexion sweep (no known poses needed).
 *
 * On a link turning about its z axis the accelerometer reads, in its own frame,
 *     f = R(-psi) w + d          (slow motion: gravity only)
 * with psi the angle the link has turned since the sweep began (the gyro, its bias from the
 * still calibration held for the sweep, integrated here: not the fused angle, which the
 * offsets themselves pull; 1 mrad of psi is 10 mg of offset), w the gravity
 * reading at the start and d the zero-g offset in x and y. Both enter linearly, so the least
 * squares fit over the sweep closes in a few running means per link:
 *     (1 - |m_G|^2) w = mean(R(-psi)^T f) - m_G^T mean(f),   d = mean(f) - m_G w,
 * m_G = mean R(-psi); as m_G m_G^T = |m_G|^2 I, that is d = (mean(f) - m_G mean(R(-psi)^T f))
 * / (1 - |m_G|^2). 1 - |m_G|^2 (the circular variance of psi) says whether the link turned
 * enough for d to be observable; a link that did not (the base IMU on the still hand) keeps
 * its offset. No sample is stored: a tick adds integers to six sums a link (psi in the fusion's
 * 2^-28 rad, its sin/cos from the fusion's table in Q15, f in 2^-8 m/s^2 rounded, which the
 * 4 mg of noise a sample dithers), and the fit divides them once, in accel_cal_offset().
 */
#ifndef EXO_ACCEL_CAL_H
#define EXO_ACCEL_CAL_H

#include <stdbool.h>
#include <stdint.h>

#include "core/fusion.h"
#include "core/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The smallest circular variance that counts as a sweep: about 28 deg of evenly spread
 * motion (a uniform sweep of width a has 1 - (sin(a/2) / (a/2))^2). */
#define ACCEL_CAL_MIN_SPREAD 0.02f
#define ACCEL_CAL_MIN_SAMPLES 50u

/* Samples a link takes at most (the sums stay within 2^30): 164 s at 200 Hz. */
#define ACCEL_CAL_MAX_SAMPLES 32767u

/* The sums of one link, in this order. */
enum { ACAL_C = 0, ACAL_S, ACAL_FX, ACAL_FY, ACAL_RX, ACAL_RY, ACAL_SUMS };

typedef struct {
  int32_t psi;            /* the link's turn since the sweep began, 2^-28 rad */
  int32_t sum[ACAL_SUMS]; /* of cos psi, sin psi (Q15), f (x, y), R(-psi)^T f (x, y) (2^-8 m/s^2) */
  uint16_t n;             /* accelerometer samples taken */
} accel_cal_link_t;

/* The moving links 1..FUSION_LINKS - 1 (the base IMU does not turn in the sweep: none kept). */
#define ACCEL_CAL_LINKS (FUSION_LINKS - 1)
typedef struct {
  accel_cal_link_t link[ACCEL_CAL_LINKS];   /* link i + 1 */
  int32_t gyro_bias[ACCEL_CAL_LINKS];       /* 2^-24 rad/s, held for the sweep: the fusion's own moves */
  uint8_t due; /* the link whose accelerometer is due (bit i: link i), 1..3 in turn; 0: no sweep */
} accel_cal_t;

/* Holds the fusion's gyro biases (those of the still calibration, tracked since) for the sweep. */
void accel_cal_begin(accel_cal_t *c, const fusion_t *f);
/* The accelerometer the sweep wants read this tick (bit i: link i; 0 when no sweep runs): one
 * moving link a tick, in turn (1, 2, 3), so each is sampled every 3 ticks and at every phase
 * of the valves' PWM period (4 ticks at 50 Hz and 200 Hz, 8 at 25 Hz: coprime with 3; the
 * fusion's one-link-in-4 pattern stays on one phase of 4 for 64 rounds, and the finger's
 * ringing there would read as an offset, docs/avr_hil.md, "The PIP estimate"). The
 * loop lets the fusion correct this same link during the sweep (fusion_correct_links): a sweep
 * tick reads one accelerometer burst and runs one link-acceleration chain, as any other tick.
 * Every moving link every tick cost the AVR image ~14 k cycles a tick more (over its 5 ms
 * tick); a third of the samples costs fit accuracy: 0.53 mg RMS against 0.43 (native, world
 * offsets 0, 32 seeds; the fusion's pattern 0.62; docs/avr_hil.md). */
uint8_t accel_cal_due(const accel_cal_t *c);
/* One tick: every moving link's gyro (its bias removed) over dt_q20 (2^-20 s) turns its psi;
 * the links in accel_mask (bit i: link i; pass accel_cal_due()) add their accelerometer
 * reading; the turn moves on to the next link. The readings in the fusion's fixed point, link
 * accelerations removed. */
void accel_cal_add_fx(accel_cal_t *c, const fusion_fx_imu_t in[FUSION_LINKS], uint16_t dt_q20,
                      uint8_t accel_mask);
/* The same from float readings and dt_s (tests). */
void accel_cal_add(accel_cal_t *c, const fusion_imu_t in[FUSION_LINKS], float dt_s, uint8_t accel_mask);
/* The fitted offset of one link (m/s^2, sensor x and y); false (d untouched) when the link
 * did not turn enough or has too few samples. */
bool accel_cal_offset(const accel_cal_t *c, uint8_t link, float d[2]);

/* Ends the sweep: adds the offsets fitted for IMUs 1..3 (the samples had the settings' offsets
 * removed already) to s. All or nothing: false, s untouched, when one of them did not turn
 * enough, the result is out of range, or no sweep was running. The offsets are read live each
 * tick and cached by no one, so the write leaves s's revision alone (settings.h). */
bool accel_cal_finish(accel_cal_t *c, settings_t *s);

#ifdef __cplusplus
}
#endif

#endif /* EXO_ACCEL_CAL_H */
