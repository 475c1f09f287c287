/* --odrive-config FILE: the emulated axes' saved configuration from a JSON file in the layout
 * `odrivetool backup-config` writes: 0.6.x a flat object {"axis0.controller.config.vel_gain":
 * 0.16, ...}, 0.5.x the same keys nested ({"axis0": {"controller": {"config": {...}}}}); both
 * are read. "axisK" is the rig's axis K (0 theta_1, 1 theta_2, 2 phi_3). Every key must be one
 * the emulation uses (wmr_odrv_key_find in the bus' protocol spelling), or one of the firmware's
 * keys the plant has no use for (board-level config.*, the encoder, motor and thermistor
 * calibration data: listed in docs/can.md), which are read and ignored. Values are JSON numbers
 * and true / false (and Infinity, -Infinity, as odrivetool writes them); enums are numbers.
 * Reads with stdio: the rig calls it before the real-time loop. */
#ifndef WMR_RIG_ODRIVE_CONFIG_H
#define WMR_RIG_ODRIVE_CONFIG_H

#include <stddef.h>

#include "odrive_can.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Applies the file's keys over c->axis[] (in c->protocol's spelling). 0; or -1 with a one-line
   message "FILE:LINE: ..." naming the key or the syntax error, c unchanged. *n_ignored (may be
   NULL) gets the number of firmware keys read and ignored. */
int wmr_odrv_config_load(const char *path, wmr_odrv_config *c, int *n_ignored, char *err, size_t errlen);
/* The same from a string (name is what messages call it). */
int wmr_odrv_config_parse(const char *text, const char *name, wmr_odrv_config *c, int *n_ignored, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
