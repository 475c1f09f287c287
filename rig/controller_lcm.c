/* wmr-demo-controller over LCM (see controller_lcm.h): wmr.state_t in, wmr.command_t out. */
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#include "controller_lcm.h"
#include "state_msg.h"
#include "wmr_command_t.h"

/* Raw subscription: the lengths are checked before lcm-gen's decoder allocates by them (any
   version of wmr.state_t, state_msg.h), and a state of another model is ignored (said once)
   instead of read out of its bounds. */
static void on_state(const lcm_recv_buf_t *rb, const char *ch, void *user) {
  ctl *c = user;
  const wmr_model *m = &c->model;
  char why[160] = "";
  static wmr_data d;
  wmr_state_msg_meta meta;
  if (wmr_state_msg_read(m, rb->data, rb->data_size, &d, &meta, why, sizeof why) != 0) {
    if (c->bad_states++ == 0) fprintf(stderr, "wmr-demo-controller: %s: ignoring a message that is not the robot's wmr.state_t (%s)\n", ch, why);
    return;
  }
  c->state_seq = meta.cmd_seq;
  c->x_c = d.q[WMR_ROBOT_XC];
  c->y_c = d.q[WMR_ROBOT_YC];
  c->gamma = d.q[WMR_ROBOT_GAMMA];
  for (int i = 0; i < NU; i++) {
    const int k = wmr_input_coord(m, i);
    c->pos[i] = d.q[k];
    c->vel[i] = d.qd[k];
    c->have[i] = 1;
  }
  c->state_step = d.step;
  c->plant_t = d.t;
  c->got_state = 1;
}

lcm_subscription_t *ctl_lcm_subscribe(ctl *c) { return lcm_subscribe(c->lcm, c->ch_state, on_state, c); }

void ctl_send_lcm(ctl *c, const double *tau, int mode) {
  wmr_command_t m;
  double store[NU];
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  wmr_command_to_msg(NU, (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000, c->session, c->seq++, tau, mode, store, &m);
  wmr_command_t_publish(c->lcm, c->ch_cmd, &m);
}

/* waits for a state with cmd_seq >= want (lockstep); 0 ok, -1 timeout */
int ctl_wait_state_seq(ctl *c, long long want, int timeout_ms) {
  int waited = 0;
  while (ctl_running && (!c->got_state || c->state_seq < want)) {
    int rc = lcm_handle_timeout(c->lcm, 50);
    if (rc < 0) return -1;
    if (rc == 0 && (waited += 50) >= timeout_ms) return -1;
  }
  return ctl_running ? 0 : -1;
}
