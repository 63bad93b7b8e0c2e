/*
 * The replay driver of the normal (gcc) build: the same fuzz target,
 * linked with this main() instead of libFuzzer's, feeds every file named
 * on the command line (a directory: every regular file in it, in name
 * order) to LLVMFuzzerTestOneInput once, as `TARGET -runs=0 DIR...` does
 * under libFuzzer.  A failed invariant aborts (FZ_CHECK), which fails the
 * test; so does an unreadable file or a run that replayed nothing.  CTest
 * runs it on tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/
 * (tests/fuzz/CMakeLists.txt), in the plain and the sanitizer build alike.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
/* defined by the targets that need set-up once; weak: the others do not */
int LLVMFuzzerInitialize(int *argc, char ***argv) __attribute__((weak));

static int replay_file(const char *path)
{
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
    return -1;
  }
  size_t cap = 4096, n = 0;
  uint8_t *buf = malloc(cap);
  for (;;) {
    if (!buf) {
      fprintf(stderr, "replay: %s: out of memory\n", path);
      fclose(f);
      return -1;
    }
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap)
      break;
    uint8_t *more = realloc(buf, cap *= 2);
    if (!more)
      free(buf);
    buf = more;
  }
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    fprintf(stderr, "replay: %s: read error\n", path);
    free(buf);
    return -1;
  }
  /* named before it runs: an abort in the harness follows this line */
  printf("%s (%zu bytes)\n", path, n);
  fflush(stdout);
  /* an exact-size copy, so ASan sees a read past the input's end */
  uint8_t *exact = malloc(n ? n : 1);
  if (!exact) {
    free(buf);
    return -1;
  }
  memcpy(exact, buf, n);
  free(buf);
  LLVMFuzzerTestOneInput(exact, n);
  free(exact);
  return 0;
}

static int by_name(const void *a, const void *b)
{
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Every regular file of dir in name order; returns the count, -1 on error. */
static long replay_dir(const char *dir)
{
  DIR *d = opendir(dir);
  if (!d) {
    fprintf(stderr, "replay: %s: %s\n", dir, strerror(errno));
    return -1;
  }
  char **names = NULL;
  size_t n = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    if (e->d_name[0] == '.')
      continue;
    if (n == cap) {
      char **more = realloc(names, (cap = cap ? 2 * cap : 32) * sizeof *names);
      if (!more)
        break;
      names = more;
    }
    size_t len = strlen(dir) + strlen(e->d_name) + 2;
    if (!(names[n] = malloc(len)))
      break;
    snprintf(names[n++], len, "%s/%s", dir, e->d_name);
  }
  closedir(d);
  if (n)
    qsort(names, n, sizeof *names, by_name);
  long done = 0;
  for (size_t i = 0; i < n; i++) {
    struct stat st;
    if (done >= 0 && stat(names[i], &st) == 0 && S_ISREG(st.st_mode))
      done = replay_file(names[i]) == 0 ? done + 1 : -1;
    free(names[i]);
  }
  free(names);
  return done;
}

int main(int argc, char **argv)
{
  if (argc < 2 || strcmp(argv[1], "--help") == 0) {
    fprintf(argc < 2 ? stderr : stdout,
            "usage: %s FILE|DIR...   (feeds every input once to the fuzz target)\n",
            argv[0]);
    return argc < 2 ? 2 : 0;
  }
  if (LLVMFuzzerInitialize)
    LLVMFuzzerInitialize(&argc, &argv);
  long total = 0;
  for (int i = 1; i < argc; i++) {
    struct stat st;
    long k;
    if (stat(argv[i], &st) != 0) {
      fprintf(stderr, "replay: %s: %s\n", argv[i], strerror(errno));
      return 1;
    }
    k = S_ISDIR(st.st_mode) ? replay_dir(argv[i]) : replay_file(argv[i]) == 0 ? 1 : -1;
    if (k < 0)
      return 1;
    total += k;
  }
  if (total == 0) {
    fprintf(stderr, "replay: no input in %s%s: nothing was checked\n", argv[1],
            argc > 2 ? " ..." : "");
    return 1;
  }
  printf("replayed %ld inputs, every invariant held\n", total);
  return 0;
}
