/*
 * Fault reason codes and the safety checks of the supervisor. The state machine itself
 * (BOOT -> IDLE -> RUN -> FAULT) lives in core/app.c; every path into FAULT goes through the
 * codes below, and the valves are put in their safe state in the same step.
 *
 * Sensor faults: (kind << 4) | device, kind a sensor_status_t (1 address NACK, 2 data NACK,
 * 3 bus error, 4 timeout, 5 identity mismatch, 6 frozen, 7 MPRLS integrity, 8 MPRLS
 * saturation, 9 MPRLS not powered, 10 MPRLS busy too long), device 0..3 the IMUs (base,
 * proximal, middle, distal), 4..6 the MPRLS (MCP, PIP, DIP), 7 the TCA9548A.
 */
#ifndef EXO_SUPERVISOR_H
#define EXO_SUPERVISOR_H

#include <stdint.h>

#include "drivers/sensor_status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FAULT_NONE 0x00u
#define FAULT_DEVICE_IMU(i) ((uint8_t)(i))
#define FAULT_DEVICE_PRS(c) ((uint8_t)(4u + (c)))
#define FAULT_DEVICE_MUX 7u
#define FAULT_SENSOR(status, device) ((uint8_t)(((uint8_t)(status) << 4) | (device)))
#define FAULT_OVERPRESSURE(chamber) ((uint8_t)(0xB0u | (chamber))) /* MCP 0, PIP 1, DIP 2 */
#define FAULT_JOINT_RANGE(joint) ((uint8_t)(0xC0u | (joint)))     /* MCP 0, PIP 1, DIP 2 */
#define FAULT_PNEUMATIC(chamber) ((uint8_t)(0xD0u | (chamber)))   /* leak / supply loss: core/pneumatic_watch.h */
#define FAULT_LOOP_OVERRUN 0xE1u   /* overrun_limit overrunning ticks in a row */
#define FAULT_WATCHDOG_RESET 0xE2u /* the MCU was reset by its watchdog */
#define FAULT_CONTROLLER 0xE3u     /* the controller reported a non-finite value */
#define FAULT_NOT_STILL 0xE4u      /* start-up calibration never saw the hand still */

/* FAULT_OVERPRESSURE(c) for the first chamber above min(p_max_pa, the 150 kPa ceiling) or not
 * finite, else FAULT_NONE. */
uint8_t supervisor_check_pressure(const float p_pa[3], float p_max_pa);
/* FAULT_JOINT_RANGE(j) for the first joint outside its anatomical range +- margin (or not
 * finite), else FAULT_NONE. */
uint8_t supervisor_check_joints(const float q[3], float margin_rad);
/* q clamped into the anatomical ranges (finite q). */
void supervisor_clamp_to_range(float q[3]);

#ifdef __cplusplus
}
#endif

#endif /* EXO_SUPERVISOR_H */
