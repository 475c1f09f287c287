/* wmr-rig over SocketCAN, the input port of the loop (rig_port.h) when the torques come over CAN:
 * the emulated ODrive bus (rig/odrive/odrive_can.h) on a CAN_RAW socket. The frames read are handled and
 * answered, the cyclic frames (encoder estimates, heartbeats) go out at their rates, and with
 * --out every frame both ways is logged to can.log (candump -L). */
#ifndef WMR_RIG_RIG_CAN_H
#define WMR_RIG_RIG_CAN_H

#include <linux/can.h>
#include <stddef.h>
#include <stdint.h>

#include "odrive_can.h"
#include "odrive_config.h"
#include "rig_port.h"
#include "trajlog.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  /* options */
  const char *iface;          /* --can IFACE, or NULL: no CAN */
  wmr_odrv_config ocfg;       /* the bus; its axes' saved configuration is built by wmr_rig_can_setup */
  const char *odrive_config;  /* --odrive-config FILE, or NULL: the firmware's defaults */
  int nodes[WMR_ODRV_NAXES], nodes_set; /* --nodes: over the configuration's node ids */
  int watchdog_set;           /* --watchdog given: it also sets the axes' watchdog */
  double encoder_rate, heartbeat_rate; /* [Hz] --encoder-rate, --heartbeat-rate on every axis; 0:
                                          the configuration's message rates */
  /* the bus */
  int fd;                     /* -1: not open */
  wmr_odrv_bus bus;
  long long can_tx, can_tx_err;
  wmr_out canlog;             /* can.log, open when canlog.fd >= 0 */
  int io_failed;              /* a can.log write failed */
} wmr_rig_can;

/* Zeroes *c and sets its defaults (the firmware's configuration, no interface). */
void wmr_rig_can_defaults(wmr_rig_can *c);
/* The axes' saved configuration: the firmware's defaults of c->ocfg.protocol, then
   --odrive-config, then --nodes, --watchdog (watchdog_ms, when watchdog_set) and the rate
   options over every axis; then the bus. 0, or -1 with a one-line message (also without --can:
   the options are checked whether or not a bus is opened). */
int wmr_rig_can_setup(wmr_rig_can *c, double watchdog_ms, double torque_limit, char *err, size_t errlen);
/* Opens c->iface into c->fd. 0, or -1 with a one-line message ("--can IFACE: ..."). */
int wmr_rig_can_open(wmr_rig_can *c, char *err, size_t errlen);
void wmr_rig_can_close(wmr_rig_can *c);
/* The port (self = c). */
wmr_rig_port wmr_rig_can_port(wmr_rig_can *c);

/* Sends one frame without blocking: counted in can_tx and logged, or counted in can_tx_err. */
void wmr_rig_can_send(wmr_rig_can *c, const struct can_frame *f);

#ifdef __cplusplus
}
#endif
#endif
