/* The JSON writer (json.h). */
#include "json.h"

#include <math.h>

static void indent(FILE *f, int blocks) {
  for (int i = 0; i < blocks; i++) fputs("  ", f);
}

/* blocks enclosing the innermost container, itself included */
static int blocks(const wmr_json *j) {
  int n = 0;
  for (int i = 0; i < j->depth; i++) n += !j->inl[i];
  return n;
}

/* the separator before a member, and its name */
static void member(wmr_json *j, const char *key) {
  if (j->depth == 0) {
    j->err = 1;
    return;
  }
  const int d = j->depth - 1;
  if (j->inl[d]) {
    if (j->count[d]) fputs(", ", j->f);
  } else {
    fputs(j->count[d] ? ",\n" : "\n", j->f);
    indent(j->f, blocks(j));
  }
  j->count[d]++;
  if (key) {
    wmr_json_escape(j->f, key);
    fputs(": ", j->f);
  }
}

static void open_container(wmr_json *j, const char *key, int inl, char op, char cl) {
  if (j->depth > 0) member(j, key);
  if (j->depth == WMR_JSON_DEPTH) {
    j->err = 1;
    return;
  }
  fputc(op, j->f);
  j->count[j->depth] = 0;
  j->inl[j->depth] = (char)(inl != 0);
  j->close[j->depth] = cl;
  j->depth++;
}

void wmr_json_begin(wmr_json *j, FILE *f) {
  j->f = f;
  j->depth = 0;
  j->err = 0;
  open_container(j, NULL, 0, '{', '}');
}

void wmr_json_end(wmr_json *j) {
  if (j->depth == 0) {
    j->err = 1;
    return;
  }
  const int d = j->depth - 1;
  if (!j->inl[d]) {
    fputc('\n', j->f);
    indent(j->f, blocks(j) - 1);
  }
  fputc(j->close[d], j->f);
  j->depth--;
}

int wmr_json_finish(wmr_json *j) {
  if (j->depth == 0) j->err = 1; /* the document was closed already */
  while (j->depth > 0) wmr_json_end(j);
  fputc('\n', j->f);
  return j->err ? -1 : 0;
}

void wmr_json_object(wmr_json *j, const char *key, int inl) { open_container(j, key, inl, '{', '}'); }
void wmr_json_array(wmr_json *j, const char *key, int inl) { open_container(j, key, inl, '[', ']'); }

void wmr_json_str(wmr_json *j, const char *key, const char *s) {
  member(j, key);
  wmr_json_escape(j->f, s);
}

void wmr_json_num(wmr_json *j, const char *key, const char *fmt, double v) {
  member(j, key);
  if (isfinite(v)) fprintf(j->f, fmt, v);
  else fputs("null", j->f); /* nan and inf are no JSON */
}

void wmr_json_int(wmr_json *j, const char *key, long long v) {
  member(j, key);
  fprintf(j->f, "%lld", v);
}

void wmr_json_bool(wmr_json *j, const char *key, int v) {
  member(j, key);
  fputs(v ? "true" : "false", j->f);
}

void wmr_json_escape(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    const unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
    else if (c < 0x20) fprintf(f, "\\u%04x", c);
    else fputc(c, f);
  }
  fputc('"', f);
}
