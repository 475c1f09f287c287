/* See heap_guard.h. glibc exports its allocator under __libc_* names, so the test binary can
 * define malloc itself and forward; every other allocation entry point is covered too, so that
 * an aligned or zeroed allocation cannot slip past the count. */
#define _GNU_SOURCE
#include <stddef.h>

#include "heap_guard.h"

static int armed;
static long count;

void wmr_test_heap_arm(int on) {
  if (on) count = 0;
  armed = on;
}
long wmr_test_heap_count(void) { return count; }

#if !defined(__SANITIZE_ADDRESS__)
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);

void *malloc(size_t n) {
  if (armed) count++;
  return __libc_malloc(n);
}
void *calloc(size_t n, size_t m) {
  if (armed) count++;
  return __libc_calloc(n, m);
}
void *realloc(void *p, size_t n) {
  if (armed) count++;
  return __libc_realloc(p, n);
}
void *memalign(size_t a, size_t n) {
  if (armed) count++;
  return __libc_memalign(a, n);
}
void *aligned_alloc(size_t a, size_t n) {
  if (armed) count++;
  return __libc_memalign(a, n);
}
int posix_memalign(void **p, size_t a, size_t n) {
  if (armed) count++;
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12 /* ENOMEM */;
}
#endif
