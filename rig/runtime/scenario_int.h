/* Internals of the scenario module, shared by its three files (no other file includes this):
     scenario.cpp      toml++ -> the table: parsing, flattening, the rules stricter than TOML, the
                       source lines; the TOML reading of a --set VALUE (the only file with toml++)
     scenario_table.c  the table itself: its arena, init/free, reading the file, lookups, the
                       lines of keys and [table] headers for editors of the text, message helpers
     scenario_get.c    the typed getters, wmr_scn_set, wmr_scn_errorf, unknown keys and hints
   Everything the table holds lives in s->arena: nothing refers to toml++'s tree after a load. */
#ifndef WMR_RIG_SCENARIO_INT_H
#define WMR_RIG_SCENARIO_INT_H

#include <stdarg.h>
#include <stddef.h>

#include "scenario.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A value as parsed, before it is stored in an entry (the fields of wmr_scn_entry). */
typedef struct {
  wmr_scn_type type;
  int is_int;
  long long ival;
  double num;
  int boolean;
  char *str;
  int count;
  double *nums;
  char **strs;
} scn_value;

/* Arena allocation, freed by wmr_scn_free only; NULL when out of memory. */
void *scn_alloc(wmr_scn *s, size_t size);
char *scn_strndup(wmr_scn *s, const char *str, size_t len);

/* The message into err, escaped with wmr_scn_escape (nothing when err is NULL or errlen 0). */
void scn_seterr(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
/* Printable rendering of the text at p up to the end of its line (at most 24 characters, then
   "..."), for "found '...'" messages. */
void scn_excerpt(const char *p, char *buf, size_t len);

static inline int scn_is_ws(int c) { return c == ' ' || c == '\t'; }
/* a character of a bare key [A-Za-z0-9_-] (ASCII only, whatever the locale) */
static inline int scn_is_bare(int c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

wmr_scn_entry *scn_find(const wmr_scn *s, const char *key);
void scn_store(wmr_scn_entry *e, const scn_value *v);

/* scenario.cpp: VALUE (trimmed, NUL-terminated, in the arena) of the override of key, by the
   grammar of scenario.h, into *v. 0 ok, -1 error with "--set: key 'k': ..." in err. */
int scn_set_value(wmr_scn *s, const char *key, char *vt, scn_value *v, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
