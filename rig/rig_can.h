/* wmr-rig over SocketCAN: the emulated ODrive bus (rig/odrive_can.h) on a CAN_RAW socket. The
 * frames read are handled and answered, the cyclic frames (encoder estimates, heartbeats) go out
 * at their rates, and with --out every frame both ways is logged to can.log (candump -L). */
#ifndef WMR_RIG_RIG_CAN_H
#define WMR_RIG_RIG_CAN_H

#include <linux/can.h>
#include <stddef.h>
#include <stdint.h>

#include "rig_loop.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Opens r->can_iface into r->can_fd. 0, or -1 with a one-line message ("--can IFACE: ..."). */
int wmr_rig_can_open(wmr_rig *r, char *err, size_t errlen);
void wmr_rig_can_close(wmr_rig *r);

/* Sends one frame without blocking: counted in can_tx and logged, or counted in can_tx_err. */
void wmr_rig_can_send(wmr_rig *r, const struct can_frame *f);
/* Reads one waiting frame, logs and handles it (answering what asks for an answer); *sync is set
   when it was an accepted SYNC. Returns 0 when nothing was waiting, else 1. */
int wmr_rig_can_read_one(wmr_rig *r, int *sync);
/* The axes' controllers on the joint estimates of the current state: tau (3) from the axes.
   Says on stderr when an axis watchdog expired. */
void wmr_rig_can_control(wmr_rig *r, double tau[WMR_ODRV_NAXES]);
/* After cycle r->cycles: the encoder estimates and heartbeats that are due. */
void wmr_rig_can_cyclic(wmr_rig *r);

/* The axes' safety state in the gate's terms. */
long long wmr_rig_can_trips(const wmr_rig *r);
int wmr_rig_can_fault(const wmr_rig *r, uint32_t fault);
/* accepted torque setpoints (Set_Input_*) over all axes */
long long wmr_rig_can_torque_updates(const wmr_rig *r);

#ifdef __cplusplus
}
#endif
#endif
