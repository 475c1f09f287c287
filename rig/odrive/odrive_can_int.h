/* What the files of the ODrive codec share (odrive_can.c: the frame table, the bus and the axis
 * state machine; odrive_rx.c: received frames; odrive_tx.c: the frames the plant sends;
 * odrive_keys.c: the configuration keys and their SDO endpoints). Not for use outside them. */
#ifndef WMR_RIG_ODRIVE_CAN_INT_H
#define WMR_RIG_ODRIVE_CAN_INT_H

#include <float.h>
#include <math.h>

#include "odrive_can.h"

#define TWO_PI 6.283185307179586476925286766559
#define ENCODER_CPR 8192 /* 0.5 encoder.config.cpr default: Get_Encoder_Count, Set_Linear_Count */
#define GPIO_COUNT 17    /* 0.5 ODrive v3.6: Get_ADC_Voltage's gpio numbers 0..16 */


/* a double as a float32 the plant may put on the bus: never inf or NaN (saturated; NaN -> 0) */
static inline float f32_sat(double x) {
  if (isnan(x)) return 0.0f;
  if (x > (double)FLT_MAX) return FLT_MAX;
  if (x < -(double)FLT_MAX) return -FLT_MAX;
  return (float)x;
}

/* x fits a float32 without overflowing to inf */
static inline int f32_ok(double x) { return isfinite(x) && !isinf((float)x); }

static inline int axis_ok(const wmr_odrv_bus *b, int axis) { return b && axis >= 0 && axis < WMR_ODRV_NAXES; }

static inline int is_calibration(uint32_t s) {
  return s == WMR_ODRV_STATE_MOTOR_CALIBRATION || s == WMR_ODRV_STATE_ENCODER_INDEX_SEARCH ||
         s == WMR_ODRV_STATE_ENCODER_OFFSET_CALIBRATION || s == WMR_ODRV_STATE_ENCODER_DIR_FIND;
}

/* a Get_* the host asks with an RTR frame (Heartbeat is not one: it is only sent) */
static inline int is_request(const wmr_odrv_frame *fr) {
  return fr && (fr->kind == WMR_ODRV_KIND_REQUEST || fr->kind == WMR_ODRV_KIND_CYCLIC_REQUEST);
}

/* a frame wmr_odrv_reply answers with */
static inline int is_answered(const wmr_odrv_frame *fr) {
  return is_request(fr) || (fr && (fr->kind == WMR_ODRV_KIND_ANSWER || fr->answered));
}

/* the live (non-configuration) endpoints of 0.6.10 that the plant serves by SDO */
enum { EP_VBUS = 1, EP_IBUS = 2, EP_ACTIVE_ERRORS = 175, EP_DISARM_REASON = 176, EP_CURRENT_STATE = 180,
       EP_REQUESTED_STATE = 181, EP_POS_ESTIMATE = 182, EP_VEL_ESTIMATE = 183, EP_TORQUE_ESTIMATE = 350,
       EP_INPUT_POS = 367, EP_INPUT_VEL = 368, EP_INPUT_TORQUE = 369, EP_TRAJECTORY_DONE = 374,
       EP_PROCEDURE_RESULT = 532, EP_WATCHDOG_FEED = 536, EP_SAVE = 606, EP_ERASE = 608, EP_REBOOT = 609,
       EP_CLEAR_ERRORS = 629, EP_TORQUE_CONSTANT = 259 };


/* odrive_keys.c: the configuration key served as endpoint id (NULL: none), and whether a key's
   SDO value is one byte */
const wmr_odrv_key *wmr_odrv_sdo_key(int id);
int wmr_odrv_key_one_byte(const wmr_odrv_key *k);

/* odrive_can.c: the axis state machine (docs/can.md, "Axis states") */
void wmr_odrv_latch(wmr_odrv_axis *a, double now, uint32_t fault);
void wmr_odrv_request_state(wmr_odrv_bus *b, wmr_odrv_axis *a, double now, uint32_t s);
void wmr_odrv_clear_errors(wmr_odrv_bus *b, int k);
void wmr_odrv_reboot(wmr_odrv_bus *b, int k, double now);

/* odrive_tx.c: the 0.6 error code of a set of faults (WMR_ODRV_FAULT_*) */
uint32_t wmr_odrv_err06(uint32_t faults);

#endif
