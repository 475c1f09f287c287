/* The rig's ports: what the real-time loop (rig_loop.h) sees of a transport. The loop owns the
 * plant and the clock; a transport (rig_lcm.h, rig_can.h) implements a table of functions, as
 * LCM's own providers do (lcm_provider_vtable_t), and never includes the loop's header. The loop
 * has one input port (the torques: LCM commands through the gate, or the CAN axes) and one output
 * port (the state and the status: LCM); a transport that is both is given as both.
 * docs/rig.md ("Inside the rig") has the call order. */
#ifndef WMR_RIG_RIG_PORT_H
#define WMR_RIG_RIG_PORT_H

#include <stdint.h>

#include "gate.h"
#include "json.h"
#include "latency.h"
#include "wmr.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { WMR_RIG_MAX_AXES = 8 }; /* axes an input port may report (the CAN bus has 3) */

/* The input port's command counters and safety state, in the gate's terms whichever transport
   carries the commands (the status message and the summary show them). */
typedef struct {
  long long trips, accepted, rejected, late, restarts, session, estops;
  int watchdog, estop;            /* WMR_WATCHDOG_*, latched estop */
  int by_reason;                  /* 1: rejected_by_reason holds the gate's reasons */
  long long rejected_by_reason[WMR_GATE_R_COUNT];
  int naxes;                      /* CAN: the axes' states and errors, frames in and out */
  int8_t axis_state[WMR_RIG_MAX_AXES];
  int64_t axis_error[WMR_RIG_MAX_AXES];
  long long can_rx, can_rejected, can_tx, can_tx_err;
} wmr_rig_cmd_health;

/* The rig as a port sees it at a call (filled by the loop). */
typedef struct {
  const wmr_model *model;
  const wmr_data *d;
  double now;                     /* the gate's and the axes' clock: plant time in lockstep */
  double rate;                    /* [Hz] plant steps per second */
  double host_s;                  /* host monotonic since the start [s] (the status' utime) */
  int lockstep;
  int plant_status;               /* first error, or WMR_OK */
  long long cycles, missed;       /* cycles run; real-time periods skipped */
  double step_max_us;
  const wmr_latency *lat;         /* real time: the cycles' lateness */
  const wmr_rig_cmd_health *cmd;  /* the input port's counters (output ports only) */
} wmr_rig_view;

/* What a read asks the lockstep loop to do. */
enum { WMR_RIG_ASK_NONE = 0, WMR_RIG_ASK_CYCLE = 1, WMR_RIG_ASK_ANSWER = 2 };

/* A NULL entry is a port that does not do that. */
typedef struct {
  int (*fd)(void *self);          /* the descriptor to poll, or -1 */
  int burst;                      /* lockstep: reads per readable poll (a frame bus: many) */
  /* Handles one waiting input. 0 when nothing was waiting, else 1, with *ask set: run one cycle
     and answer (an accepted command, a SYNC), answer only (a refused command), or nothing. */
  int (*read)(void *self, const wmr_rig_view *v, int *ask);
  void (*torques)(void *self, const wmr_rig_view *v, double *tau); /* input: this cycle's (nu) */
  void (*plant_fault)(void *self);                                  /* input: the plant stopped */
  void (*cycled)(void *self, const wmr_rig_view *v);                /* after each cycle */
  void (*state)(void *self, const wmr_rig_view *v);                 /* output: publish the state */
  void (*status)(void *self, const wmr_rig_view *v, int final);     /* output: the rig's health */
  void (*health)(const void *self, wmr_rig_cmd_health *h);          /* input: its counters */
  /* a log write failed (the run ends): 1, with its errno (0 if unknown) and the log's name */
  int (*failed)(const void *self, int *err, const char **what);
  /* its part of summary.json: WMR_RIG_SUM_LOGS (after the command counters: its own logs) or
     WMR_RIG_SUM_BUS (after watchdog_trips: the bus and its axes) */
  void (*summary)(const void *self, wmr_json *j, int part);
} wmr_rig_port_vt;
enum { WMR_RIG_SUM_LOGS = 1, WMR_RIG_SUM_BUS = 2 };

typedef struct {
  const wmr_rig_port_vt *vt;
  void *self;
} wmr_rig_port;

#ifdef __cplusplus
}
#endif
#endif
