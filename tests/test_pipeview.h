/*
 * Test helper: the heading of a pipeline the tests build by hand (body,
 * status PV_PIPE_OK, its time origin and newest input, its frame's origin
 * in degrees and metres).  Nothing else is written: the caller zeroes what
 * it wants zero and sets the landing and the levels.  Header-only like
 * geo_point.h.
 */
#ifndef FP_TEST_PIPEVIEW_H
#define FP_TEST_PIPEVIEW_H

#include <stdio.h>

#include "fp/pipeview.h"

static inline void test_pv_ok(pv_pipeline_t *p, const char *body, double t_origin_utc_s,
                              double valid_from_utc_s, double lat_deg, double lon_deg,
                              double alt_m)
{
  snprintf(p->body, sizeof p->body, "%s", body);
  p->status = PV_PIPE_OK;
  p->t_origin_utc_s = t_origin_utc_s;
  p->valid_from_utc_s = valid_from_utc_s;
  p->origin_lat_deg = lat_deg;
  p->origin_lon_deg = lon_deg;
  p->origin_alt_m = alt_m;
}

#endif
