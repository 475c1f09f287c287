/* Scenario files: a TOML subset, parsed into a flat table of dotted keys.

   Grammar (everything else is an error reported as "FILE:LINE: <what is wrong>"):
     - comments from '#' to the end of the line (also after a value or a header), blank lines;
     - table headers [section] and [section.sub] (whitespace around names and dots allowed);
       a table may be opened once; [[arrays of tables]] are not supported;
     - key = value, keys are bare keys [A-Za-z0-9_-]+ or dotted bare keys (a.b = 1); inside
       [section] a key k is stored as "section.k"; quoted keys are not supported;
     - values:
         integers   42, -7, +3, 1_000, 0x1F, 0o17, 0b101 (TOML: no leading zeros, 64-bit range)
         floats     1.5, -0.25, 3e8, 6.02e+23, 1_000.5 (TOML: digits on both sides of '.')
                    inf / nan (any sign or case) and out-of-range values like 1e999 are REJECTED
         strings    "basic" with escapes \" \\ \n \t \r \b \f \e \uXXXX \UXXXXXXXX,
                    'literal' (no escapes); strings end on the same line (no multi-line strings)
         booleans   true, false
         arrays     of numbers or of strings: [1, 2.5, -3e-2], ["a", "b"], [] ; a trailing comma
                    is allowed; an array may span several lines and hold comments; no nesting,
                    no mixing numbers and strings, no arrays of booleans
       dates, inline tables and multi-line strings are not supported.
     - a key defined twice, or a key that is both a value and a table, is an error.

   Overrides (wmr_scn_set) take "KEY=VALUE" with the same value grammar; in addition a VALUE
   that does not start with '"', '\'' or '[' and is not a number or a boolean is taken verbatim
   as a string (so "terrain.kind=plane" works). Non-finite numbers are rejected there too.
   Messages about an overridden key start with "--set:" instead of "FILE:LINE:".

   Return convention of the getters: 0 = found and stored in *out, 1 = optional key absent
   (*out left unchanged, so pre-fill the default), -1 = error (message in err). Every getter
   marks the key as used, found or not; wmr_scn_check_unused then reports the first key that no
   getter asked for as "FILE:LINE: unknown key 'k'".

   All strings returned (wmr_scn_str, wmr_scn_strs, entry fields) stay valid until
   wmr_scn_free, even if the key is overridden later. Not thread-safe; no global state. */
#ifndef WMR_RIG_SCENARIO_H
#define WMR_RIG_SCENARIO_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_SCN_MAX_ENTRIES 512 /* keys per scenario (file + overrides) */
#define WMR_SCN_MAX_TABLES 256  /* [table] headers per file */
#define WMR_SCN_MAX_KEY 256     /* bytes of a full dotted key, including the NUL */

typedef enum {
  WMR_SCN_NUMBER = 1,   /* num (and ival exactly when is_int) */
  WMR_SCN_STRING = 2,   /* str */
  WMR_SCN_BOOL = 3,     /* boolean */
  WMR_SCN_NUMBERS = 4,  /* nums[count], count >= 1 */
  WMR_SCN_STRINGS = 5,  /* strs[count], count >= 1 */
  WMR_SCN_EMPTY_ARRAY = 6 /* [] : accepted by both array getters */
} wmr_scn_type;

typedef struct {
  const char *key;  /* full dotted name, e.g. "solver.dt" */
  wmr_scn_type type;
  const char *file; /* the scenario path as given to wmr_scn_load, or "--set" */
  int line;         /* 1-based line of the key; 0 for an override */
  int used;         /* set by the getters */
  int is_int;       /* number written as an integer literal: ival holds it exactly */
  long long ival;
  double num;       /* always set for WMR_SCN_NUMBER */
  int boolean;
  const char *str;
  int count;        /* elements of nums / strs */
  const double *nums;
  const char *const *strs;
} wmr_scn_entry;

struct wmr_scn_chunk;

/* Treat the members as read-only; use the functions below. */
typedef struct {
  const char *path; /* scenario file as given, or NULL when nothing was loaded */
  const char *dir;  /* its directory ("." when the path has no '/') */
  int n;
  wmr_scn_entry e[WMR_SCN_MAX_ENTRIES]; /* in file order, new overrides appended */
  int ntables;
  struct { const char *name; int line; } tables[WMR_SCN_MAX_TABLES];
  int nasked; /* distinct keys the getters asked for (for "did you mean" hints) */
  const char *asked[WMR_SCN_MAX_ENTRIES];
  struct wmr_scn_chunk *arena;
} wmr_scn;

/* An empty scenario (no file): overrides can still be applied. wmr_scn_load calls it itself. */
void wmr_scn_init(wmr_scn *s);

/* Copies in to out (at most outlen bytes with the NUL) with control characters shown as \n, \t,
   \r or \xHH: a message that echoes outside text stays one line and sends nothing to the terminal.
   Every message of this module and of wmr_scn_errorf is escaped so. */
void wmr_scn_escape(const char *in, char *out, size_t outlen);

/* Initialize *s and parse the file at path. 0 on success; non-zero with a one-line message in err
   ("cannot open 'x.toml': No such file or directory", "x.toml:12: key 'solver.dt': ...").
   Call wmr_scn_free afterwards in both cases. */
int wmr_scn_load(wmr_scn *s, const char *path, char *err, size_t errlen);

/* Apply a command-line override "KEY=VALUE" (see the grammar above). An existing key is replaced
   (its type may change; the getter decides whether that is acceptable), a new key is appended and
   is then subject to wmr_scn_check_unused like any other. 0 on success, -1 on error. */
int wmr_scn_set(wmr_scn *s, const char *assignment, char *err, size_t errlen);

/* Typed getters: 0 found, 1 optional and absent (*out unchanged), -1 error.
   Errors: "FILE:LINE: key 'k': expected a number, got a string", "FILE: missing key 'k'". */
int wmr_scn_num(wmr_scn *s, const char *key, double *out, int required, char *err, size_t errlen);
/* An integer literal, or a float with an integral value (1e3); must fit in a long. */
int wmr_scn_int(wmr_scn *s, const char *key, long *out, int required, char *err, size_t errlen);
int wmr_scn_str(wmr_scn *s, const char *key, const char **out, int required, char *err,
                size_t errlen);
int wmr_scn_bool(wmr_scn *s, const char *key, int *out, int required, char *err, size_t errlen);
/* Array of numbers (integers accepted) into out[0..*n-1]; more than max elements is an error.
   On absence *n and out are unchanged. */
int wmr_scn_nums(wmr_scn *s, const char *key, double *out, int max, int *n, int required,
                 char *err, size_t errlen);
int wmr_scn_strs(wmr_scn *s, const char *key, const char **out, int max, int *n, int required,
                 char *err, size_t errlen);
/* A string key as a path: relative paths from the file are resolved against wmr_scn_dir;
   absolute paths, and paths given with --set (typed relative to the shell's working directory),
   are returned unchanged. A result that does not fit in outlen is an error. */
int wmr_scn_path(wmr_scn *s, const char *key, char *out, size_t outlen, int required, char *err,
                 size_t errlen);

/* Presence tests; they do not mark anything as used. has_prefix("solver") (or "solver.") is true
   when any key lies under "solver.". */
int wmr_scn_has(const wmr_scn *s, const char *key);
int wmr_scn_has_prefix(const wmr_scn *s, const char *prefix);
/* The entry of key, or NULL; does not mark it as used. */
const wmr_scn_entry *wmr_scn_find(const wmr_scn *s, const char *key);

/* For the caller's own validation: writes "LOC: key 'k': <message>" where LOC is FILE:LINE,
   "--set", or FILE alone when the key is absent. Returns -1 so it can end a return statement. */
int wmr_scn_errorf(const wmr_scn *s, const char *key, char *err, size_t errlen, const char *fmt,
                   ...) __attribute__((format(printf, 5, 6)));

/* 0 when every key was asked for by a getter; otherwise -1 and
   "FILE:LINE: unknown key 'solver.dtt'" (with "(did you mean 'solver.dt'?)" when one is close). */
int wmr_scn_check_unused(const wmr_scn *s, char *err, size_t errlen);

/* Directory of the scenario file ("." when the path has none or nothing was loaded). */
const char *wmr_scn_dir(const wmr_scn *s);

/* Frees everything; *s is left as after wmr_scn_init. Safe to call twice. */
void wmr_scn_free(wmr_scn *s);

#ifdef __cplusplus
}
#endif
#endif
