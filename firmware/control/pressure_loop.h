/*
 * The inner pressure loop of the paper's Section 4: p = p_c + dp, dp = p_cmd - p_measured,
 * turned into a signed valve demand (+ inflate, - exhaust) with gain pressure_gain_per_pa,
 * limited to [-1, 1]. The valve driver applies deadband, duty limits and mutual exclusion.
 */
#ifndef EXO_CTL_PRESSURE_LOOP_H
#define EXO_CTL_PRESSURE_LOOP_H

#include "control/controller.h"
#include "core/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* p_law: the law's pressures (finite); p_meas: measured gauge pressures. Sets p_cmd_q9
 * (clamped into [0, CTL_P_CMD_SHARE p_max]), valve_demand_q15 and CTRL_FLAG_CLAMPED in out->flags. */
void ctl_pressure_loop(const settings_t *s, const float p_law[3], const float p_meas[3],
                       ctrl_output_t *out);

/* The loop's settings as the control step takes them (ctl_loop_gains_t, controller.h). */
void ctl_loop_gains(const settings_t *s, ctl_loop_gains_t *g);
/* The same loop on the law's and the measured pressures in 2^-9 Pa (the fixed-point law's
 * output, the MPRLS driver's). A kernel (control/ctl_kernels.h): AVR assembly in the image, the
 * C twin in ctl_kernels.c. */
void ctl_pressure_loop_q9(const ctl_loop_gains_t *g, const int32_t p_law_q9[3], const int32_t p_meas_q9[3],
                          ctrl_output_t *out);
/* The valve demand's fraction bits at the smallest gains (the product stays within int32). */
#define CTL_DEMAND_FRAC_MAX 30
/* Safe state: no pressure asked for, exhaust fully open. */
void ctl_vent(ctrl_output_t *out);
/* Commands stop this share of p_max below it: one inflate pulse (about 5 kPa in the MCP chamber
 * at the valves' shortest opening) must not carry the chamber over the supervisor's limit. */
#define CTL_P_CMD_SHARE 0.95f
/* The p_max in force: the setting, within (0, SETTINGS_P_MAX_CEILING_PA]. */
float ctl_p_max(const settings_t *s);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_PRESSURE_LOOP_H */
