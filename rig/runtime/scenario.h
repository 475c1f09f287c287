/* Scenario files: TOML 1.0, parsed by toml++ (rig/runtime/scenario.cpp) and flattened into a table of
   dotted keys, with the restrictions below (the module: scenario.cpp, scenario_table.c,
   scenario_get.c; see scenario_int.h). Every error is one line, "FILE:LINE: <what is wrong>".

   Accepted (all of it TOML 1.0):
     - comments from '#' to the end of the line, blank lines, LF or CRLF line ends, a UTF-8 BOM;
       the file must be valid UTF-8;
     - table headers [section] and [section.sub] (whitespace around names and dots allowed);
     - key = value; dotted keys (a.b = 1); inside [section] a key k is stored as "section.k";
       inline tables, a = {b = 1, c.d = 2}, are stored as "a.b" and "a.c.d";
       a quoted key is accepted when its text is a bare key ("k_1" = 1 is k_1 = 1);
     - values:
         integers   42, -7, +3, 1_000, 0x1F, 0o17, 0b101 (no leading zeros, 64-bit range)
         floats     1.5, -0.25, 3e8, 6.02e+23, 1_000.5, -0.0 (digits on both sides of '.')
         strings    "basic" with the TOML 1.0 escapes \" \\ \b \t \n \f \r \uXXXX \UXXXXXXXX,
                    'literal' (no escapes), """multi-line basic""" and '''multi-line literal'''
         booleans   true, false
         arrays     of numbers (integers and floats may mix) or of strings, and [] ; a trailing
                    comma is allowed; an array may span several lines and hold comments

   Rejected although TOML allows them, as "FILE:LINE: key 'k': <why>" on the line of the offending
   value (of the array element):
     - inf and nan (any sign): "non-finite number 'inf' is not allowed";
     - dates and times (1979-05-27, 07:32:00, offset date-times);
     - arrays of booleans, nested arrays, arrays mixing numbers and strings, arrays holding
       inline tables, arrays of tables ([[x]] headers or x = [{...}]);
     - strings holding U+0000 (the table hands out C strings);
     - empty inline tables, a = {} (they set no key: a misspelt name would go unreported);
     - quoted keys whose text is not a bare key [A-Za-z0-9_-]+ ("a.b", "a b", ""): the keys of the
       table are dotted bare keys, the names --set and the messages use.

   Everything else TOML forbids is a parse error, "FILE:LINE: <toml++'s description>": a key or a
   table defined twice, a key that is both a value and a table, a table extended by a header after
   dotted keys defined it, an unquoted string, an integer beyond 64 bits, a float beyond the range
   of a double (1e999), a control character in a string, the escape \e (TOML 1.1), invalid UTF-8.

   Each entry records the 1-based line of its key (of the last segment of a dotted key), the last
   line of its value (a multi-line array or string ends below its key), and whether it was
   written inside an inline table (its line then holds other keys too); tables[] records the
   [header] lines. Editors of the text (wmr-fit's scenario_fitted.toml) use these, rather than
   scanning TOML again.

   Overrides (wmr_scn_set) take "KEY=VALUE". KEY is a dotted bare key (no quoted keys). VALUE is
   read as the TOML value of the one-line document "x = VALUE", with the restrictions above; in
   addition a VALUE that does not start with '"', '\'' or '[' and is not a number or a boolean
   (or is a date, or an inline table) is taken verbatim as a string (so "terrain.kind=plane"
   works); it must be valid UTF-8. Non-finite numbers are rejected there too, in any case
   (-NaN, Infinity), as are number literals out of range (1e999). Messages about an overridden
   key start with "--set:" instead of "FILE:LINE:".

   Return convention of the getters: 0 = found and stored in *out, 1 = optional key absent
   (*out left unchanged, so pre-fill the default), -1 = error (message in err). Every getter
   marks the key as used, found or not; wmr_scn_check_unused then reports the first key in file
   order that no getter asked for as "FILE:LINE: unknown key 'k'".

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
  int last_line;    /* last line of the value (> line for a multi-line array or string); 0 for
                       an override */
  int in_inline;    /* written inside an inline table: its line holds other keys too */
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
  const char *text; /* the file's text as parsed (NUL-terminated; NULL when nothing was loaded):
                       editors of the text go by the lines of the entries and tables */
  size_t text_len;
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

/* As wmr_scn_load, of text[0..len) already read from path (path names it in messages and gives
   wmr_scn_dir). */
int wmr_scn_parse(wmr_scn *s, const char *path, const char *text, size_t len, char *err, size_t errlen);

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

/* The [table] a line of the file lies in: the name of the last header at or before the line, ""
   for the root (before any header). For an entry e not in an inline table, e->key is that name,
   '.', and the key as written on e->line (a dotted key relative to the table). */
const char *wmr_scn_table_at(const wmr_scn *s, int line);
/* The line of the header [name], or 0 when the file has none (the table may still exist,
   through dotted keys or as [name.sub]). */
int wmr_scn_table_line(const wmr_scn *s, const char *name);

/* Directory of the scenario file ("." when the path has none or nothing was loaded). */
const char *wmr_scn_dir(const wmr_scn *s);

/* Frees everything; *s is left as after wmr_scn_init. Safe to call twice. */
void wmr_scn_free(wmr_scn *s);

#ifdef __cplusplus
}
#endif
#endif
