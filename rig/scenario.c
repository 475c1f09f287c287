/* Scenario file parser: a TOML subset (grammar in scenario.h). */
#include "scenario.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---------------------------------------------------------------- arena */

struct wmr_scn_chunk {
  struct wmr_scn_chunk *next;
  size_t used, cap;
  max_align_t data[];
};

static void *arena_alloc(wmr_scn *s, size_t size) {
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

static char *arena_strndup(wmr_scn *s, const char *str, size_t len) {
  char *p = arena_alloc(s, len + 1);
  if (!p) return NULL;
  memcpy(p, str, len);
  p[len] = '\0';
  return p;
}

/* ---------------------------------------------------------------- messages */

static void seterr(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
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

static void seterr(char *err, size_t errlen, const char *fmt, ...) {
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

static const char *scn_file(const wmr_scn *s) { return s->path ? s->path : "scenario"; }

/* "FILE:LINE" of an entry, or "--set". */
static void entry_loc(const wmr_scn_entry *e, char *buf, size_t len) {
  if (e->line > 0)
    snprintf(buf, len, "%s:%d", e->file, e->line);
  else
    snprintf(buf, len, "--set");
}

/* Printable rendering of the text at p up to the end of the line (at most 24 chars). */
static void excerpt(const char *p, char *buf, size_t len) {
  size_t k = 0;
  while (*p && *p != '\n' && !(*p == '\r' && p[1] == '\n') && k + 5 < len && k < 24) {
    unsigned char c = (unsigned char)*p++;
    if (c >= 0x20 && c < 0x7f) {
      buf[k++] = (char)c;
    } else {
      k += (size_t)snprintf(buf + k, len - k, "\\x%02x", c);
    }
  }
  if (*p && *p != '\n' && !(*p == '\r' && p[1] == '\n') && k + 4 < len) {
    memcpy(buf + k, "...", 3);
    k += 3;
  }
  buf[k] = '\0';
}

/* ---------------------------------------------------------------- lexical helpers */

static int is_bare(int c) { return isalnum((unsigned char)c) || c == '_' || c == '-'; }
static int is_ws(int c) { return c == ' ' || c == '\t'; }
static int at_eol(const char *p) {
  return *p == '\0' || *p == '\n' || (*p == '\r' && p[1] == '\n') || *p == '#';
}

typedef struct {
  wmr_scn *s;
  const char *p;
  int line;
  const char *file; /* for messages */
  int set_mode;     /* parsing a --set value: no comments, no newlines */
  char msg[384];    /* message without location, filled on error */
  int msg_line;     /* line the message refers to */
} parser;

static void perr(parser *ps, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void perr(parser *ps, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(ps->msg, sizeof ps->msg, fmt, ap);
  va_end(ap);
  ps->msg_line = ps->line;
}

static void skip_ws(parser *ps) {
  while (is_ws(*ps->p)) ps->p++;
}

/* Whitespace, newlines and comments (inside arrays). */
static void skip_ws_nl(parser *ps) {
  for (;;) {
    char c = *ps->p;
    if (is_ws(c)) {
      ps->p++;
    } else if (c == '\n' && !ps->set_mode) {
      ps->p++;
      ps->line++;
    } else if (c == '\r' && ps->p[1] == '\n' && !ps->set_mode) {
      ps->p++;
    } else if (c == '#' && !ps->set_mode) {
      while (*ps->p && *ps->p != '\n') ps->p++;
    } else {
      return;
    }
  }
}

/* Dotted bare key into out (segments joined by '.'). 0 ok, -1 error (message set). */
static int parse_key(parser *ps, char *out, size_t outlen, const char *what) {
  size_t k = 0;
  for (;;) {
    skip_ws(ps);
    if (!is_bare(*ps->p)) {
      char ex[64];
      excerpt(ps->p, ex, sizeof ex);
      if (*ps->p == '"' || *ps->p == '\'')
        perr(ps, "quoted keys are not supported (use bare keys [A-Za-z0-9_-])");
      else if (k == 0)
        perr(ps, "expected %s, found '%s'", what, ex);
      else
        perr(ps, "expected a key segment after '.', found '%s'", ex);
      return -1;
    }
    if (k > 0) out[k++] = '.';
    while (is_bare(*ps->p)) {
      if (k + 1 >= outlen) {
        perr(ps, "key is too long (at most %zu characters)", outlen - 1);
        return -1;
      }
      out[k++] = *ps->p++;
    }
    out[k] = '\0';
    const char *save = ps->p;
    skip_ws(ps);
    if (*ps->p != '.') {
      ps->p = save;
      return 0;
    }
    ps->p++;
    if (k + 1 >= outlen) {
      perr(ps, "key is too long (at most %zu characters)", outlen - 1);
      return -1;
    }
  }
}

/* ---------------------------------------------------------------- values */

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
} value;

static int nonfinite_word(const char *t, size_t n) {
  if (n > 0 && (t[0] == '+' || t[0] == '-')) {
    t++;
    n--;
  }
  static const char *const words[] = {"inf", "infinity", "nan"};
  for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
    if (n == strlen(words[i]) && strncasecmp(t, words[i], n) == 0) return 1;
  return 0;
}

/* Digits of the given base with single underscores between digits; appends them to buf.
   Returns the number of digits, or -1 on a misplaced underscore. */
static int scan_digits(const char *t, size_t n, size_t *i, int base, char *buf, size_t *bk) {
  int nd = 0;
  int prev_digit = 0;
  while (*i < n) {
    char c = t[*i];
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (d >= 0 && d < base) {
      buf[(*bk)++] = c;
      nd++;
      prev_digit = 1;
    } else if (c == '_') {
      if (!prev_digit || *i + 1 >= n) return -1;
      prev_digit = 0;
    } else {
      break;
    }
    (*i)++;
  }
  if (!prev_digit && nd > 0) return -1; /* trailing underscore */
  return nd;
}

/* Number or boolean token t[0..n). 0 ok, 1 not number-like (bare word), -1 invalid number,
   -2 non-finite / out of range (always an error, also for --set). */
static int parse_scalar_token(parser *ps, const char *t, size_t n, value *v) {
  if (n == 4 && memcmp(t, "true", 4) == 0) {
    v->type = WMR_SCN_BOOL;
    v->boolean = 1;
    return 0;
  }
  if (n == 5 && memcmp(t, "false", 5) == 0) {
    v->type = WMR_SCN_BOOL;
    v->boolean = 0;
    return 0;
  }
  if (nonfinite_word(t, n)) {
    perr(ps, "non-finite number '%.*s' is not allowed", (int)n, t);
    return -2;
  }
  char buf[128];
  size_t bk = 0;
  size_t i = 0;
  if (n >= sizeof buf - 2) {
    perr(ps, "invalid value '%.32s...'", t); /* t is NUL-terminated further on */
    return (t[0] >= '0' && t[0] <= '9') || t[0] == '+' || t[0] == '-' ? -1 : 1;
  }
  if (n > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'o' || t[1] == 'b')) {
    int base = t[1] == 'x' ? 16 : t[1] == 'o' ? 8 : 2;
    i = 2;
    int nd = scan_digits(t, n, &i, base, buf, &bk);
    if (nd <= 0 || i != n) {
      perr(ps, "invalid number '%.*s'", (int)n, t);
      return -1;
    }
    buf[bk] = '\0';
    errno = 0;
    char *end;
    unsigned long long u = strtoull(buf, &end, base);
    if (errno == ERANGE || u > (unsigned long long)LLONG_MAX) {
      perr(ps, "integer '%.*s' is out of range", (int)n, t);
      return -2;
    }
    v->type = WMR_SCN_NUMBER;
    v->is_int = 1;
    v->ival = (long long)u;
    v->num = (double)u;
    return 0;
  }
  if (t[0] == '+' || t[0] == '-') buf[bk++] = t[i++];
  if (i >= n || !(t[i] >= '0' && t[i] <= '9')) {
    if (bk > 0 && i < n && t[i] == '.') {
      perr(ps, "invalid number '%.*s' (TOML needs a digit before '.')", (int)n, t);
      return -1;
    }
    if (n > 0 && t[0] == '.') {
      perr(ps, "invalid number '%.*s' (TOML needs a digit before '.')", (int)n, t);
      return -1;
    }
    perr(ps, "invalid value '%.*s' (strings must be quoted)", (int)n, t);
    return 1;
  }
  size_t int_start = bk;
  int nd = scan_digits(t, n, &i, 10, buf, &bk);
  if (nd < 0) {
    perr(ps, "invalid number '%.*s' (misplaced '_')", (int)n, t);
    return -1;
  }
  if (nd > 1 && buf[int_start] == '0') {
    perr(ps, "invalid number '%.*s' (leading zeros are not allowed)", (int)n, t);
    return -1;
  }
  int is_float = 0;
  if (i < n && t[i] == '.') {
    is_float = 1;
    buf[bk++] = t[i++];
    if (scan_digits(t, n, &i, 10, buf, &bk) <= 0) {
      perr(ps, "invalid number '%.*s' (TOML needs a digit after '.')", (int)n, t);
      return -1;
    }
  }
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    is_float = 1;
    buf[bk++] = t[i++];
    if (i < n && (t[i] == '+' || t[i] == '-')) buf[bk++] = t[i++];
    if (scan_digits(t, n, &i, 10, buf, &bk) <= 0) {
      perr(ps, "invalid number '%.*s' (expected digits in the exponent)", (int)n, t);
      return -1;
    }
  }
  if (i != n) {
    perr(ps, "invalid number '%.*s'", (int)n, t);
    return -1;
  }
  buf[bk] = '\0';
  errno = 0;
  char *end;
  v->type = WMR_SCN_NUMBER;
  if (!is_float) {
    long long x = strtoll(buf, &end, 10);
    if (errno == ERANGE) {
      perr(ps, "integer '%.*s' is out of range", (int)n, t);
      return -2;
    }
    v->is_int = 1;
    v->ival = x;
    v->num = (double)x;
    return 0;
  }
  double x = strtod(buf, &end);
  if (!isfinite(x)) {
    perr(ps, "number '%.*s' is out of range (not finite)", (int)n, t);
    return -2;
  }
  v->is_int = 0;
  v->num = x;
  return 0;
}

static void put_utf8(char *out, size_t *k, unsigned long cp) {
  if (cp < 0x80) {
    out[(*k)++] = (char)cp;
  } else if (cp < 0x800) {
    out[(*k)++] = (char)(0xC0 | (cp >> 6));
    out[(*k)++] = (char)(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out[(*k)++] = (char)(0xE0 | (cp >> 12));
    out[(*k)++] = (char)(0x80 | ((cp >> 6) & 0x3F));
    out[(*k)++] = (char)(0x80 | (cp & 0x3F));
  } else {
    out[(*k)++] = (char)(0xF0 | (cp >> 18));
    out[(*k)++] = (char)(0x80 | ((cp >> 12) & 0x3F));
    out[(*k)++] = (char)(0x80 | ((cp >> 6) & 0x3F));
    out[(*k)++] = (char)(0x80 | (cp & 0x3F));
  }
}

/* String starting at the opening quote. 0 ok, -1 error. */
static int parse_string(parser *ps, value *v) {
  char q = *ps->p;
  if (ps->p[1] == q && ps->p[2] == q) {
    perr(ps, "multi-line strings are not supported");
    return -1;
  }
  const char *start = ++ps->p;
  const char *e = start;
  while (*e && *e != q && *e != '\n') {
    if (q == '"' && *e == '\\' && e[1] && e[1] != '\n') e++;
    e++;
  }
  if (*e != q) {
    perr(ps, "unterminated string (missing closing %c on this line)", q);
    return -1;
  }
  /* The decoded text is never longer than the source (a \U escape of 10 chars gives <= 4). */
  char *out = arena_alloc(ps->s, (size_t)(e - start) + 1);
  if (!out) {
    perr(ps, "out of memory");
    return -1;
  }
  size_t k = 0;
  for (const char *c = start; c < e; c++) {
    unsigned char ch = (unsigned char)*c;
    if ((ch < 0x20 && ch != '\t') || ch == 0x7f) {
      perr(ps, "control character 0x%02x in string (use an escape)", ch);
      return -1;
    }
    if (q == '\'' || ch != '\\') {
      out[k++] = (char)ch;
      continue;
    }
    c++;
    switch (*c) {
    case '"': out[k++] = '"'; break;
    case '\\': out[k++] = '\\'; break;
    case 'n': out[k++] = '\n'; break;
    case 't': out[k++] = '\t'; break;
    case 'r': out[k++] = '\r'; break;
    case 'b': out[k++] = '\b'; break;
    case 'f': out[k++] = '\f'; break;
    case 'e': out[k++] = '\x1b'; break;
    case 'u':
    case 'U': {
      int nh = *c == 'u' ? 4 : 8;
      unsigned long cp = 0;
      for (int j = 1; j <= nh; j++) {
        if (c + j >= e || !isxdigit((unsigned char)c[j])) {
          perr(ps, "invalid escape '\\%c' in string (expected %d hex digits)", *c, nh);
          return -1;
        }
        int d = isdigit((unsigned char)c[j]) ? c[j] - '0' : (tolower((unsigned char)c[j]) - 'a' + 10);
        cp = cp * 16 + (unsigned long)d;
      }
      if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF) || cp == 0) {
        perr(ps, "invalid escape '\\%c%.*s' in string (not a Unicode scalar value)", *c, nh, c + 1);
        return -1;
      }
      put_utf8(out, &k, cp);
      c += nh;
      break;
    }
    default:
      if ((unsigned char)*c >= 0x20 && (unsigned char)*c < 0x7f)
        perr(ps, "invalid escape '\\%c' in string", *c);
      else
        perr(ps, "invalid escape '\\' followed by byte 0x%02x in string", (unsigned char)*c);
      return -1;
    }
  }
  out[k] = '\0';
  ps->p = e + 1;
  v->type = WMR_SCN_STRING;
  v->str = out;
  return 0;
}

static size_t token_len(const char *p) {
  size_t n = 0;
  while (p[n] && !is_ws(p[n]) && p[n] != '\n' && p[n] != '\r' && p[n] != ',' && p[n] != ']' &&
         p[n] != '#' && p[n] != '[' && p[n] != '"' && p[n] != '\'' && p[n] != '=' &&
         p[n] != '{' && p[n] != '}')
    n++;
  return n;
}

/* A scalar: string, number or boolean. Returns as parse_scalar_token, plus strings. */
static int parse_scalar(parser *ps, value *v) {
  if (*ps->p == '"' || *ps->p == '\'') return parse_string(ps, v);
  size_t n = token_len(ps->p);
  if (n == 0) {
    char ex[64];
    excerpt(ps->p, ex, sizeof ex);
    if (*ps->p == '{')
      perr(ps, "inline tables are not supported");
    else
      perr(ps, "expected a value, found '%s'", ex);
    return -1;
  }
  int rc = parse_scalar_token(ps, ps->p, n, v);
  if (rc == 0) ps->p += n;
  return rc;
}

static int parse_array(parser *ps, value *v) {
  int open_line = ps->line;
  ps->p++; /* '[' */
  int cap = 0, cnt = 0;
  double *nums = NULL;
  char **strs = NULL;
  wmr_scn_type et = 0;
  int rc = -1;
  for (;;) {
    skip_ws_nl(ps);
    if (*ps->p == ']') {
      ps->p++;
      break;
    }
    if (*ps->p == '\0') {
      ps->line = open_line;
      perr(ps, "unterminated array (no ']' before the end of %s)",
           ps->set_mode ? "the value" : "the file");
      goto out;
    }
    if (*ps->p == '[') {
      perr(ps, "nested arrays are not supported");
      goto out;
    }
    value ev = {0};
    if (parse_scalar(ps, &ev) != 0) goto out;
    if (ev.type == WMR_SCN_BOOL) {
      perr(ps, "arrays may hold only numbers or strings, not booleans");
      goto out;
    }
    if (et && ev.type != et) {
      perr(ps, "array mixes numbers and strings");
      goto out;
    }
    et = ev.type;
    if (cnt == cap) {
      cap = cap ? 2 * cap : 8;
      if (et == WMR_SCN_NUMBER) {
        double *nn = realloc(nums, (size_t)cap * sizeof *nn);
        if (!nn) { perr(ps, "out of memory"); goto out; }
        nums = nn;
      } else {
        char **ns = realloc(strs, (size_t)cap * sizeof *ns);
        if (!ns) { perr(ps, "out of memory"); goto out; }
        strs = ns;
      }
    }
    if (et == WMR_SCN_NUMBER)
      nums[cnt++] = ev.num;
    else
      strs[cnt++] = ev.str;
    skip_ws_nl(ps);
    if (*ps->p == ',') {
      ps->p++;
      continue;
    }
    if (*ps->p == ']') {
      ps->p++;
      break;
    }
    if (*ps->p == '\0') {
      ps->line = open_line;
      perr(ps, "unterminated array (no ']' before the end of %s)",
           ps->set_mode ? "the value" : "the file");
      goto out;
    }
    char ex[64];
    excerpt(ps->p, ex, sizeof ex);
    if (ps->line != open_line)
      perr(ps, "expected ',' or ']' in the array opened at line %d, found '%s'", open_line, ex);
    else
      perr(ps, "expected ',' or ']' in array, found '%s'", ex);
    goto out;
  }
  v->count = cnt;
  if (cnt == 0) {
    v->type = WMR_SCN_EMPTY_ARRAY;
  } else if (et == WMR_SCN_NUMBER) {
    v->type = WMR_SCN_NUMBERS;
    v->nums = arena_alloc(ps->s, (size_t)cnt * sizeof(double));
    if (!v->nums) { perr(ps, "out of memory"); goto out; }
    memcpy(v->nums, nums, (size_t)cnt * sizeof(double));
  } else {
    v->type = WMR_SCN_STRINGS;
    v->strs = arena_alloc(ps->s, (size_t)cnt * sizeof(char *));
    if (!v->strs) { perr(ps, "out of memory"); goto out; }
    memcpy(v->strs, strs, (size_t)cnt * sizeof(char *));
  }
  rc = 0;
out:
  free(nums);
  free(strs);
  return rc;
}

/* A value at the cursor. 0 ok; 1 bare word; -1 invalid; -2 non-finite. Message in ps->msg. */
static int parse_value(parser *ps, value *v) {
  memset(v, 0, sizeof *v);
  if (*ps->p == '[') return parse_array(ps, v);
  return parse_scalar(ps, v);
}

/* ---------------------------------------------------------------- the table */

static wmr_scn_entry *find_entry(const wmr_scn *s, const char *key) {
  for (int i = 0; i < s->n; i++)
    if (strcmp(s->e[i].key, key) == 0) return (wmr_scn_entry *)&s->e[i];
  return NULL;
}

/* Does `full` lie under the table `prefix` (prefix + '.' + ...)? */
static int under(const char *full, const char *prefix) {
  size_t n = strlen(prefix);
  return strncmp(full, prefix, n) == 0 && full[n] == '.';
}

/* Message if `key` (being defined as a value, or as a table when is_table) conflicts with what
   exists. 0 ok, -1 conflict (message in buf). */
static int conflict(const wmr_scn *s, const char *key, int is_table, char *buf, size_t len) {
  for (int i = 0; i < s->n; i++) {
    const wmr_scn_entry *e = &s->e[i];
    if (under(key, e->key)) {
      if (e->line)
        snprintf(buf, len, "'%s' is already a value (line %d), it cannot hold '%s'", e->key,
                 e->line, key);
      else
        snprintf(buf, len, "'%s' is already a value (--set), it cannot hold '%s'", e->key, key);
      return -1;
    }
    if (!is_table && under(e->key, key)) {
      if (e->line)
        snprintf(buf, len, "'%s' is already a table (it holds '%s', line %d)", key, e->key,
                 e->line);
      else
        snprintf(buf, len, "'%s' is already a table (it holds '%s')", key, e->key);
      return -1;
    }
    if (is_table && strcmp(e->key, key) == 0) {
      snprintf(buf, len, "'%s' is already a value (line %d), it cannot be a table", key,
               e->line);
      return -1;
    }
  }
  if (!is_table) {
    for (int i = 0; i < s->ntables; i++) {
      if (strcmp(s->tables[i].name, key) == 0) {
        snprintf(buf, len, "'%s' is already a table (line %d)", key, s->tables[i].line);
        return -1;
      }
    }
  }
  return 0;
}

static void store(wmr_scn_entry *e, const value *v) {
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

/* ---------------------------------------------------------------- file parsing */

static int parse_file(parser *ps, char *err, size_t errlen) {
  wmr_scn *s = ps->s;
  char table[WMR_SCN_MAX_KEY] = "";
  char key[WMR_SCN_MAX_KEY];
  char full[WMR_SCN_MAX_KEY];
  char what[WMR_SCN_MAX_KEY + 32];
  char cbuf[384];
  char ex[64];
  if ((unsigned char)ps->p[0] == 0xEF && (unsigned char)ps->p[1] == 0xBB &&
      (unsigned char)ps->p[2] == 0xBF)
    ps->p += 3; /* UTF-8 BOM */
  for (;;) {
    skip_ws(ps);
    char c = *ps->p;
    if (c == '\0') return 0;
    if (c == '\n') {
      ps->p++;
      ps->line++;
      continue;
    }
    if (c == '\r' && ps->p[1] == '\n') {
      ps->p++;
      continue;
    }
    if (c == '#') {
      while (*ps->p && *ps->p != '\n') ps->p++;
      continue;
    }
    if (c == '[') {
      ps->p++;
      if (*ps->p == '[') {
        seterr(err, errlen, "%s:%d: arrays of tables ([[...]]) are not supported", ps->file,
               ps->line);
        return -1;
      }
      if (parse_key(ps, table, sizeof table, "a table name after '['") != 0) {
        seterr(err, errlen, "%s:%d: %s", ps->file, ps->line, ps->msg);
        return -1;
      }
      skip_ws(ps);
      if (*ps->p != ']') {
        excerpt(ps->p, ex, sizeof ex);
        seterr(err, errlen, "%s:%d: expected ']' after table name '%s', found '%s'", ps->file,
               ps->line, table, ex);
        return -1;
      }
      ps->p++;
      for (int i = 0; i < s->ntables; i++) {
        if (strcmp(s->tables[i].name, table) == 0) {
          seterr(err, errlen, "%s:%d: table [%s] is defined twice (first at line %d)", ps->file,
                 ps->line, table, s->tables[i].line);
          return -1;
        }
      }
      if (conflict(s, table, 1, cbuf, sizeof cbuf) != 0) {
        seterr(err, errlen, "%s:%d: table [%s]: %s", ps->file, ps->line, table, cbuf);
        return -1;
      }
      if (s->ntables >= WMR_SCN_MAX_TABLES) {
        seterr(err, errlen, "%s:%d: too many tables (at most %d)", ps->file, ps->line,
               WMR_SCN_MAX_TABLES);
        return -1;
      }
      s->tables[s->ntables].name = arena_strndup(s, table, strlen(table));
      if (!s->tables[s->ntables].name) {
        seterr(err, errlen, "%s:%d: out of memory", ps->file, ps->line);
        return -1;
      }
      s->tables[s->ntables].line = ps->line;
      s->ntables++;
      snprintf(what, sizeof what, "after the table header");
    } else {
      int key_line = ps->line;
      if (parse_key(ps, key, sizeof key, "a key or a [table] header") != 0) {
        seterr(err, errlen, "%s:%d: %s", ps->file, ps->line, ps->msg);
        return -1;
      }
      int nf;
      if (table[0])
        nf = snprintf(full, sizeof full, "%s.%s", table, key);
      else
        nf = snprintf(full, sizeof full, "%s", key);
      if (nf < 0 || (size_t)nf >= sizeof full) {
        seterr(err, errlen, "%s:%d: key '%s.%s' is too long (at most %d characters)", ps->file,
               ps->line, table, key, WMR_SCN_MAX_KEY - 1);
        return -1;
      }
      skip_ws(ps);
      if (*ps->p != '=') {
        excerpt(ps->p, ex, sizeof ex);
        if (at_eol(ps->p))
          seterr(err, errlen, "%s:%d: key '%s': expected '=' after the key", ps->file, ps->line,
                 full);
        else
          seterr(err, errlen, "%s:%d: key '%s': expected '=' after the key, found '%s'",
                 ps->file, ps->line, full, ex);
        return -1;
      }
      ps->p++;
      skip_ws(ps);
      if (at_eol(ps->p)) {
        seterr(err, errlen, "%s:%d: key '%s': expected a value after '='", ps->file, ps->line,
               full);
        return -1;
      }
      value v;
      if (parse_value(ps, &v) != 0) {
        seterr(err, errlen, "%s:%d: key '%s': %s", ps->file, ps->msg_line, full, ps->msg);
        return -1;
      }
      const wmr_scn_entry *old = find_entry(s, full);
      if (old) {
        seterr(err, errlen, "%s:%d: duplicate key '%s' (first defined at line %d)", ps->file,
               key_line, full, old->line);
        return -1;
      }
      if (conflict(s, full, 0, cbuf, sizeof cbuf) != 0) {
        seterr(err, errlen, "%s:%d: key '%s': %s", ps->file, key_line, full, cbuf);
        return -1;
      }
      if (s->n >= WMR_SCN_MAX_ENTRIES) {
        seterr(err, errlen, "%s:%d: too many keys (at most %d)", ps->file, key_line,
               WMR_SCN_MAX_ENTRIES);
        return -1;
      }
      wmr_scn_entry *e = &s->e[s->n];
      memset(e, 0, sizeof *e);
      e->key = arena_strndup(s, full, strlen(full));
      if (!e->key) {
        seterr(err, errlen, "%s:%d: out of memory", ps->file, key_line);
        return -1;
      }
      e->file = s->path;
      e->line = key_line;
      store(e, &v);
      s->n++;
      snprintf(what, sizeof what, "after the value of key '%s'", full);
    }
    skip_ws(ps);
    if (!at_eol(ps->p)) {
      excerpt(ps->p, ex, sizeof ex);
      seterr(err, errlen, "%s:%d: unexpected text %s: '%s'", ps->file, ps->line, what, ex);
      return -1;
    }
  }
}

void wmr_scn_init(wmr_scn *s) {
  s->path = NULL;
  s->dir = ".";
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

int wmr_scn_load(wmr_scn *s, const char *path, char *err, size_t errlen) {
  wmr_scn_init(s);
  if (err && errlen) err[0] = '\0';
  FILE *f = fopen(path, "rb");
  if (!f) {
    seterr(err, errlen, "cannot open '%s': %s", path, strerror(errno));
    return -1;
  }
  size_t cap = 4096, len = 0;
  char *buf = malloc(cap);
  int rc = -1;
  if (!buf) {
    seterr(err, errlen, "cannot read '%s': out of memory", path);
    goto out;
  }
  for (;;) {
    if (cap - len < 2) {
      char *nb = realloc(buf, cap * 2);
      if (!nb) {
        seterr(err, errlen, "cannot read '%s': out of memory", path);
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
    seterr(err, errlen, "cannot read '%s': %s", path, strerror(errno));
    goto out;
  }
  buf[len] = '\0';

  s->path = arena_strndup(s, path, strlen(path));
  const char *slash = strrchr(path, '/');
  if (!slash)
    s->dir = ".";
  else if (slash == path)
    s->dir = "/";
  else
    s->dir = arena_strndup(s, path, (size_t)(slash - path));
  if (!s->path || !s->dir) {
    seterr(err, errlen, "cannot read '%s': out of memory", path);
    goto out;
  }
  const char *nul = memchr(buf, '\0', len);
  if (nul) {
    int line = 1;
    for (const char *c = buf; c < nul; c++) line += *c == '\n';
    seterr(err, errlen, "%s:%d: NUL byte in file (not a text file?)", path, line);
    goto out;
  }
  parser ps = {.s = s, .p = buf, .line = 1, .file = s->path};
  rc = parse_file(&ps, err, errlen);
out:
  free(buf);
  fclose(f);
  return rc;
}

/* ---------------------------------------------------------------- overrides */

int wmr_scn_set(wmr_scn *s, const char *assignment, char *err, size_t errlen) {
  const char *eq = strchr(assignment, '=');
  if (!eq) {
    seterr(err, errlen, "--set: expected KEY=VALUE, got '%s'", assignment);
    return -1;
  }
  char keytext[WMR_SCN_MAX_KEY + 8];
  size_t kl = (size_t)(eq - assignment);
  if (kl >= sizeof keytext) {
    seterr(err, errlen, "--set: key is too long (at most %d characters)", WMR_SCN_MAX_KEY - 1);
    return -1;
  }
  memcpy(keytext, assignment, kl);
  keytext[kl] = '\0';
  char key[WMR_SCN_MAX_KEY];
  parser ks = {.s = s, .p = keytext, .line = 0, .file = "--set", .set_mode = 1};
  if (parse_key(&ks, key, sizeof key, "a key before '='") != 0) {
    seterr(err, errlen, "--set: %s in '%s'", ks.msg, assignment);
    return -1;
  }
  skip_ws(&ks);
  if (*ks.p) {
    char ex[64];
    excerpt(ks.p, ex, sizeof ex);
    seterr(err, errlen, "--set: invalid key '%s' (unexpected '%s')", keytext, ex);
    return -1;
  }

  const char *vt = eq + 1;
  while (is_ws(*vt)) vt++;
  size_t vl = strlen(vt);
  while (vl > 0 && (is_ws(vt[vl - 1]) || vt[vl - 1] == '\n' || vt[vl - 1] == '\r')) vl--;
  if (vl == 0) {
    seterr(err, errlen, "--set: key '%s': expected a value after '='", key);
    return -1;
  }
  char *vcopy = arena_strndup(s, vt, vl);
  if (!vcopy) {
    seterr(err, errlen, "--set: out of memory");
    return -1;
  }
  parser ps = {.s = s, .p = vcopy, .line = 0, .file = "--set", .set_mode = 1};
  value v;
  int strict = vcopy[0] == '"' || vcopy[0] == '\'' || vcopy[0] == '[';
  int rc = parse_value(&ps, &v);
  if (rc == 0) {
    skip_ws(&ps);
    if (*ps.p) {
      if (strict) {
        char ex[64];
        excerpt(ps.p, ex, sizeof ex);
        seterr(err, errlen, "--set: key '%s': unexpected text after the value: '%s'", key, ex);
        return -1;
      }
      rc = 1; /* e.g. "1 2" or "a b": the whole text is a string */
    }
  }
  if (rc == -2 || (rc != 0 && strict)) {
    seterr(err, errlen, "--set: key '%s': %s", key, ps.msg);
    return -1;
  }
  if (rc != 0) {
    memset(&v, 0, sizeof v);
    v.type = WMR_SCN_STRING;
    v.str = vcopy;
  }

  wmr_scn_entry *e = find_entry(s, key);
  if (!e) {
    char cbuf[384];
    if (conflict(s, key, 0, cbuf, sizeof cbuf) != 0) {
      seterr(err, errlen, "--set: key '%s': %s", key, cbuf);
      return -1;
    }
    if (s->n >= WMR_SCN_MAX_ENTRIES) {
      seterr(err, errlen, "--set: too many keys (at most %d)", WMR_SCN_MAX_ENTRIES);
      return -1;
    }
    e = &s->e[s->n];
    memset(e, 0, sizeof *e);
    e->key = arena_strndup(s, key, strlen(key));
    if (!e->key) {
      seterr(err, errlen, "--set: out of memory");
      return -1;
    }
    s->n++;
  }
  e->file = "--set";
  e->line = 0;
  e->used = 0;
  store(e, &v);
  return 0;
}

/* ---------------------------------------------------------------- getters */

static void remember(wmr_scn *s, const char *key) {
  for (int i = 0; i < s->nasked; i++)
    if (strcmp(s->asked[i], key) == 0) return;
  if (s->nasked >= WMR_SCN_MAX_ENTRIES) return;
  const char *k = arena_strndup(s, key, strlen(key));
  if (k) s->asked[s->nasked++] = k;
}

/* The entry (marked used) or NULL with *rc = 1 (absent) or -1 (missing required). */
static wmr_scn_entry *lookup(wmr_scn *s, const char *key, int required, char *err, size_t errlen,
                             int *rc) {
  remember(s, key);
  wmr_scn_entry *e = find_entry(s, key);
  if (e) {
    e->used = 1;
    *rc = 0;
    return e;
  }
  if (required) {
    seterr(err, errlen, "%s: missing key '%s'", scn_file(s), key);
    *rc = -1;
  } else {
    *rc = 1;
  }
  return NULL;
}

static const char *type_desc(const wmr_scn_entry *e) {
  switch (e->type) {
  case WMR_SCN_NUMBER: return "a number";
  case WMR_SCN_STRING: return "a string";
  case WMR_SCN_BOOL: return "a boolean";
  case WMR_SCN_NUMBERS: return "an array of numbers";
  case WMR_SCN_STRINGS: return "an array of strings";
  case WMR_SCN_EMPTY_ARRAY: return "an empty array";
  }
  return "a value";
}

static int vkey_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt,
                      va_list ap) {
  char loc[WMR_SCN_MAX_KEY + 64];
  char msg[512];
  entry_loc(e, loc, sizeof loc);
  vsnprintf(msg, sizeof msg, fmt, ap);
  seterr(err, errlen, "%s: key '%s': %s", loc, e->key, msg);
  return -1;
}

static int key_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int key_error(const wmr_scn_entry *e, char *err, size_t errlen, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int rc = vkey_error(e, err, errlen, fmt, ap);
  va_end(ap);
  return rc;
}

static int type_error(const wmr_scn_entry *e, const char *want, char *err, size_t errlen) {
  return key_error(e, err, errlen, "expected %s, got %s", want, type_desc(e));
}

int wmr_scn_num(wmr_scn *s, const char *key, double *out, int required, char *err,
                size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_NUMBER) return type_error(e, "a number", err, errlen);
  *out = e->num;
  return 0;
}

int wmr_scn_int(wmr_scn *s, const char *key, long *out, int required, char *err,
                size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_NUMBER) return type_error(e, "an integer", err, errlen);
  if (e->is_int) {
    if (e->ival < LONG_MIN || e->ival > LONG_MAX)
      return key_error(e, err, errlen, "integer %lld does not fit in a long", e->ival);
    *out = (long)e->ival;
    return 0;
  }
  if (e->num != floor(e->num))
    return key_error(e, err, errlen, "expected an integer, got %.17g", e->num);
  if (e->num < (double)LONG_MIN || e->num >= -(double)LONG_MIN)
    return key_error(e, err, errlen, "integer %g does not fit in a long", e->num);
  *out = (long)e->num;
  return 0;
}

int wmr_scn_str(wmr_scn *s, const char *key, const char **out, int required, char *err,
                size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_STRING) return type_error(e, "a string", err, errlen);
  *out = e->str;
  return 0;
}

int wmr_scn_bool(wmr_scn *s, const char *key, int *out, int required, char *err,
                 size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_BOOL) return type_error(e, "a boolean (true or false)", err, errlen);
  *out = e->boolean;
  return 0;
}

int wmr_scn_nums(wmr_scn *s, const char *key, double *out, int max, int *n, int required,
                 char *err, size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_NUMBERS && e->type != WMR_SCN_EMPTY_ARRAY)
    return type_error(e, "an array of numbers", err, errlen);
  if (e->count > max)
    return key_error(e, err, errlen, "expected at most %d numbers, got %d", max, e->count);
  for (int i = 0; i < e->count; i++) out[i] = e->nums[i];
  *n = e->count;
  return 0;
}

int wmr_scn_strs(wmr_scn *s, const char *key, const char **out, int max, int *n, int required,
                 char *err, size_t errlen) {
  int rc;
  wmr_scn_entry *e = lookup(s, key, required, err, errlen, &rc);
  if (!e) return rc;
  if (e->type != WMR_SCN_STRINGS && e->type != WMR_SCN_EMPTY_ARRAY)
    return type_error(e, "an array of strings", err, errlen);
  if (e->count > max)
    return key_error(e, err, errlen, "expected at most %d strings, got %d", max, e->count);
  for (int i = 0; i < e->count; i++) out[i] = e->strs[i];
  *n = e->count;
  return 0;
}

int wmr_scn_path(wmr_scn *s, const char *key, char *out, size_t outlen, int required, char *err,
                 size_t errlen) {
  const char *str = NULL;
  int rc = wmr_scn_str(s, key, &str, required, err, errlen);
  if (rc != 0) return rc;
  const wmr_scn_entry *e = find_entry(s, key);
  if (str[0] == '\0') return key_error(e, err, errlen, "empty path");
  int n;
  if (str[0] == '/' || e->line == 0 || strcmp(s->dir, ".") == 0)
    n = snprintf(out, outlen, "%s", str);
  else if (strcmp(s->dir, "/") == 0)
    n = snprintf(out, outlen, "/%s", str);
  else
    n = snprintf(out, outlen, "%s/%s", s->dir, str);
  if (n < 0 || (size_t)n >= outlen)
    return key_error(e, err, errlen, "path '%s' is too long (at most %zu characters)", str,
                     outlen ? outlen - 1 : 0);
  return 0;
}

/* ---------------------------------------------------------------- queries */

int wmr_scn_has(const wmr_scn *s, const char *key) { return find_entry(s, key) != NULL; }

int wmr_scn_has_prefix(const wmr_scn *s, const char *prefix) {
  size_t n = strlen(prefix);
  if (n > 0 && prefix[n - 1] == '.') n--;
  for (int i = 0; i < s->n; i++)
    if (strncmp(s->e[i].key, prefix, n) == 0 && s->e[i].key[n] == '.') return 1;
  return 0;
}

const wmr_scn_entry *wmr_scn_find(const wmr_scn *s, const char *key) { return find_entry(s, key); }

const char *wmr_scn_dir(const wmr_scn *s) { return s->dir ? s->dir : "."; }

int wmr_scn_errorf(const wmr_scn *s, const char *key, char *err, size_t errlen, const char *fmt,
                   ...) {
  const wmr_scn_entry *e = find_entry(s, key);
  va_list ap;
  va_start(ap, fmt);
  if (e) {
    vkey_error(e, err, errlen, fmt, ap);
  } else {
    char msg[512];
    vsnprintf(msg, sizeof msg, fmt, ap);
    seterr(err, errlen, "%s: key '%s': %s", scn_file(s), key, msg);
  }
  va_end(ap);
  return -1;
}

/* Levenshtein distance, capped (returns cap + 1 when larger). */
static int edit_distance(const char *a, const char *b, int cap) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 63 || lb > 63) return cap + 1;
  if ((la > lb ? la - lb : lb - la) > (size_t)cap) return cap + 1;
  int row[64];
  for (size_t j = 0; j <= lb; j++) row[j] = (int)j;
  for (size_t i = 1; i <= la; i++) {
    int diag = row[0];
    row[0] = (int)i;
    for (size_t j = 1; j <= lb; j++) {
      int up = row[j];
      int best = diag + (a[i - 1] != b[j - 1]);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

static const char *last_segment(const char *k) {
  const char *d = strrchr(k, '.');
  return d ? d + 1 : k;
}

int wmr_scn_check_unused(const wmr_scn *s, char *err, size_t errlen) {
  for (int i = 0; i < s->n; i++) {
    const wmr_scn_entry *e = &s->e[i];
    if (e->used) continue;
    char loc[WMR_SCN_MAX_KEY + 64];
    entry_loc(e, loc, sizeof loc);
    /* Hint: a key some getter asked for that is not defined (so the user may have meant it). */
    const char *hint = NULL;
    int best = 3;
    for (int j = 0; j < s->nasked; j++) {
      if (find_entry(s, s->asked[j])) continue;
      int d = edit_distance(e->key, s->asked[j], 2);
      if (d < best) {
        best = d;
        hint = s->asked[j];
      }
    }
    if (!hint) {
      for (int j = 0; j < s->nasked; j++) {
        if (find_entry(s, s->asked[j])) continue;
        if (strcmp(last_segment(s->asked[j]), last_segment(e->key)) == 0) {
          hint = s->asked[j];
          break;
        }
      }
    }
    if (hint)
      seterr(err, errlen, "%s: unknown key '%s' (did you mean '%s'?)", loc, e->key, hint);
    else
      seterr(err, errlen, "%s: unknown key '%s'", loc, e->key);
    return -1;
  }
  return 0;
}
