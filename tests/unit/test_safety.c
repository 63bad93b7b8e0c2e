/*
 * The safe-airspace decision flow (Zou 2024 Fig. 3) on hand-made pipelines
 * with known answers: every branch, the escape heading, interpolation,
 * heights above the top and below the site, and every kind of "no data".
 */
#include "harness.h"

#include <string.h>

#include "fp/geodesy.h"
#include "safety/safety.h"

static const double O_LAT = 42.0, O_LON = 111.0, SITE = 1000.0, T0 = 1.8e9;

/* Levels 0, 1, 2 km: radius 3, 2, 1 km; safe 600, 400, 200 s; expected
 * position 5, 3, 1 km east. */
static void make(safety_pipeline_t *p, const char *body)
{
  memset(p, 0, sizeof *p);
  snprintf(p->body, sizeof p->body, "%s", body);
  p->status = SAFETY_PIPE_OK;
  p->t_origin_utc_s = T0;
  p->valid_from_utc_s = T0 + 50.0;
  p->origin_lat_deg = O_LAT;
  p->origin_lon_deg = O_LON;
  p->origin_alt_m = SITE;
  p->n = 3;
  for (int k = 0; k < 3; k++)
    p->level[k] = (safety_level_t){ 1000.0 * k, 3000.0 - 1000.0 * k, 600.0 - 200.0 * k,
                                    5000.0 - 2000.0 * k, 0.0 };
}

/* A helicopter at ENU (e, n) of the pipeline frame, h above the site, at
 * t seconds after the time origin. */
static safety_heli_t heli(double e, double n, double h, double t)
{
  geo_frame_t f;
  geo_frame_init(&f, O_LAT * GEO_DEG, O_LON * GEO_DEG, SITE);
  /* up so that the height above the site is h (curvature correction) */
  double u = h;
  for (int it = 0; it < 3; it++) {
    double p[3] = { e, n, u };
    u += h - geo_frame_height(&f, p);
  }
  double enu[3] = { e, n, u }, ecef[3], lat, lon, alt;
  geo_frame_to_ecef(&f, enu, ecef);
  geo_ecef_to_lla(ecef, &lat, &lon, &alt);
  safety_heli_t s = { T0 + t, lat / GEO_DEG, lon / GEO_DEG, alt };
  return s;
}

static const char *const one[] = { "capsule" };

static safety_advisory_t check1(const safety_pipeline_t *p, safety_heli_t h)
{
  const safety_pipeline_t *ps[1] = { p };
  safety_advisory_t a;
  safety_check(&h, one, 1, ps, 1000.0, &a); /* staleness: its own case */
  return a;
}

TEST_CASE(time_check_space_check_and_escape)
{
  static safety_pipeline_t p;
  make(&p, "capsule");
  /* At 1.5 km: radius 1.5 km, expected 2 km east, safe time 400 s (the
   * later of the two levels around it). */
  safety_advisory_t a = check1(&p, heli(2500.0, 0.0, 1500.0, 60.0));
  CHECK(a.overall == SAFETY_AT_RISK && a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].h_agl_m, 1500.0, 1e-3, "constructed height");
  CHECK_NEAR(a.body[0].radius_m, 1500.0, 1e-9, "linear between 2 and 1 km");
  CHECK_NEAR(a.body[0].distance_m, 500.0, 1e-3, "2.5 km vs 2 km east");
  CHECK_NEAR(a.body[0].escape_heading_deg, 90.0, 1e-6, "away from the body: east");
  CHECK_NEAR(a.body[0].time_until_safe_s, 340.0, 1e-9, "400 s - 60 s");
  /* West of the expected position: escape west. */
  a = check1(&p, heli(1000.0, 0.0, 1500.0, 60.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].escape_heading_deg, 270.0, 1e-6, "away: west");
  /* South-east: heading 135. */
  a = check1(&p, heli(2000.0 + 300.0, -300.0, 1500.0, 60.0));
  CHECK_NEAR(a.body[0].escape_heading_deg, 135.0, 1e-6, "away: south-east");
  /* Outside the radius: safe by distance, with the margin. */
  a = check1(&p, heli(2000.0, 2000.0, 1500.0, 60.0));
  CHECK(a.overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK_NEAR(a.body[0].margin_m, 500.0, 1e-3, "2 km from the centre, radius 1.5 km");
  CHECK(isnan(a.body[0].escape_heading_deg));
  /* After the safe time: safe by time, wherever it is. */
  a = check1(&p, heli(2000.0, 0.0, 1500.0, 401.0));
  CHECK(a.overall == SAFETY_SAFE_BY_TIME && a.body[0].time_until_safe_s == 0.0);
  /* Exactly on the expected position: at risk, a defined heading. */
  a = check1(&p, heli(2000.0, 0.0, 1500.0, 10.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK && a.body[0].escape_heading_deg >= 0.0);
}

TEST_CASE(above_the_top_and_below_the_site)
{
  static safety_pipeline_t p;
  make(&p, "capsule");
  /* 3 km: above the top level, its values (safe 200 s, radius 1 km at 1 km east). */
  safety_advisory_t a = check1(&p, heli(1000.0, 500.0, 3000.0, 100.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].radius_m, 1000.0, 0.0, "top level");
  a = check1(&p, heli(1000.0, 500.0, 3000.0, 201.0));
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_TIME);
  /* Below the site: the ground level (radius 3 km at 5 km east, safe 600 s). */
  a = check1(&p, heli(5000.0, 2900.0, -50.0, 500.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].radius_m, 3000.0, 0.0, "ground level");
}

TEST_CASE(unreached_levels_are_safe_by_time)
{
  static safety_pipeline_t p;
  make(&p, "drogue");
  p.level[2].radius_m = NAN; /* no trajectory at 2 km (above its release) */
  p.level[2].safe_time_s = NAN;
  safety_advisory_t a = check1(&p, heli(1000.0, 0.0, 2100.0, 10.0));
  CHECK(a.body[0].verdict == SAFETY_SAFE_BY_TIME); /* the body is never up there */
  /* between a reached and an unreached level: the reached one's values */
  a = check1(&p, heli(3000.0, 0.0, 1500.0, 10.0));
  CHECK(a.body[0].verdict == SAFETY_AT_RISK);
  CHECK_NEAR(a.body[0].radius_m, 2000.0, 0.0, "the 1 km level's radius, not a blend");
}

TEST_CASE(missing_stale_failed_unanchored_never_safe)
{
  static safety_pipeline_t p;
  make(&p, "capsule");
  safety_heli_t far = heli(50000.0, 50000.0, 1500.0, 60.0); /* would be safe by distance */
  CHECK(check1(&p, far).overall == SAFETY_SAFE_BY_DISTANCE);
  CHECK(check1(NULL, far).overall == SAFETY_NO_DATA);
  p.status = SAFETY_PIPE_FAILED;
  CHECK(check1(&p, far).overall == SAFETY_NO_DATA);
  p.status = SAFETY_PIPE_NO_DATA;
  CHECK(check1(&p, far).overall == SAFETY_NO_DATA);
  make(&p, "capsule");
  p.t_origin_utc_s = NAN;
  CHECK(check1(&p, far).overall == SAFETY_NO_DATA);
  make(&p, "capsule");
  safety_heli_t late = far;
  late.t_utc_s = p.valid_from_utc_s + 1000.5; /* max age 1000 s */
  safety_advisory_t a = check1(&p, late);
  CHECK(a.overall == SAFETY_NO_DATA && strstr(a.body[0].reason, "stale"));
  safety_heli_t bad = far;
  bad.alt_m = NAN;
  CHECK(check1(&p, bad).overall == SAFETY_NO_DATA);
  /* Overall: one body without data makes the whole advisory "no data";
   * at risk wins over it; every body safe by time gives safe by time. */
  static safety_pipeline_t q;
  make(&q, "cover");
  const char *const two[] = { "capsule", "cover" };
  const safety_pipeline_t *ps[2] = { &p, NULL };
  safety_check(&far, two, 2, ps, 1000.0, &a);
  CHECK(a.overall == SAFETY_NO_DATA && a.body[0].verdict == SAFETY_SAFE_BY_DISTANCE);
  safety_heli_t near = heli(2500.0, 0.0, 1500.0, 60.0);
  safety_check(&near, two, 2, ps, 1000.0, &a);
  CHECK(a.overall == SAFETY_AT_RISK);
  ps[1] = &q;
  safety_heli_t after = heli(2500.0, 0.0, 1500.0, 401.0);
  safety_check(&after, two, 2, ps, 1000.0, &a);
  CHECK(a.overall == SAFETY_SAFE_BY_TIME);
  safety_check(&far, two, 0, ps, 1000.0, &a);
  CHECK(a.overall == SAFETY_NO_DATA); /* nothing checked is nothing known */
}
