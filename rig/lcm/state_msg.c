/* The plant state <-> wmr.state_t / wmr.command_t (state_msg.h). */
#include "state_msg.h"

#include "wmr_state_v1_t.h" /* lcm-gen, from lcmtypes/old/: logs recorded before version 2 */

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

void wmr_state_to_msg(const wmr_model *m, const wmr_data *d, long long cmd_seq, int status, wmr_state_msg_buf *buf,
                      wmr_state_t *s) {
  memset(s, 0, sizeof *s);
  memset(buf, 0, sizeof *buf);
  s->utime = llround(d->t * 1e6);
  s->t = d->t;
  s->step = d->step;
  s->cmd_seq = cmd_seq;
  s->status = (int8_t)status;
  s->status_name = (char *)wmr_status_name(status);
  s->nu = m->nu;
  s->tau = buf->tau;
  for (int i = 0; i < m->nu; i++) buf->tau[i] = d->u[i];
  s->nq = m->nq;
  s->q = buf->q;
  s->qd = buf->qd;
  for (int i = 0; i < m->nq; i++) {
    buf->q[i] = d->q[i];
    buf->qd[i] = d->qd[i];
  }
  if (m->kind == WMR_MODEL_ROBOT) {
    for (int i = 0; i < 3; i++) {
      s->platform_xyz[i] = d->q[WMR_ROBOT_XC + i];
      s->platform_abg[i] = d->q[WMR_ROBOT_ALPHA + i];
    }
  }
  s->ncontact = m->ncontact;
  s->contact = buf->contact;
  for (int i = 0; i < m->ncontact; i++) {
    wmr_contact_t *c = &buf->contact[i];
    c->slip_speed = sqrt(d->slip[i][0] * d->slip[i][0] + d->slip[i][1] * d->slip[i][1] + d->slip[i][2] * d->slip[i][2]);
    for (int k = 0; k < 3; k++) {
      c->centre[k] = d->center[i][k];
      c->point[k] = d->contact[i][k];
    }
  }
  s->residual_holonomic = d->residual_holonomic;
  s->residual_velocity = d->residual_velocity;
  s->kinetic_energy = d->ke;
  s->potential_energy = d->pe;
  s->energy = d->energy;
  s->work = d->work;
}

static int why_fail(char *why, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int why_fail(char *why, size_t n, const char *fmt, ...) {
  if (why && n) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, n, fmt, ap);
    va_end(ap);
  }
  return -1;
}

int wmr_state_from_msg(const wmr_model *m, const wmr_state_t *s, wmr_data *d, char *why, size_t whylen) {
  if (s->nq != m->nq || s->nu != m->nu || s->ncontact != m->ncontact)
    return why_fail(why, whylen, "nq %d, nu %d, ncontact %d: the model has %d, %d, %d", (int)s->nq, (int)s->nu,
                    (int)s->ncontact, m->nq, m->nu, m->ncontact);
  memset(d, 0, sizeof *d);
  d->t = s->t;
  d->step = s->step;
  for (int i = 0; i < m->nq; i++) {
    d->q[i] = s->q[i];
    d->qd[i] = s->qd[i];
  }
  for (int i = 0; i < m->nu; i++) d->u[i] = s->tau[i];
  for (int i = 0; i < m->ncontact; i++) {
    for (int k = 0; k < 3; k++) {
      d->center[i][k] = s->contact[i].centre[k];
      d->contact[i][k] = s->contact[i].point[k];
    }
    if (i == 0 || s->contact[i].slip_speed > d->slip_speed) d->slip_speed = s->contact[i].slip_speed;
  }
  d->residual_holonomic = s->residual_holonomic;
  d->residual_velocity = s->residual_velocity;
  d->ke = s->kinetic_energy;
  d->pe = s->potential_energy;
  d->energy = s->energy;
  d->work = s->work;
  d->status = s->status;
  return 0;
}

/* A bounded walk over LCM's big-endian encoding. */
typedef struct {
  const unsigned char *b;
  size_t len, pos;
} walk;

static int take(walk *w, size_t n) {
  if (n > w->len - w->pos) return -1;
  w->pos += n;
  return 0;
}

static int take_i32(walk *w, int32_t *v) {
  if (4 > w->len - w->pos) return -1;
  const unsigned char *p = w->b + w->pos;
  *v = (int32_t)((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]);
  w->pos += 4;
  return 0;
}

static int fingerprint(walk *w, int64_t want) {
  if (8 > w->len) return -1;
  uint64_t h = 0;
  for (int i = 0; i < 8; i++) h = h << 8 | w->b[i];
  w->pos = 8;
  return (int64_t)h == want ? 0 : -1;
}

/* a length field: present, and equal to the model's */
static int take_len(walk *w, const char *name, int want, char *why, size_t whylen) {
  int32_t n;
  if (take_i32(w, &n) != 0) return why_fail(why, whylen, "cut short before %s", name);
  if (n != want) return why_fail(why, whylen, "%s %d, the model has %d", name, (int)n, want);
  return 0;
}

/* A message of an earlier version, decoded by lcm-gen's code for its type (lcmtypes/old/). */
typedef union {
  wmr_state_v1_t v1;
} old_msg;

/* Version 1 into the current type: the arrays stay v1's (freed with it); energy, which version 1
   did not carry (pe is gravity only, energy adds the springs), is NaN: wmr_observe gives it. */
static int decode_v1(const void *data, int len, wmr_state_t *s, old_msg *o) {
  wmr_state_v1_t *old = &o->v1;
  if (wmr_state_v1_t_decode(data, 0, len, old) != len) return -1;
  *s = (wmr_state_t){.utime = old->utime, .t = old->t, .step = old->step, .cmd_seq = old->cmd_seq,
                     .status = old->status, .status_name = old->status_name, .nu = old->nu, .tau = old->tau,
                     .nq = old->nq, .q = old->q, .qd = old->qd, .ncontact = old->ncontact, .contact = old->contact,
                     .residual_holonomic = old->residual_holonomic, .residual_velocity = old->residual_velocity,
                     .kinetic_energy = old->kinetic_energy, .potential_energy = old->potential_energy,
                     .energy = NAN, .work = old->work};
  memcpy(s->platform_xyz, old->platform_xyz, sizeof s->platform_xyz);
  memcpy(s->platform_abg, old->platform_abg, sizeof s->platform_abg);
  return 0;
}
static void free_v1(old_msg *o) { wmr_state_v1_t_decode_cleanup(&o->v1); }

static int decode_v2(const void *data, int len, wmr_state_t *s, old_msg *o) {
  (void)o;
  return wmr_state_t_decode(data, 0, len, s) == len ? 0 : -1;
}

/* The versions of wmr.state_t a log may hold, newest first (docs/rig.md, "Versions of
   wmr.state_t"). A new field: its .lcm line, the previous type copied to lcmtypes/old/ under
   the next version's name, and a row here whose decoder fills the new field in. */
static const struct {
  int version;
  int64_t (*hash)(void);
  size_t tail; /* bytes after the contacts: the residuals, the energies and the work */
  int (*decode)(const void *data, int len, wmr_state_t *s, old_msg *old); /* 0 when it took all len bytes */
  void (*cleanup)(old_msg *old); /* frees what decode allocated (NULL: it decoded into s itself) */
} kVersions[] = {
    {2, __wmr_state_t_get_hash, 6 * 8, decode_v2, NULL},
    {1, __wmr_state_v1_t_get_hash, 5 * 8, decode_v1, free_v1},
};
enum { NVERSION = sizeof kVersions / sizeof kVersions[0] };

static int version_of(const void *data, size_t len) {
  if (len < 8) return -1;
  const unsigned char *b = data;
  uint64_t h = 0;
  for (int i = 0; i < 8; i++) h = h << 8 | b[i];
  for (int v = 0; v < NVERSION; v++)
    if ((int64_t)h == kVersions[v].hash()) return v;
  return -1;
}

/* wmr_state_msg_check's walk; the message's row of kVersions, or -1 */
static int walk_state(const void *data, size_t len, int nq, int nu, int ncontact, char *why, size_t whylen) {
  walk w = {data, len, 8};
  const int v = version_of(data, len);
  if (v < 0) return why_fail(why, whylen, "another type's fingerprint");
  int32_t slen;
  if (take(&w, 8 + 8 + 8 + 8 + 1) != 0 || take_i32(&w, &slen) != 0) return why_fail(why, whylen, "cut short before status_name");
  /* the string's length counts its NUL, which lcm-gen takes on trust */
  if (slen < 1 || (size_t)slen > w.len - w.pos || w.b[w.pos + (size_t)slen - 1] != '\0')
    return why_fail(why, whylen, "status_name of length %d does not fit or has no NUL", (int)slen);
  w.pos += (size_t)slen;
  if (take_len(&w, "nu", nu, why, whylen) != 0) return -1;
  if (take(&w, 8 * (size_t)nu) != 0) return why_fail(why, whylen, "cut short in tau");
  if (take_len(&w, "nq", nq, why, whylen) != 0) return -1;
  if (take(&w, 16 * (size_t)nq + 48) != 0) return why_fail(why, whylen, "cut short in q, qd or the platform pose");
  if (take_len(&w, "ncontact", ncontact, why, whylen) != 0) return -1;
  if (take(&w, 56 * (size_t)ncontact + kVersions[v].tail) != 0) return why_fail(why, whylen, "cut short in the contacts or energies");
  if (w.pos != w.len) return why_fail(why, whylen, "%zu trailing bytes", w.len - w.pos);
  return v;
}

int wmr_state_msg_check(const void *data, size_t len, int nq, int nu, int ncontact, char *why, size_t whylen) {
  const int v = walk_state(data, len, nq, nu, ncontact, why, whylen);
  return v < 0 ? -1 : kVersions[v].version;
}

int wmr_state_msg_read(const wmr_model *m, const void *data, size_t len, wmr_data *d, wmr_state_msg_meta *meta, char *why,
                       size_t whylen) {
  if (len > INT32_MAX) return why_fail(why, whylen, "%zu bytes: longer than any LCM message", len);
  const int v = walk_state(data, len, m->nq, m->nu, m->ncontact, why, whylen);
  if (v < 0) return -1;
  wmr_state_t s;
  old_msg old;
  memset(&s, 0, sizeof s);
  memset(&old, 0, sizeof old);
  if (kVersions[v].decode(data, (int)len, &s, &old) != 0) {
    if (kVersions[v].cleanup) kVersions[v].cleanup(&old);
    else wmr_state_t_decode_cleanup(&s);
    return why_fail(why, whylen, "decoding failed: corrupt");
  }
  int rc = wmr_state_from_msg(m, &s, d, why, whylen);
  meta->version = kVersions[v].version;
  meta->cmd_seq = s.cmd_seq;
  snprintf(meta->status_name, sizeof meta->status_name, "%s", s.status_name ? s.status_name : "?");
  if (kVersions[v].cleanup) kVersions[v].cleanup(&old);
  else wmr_state_t_decode_cleanup(&s);
  return rc;
}

int wmr_command_msg_check(const void *data, size_t len, int nu, int *nu_wrong, char *why, size_t whylen) {
  walk w = {data, len, 0};
  *nu_wrong = 0;
  if (fingerprint(&w, __wmr_command_t_get_hash()) != 0) return why_fail(why, whylen, "another type's fingerprint");
  int32_t n;
  if (take(&w, 8 + 8 + 8) != 0 || take_i32(&w, &n) != 0) return why_fail(why, whylen, "cut short before nu");
  if (n < 0 || (size_t)n > (w.len - w.pos) / 8) return why_fail(why, whylen, "nu %d does not fit", (int)n);
  if (take(&w, 8 * (size_t)n + 1) != 0) return why_fail(why, whylen, "cut short in tau or mode");
  if (w.pos != w.len) return why_fail(why, whylen, "%zu trailing bytes", w.len - w.pos);
  if (n != nu) {
    *nu_wrong = 1;
    return why_fail(why, whylen, "nu %d, the model has %d", (int)n, nu);
  }
  return 0;
}

void wmr_command_to_msg(int nu, long long utime, long long session, long long seq, const double *tau, int mode,
                        double *tau_store, wmr_command_t *c) {
  memset(c, 0, sizeof *c);
  c->utime = utime;
  c->session = session;
  c->seq = seq;
  c->nu = nu;
  c->tau = tau_store;
  for (int i = 0; i < nu; i++) tau_store[i] = tau[i];
  c->mode = (int8_t)mode;
}
