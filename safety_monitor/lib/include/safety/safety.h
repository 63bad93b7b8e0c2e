/*
 * The helicopter safe-airspace decision of Zou 2024 (section 2.2, Fig. 3),
 * for every body's flight pipeline: at the helicopter's height above the
 * site, the time check against the body's safe time, then the space check
 * against the pipeline radius around the body's expected position, and,
 * when at risk, the escape heading straight away from that position.
 *
 * Distrust is the default: a body whose pipeline is missing, stale, failed
 * or not anchored in time (a plan with no deployment event) gives "no data",
 * which a crew must treat as unsafe, and the overall verdict is never
 * "safe" unless every required body is safe.  No DDS here.
 */
#ifndef SAFETY_SAFETY_H
#define SAFETY_SAFETY_H

#include <stdbool.h>
#include <stddef.h>

#define SAFETY_MAX_LEVELS 512
#define SAFETY_MAX_BODIES 5
#define SAFETY_MAX_CROSSINGS 4096

typedef struct safety_level {
  double h_agl_m;
  double radius_m;           /* NAN: no trajectory reaches this level */
  double safe_time_s;        /* after the pipeline's time origin */
  double east_m, north_m;    /* expected position, pipeline frame */
} safety_level_t;

typedef enum safety_pipe_status {
  SAFETY_PIPE_OK,
  SAFETY_PIPE_FAILED,        /* the predictor says its last computation failed */
  SAFETY_PIPE_NO_DATA
} safety_pipe_status_t;

/* One sampled trajectory in the band about the working altitude (the
 * route planner's; the safety decision does not use them). */
typedef struct safety_crossing {
  double t_in_s, t_out_s, east_m, north_m, weight;
} safety_crossing_t;

/* One body's pipeline as received (levels ascending in height). */
typedef struct safety_pipeline {
  char body[33];
  unsigned long long seq;    /* the publication's */
  safety_pipe_status_t status;
  double t_origin_utc_s;     /* NAN: a plan, not anchored in time */
  double valid_from_utc_s;   /* newest input it used (message time) */
  double origin_lat_deg, origin_lon_deg, origin_alt_m; /* its frame; alt = site */
  double exp_land_time_s, exp_land_east_m, exp_land_north_m, latest_land_time_s;
  size_t n;
  safety_level_t level[SAFETY_MAX_LEVELS];
  double crossing_h_agl_m, crossing_band_m;
  size_t n_cross;
  safety_crossing_t cross[SAFETY_MAX_CROSSINGS];
} safety_pipeline_t;

typedef enum safety_verdict {
  SAFETY_SAFE_BY_TIME,       /* the body is already below this altitude */
  SAFETY_SAFE_BY_DISTANCE,   /* outside the pipeline radius here */
  SAFETY_AT_RISK,            /* inside it before the safe time: fly the escape heading */
  SAFETY_NO_DATA             /* missing, stale, failed or unanchored: treat as unsafe */
} safety_verdict_t;

typedef struct safety_body_result {
  char body[33];
  safety_verdict_t verdict;
  char reason[160];
  double h_agl_m;            /* helicopter height above the site */
  double time_until_safe_s;  /* 0 when safe by time; NAN without data */
  double distance_m;         /* to the expected position at this height */
  double radius_m;           /* pipeline radius at this height */
  double margin_m;           /* distance - radius (negative: inside) */
  double escape_heading_deg; /* compass, away from the expected position (at risk) */
} safety_body_result_t;

typedef struct safety_advisory {
  safety_verdict_t overall;  /* at risk > no data > safe */
  size_t n;
  safety_body_result_t body[SAFETY_MAX_BODIES];
} safety_advisory_t;

typedef struct safety_heli {
  double t_utc_s;
  double lat_deg, lon_deg, alt_m;  /* alt above the WGS-84 ellipsoid */
} safety_heli_t;

/*
 * Decide for one helicopter sample against the pipelines of the required
 * bodies.  pipes[k] may be NULL (never received).  A pipeline whose newest
 * input is older than max_age_s at the helicopter's sample time is stale.
 */
void safety_check(const safety_heli_t *heli, const char *const *bodies, size_t n_bodies,
                  const safety_pipeline_t *const *pipes, double max_age_s,
                  safety_advisory_t *out);

/* Why body pipeline p cannot be trusted for a decision at message time
 * t_utc_s (missing, failed, no data, a plan, stale), or NULL when it can. */
const char *safety_distrust(const safety_pipeline_t *p, double t_utc_s, double max_age_s);

/* The pipeline at height h above the site, interpolated linearly between
 * the levels around it (the later safe time of the two; a level no
 * trajectory reaches takes its neighbour's values); below the site the
 * ground level, above the top level the top.  p->n must be > 0. */
void safety_at_height(const safety_pipeline_t *p, double h, safety_level_t *out);

/* "safe by time", "safe by distance", "at risk", "no data". */
const char *safety_verdict_name(safety_verdict_t v);

#endif
