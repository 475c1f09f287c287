/* wmr-demo-controller's state, shared by its modules: the options, the plant view, the I/O, the
 * control loops' sums (rig/main_controller.c: the loop; controller_args: the command line;
 * controller_law: the control law; controller_lcm, controller_can: the two transports). */
#ifndef WMR_RIG_CONTROLLER_H
#define WMR_RIG_CONTROLLER_H

#include <lcm/lcm.h>
#include <signal.h>

#include "wmr.h"

/* the robot's inputs, in the order of its model (tools/model/model_robot.py): tau_1, tau_2 drive the
   rear wheels, tau_3 steers; the firmware's axes and plant view follow it */
enum { NU = WMR_GEN_ROBOT_NU, DRIVE_1 = WMR_GEN_ROBOT_U_TAU_1, DRIVE_2 = WMR_GEN_ROBOT_U_TAU_2, STEER = WMR_GEN_ROBOT_U_TAU_3 };

/* cleared by SIGINT / SIGTERM: every wait gives up */
extern volatile sig_atomic_t ctl_running;

enum { FAULT_NONE, FAULT_SILENT, FAULT_NAN, FAULT_GARBAGE, FAULT_OVERLIMIT, FAULT_ESTOP, FAULT_COUNT };
extern const char *const kFaultNames[FAULT_COUNT];
/* finite and far above any torque limit the rig takes (its default is 5 N m) */
static const double kOverLimit = 1e3;
/* the tracking error after a fault is taken from this long after its end (the loops settle) */
static const double kSettle = 2.0;

typedef struct {
  const char *lcm_url, *can_iface, *path;
  char prefix[64], ch_cmd[96], ch_state[96];
  int nodes[NU], dir[NU], lockstep, quiet, fault;
  double rate, plant_rate, duration, speed, fault_t, fault_d, pace;
  long long fault_sent;     /* messages (LCM) or frames (CAN) that carried the fault; silent: ticks */
  /* plant view */
  double pos[NU], vel[NU]; /* theta_1, theta_2, phi_3 [rad], rates [rad/s] */
  int have[NU];
  wmr_terrain flat;         /* the model whose states the plant sends (its sizes, names) */
  wmr_model model;
  long long bad_states;     /* state-channel messages that are not the robot's wmr.state_t */
  long long state_seq, state_step;
  int got_state;
  double plant_t, x_c, y_c, gamma;
  /* I/O */
  lcm_t *lcm;
  int can_fd;
  long long session, seq; /* this process' boot id (wmr.command_t.session) and the next seq */
  /* control */
  double integ[2];
  double sum_e2[NU], max_e[NU];
  long long n_e;
  double after_e2[NU];      /* squared tracking error from kSettle after the fault's end */
  long long n_after;
  double armed_t[NU];       /* control time of the last arming of each axis (CAN) [s] */
  long long rearms;         /* axes re-armed after a trip this controller did not cause (CAN) */
} ctl;

#endif
