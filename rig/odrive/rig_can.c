/* wmr-rig over SocketCAN (rig_can.h). */
#define _DEFAULT_SOURCE /* gettimeofday */
#include "rig_can.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "can_log.h"
#include "can_socket.h"

_Static_assert(WMR_ODRV_NAXES <= WMR_RIG_MAX_AXES, "the port's axis arrays");

void wmr_rig_can_defaults(wmr_rig_can *c) {
  memset(c, 0, sizeof *c);
  wmr_odrv_config_default(&c->ocfg);
  c->fd = -1;
  c->canlog.fd = -1;
}

int wmr_rig_can_setup(wmr_rig_can *c, double watchdog_ms, double torque_limit, char *err, size_t errlen) {
  wmr_odrv_config *o = &c->ocfg;
  o->torque_limit = torque_limit;
  for (int k = 0; k < WMR_ODRV_NAXES; k++) wmr_odrv_axis_config_stock(&o->axis[k], o->protocol, k);
  if (c->odrive_config && wmr_odrv_config_load(c->odrive_config, o, NULL, err, errlen) != 0) {
    char why[512];
    snprintf(why, sizeof why, "option --odrive-config: %s", err);
    snprintf(err, errlen, "%s", why);
    return -1;
  }
  for (int k = 0; k < WMR_ODRV_NAXES; k++) {
    wmr_odrv_axis_config *a = &o->axis[k];
    if (c->nodes_set) a->node_id = c->nodes[k];
    if (c->watchdog_set) { /* --watchdog MS: as axis.config.watchdog_timeout with enable_watchdog */
      a->enable_watchdog = watchdog_ms > 0;
      a->watchdog_timeout = (float)(watchdog_ms * 1e-3);
    }
    if (c->encoder_rate > 0) a->msg_rate_ms[WMR_ODRV_MSG_ENCODER] = (uint32_t)fmax(1.0, round(1000.0 / c->encoder_rate));
    if (c->heartbeat_rate > 0) a->msg_rate_ms[WMR_ODRV_MSG_HEARTBEAT] = (uint32_t)fmax(1.0, round(1000.0 / c->heartbeat_rate));
  }
  if (wmr_odrv_bus_init(&c->bus, o, 0.0) != 0) {
    snprintf(err, errlen, "the CAN axes' node ids (--nodes, --odrive-config) must be distinct, in 0..63");
    return -1;
  }
  return 0;
}

int wmr_rig_can_open(wmr_rig_can *c, char *err, size_t errlen) {
  c->fd = wmr_can_socket_open(c->iface, err, errlen);
  return c->fd < 0 ? -1 : 0;
}

void wmr_rig_can_close(wmr_rig_can *c) {
  if (c->fd >= 0) close(c->fd);
  c->fd = -1;
}

static void can_log(wmr_rig_can *c, const struct can_frame *f) {
  if (c->canlog.fd < 0) return;
  struct timeval tv;
  gettimeofday(&tv, NULL);
  char line[128];
  if (wmr_can_log_format(line, sizeof line, (long long)tv.tv_sec, (long)tv.tv_usec, c->iface, f) >= 0) {
    wmr_out_printf(&c->canlog, "%s\n", line);
    if (wmr_out_row(&c->canlog) != 0) c->io_failed = 1;
  }
}

void wmr_rig_can_send(wmr_rig_can *c, const struct can_frame *f) {
  ssize_t n = send(c->fd, f, sizeof *f, MSG_DONTWAIT);
  if (n != (ssize_t)sizeof *f) {
    c->can_tx_err++; /* ENOBUFS when nobody drains the bus: counted, never fatal */
    return;
  }
  c->can_tx++;
  can_log(c, f);
}

/* the plant coordinates behind the CAN axes: one axis per model input, on the coordinate it drives
   (the robot's theta_1, theta_2, phi_3) */
_Static_assert(WMR_ODRV_NAXES == WMR_GEN_ROBOT_NU, "one ODrive axis per robot input");
static const int kAxisCoord[WMR_ODRV_NAXES] = {WMR_GEN_ROBOT_U_TAU_1_COORD, WMR_GEN_ROBOT_U_TAU_2_COORD,
                                               WMR_GEN_ROBOT_U_TAU_3_COORD};

/* ---------- the port ---------- */

static int port_fd(void *self) { return ((wmr_rig_can *)self)->fd; }

/* lockstep: the loop runs one cycle per SYNC, in order, so frames after a SYNC apply to the next
   one; in real time a SYNC means nothing */
static int port_read(void *self, const wmr_rig_view *v, int *ask) {
  wmr_rig_can *c = self;
  struct can_frame f;
  *ask = WMR_RIG_ASK_NONE;
  ssize_t n = recv(c->fd, &f, sizeof f, MSG_DONTWAIT);
  if (n < 0) return 0;
  if (n != (ssize_t)sizeof f) return 1; /* CAN FD or truncated: not ours */
  can_log(c, &f);
  wmr_odrv_event ev;
  wmr_odrv_handle(&c->bus, v->now, &f, &ev);
  if (ev.result == WMR_ODRV_ACCEPTED) {
    struct can_frame a;
    for (int k = 0; k < WMR_ODRV_NAXES; k++) /* one answer, or one per axis (an Address broadcast) */
      if ((ev.replies >> k & 1) && wmr_odrv_reply(&c->bus, k, ev.reply, &a) == 0) wmr_rig_can_send(c, &a);
    if (ev.sync) *ask = WMR_RIG_ASK_CYCLE;
  }
  return 1;
}

static void port_torques(void *self, const wmr_rig_view *v, double *tau) {
  wmr_rig_can *c = self;
  /* the axes' controllers close their loops on the joint estimates at the start of the step */
  double q[WMR_ODRV_NAXES], qd[WMR_ODRV_NAXES];
  for (int i = 0; i < WMR_ODRV_NAXES; i++) {
    q[i] = v->d->q[kAxisCoord[i]];
    qd[i] = v->d->qd[kAxisCoord[i]];
  }
  if (wmr_odrv_update(&c->bus, v->now, 1.0 / v->rate, q, qd, tau) > 0)
    fprintf(stderr, "wmr-rig: t = %.6f s: CAN watchdog expired on an axis (heartbeat shows it; Clear_Errors re-arms)\n", v->d->t);
}

static void port_plant_fault(void *self) { wmr_odrv_plant_fault(&((wmr_rig_can *)self)->bus); }

static void port_cycled(void *self, const wmr_rig_view *v) {
  wmr_rig_can *c = self;
  /* message by message, axis by axis: the encoder frames of all axes, then the heartbeats, ... */
  for (int m = 0; m < WMR_ODRV_MSG_COUNT; m++)
    for (int i = 0; i < WMR_ODRV_NAXES; i++) {
      struct can_frame f;
      if (wmr_odrv_cyclic_due(&c->bus, i, m, v->cycles, v->rate) && wmr_odrv_cyclic_frame(&c->bus, i, m, &f) == 0)
        wmr_rig_can_send(c, &f);
    }
}

static int any_fault(const wmr_rig_can *c, uint32_t fault) {
  for (int i = 0; i < WMR_ODRV_NAXES; i++)
    if (c->bus.axis[i].faults & fault) return 1;
  return 0;
}

/* the axes' safety state in the gate's terms: commands are the accepted torque setpoints
   (Set_Input_*) over all axes, the rejected ones the bus's refused frames */
static void port_health(const void *self, wmr_rig_cmd_health *h) {
  const wmr_rig_can *c = self;
  memset(h, 0, sizeof *h);
  for (int i = 0; i < WMR_ODRV_NAXES; i++) {
    h->trips += c->bus.axis[i].watchdog_trips;
    h->accepted += c->bus.axis[i].torque_updates;
    h->axis_state[i] = (int8_t)c->bus.axis[i].axis_state;
    h->axis_error[i] = (int64_t)wmr_odrv_axis_error(&c->bus, i);
  }
  h->rejected = c->bus.rejected;
  h->watchdog = any_fault(c, WMR_ODRV_FAULT_WATCHDOG) ? WMR_WATCHDOG_TRIPPED : WMR_WATCHDOG_OK;
  h->estop = any_fault(c, WMR_ODRV_FAULT_ESTOP);
  h->naxes = WMR_ODRV_NAXES;
  h->can_rx = c->bus.rx;
  h->can_rejected = c->bus.rejected;
  h->can_tx = c->can_tx;
  h->can_tx_err = c->can_tx_err;
}

static int port_failed(const void *self, int *err, const char **what) {
  const wmr_rig_can *c = self;
  *err = c->canlog.err;
  *what = "can.log";
  return c->io_failed || c->canlog.err;
}

static void port_summary(const void *self, wmr_json *j, int part) {
  const wmr_rig_can *c = self;
  if (part != WMR_RIG_SUM_BUS) return;
  wmr_json_int(j, "can_rx", c->bus.rx);
  wmr_json_int(j, "can_accepted", c->bus.accepted);
  wmr_json_int(j, "can_rejected", c->bus.rejected);
  wmr_json_int(j, "can_ignored", c->bus.ignored);
  wmr_json_object(j, "can_rejected_by_reason", 1);
  for (int k = 1; k < WMR_ODRV_R_COUNT; k++) wmr_json_int(j, wmr_odrv_reason_str(k), c->bus.rej[k]);
  wmr_json_end(j);
  wmr_json_str(j, "odrive_protocol", c->ocfg.protocol == WMR_ODRV_PROTO_05 ? "0.5" : "0.6");
  wmr_json_array(j, "axes", 0);
  for (int i = 0; i < WMR_ODRV_NAXES; i++) {
    const wmr_odrv_axis *a = &c->bus.axis[i];
    wmr_json_object(j, NULL, 1);
    wmr_json_int(j, "node", a->node_id);
    wmr_json_int(j, "dir", a->dir);
    wmr_json_int(j, "axis_state", (unsigned)a->axis_state);
    wmr_json_int(j, "axis_error", (unsigned)wmr_odrv_axis_error(&c->bus, i));
    wmr_json_int(j, "control_mode", (unsigned)a->conf.control_mode);
    wmr_json_int(j, "input_mode", (unsigned)a->conf.input_mode);
    wmr_json_int(j, "reboots", a->reboots);
    wmr_json_int(j, "watchdog_trips", a->watchdog_trips);
    wmr_json_end(j);
  }
  wmr_json_end(j);
}

static const wmr_rig_port_vt kCanPort = {
    .fd = port_fd, .burst = 256, .read = port_read, .torques = port_torques, .plant_fault = port_plant_fault,
    .cycled = port_cycled, .health = port_health, .failed = port_failed, .summary = port_summary,
};

wmr_rig_port wmr_rig_can_port(wmr_rig_can *c) { return (wmr_rig_port){&kCanPort, c}; }
