/*
 * Minimal test harness: every TEST_CASE(name) in a test source registers
 * itself; cmake/Testing.cmake finds the names and makes each one its own
 * CTest entry, run as `test_exe name`.  A case fails when any CHECK fails.
 */
#ifndef FP_TEST_HARNESS_H
#define FP_TEST_HARNESS_H

#include <math.h>
#include <stdio.h>

typedef void (*harness_fn_t)(void);
void harness_register(const char *name, harness_fn_t fn);
void harness_fail(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* End the case as skipped (exit 77, CTest's SKIP_RETURN_CODE) with a reason,
 * or as failed when FP_REQUIRE_ALL=1 (tools/test sets it as root, where
 * nothing may skip). */
void harness_skip(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
/* Directory of the source tree's tests/ (for data files), set by CMake. */
const char *harness_source_dir(void);
/* The default mission (deploy/missions/change5-default.cfg) edited by the
 * sed script `sed_script` (quoted for the shell in '...'), written to path
 * with the mission's wind files copied beside it: 0, or -1 and the test
 * failed (the command failed, or the script changed nothing). */
int harness_mission_variant(const char *sed_script, const char *path);

#define TEST_CASE(name)                                                     \
  static void test_##name(void);                                            \
  __attribute__((constructor)) static void register_##name(void)            \
  { harness_register(#name, test_##name); }                                 \
  static void test_##name(void)

#define CHECK(cond)                                                         \
  do { if (!(cond)) harness_fail(__FILE__, __LINE__, "%s", #cond); } while (0)

/* |a - b| <= tol; `why` says where the tolerance comes from. */
#define CHECK_NEAR(a, b, tol, why)                                          \
  do {                                                                      \
    double a_ = (a), b_ = (b), t_ = (tol);                                  \
    if (!(fabs(a_ - b_) <= t_))                                             \
      harness_fail(__FILE__, __LINE__, "%s = %.12g, expected %s = %.12g "  \
                   "within %.3g (%s)", #a, a_, #b, b_, t_, why);            \
  } while (0)

#define CHECK_OK(expr)                                                      \
  do { int rc_ = (expr);                                                    \
    if (rc_ != 0) harness_fail(__FILE__, __LINE__, "%s returned %d", #expr, rc_); \
  } while (0)

#endif
