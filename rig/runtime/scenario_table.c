/* The scenario's table of entries (scenario.h): its arena, init/free, reading the file (parsed by
   scenario.cpp), lookups, the lines of the keys and [table] headers for editors of the text, and
   the message helpers of the module (scenario_int.h). */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scenario.h"
#include "scenario_int.h"

/* ---------------------------------------------------------------- arena */

struct wmr_scn_chunk {
  struct wmr_scn_chunk *next;
  size_t used, cap;
  max_align_t data[];
};

void *scn_alloc(wmr_scn *s, size_t size) {
  const size_t align = _Alignof(max_align_t);
  size = (size + align - 1) / align * align;
  if (size == 0) size = align;
  struct wmr_scn_chunk *c = s->arena;
  if (!c || c->cap - c->used < size) {
    size_t cap = size > 16384 ? size : 16384;
    c = malloc(sizeof *c + cap);
    if (!c) return NULL;
    c->cap = cap;
    c->used = 0;
    c->next = s->arena;
    s->arena = c;
  }
  void *p = (char *)c->data + c->used;
  c->used += size;
  return p;
}

char *scn_strndup(wmr_scn *s, const char *str, size_t len) {
  char *p = scn_alloc(s, len + 1);
  if (!p) return NULL;
  memcpy(p, str, len);
  p[len] = '\0';
  return p;
}

void wmr_scn_init(wmr_scn *s) {
  s->path = NULL;
  s->dir = ".";
  s->text = NULL;
  s->text_len = 0;
  s->n = 0;
  s->ntables = 0;
  s->nasked = 0;
  s->arena = NULL;
}

void wmr_scn_free(wmr_scn *s) {
  struct wmr_scn_chunk *c = s->arena;
  while (c) {
    struct wmr_scn_chunk *next = c->next;
    free(c);
    c = next;
  }
  wmr_scn_init(s);
}

/* ---------------------------------------------------------------- messages */

void wmr_scn_escape(const char *in, char *out, size_t outlen) {
  if (!out || outlen == 0) return;
  size_t k = 0;
  for (const unsigned char *c = (const unsigned char *)in; c && *c && k + 1 < outlen; c++) {
    if (*c >= 0x20 && *c != 0x7f) {
      out[k++] = (char)*c;
      continue;
    }
    char esc[8];
    int n = *c == '\n' ? snprintf(esc, sizeof esc, "\\n") : *c == '\t' ? snprintf(esc, sizeof esc, "\\t")
            : *c == '\r' ? snprintf(esc, sizeof esc, "\\r") : snprintf(esc, sizeof esc, "\\x%02x", *c);
    if (k + (size_t)n + 1 > outlen) break;
    memcpy(out + k, esc, (size_t)n);
    k += (size_t)n;
  }
  out[k] = '\0';
}

void scn_seterr(char *err, size_t errlen, const char *fmt, ...) {
  if (!err || errlen == 0) return;
  char raw[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(raw, sizeof raw, fmt, ap);
  va_end(ap);
  /* messages echo strings from the file and the command line: a control character in one would
     split the one-line error or reach the terminal (an ESC sequence) */
  wmr_scn_escape(raw, err, errlen);
}

void scn_excerpt(const char *p, char *buf, size_t len) {
  size_t k = 0;
  while (*p && *p != '\n' && !(*p == '\r' && p[1] == '\n') && k + 5 < len && k < 24) {
    unsigned char c = (unsigned char)*p++;
    if (c >= 0x20 && c < 0x7f)
      buf[k++] = (char)c;
    else
      k += (size_t)snprintf(buf + k, len - k, "\\x%02x", c);
  }
  if (*p && *p != '\n' && !(*p == '\r' && p[1] == '\n') && k + 4 < len) {
    memcpy(buf + k, "...", 3);
    k += 3;
  }
  buf[k] = '\0';
}

/* ---------------------------------------------------------------- reading the file */

int wmr_scn_load(wmr_scn *s, const char *path, char *err, size_t errlen) {
  wmr_scn_init(s);
  if (err && errlen) err[0] = '\0';
  FILE *f = fopen(path, "rb");
  if (!f) {
    scn_seterr(err, errlen, "cannot open '%s': %s", path, strerror(errno));
    return -1;
  }
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  int rc = -1;
  if (!buf) {
    scn_seterr(err, errlen, "cannot read '%s': out of memory", path);
    fclose(f);
    return -1;
  }
  for (;;) {
    if (cap - len < 2) {
      char *nb = realloc(buf, cap * 2);
      if (!nb) {
        scn_seterr(err, errlen, "cannot read '%s': out of memory", path);
        goto out;
      }
      buf = nb;
      cap *= 2;
    }
    size_t got = fread(buf + len, 1, cap - len - 1, f);
    len += got;
    if (got == 0) break;
  }
  if (ferror(f)) {
    scn_seterr(err, errlen, "cannot read '%s': %s", path, strerror(errno));
    goto out;
  }
  rc = wmr_scn_parse(s, path, buf, len, err, errlen);
out:
  free(buf);
  fclose(f);
  return rc;
}

/* ---------------------------------------------------------------- lookups */

wmr_scn_entry *scn_find(const wmr_scn *s, const char *key) {
  for (int i = 0; i < s->n; i++)
    if (strcmp(s->e[i].key, key) == 0) return (wmr_scn_entry *)&s->e[i];
  return NULL;
}

void scn_store(wmr_scn_entry *e, const scn_value *v) {
  e->type = v->type;
  e->is_int = v->is_int;
  e->ival = v->ival;
  e->num = v->num;
  e->boolean = v->boolean;
  e->str = v->str;
  e->count = v->count;
  e->nums = v->nums;
  e->strs = (const char *const *)v->strs;
}

int wmr_scn_has(const wmr_scn *s, const char *key) { return scn_find(s, key) != NULL; }

int wmr_scn_has_prefix(const wmr_scn *s, const char *prefix) {
  size_t n = strlen(prefix);
  if (n > 0 && prefix[n - 1] == '.') n--;
  for (int i = 0; i < s->n; i++)
    if (strncmp(s->e[i].key, prefix, n) == 0 && s->e[i].key[n] == '.') return 1;
  return 0;
}

const wmr_scn_entry *wmr_scn_find(const wmr_scn *s, const char *key) { return scn_find(s, key); }

const char *wmr_scn_dir(const wmr_scn *s) { return s->dir ? s->dir : "."; }

/* ---------------------------------------------------------------- lines, for editors of the text */

const char *wmr_scn_table_at(const wmr_scn *s, int line) {
  const char *name = "";
  int best = 0;
  for (int i = 0; i < s->ntables; i++)
    if (s->tables[i].line <= line && s->tables[i].line > best) {
      best = s->tables[i].line;
      name = s->tables[i].name;
    }
  return name;
}

int wmr_scn_table_line(const wmr_scn *s, const char *name) {
  for (int i = 0; i < s->ntables; i++)
    if (strcmp(s->tables[i].name, name) == 0) return s->tables[i].line;
  return 0;
}
