/* Replays files through a harness's LLVMFuzzerTestOneInput without libFuzzer, so `make test` and
 * `make asan` check every seed and past crasher with the normal toolchain (no clang needed).
 * Usage: replay DIR|FILE...; prints the number of inputs; a violated invariant aborts. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

static int one(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    perror(path);
    return -1;
  }
  struct stat st;
  if (fstat(fileno(f), &st) != 0) {
    perror(path);
    fclose(f);
    return -1;
  }
  size_t n = (size_t)st.st_size;
  /* a private heap copy of exactly n bytes, as libFuzzer passes it, so ASan sees overreads */
  uint8_t *buf = malloc(n ? n : 1);
  if (!buf || fread(buf, 1, n, f) != n) {
    fprintf(stderr, "%s: read error\n", path);
    free(buf);
    fclose(f);
    return -1;
  }
  fclose(f);
  LLVMFuzzerTestOneInput(buf, n);
  free(buf);
  return 0;
}

static int cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

int main(int argc, char **argv) {
  long total = 0;
  for (int a = 1; a < argc; a++) {
    struct stat st;
    if (stat(argv[a], &st) != 0) continue; /* a harness may have no regress inputs yet */
    if (!S_ISDIR(st.st_mode)) {
      if (one(argv[a]) != 0) return 1;
      total++;
      continue;
    }
    DIR *d = opendir(argv[a]);
    if (!d) {
      perror(argv[a]);
      return 1;
    }
    char **list = NULL;
    size_t n = 0, cap = 0;
    for (struct dirent *e; (e = readdir(d));) {
      if (e->d_name[0] == '.') continue;
      if (n == cap) {
        cap = cap ? 2 * cap : 64;
        char **nl = realloc(list, cap * sizeof *list);
        if (!nl) return 1;
        list = nl;
      }
      size_t len = strlen(argv[a]) + strlen(e->d_name) + 2;
      list[n] = malloc(len);
      if (!list[n]) return 1;
      snprintf(list[n++], len, "%s/%s", argv[a], e->d_name);
    }
    closedir(d);
    qsort(list, n, sizeof *list, cmp); /* a fixed order: a failure replays the same way */
    for (size_t i = 0; i < n; i++) {
      if (one(list[i]) != 0) return 1;
      total++;
      free(list[i]);
    }
    free(list);
  }
  printf("%s: %ld inputs replayed, every invariant held\n", argv[0], total);
  return 0;
}
