/*
 * Joint angles from four IMUs, one per segment: base (hand), proximal, middle, distal link.
 *
 * Per link a complementary filter with a gyro-bias state estimates the flexion angle phi about
 * the sensor z axis (the joint axis; flexion positive; x along the link towards the tip):
 *     phi  += (w_z - b) dt                           every tick
 *     e     = wrap(phi_acc - phi),  phi_acc = atan2(-f_x, -f_y)
 *     phi  += k_phi e,  b -= k_b e                   one link per tick, each every N ticks
 * (the pattern turns by one tick every FUSION_TURN_ROUNDS rounds of N: below)
 * with f the specific force. Start-up calibration averages w_z while the hand is still;
 * zeroing stores each link's angle in the extended pose as its mounting offset. Joint angles:
 * MCP = phi1 - phi0, PIP = phi2 - phi1, DIP = phi3 - phi2.
 *
 * The filter runs in fixed point (a soft-float add is ~110 cycles on the AVR, an integer one 4):
 * angles in 2^-28 rad (kept in [-pi, pi]), gyro rates and biases in 2^-24 rad/s,
 * specific force in 2^-20 m/s^2; floats only at the edges (readings in, joint angles out).
 * Cost per tick on the AVR: docs/firmware.md, "Cycle counts".
 */
#ifndef EXO_FUSION_H
#define EXO_FUSION_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FUSION_LINKS 4
#define FUSION_JOINTS 3

/* The correction pattern turns by one tick (every link's correction one tick earlier) every
 * this many rounds of N ticks, so that over N of these stretches (5.1 s at N = 4 and 200 Hz)
 * each link is read at every phase of the valves' PWM period, whatever that period and
 * whichever tick the fusion was restarted on. Why slowly: the accelerometer's error after the
 * link-acceleration removal (the valves' ringing) is negatively correlated one and two PWM
 * periods apart, so corrections of a link one period apart cancel much of each other's slow
 * error; a pattern that moves every round (or N = 5) reads every phase too, but loses that
 * and doubles the PIP and DIP estimate errors (docs/avr_hil.md, "The correction pattern
 * against the valves' PWM"). Here 63 of 64 gaps stay N ticks. */
#define FUSION_TURN_ROUNDS 64u /* a power of two (a mask of the round count) */

typedef struct {
  float gyro_z;  /* rad/s */
  float accel_x; /* m/s^2, specific force */
  float accel_y;
} fusion_imu_t;

/* The fusion's fixed point: fractional bits of each quantity, and one tick's readings. */
#define FUSION_ANGLE_Q 28 /* rad */
#define FUSION_RATE_Q 24  /* rad/s, gyro readings and rates */
#define FUSION_BIAS_Q 24  /* rad/s */
#define FUSION_ACCEL_Q 20 /* m/s^2 */
typedef struct {
  int32_t gyro_z;   /* 2^-24 rad/s */
  int32_t accel[2]; /* 2^-20 m/s^2, x and y; only for the links of the mask it was made with */
  /* the accelerometer read the end of its range (mpu6050_sample_t): the update and the
   * accelerometer calibration leave the reading out (the link keeps its gyro angle) */
  uint8_t accel_clipped;
} fusion_fx_imu_t;

typedef enum { FUSION_CALIB_BUSY = 0, FUSION_CALIB_DONE, FUSION_CALIB_NOT_STILL } fusion_calib_t;

typedef struct {
  int32_t phi;    /* 2^-28 rad in [-pi, pi], mounting offset removed */
  int32_t bias;   /* gyro bias, 2^-24 rad/s */
  int32_t offset; /* mounting offset, 2^-28 rad */
  int32_t rate;   /* bias-corrected rate of the last update, 2^-24 rad/s */
  /* calibration: sums of gyro_z (2^-16 rad/s) and specific force (2^-12 m/s^2, x and y), within
   * int32 for 500 samples at +-35 rad/s and +-16 g; the window's first gyro_z (2^-16 rad/s) */
  int32_t calib_sum, calib_f[2], calib_first;
} fusion_link_t;

typedef struct {
  fusion_link_t link[FUSION_LINKS];
  uint16_t dt_q20;            /* of the next update, 2^-20 s */
  uint16_t dt_nominal_q20;    /* the tick period */
  uint16_t k_phi_q16;         /* angle gain per correction, 2^-16 */
  uint16_t k_bias_q20;        /* bias gain per correction, (rad/s)/rad in 2^-20 */
  uint16_t inv_dt_q4;         /* 1 / dt_q20, 2^-4 Hz (the tangential term) */
  uint16_t inv_dt_nominal_q4; /* 1 / the tick period */
  uint8_t accel_every;        /* N */
  uint8_t phase;              /* tick of the round of N ticks */
  uint8_t rounds;             /* rounds of N ticks, mod 256 */
  uint8_t correct_mask;       /* links corrected instead of the phase's (0: the phase's) */
  bool started;               /* phi initialised from the accelerometer */
  uint16_t calib_n, calib_target;
  uint16_t still_q16; /* 2^-16 rad/s */
} fusion_t;

/* dt_s: tick period; tau_s: complementary time constant; bias_tau_s: bias tracking time
 * constant; accel_every: N >= 1. */
void fusion_init(fusion_t *f, float dt_s, float tau_s, float bias_tau_s, uint8_t accel_every);
/* still_rad_s: below 1 rad/s (kept in 2^-16 rad/s, 16 bits; larger saturates there). */
void fusion_calibrate_begin(fusion_t *f, uint16_t samples, float still_rad_s);
/* Adds one sample; DONE stores the biases and restarts the angles from the window's mean
 * accelerometer reading;
 * NOT_STILL means a gyro moved more than still_rad_s from its first sample of the window (the
 * window spans at most twice that): begin again. */
fusion_calib_t fusion_calibrate_add_fx(fusion_t *f, const fusion_fx_imu_t in[FUSION_LINKS]);
/* The same from float readings (tests). */
fusion_calib_t fusion_calibrate_add(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]);
/* The readings in the fusion's fixed point: every gyro, the accelerometers of the links in
 * accel_mask (bit i: link i; the others' accel is left unset), none clipped. Saturated at
 * +-128 rad/s and +-2048 m/s^2; NaN and infinities read 0. */
void fusion_to_fixed(const fusion_imu_t in[FUSION_LINKS], uint8_t accel_mask,
                     fusion_fx_imu_t out[FUSION_LINKS]);
/* One tick: integrates every gyro over the time since the last samples and corrects the links
 * whose accelerometer is due (fusion_accel_due(): in must hold their accel) and not clipped
 * (a clipped link's correction waits for its next turn). The time: set by
 * fusion_set_dt_ticks(). */
void fusion_update_fx(fusion_t *f, const fusion_fx_imu_t in[FUSION_LINKS]);
/* fusion_update_fx() of float readings (the tests' and the bench's entry). */
void fusion_update(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]);
/* The time since the previous update's samples, for the next update, in control ticks: one
 * unless the loop overran; clamped to 4 periods of fusion_init()'s and to 62.5 ms (the 2^-20 s
 * step in 16 bits). Ticks, not the time the code read the samples: the IMUs sample on their
 * own clock, so the read time would add only the code's jitter (on the board microseconds that
 * move with unrelated code, which the closed loop amplifies; natively none). */
void fusion_set_dt_ticks(fusion_t *f, uint16_t ticks);
/* Links whose accelerometer the next fusion_update() reads (bit i: link i); the others need
 * only gyro_z, so the sensor bank can skip their accelerometer bytes. */
uint8_t fusion_accel_due(const fusion_t *f);
/* The links the next updates correct (bit i: link i) instead of the one-link-in-N pattern,
 * whose phase still counts on; 0 goes back to the pattern. For a calibration that reads other
 * links than the pattern's (accel_cal_due()): the fusion corrects those, and a tick reads and
 * rids of link accelerations one set of accelerometers. Each correction keeps the gain of
 * one in N ticks. */
void fusion_correct_links(fusion_t *f, uint8_t mask);
/* Removes from the accelerometer readings of the links in mask (bit i: link i) the
 * acceleration of the IMU's place, the centre of its link (finger.link_half_length_m): the
 * centripetal and tangential terms of every link from the hand out, from the bias-corrected
 * gyro rates, their change since the last update and the current joint angles. The hand
 * (link 0) is taken as still. Without it the slow sweep of the accelerometer calibration reads
 * its links' centripetal and tangential accelerations (~5-20 mg, most on the distal link) as
 * offsets; in the running fusion it halves the DIP estimate's error on the paper's trajectory
 * (docs/tuning.md). Call before the update of the same readings. Cost: at most two table
 * sin/cos and a few 16 x 16-bit products a link. The tangential term divides by the tick
 * period unless the time since the last samples is off it by more than 1/16. */
void fusion_remove_link_accel_fx(const fusion_t *f, fusion_fx_imu_t in[FUSION_LINKS], uint8_t mask);
/* The same on float readings (tests). */
void fusion_remove_link_accel(const fusion_t *f, fusion_imu_t in[FUSION_LINKS], uint8_t mask);
/* Link i's angle (rad, mounting offset removed) and gyro bias (rad/s), as floats. */
float fusion_link_angle(const fusion_t *f, uint8_t link);
float fusion_link_bias(const fusion_t *f, uint8_t link);
/* sin and cos of an angle in 2^-28 rad within [-pi, pi], Q15 (|error| < 2.2e-5): control's
 * table (ctl_sincos_q15), which the link-acceleration removal turns with, for the accelerometer
 * calibration's sweep angle. */
void fusion_sincos_q15(int32_t angle, int16_t *s, int16_t *c);
/* angle += rate dt_q20 (2^-28 rad, 2^-24 rad/s, 2^-20 s), wrapped into [-pi, pi]; |rate dt| < 2 pi
 * (the gyro's range over a clamped dt). */
int32_t fusion_turn(int32_t angle, int32_t rate, uint16_t dt_q20);
/* Mounting offsets := the current angles (call in the extended pose). */
void fusion_zero(fusion_t *f);
/* The joint angles (rad) and the joint rates (rad/s, bias-corrected). */
void fusion_joints(const fusion_t *f, float q[FUSION_JOINTS], float qd[FUSION_JOINTS]);
/* The joint angles alone (tests). */
void fusion_joint_angles(const fusion_t *f, float q[FUSION_JOINTS]);

#ifdef __cplusplus
}
#endif

#endif /* EXO_FUSION_H */
