/*
 * Joint angles from four IMUs, one per segment: base (hand), proximal, middle, distal link.
 *
 * Per link a complementary filter with a gyro-bias state estimates the flexion angle phi about
 * the sensor z axis (the joint axis; flexion positive; x along the link towards the tip):
 *     phi  += (w_z - b) dt                           every tick
 *     e     = wrap(phi_acc - phi),  phi_acc = atan2(-f_x, -f_y)
 *     phi  += k_phi e,  b -= k_b e                   one link per tick, each every N ticks
 * with f the specific force. Start-up calibration averages w_z while the hand is still;
 * zeroing stores each link's angle in the extended pose as its mounting offset. Joint angles:
 * MCP = phi1 - phi0, PIP = phi2 - phi1, DIP = phi3 - phi2.
 *
 * Cost per tick on the AVR: 4 x (fsub, fmul, fadd) plus at most one table atan2 (one fdiv)
 * and a few multiply-adds (docs/firmware.md, "Cycle counts").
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

typedef struct {
  float gyro_z;  /* rad/s */
  float accel_x; /* m/s^2, specific force */
  float accel_y;
} fusion_imu_t;

typedef enum { FUSION_CALIB_BUSY = 0, FUSION_CALIB_DONE, FUSION_CALIB_NOT_STILL } fusion_calib_t;

typedef struct {
  float phi[FUSION_LINKS];    /* rad, mounting offset removed */
  float bias[FUSION_LINKS];   /* gyro bias, rad/s */
  float offset[FUSION_LINKS]; /* mounting offsets, rad */
  float rate[FUSION_LINKS];   /* bias-corrected rate of the last update, rad/s */
  float dt_s;                 /* of the next update */
  float dt_nominal_s;         /* the tick period */
  float dt_min_s, dt_max_s;   /* fusion_set_dt()'s clamp */
  float k_phi, k_bias;        /* gains per correction */
  uint8_t accel_every;        /* N */
  uint8_t phase;              /* tick counter mod N */
  bool started;               /* phi initialised from the accelerometer */
  /* calibration */
  float calib_sum[FUSION_LINKS];
  float calib_ax[FUSION_LINKS], calib_ay[FUSION_LINKS]; /* specific force sums, m/s^2 */
  float calib_min[FUSION_LINKS], calib_max[FUSION_LINKS];
  uint16_t calib_n, calib_target;
  float still_rad_s;
} fusion_t;

/* dt_s: tick period; tau_s: complementary time constant; bias_tau_s: bias tracking time
 * constant; accel_every: N >= 1. */
void fusion_init(fusion_t *f, float dt_s, float tau_s, float bias_tau_s, uint8_t accel_every);
void fusion_calibrate_begin(fusion_t *f, uint16_t samples, float still_rad_s);
/* Adds one sample; DONE stores the biases and restarts the angles from the window's mean
 * accelerometer reading;
 * NOT_STILL means the window moved more than still_rad_s: begin again. */
fusion_calib_t fusion_calibrate_add(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]);
void fusion_update(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]);
/* The time since the previous update's samples, for the next update (the tick period unless
 * the loop overran); clamped to 0.25..4 times the period given to fusion_init(). */
void fusion_set_dt(fusion_t *f, float dt_s);
/* Links whose accelerometer the next fusion_update() reads (bit i: link i); the others need
 * only gyro_z, so the sensor bank can skip their accelerometer bytes. */
uint8_t fusion_accel_due(const fusion_t *f);
/* Removes from the accelerometer readings of the links in mask (bit i: link i) the
 * acceleration of the IMU's place, the centre of its link (finger.link_half_length_m): the
 * centripetal and tangential terms of every link from the hand out, from the bias-corrected
 * gyro rates, their change since the last update and the current joint angles. The hand
 * (link 0) is taken as still. Without it the slow sweep of the accelerometer calibration reads
 * its links' centripetal and tangential accelerations (~5-20 mg, most on the distal link) as
 * offsets; in the running fusion it halves the DIP estimate's error on the paper's trajectory
 * (docs/tuning.md). Cost: at most two table sin/cos and a few multiply-adds a link. */
void fusion_remove_link_accel(const fusion_t *f, fusion_imu_t in[FUSION_LINKS], uint8_t mask);
/* Mounting offsets := the current angles (call in the extended pose). */
void fusion_zero(fusion_t *f);
void fusion_joint_angles(const fusion_t *f, float q[FUSION_JOINTS]);
void fusion_joint_rates(const fusion_t *f, float qd[FUSION_JOINTS]);

#ifdef __cplusplus
}
#endif

#endif /* EXO_FUSION_H */
