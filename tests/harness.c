/* Test runner for tests/harness.h: runs one named case, or all of them. */
#include "harness.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#define HARNESS_MAX_CASES 256

static struct { const char *name; harness_fn_t fn; } cases[HARNESS_MAX_CASES];
static int n_cases;
static int failures;

void harness_register(const char *name, harness_fn_t fn)
{
  if (n_cases >= HARNESS_MAX_CASES) {
    fprintf(stderr, "harness: too many test cases\n");
    exit(2);
  }
  cases[n_cases].name = name;
  cases[n_cases].fn = fn;
  n_cases++;
}

void harness_fail(const char *file, int line, const char *fmt, ...)
{
  va_list ap;
  fprintf(stderr, "FAIL %s:%d: ", file, line);
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputc('\n', stderr);
  failures++;
}

void harness_skip(const char *fmt, ...)
{
  const char *req = getenv("FP_REQUIRE_ALL");
  bool must = req && strcmp(req, "1") == 0;
  va_list ap;
  fprintf(stderr, must ? "FAIL (FP_REQUIRE_ALL=1, may not skip): " : "SKIP: ");
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputc('\n', stderr);
  exit(must ? 1 : 77);
}

const char *harness_source_dir(void)
{
  return FP_TEST_SOURCE_DIR;
}

int harness_mission_variant(const char *sed_script, const char *path)
{
  char dir[1024];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash)
    *slash = '\0';
  else
    snprintf(dir, sizeof dir, ".");
  const char *src = harness_source_dir();
  char cmd[8192];
  int n = snprintf(cmd, sizeof cmd,
                   "sed '%s' %s/../deploy/missions/change5-default.cfg > %s && "
                   "! cmp -s %s/../deploy/missions/change5-default.cfg %s && "
                   "cp %s/../deploy/missions/*.wind %s/",
                   sed_script, src, path, src, path, src, dir);
  if (n < 0 || (size_t)n >= sizeof cmd || system(cmd) != 0) {
    harness_fail(__FILE__, __LINE__, "cannot write the mission variant %s (sed '%s')", path,
                 sed_script);
    return -1;
  }
  return 0;
}

int main(int argc, char **argv)
{
  int ran = 0, failed = 0;
  for (int i = 0; i < n_cases; i++) {
    if (argc > 1 && strcmp(argv[1], cases[i].name) != 0)
      continue;
    int before = failures;
    cases[i].fn();
    ran++;
    if (failures != before) {
      failed++;
      fprintf(stderr, "case %s: FAILED\n", cases[i].name);
    } else {
      printf("case %s: ok\n", cases[i].name);
    }
  }
  if (ran == 0) {
    fprintf(stderr, "harness: no test case named '%s'\n", argc > 1 ? argv[1] : "");
    return 2;
  }
  printf("%d passed, %d failed\n", ran - failed, failed);
  return failed ? 1 : 0;
}
