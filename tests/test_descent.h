/*
 * Test helper: a recorded descent of tests/data/dropsondes (one HALO flight)
 * by its name without ".csv", loaded with fp_descent_load() into *d: FP_OK,
 * or the loader's code with the test failed on its message.  Header-only
 * like geo_point.h: each test that uses it links fp_common already.
 */
#ifndef FP_TEST_DESCENT_H
#define FP_TEST_DESCENT_H

#include <stdio.h>

#include "fp/descent_file.h"
#include "harness.h"

static inline int test_descent_load(const char *name, fp_descent_t *d)
{
  char path[1024];
  fp_error_t err;
  snprintf(path, sizeof path, "%s/data/dropsondes/%s.csv", harness_source_dir(), name);
  int rc = fp_descent_load(path, d, &err);
  if (rc != FP_OK)
    harness_fail(__FILE__, __LINE__, "%s: %s", name, err.msg);
  return rc;
}

#endif
