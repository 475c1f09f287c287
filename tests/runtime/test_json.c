/* json_suite: the JSON writer of the summaries and fit.json (rig/runtime/json.c): string escaping, the
   number formats, non-finite numbers as null, the block / inline layout the files have, and a
   misuse that must not pass for a document. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json.h"

/* wmr_json_escape of s into buf */
static void esc(char *buf, size_t n, const char *s) {
  FILE *f = fmemopen(buf, n, "w");
  ck_assert_ptr_nonnull(f);
  wmr_json_escape(f, s);
  ck_assert_int_eq(fclose(f), 0);
}

START_TEST(test_escaping) {
  char buf[256];
  esc(buf, sizeof buf, "plain/path.toml");
  ck_assert_str_eq(buf, "\"plain/path.toml\"");
  esc(buf, sizeof buf, "");
  ck_assert_str_eq(buf, "\"\"");
  esc(buf, sizeof buf, "say \"hi\" \\ back\\slash");
  ck_assert_str_eq(buf, "\"say \\\"hi\\\" \\\\ back\\\\slash\"");
  /* every control character as \u00XX (also \n, \t, \r: one form), DEL and UTF-8 as they are */
  esc(buf, sizeof buf, "a\nb\tc\rd\x01\x1f\x7f \xc3\xa9 \xe2\x82\xac");
  ck_assert_str_eq(buf, "\"a\\u000ab\\u0009c\\u000dd\\u0001\\u001f\x7f \xc3\xa9 \xe2\x82\xac\"");
}
END_TEST

/* a document written by fill into a malloc'd string */
static char *doc(void (*fill)(wmr_json *), int *rc) {
  char *text = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&text, &len);
  ck_assert_ptr_nonnull(f);
  wmr_json j;
  wmr_json_begin(&j, f);
  fill(&j);
  *rc = wmr_json_finish(&j);
  ck_assert_int_eq(fclose(f), 0);
  return text;
}

static void numbers(wmr_json *j) {
  wmr_json_num(j, "g", "%.17g", 0.1);
  wmr_json_num(j, "z", "%.17g", -0.0);
  wmr_json_num(j, "tiny", "%.17g", 5e-324);
  wmr_json_num(j, "e", "%.6e", 1234.5);
  wmr_json_num(j, "f", "%.3f", 2.0 / 3.0);
  wmr_json_num(j, "nan", "%.17g", NAN);
  wmr_json_num(j, "inf", "%.6e", INFINITY);
  wmr_json_num(j, "minf", "%.3f", -INFINITY);
  wmr_json_int(j, "i", -9007199254740993LL);
  wmr_json_bool(j, "yes", 1);
  wmr_json_bool(j, "no", 0);
  wmr_json_str(j, "s", "a\"b");
}

START_TEST(test_numbers) {
  int rc;
  char *t = doc(numbers, &rc);
  ck_assert_int_eq(rc, 0);
  ck_assert_str_eq(t, "{\n"
                      "  \"g\": 0.10000000000000001,\n"
                      "  \"z\": -0,\n"
                      "  \"tiny\": 4.9406564584124654e-324,\n"
                      "  \"e\": 1.234500e+03,\n"
                      "  \"f\": 0.667,\n"
                      "  \"nan\": null,\n"
                      "  \"inf\": null,\n"
                      "  \"minf\": null,\n"
                      "  \"i\": -9007199254740993,\n"
                      "  \"yes\": true,\n"
                      "  \"no\": false,\n"
                      "  \"s\": \"a\\\"b\"\n"
                      "}\n");
  free(t);
}
END_TEST

/* the shapes of the three files: inline objects and arrays in the document, a block array of
   inline objects, a block array inside an inline object (fit.json's schedule) */
static void layout(wmr_json *j) {
  wmr_json_int(j, "steps", 3);
  wmr_json_object(j, "late_us", 1);
  wmr_json_num(j, "min", "%.3f", 1.0);
  wmr_json_num(j, "max", "%.3f", 2.0);
  wmr_json_end(j);
  wmr_json_array(j, "axes", 0);
  for (int i = 0; i < 2; i++) {
    wmr_json_object(j, NULL, 1);
    wmr_json_int(j, "node", i);
    wmr_json_array(j, "x", 1);
    wmr_json_num(j, NULL, "%.17g", 0.5 * i);
    wmr_json_num(j, NULL, "%.17g", 1.0);
    wmr_json_end(j);
    wmr_json_end(j);
  }
  wmr_json_end(j);
  wmr_json_object(j, "schedule", 1);
  wmr_json_str(j, "p", "gn");
  wmr_json_array(j, "stages", 0);
  wmr_json_object(j, NULL, 1);
  wmr_json_int(j, "rows", 7);
  wmr_json_end(j);
  wmr_json_end(j);
  wmr_json_end(j);
  wmr_json_object(j, "empty", 1);
  wmr_json_end(j);
  wmr_json_object(j, "open", 1); /* closed by finish */
  wmr_json_int(j, "a", 1);
}

START_TEST(test_layout) {
  int rc;
  char *t = doc(layout, &rc);
  ck_assert_int_eq(rc, 0);
  ck_assert_str_eq(t, "{\n"
                      "  \"steps\": 3,\n"
                      "  \"late_us\": {\"min\": 1.000, \"max\": 2.000},\n"
                      "  \"axes\": [\n"
                      "    {\"node\": 0, \"x\": [0, 1]},\n"
                      "    {\"node\": 1, \"x\": [0.5, 1]}\n"
                      "  ],\n"
                      "  \"schedule\": {\"p\": \"gn\", \"stages\": [\n"
                      "    {\"rows\": 7}\n"
                      "  ]},\n"
                      "  \"empty\": {},\n"
                      "  \"open\": {\"a\": 1}\n"
                      "}\n");
  free(t);
}
END_TEST

static void too_deep(wmr_json *j) {
  for (int i = 0; i < WMR_JSON_DEPTH + 2; i++) wmr_json_array(j, i ? NULL : "a", 1);
}
static void closed_twice(wmr_json *j) {
  wmr_json_end(j); /* the document itself */
  wmr_json_int(j, "late", 1);
}

START_TEST(test_misuse) {
  int rc;
  free(doc(too_deep, &rc));
  ck_assert_int_eq(rc, -1);
  free(doc(closed_twice, &rc));
  ck_assert_int_eq(rc, -1);
}
END_TEST

Suite *json_suite(void) {
  Suite *s = suite_create("json");
  TCase *tc = tcase_create("core");
  tcase_add_test(tc, test_escaping);
  tcase_add_test(tc, test_numbers);
  tcase_add_test(tc, test_layout);
  tcase_add_test(tc, test_misuse);
  suite_add_tcase(s, tc);
  return s;
}
