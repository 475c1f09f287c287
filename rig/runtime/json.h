/* The JSON files the executables write (wmr-sim's and wmr-rig's summary.json, wmr-fit's fit.json):
 * one writer, so that every string is escaped and every number formatted the same way.
 *
 * Layout: the document is an object; a member's value may be a container written across lines
 * ("block": each member on its own line, indented two spaces per enclosing block) or on one line
 * ("inline": members separated by ", "). For example
 *   {
 *     "steps": 20000,
 *     "late_us": {"min": 1.000, "p50": 2.000},
 *     "axes": [
 *       {"node": 0, "dir": -1},
 *       {"node": 1, "dir": -1}
 *     ]
 *   }
 * Strings: '"' and '\' escaped with '\', the other bytes below 0x20 as \u00XX, every other byte as it
 * is (UTF-8 passes through). Numbers: in the printf conversion the caller names ("%.17g" round-trips
 * a double; "%.6e", "%.3f" for figures), null when not finite; integers as %lld. */
#ifndef WMR_RIG_JSON_H
#define WMR_RIG_JSON_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WMR_JSON_DEPTH 8

typedef struct {
  FILE *f;
  int depth;                       /* open containers, the document's object included */
  int count[WMR_JSON_DEPTH];       /* members written so far in each */
  char inl[WMR_JSON_DEPTH];        /* written on one line */
  char close[WMR_JSON_DEPTH];      /* '}' or ']' */
  int err;                         /* a container too deep, or closed once too often */
} wmr_json;

/* Starts the document's object on f. */
void wmr_json_begin(wmr_json *j, FILE *f);
/* Closes what is open and ends the document with a newline: 0, or -1 after a misuse (the text is
   then no document to keep). Errors of f are the caller's (fclose). */
int wmr_json_finish(wmr_json *j);

/* Members: key is the member's name in an object, NULL in an array. */
void wmr_json_object(wmr_json *j, const char *key, int inl);
void wmr_json_array(wmr_json *j, const char *key, int inl);
void wmr_json_end(wmr_json *j); /* closes the innermost container */
void wmr_json_str(wmr_json *j, const char *key, const char *s);
void wmr_json_num(wmr_json *j, const char *key, const char *fmt, double v);
void wmr_json_int(wmr_json *j, const char *key, long long v);
void wmr_json_bool(wmr_json *j, const char *key, int v);

/* s as a JSON string, quotes included. */
void wmr_json_escape(FILE *f, const char *s);

#ifdef __cplusplus
}
#endif
#endif
