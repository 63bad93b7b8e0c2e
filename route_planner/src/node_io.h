/*
 * The route planner's IDL conversions (node code: the generated types, no
 * DDS calls).  Its inputs FlightPipeline and HelicopterState come through
 * fp/monitor_io.h (shared with the safety monitor); RouteRequest in and
 * SearchRoute out are here, one function each, both tested
 * (tests/unit/test_route_io.c) and fuzzed (tests/fuzz/fuzz_rio.c).
 * Invariant: a SearchRoute this file writes is ROUTE_OK only with every
 * figure of the route finite and in range; every figure not known is NaN.
 */
#ifndef ROUTE_NODE_IO_H
#define ROUTE_NODE_IO_H

#include <stdint.h>

#include "flight_pipeline.h"
#include "fp/geodesy.h"
#include "fp/pipeview.h"
#include "fp/status.h"
#include "route/route.h"

/* A RouteRequest, validated. */
typedef struct rio_request {
  char helicopter_id[33];
  uint32_t seq;
  double t_utc_s;
} rio_request_t;

/*
 * Validate a RouteRequest at now_utc_s (the process's own clock): a
 * non-empty id, t_utc_s finite, positive and at most max_skew_s ahead.  On
 * error *reason becomes "request_invalid" or "request_future", err names
 * the field and value, and *out is unchanged.  (Staleness against the
 * helicopter's last request is the caller's, which holds that.)
 */
fp_status_t rio_request_from_msg(const fp_RouteRequest *msg, double now_utc_s,
                                 double max_skew_s, rio_request_t *out, const char **reason,
                                 fp_error_t *err);

/* What one SearchRoute answers.  Pointers are borrowed for the call. */
typedef struct rio_route {
  const char *helicopter_id;
  uint64_t seq;
  double t_utc_s;              /* the helicopter sample or request it answers */
  double working_h_agl_m, speed_mps, keep_margin_s;
  pv_definition_t def;
  /* non-NULL: ROUTE_NO_DATA with this reason as the status text; nothing
   * below is read */
  const char *no_data;
  const pv_pipeline_t *capsule; /* the time origin and frame (passed pv_validate, as the
                                   store's pipelines have) */
  const geo_frame_t *frame;     /* the capsule's frame (geo_frame_init of its origin) */
  const route_input_t *in;      /* what was planned on */
  route_choice_t choice;        /* route_choose()'s answer */
  const route_candidate_t *route, *best, *due_east; /* route_choose()'s outputs (best
                                                       read only when kept) */
} rio_route_t;

/*
 * The SearchRoute sample of r into *msg (the caller's; no pointer into r
 * is kept).  FP_OK, or, when r says ROUTE_OK with a figure of the route,
 * the landing or the transit not finite or out of range (a programmer's
 * error upstream, never published as a route), FP_ERR_NONFINITE or
 * FP_ERR_RANGE with err filled and *msg a ROUTE_NO_DATA saying why.
 */
fp_status_t rio_route_to_msg(const rio_route_t *r, fp_SearchRoute *msg, fp_error_t *err);

#endif
