/* The one mapping between the plant's state (wmr_model, wmr_data) and the LCM messages
 * wmr.state_t and wmr.command_t (lcmtypes/), in both directions: the rig publishes with it, the
 * controller and wmr-fit's log reader read with it. The messages' arrays are length-prefixed
 * (nu, nq, ncontact); a message is only ever taken for a model whose sizes it carries.
 *
 * lcm-gen's C decoders malloc the arrays at the lengths the bytes claim: wmr_state_msg_check and
 * wmr_command_msg_check walk an encoded message first, so that only one whose lengths fit the
 * model and whose bytes are all there reaches them. */
#ifndef WMR_RIG_STATE_MSG_H
#define WMR_RIG_STATE_MSG_H

#include <stddef.h>

#include "wmr.h"
#include "wmr_command_t.h"
#include "wmr_state_t.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Storage of a state message's arrays (the message points into it). */
typedef struct {
  double tau[WMR_MAX_NU];
  double q[WMR_MAX_NQ], qd[WMR_MAX_NQ];
  wmr_contact_t contact[WMR_MAX_CONTACTS];
} wmr_state_msg_buf;

/* s from the plant state d of model m: t, step, u, q, qd, the contacts, the platform pose (the
   robot; zero for another model), residuals and energies; cmd_seq and the status as given (the
   name points into static storage). The arrays point into buf. */
void wmr_state_to_msg(const wmr_model *m, const wmr_data *d, long long cmd_seq, int status, wmr_state_msg_buf *buf,
                      wmr_state_t *s);

/* The other direction: d's t, step, q, qd, u, centres, contact points, residuals, ke, pe, energy,
   work and status from s (d's slip vectors are not in the message: slip_speed becomes the largest
   contact slip speed). 0, or -1 with a reason in why if s's nq, nu or ncontact are not m's. */
int wmr_state_from_msg(const wmr_model *m, const wmr_state_t *s, wmr_data *d, char *why, size_t whylen);

/* An encoded wmr.state_t (data[0..len-1], fingerprint first) of a model with nq coordinates, nu
   inputs and ncontact contacts: the fingerprint one of the type's versions (docs/rig.md, "Versions
   of wmr.state_t"), every length inside the bytes and equal to the model's, the status name
   NUL-terminated, nothing after the message. The version (1, 2, ...), or -1 with a reason in why. */
int wmr_state_msg_check(const void *data, size_t len, int nq, int nu, int ncontact, char *why, size_t whylen);

/* What a state message carries besides wmr_data's fields. */
typedef struct {
  int version;          /* the message's version of wmr.state_t */
  long long cmd_seq;    /* seq of the last command applied (-1 before the first) */
  char status_name[64]; /* as sent (cut to 63 characters) */
} wmr_state_msg_meta;

/* An encoded wmr.state_t of any version, of model m, into d (wmr_state_from_msg; energy is NaN
   from a version that did not carry it: wmr_observe(m, d) computes it) and meta: checked by
   wmr_state_msg_check before lcm-gen's decoder sees it. 0, or -1 with a reason in why. */
int wmr_state_msg_read(const wmr_model *m, const void *data, size_t len, wmr_data *d, wmr_state_msg_meta *meta, char *why,
                       size_t whylen);

/* The same for an encoded wmr.command_t of a model with nu inputs. -1 with *nu_wrong = 1 when
   the message is whole but its nu is not the model's, 0 otherwise. */
int wmr_command_msg_check(const void *data, size_t len, int nu, int *nu_wrong, char *why, size_t whylen);

/* A command of nu torques tau of controller session `session` (the array points into tau_store,
   which holds nu values). */
void wmr_command_to_msg(int nu, long long utime, long long session, long long seq, const double *tau, int mode,
                        double *tau_store, wmr_command_t *c);

#ifdef __cplusplus
}
#endif
#endif
