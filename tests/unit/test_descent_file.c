/* Recorded descent files (common/src/descent_file.c): reading, every
 * rejection named by file, line and column, and the binned sounding
 * checked against descents built with a known wind. */
#include "harness.h"

#include <stdlib.h>
#include <string.h>

#include "fp/descent_file.h"
#include "fp/geodesy.h"
#include "test_descent.h"

#define HEADER "t_utc_s,latitude_deg,longitude_deg,height_m,pressure_pa,temperature_k," \
               "relative_humidity_pct,wind_speed_mps,wind_from_deg\n"

static const char *good = "# a comment\n# another\n" HEADER
                          "1000.0,14.1,-58.2,5000.5,54000,260.1,50,,\n"
                          "1001.0,14.1001,-58.2,4990.5,,,,8.5,90\n"
                          "1002.0,14.1002,-58.2,150.0,100000,299.0,,,\n";

TEST_CASE(parse_good)
{
  fp_descent_t d;
  fp_error_t err;
  CHECK_OK(fp_descent_parse(good, "dir/HALO_20200122_151815.csv", &d, &err));
  CHECK(d.n == 3);
  CHECK(strcmp(d.name, "HALO_20200122_151815") == 0);
  CHECK(strcmp(d.platform, "HALO") == 0);
  CHECK_NEAR(d.fix[0].height_m, 5000.5, 0.0, "parsed exactly");
  CHECK(isnan(d.fix[0].wind_speed_mps) && isnan(d.fix[1].pressure_pa));
  CHECK(d.fix[0].line == 4 && d.fix[2].line == 6); /* its line in the text */
  CHECK_NEAR(d.fix[1].wind_from_deg, 90.0, 0.0, "parsed exactly");
  CHECK(fp_descent_index_at(&d, 1001.5) == 1 && fp_descent_index_at(&d, 0.0) == 0 &&
        fp_descent_index_at(&d, 5000.0) == 2);
  fp_descent_free(&d);
  fp_descent_free(&d); /* a no-op the second time */
}

static void expect_error(const char *text, fp_status_t code, const char *needle)
{
  fp_descent_t d = { .n = 12345 };
  fp_error_t err;
  fp_status_t rc = fp_descent_parse(text, "x.csv", &d, &err);
  if (rc != code || !strstr(err.msg, needle))
    harness_fail(__FILE__, __LINE__, "got %d '%s', expected %d with '%s'", rc,
                 rc ? err.msg : "", code, needle);
  CHECK(d.n == 12345); /* untouched */
}

TEST_CASE(bad_input_named)
{
  expect_error(HEADER "1,14,-58,5000,,,,,\n2,14,-58,100,,,,\n", FP_ERR_SYNTAX,
               "x.csv:3: column 9: only 8 columns");
  expect_error(HEADER "1,14,-58,5000,,,,,\n2,14,-58,100,,,,,,\n", FP_ERR_SYNTAX,
               "x.csv:3: column 10: more than 9 columns");
  expect_error(HEADER "1,14,-58,5000,,,,,\n2,14,abc,100,,,,,\n", FP_ERR_SYNTAX,
               "x.csv:3: column 3 (longitude_deg): 'abc' is not a number");
  expect_error(HEADER "1,14,-58,5000,,,,,\n2,14,-58,100,,,,,x\n", FP_ERR_SYNTAX,
               "x.csv:3: column 9 (wind_from_deg): 'x' is not a number");
  expect_error(HEADER "1,14,-58,5000,,,,,\n1,14,-58,100,,,,,\n", FP_ERR_ORDER,
               "x.csv:3: column 1 (t_utc_s): 1.000 does not increase (line 2");
  expect_error(HEADER "1,14,-58,5000,,,,,\n2,14,-58,250,,,,,\n", FP_ERR_RANGE,
               "x.csv:3: column 4 (height_m): the lowest fix is at 250.0 m");
  expect_error(HEADER "1,14,-58,,,,,,\n2,14,-58,100,,,,,\n", FP_ERR_MISSING,
               "x.csv:2: column 4 (height_m): empty");
  expect_error(HEADER "1,95,-58,5000,,,,,\n2,14,-58,100,,,,,\n", FP_ERR_RANGE,
               "x.csv:2: column 2 (latitude_deg): 95 is out of range");
  expect_error(HEADER "1,14,-58,5000,,,,,\n2,14,-58,100,,,,nan,\n", FP_ERR_NONFINITE,
               "x.csv:3: column 8 (wind_speed_mps)");
  expect_error("t_utc_s,lat,longitude_deg,height_m,pressure_pa,temperature_k,"
               "relative_humidity_pct,wind_speed_mps,wind_from_deg\n1,14,-58,100,,,,,\n",
               FP_ERR_SYNTAX, "x.csv:1: column 2: header 'lat'");
  expect_error(HEADER "1,14,-58,100,,,,,\n", FP_ERR_MISSING, "1 fixes");
  expect_error("# nothing\n", FP_ERR_MISSING, "no header");
  fp_descent_t d;
  fp_error_t err;
  CHECK(fp_descent_load("/nonexistent/x.csv", &d, &err) == FP_ERR_IO);
}

TEST_CASE(offsets_invert)
{
  double e, n, lat, lon;
  fp_descent_offset_m(14.1, -58.2, 14.2, -58.05, &e, &n);
  /* 0.1 deg of latitude is about 11.0 km, 0.15 deg of longitude at 14 deg
   * about 16.2 km: a coarse independent check of the frame. */
  CHECK_NEAR(n, 11062.0, 30.0, "meridian arc of 0.1 deg at 14 deg N");
  CHECK_NEAR(e, 0.15 * GEO_DEG * 6378137.0 * cos(14.15 * GEO_DEG), 60.0, "parallel arc");
  fp_descent_offset_position(14.1, -58.2, e, n, &lat, &lon);
  CHECK_NEAR(lat, 14.2, 1e-6, "inverse to 0.1 m");
  CHECK_NEAR(lon, -58.05, 1e-6, "inverse to 0.1 m");
  CHECK_NEAR(fp_descent_distance_m(14.1, -58.2, 14.2, -58.05), hypot(e, n), 1e-9, "same");
}

/* A synthetic descent at 1 Hz from 3000 m at 10 m/s drifting with a wind
 * that turns with height: east 5 + h/1000, north -2 (m/s). */
static fp_descent_t synthetic(bool wind_columns)
{
  fp_descent_t d = { .name = "SYN_1", .platform = "SYN" };
  d.n = 300;
  d.fix = calloc(d.n, sizeof *d.fix);
  double e = 0.0, n = 0.0;
  for (size_t i = 0; i < d.n; i++) {
    fp_descent_fix_t *x = &d.fix[i];
    x->t_utc_s = 1000.0 + (double)i;
    x->height_m = 3000.0 - 10.0 * (double)i;
    fp_descent_offset_position(14.0, -58.0, e, n, &x->lat_deg, &x->lon_deg);
    double we = 5.0 + (x->height_m - 5.0) / 1000.0, wn = -2.0;
    e += we;  /* the drift over the next second, at the mid-step height */
    n += wn;
    x->temperature_k = 288.15 - 0.0065 * x->height_m;
    x->pressure_pa = 101325.0 * exp(-x->height_m / 8400.0);
    x->rh_pct = NAN;
    double wce = 5.0 + x->height_m / 1000.0;
    x->wind_speed_mps = wind_columns ? hypot(wce, wn) : (double)NAN;
    x->wind_from_deg = wind_columns ? fmod(atan2(-wce, -wn) / GEO_DEG + 360.0, 360.0) : (double)NAN;
  }
  return d;
}

TEST_CASE(sounding_from_drift_and_columns)
{
  for (int cols = 0; cols < 2; cols++) {
    fp_descent_t d = synthetic(cols);
    wind_profile_t w;
    fp_descent_place_t pl;
    fp_error_t err;
    CHECK_OK(fp_descent_sounding(&d, 100.0, &w, &pl, &err));
    CHECK(w.has_thermo);
    CHECK(w.n == 30);
    for (size_t k = 0; k < w.n; k++) {
      double e, n;
      wind_at(&w, w.level[k].alt_msl_m, &e, &n);
      /* The bin mean of a wind linear in height is the wind at the bin's
       * mean height, within the 5 m half-step of the fixes. */
      CHECK_NEAR(e, 5.0 + w.level[k].alt_msl_m / 1000.0, 0.02, "linear wind, bin mean");
      CHECK_NEAR(n, -2.0, 0.01, "constant wind");
      CHECK_NEAR(w.level[k].temp_k, 288.15 - 0.0065 * w.level[k].alt_msl_m, 0.05,
                 "linear temperature, bin mean");
    }
    CHECK_NEAR(pl.t_utc_s, 1000.0, 0.0, "the first fix's time");
    CHECK(fabs(pl.lat_deg - 14.0) < 0.05 && fabs(pl.lon_deg - (-58.0)) < 0.1);
    fp_descent_free(&d);
  }
}

TEST_CASE(sounding_of_shared_descent)
{
  fp_descent_t d;
  fp_error_t err;
  CHECK_OK(test_descent_load("HALO_20200202_134343", &d));
  wind_profile_t w;
  CHECK_OK(fp_descent_sounding(&d, 50.0, &w, NULL, &err));
  CHECK(w.n > 150 && w.has_thermo);
  CHECK(w.level[w.n - 1].alt_msl_m > 9000.0);
  CHECK(w.level[0].pressure_pa > 99000.0 && w.level[0].pressure_pa < 102500.0);
  fp_descent_free(&d);
}

/* The sounding file a descent's mission names reads back as the same
 * profile, with its time and place (fp_descent_wind_text, wind_parse). */
#include "fp/descent_mission.h"

TEST_CASE(sounding_text_round_trips)
{
  fp_descent_t d = synthetic(false);
  wind_profile_t w, back;
  fp_descent_place_t pl;
  fp_error_t err;
  CHECK_OK(fp_descent_sounding(&d, 100.0, &w, &pl, &err));
  char *text = NULL;
  CHECK_OK(fp_descent_wind_text(&w, d.name, &pl, &text, &err));
  CHECK_OK(wind_parse(text, "syn.wind", &back, &err));
  CHECK(back.n == w.n && back.has_thermo);
  CHECK_NEAR(back.t_utc_s, 1000.0, 1e-3, "written to 1 ms");
  CHECK_NEAR(back.lat_deg, pl.lat_deg, 1e-6, "written to 1e-6 deg");
  CHECK_NEAR(back.lon_deg, pl.lon_deg, 1e-6, "written to 1e-6 deg");
  for (size_t k = 0; k < w.n; k++) {
    CHECK_NEAR(back.level[k].speed_mps, w.level[k].speed_mps, 5e-4, "written to 1 mm/s");
    CHECK_NEAR(back.level[k].pressure_pa, w.level[k].pressure_pa, 0.05, "written to 0.1 Pa");
  }
  free(text);
  fp_descent_free(&d);
}

/* The deployment of a recorded descent (fp_descent_fit_deployment()): a
 * body at 8 m/s east, -3 north, falling at 18 m/s from 10 km, at 1 Hz;
 * its first fixes spoiled as real receivers spoil them.  The fit recovers
 * the state at the first good fix exactly (a linear track: within the
 * local frame's round trip, 1e-4 m/s and 1 mm) whatever came before. */
#include "fp/descent_mission.h"

#define TRUE_VE 8.0
#define TRUE_VN (-3.0)
#define TRUE_VU (-18.0)

static fp_descent_t true_track(void)
{
  fp_descent_t d = { .name = "SYN_2", .platform = "SYN", .n = 400 };
  d.fix = calloc(d.n, sizeof *d.fix);
  for (size_t i = 0; i < d.n; i++) {
    fp_descent_fix_t *x = &d.fix[i];
    double t = (double)i;
    x->t_utc_s = 2000.0 + t;
    x->height_m = 10000.0 + TRUE_VU * t;
    x->line = i + 4; /* two comments and a header before */
    fp_descent_offset_position(13.5, -57.5, TRUE_VE * t, TRUE_VN * t, &x->lat_deg,
                               &x->lon_deg);
    x->pressure_pa = x->temperature_k = x->rh_pct = NAN;
    x->wind_speed_mps = x->wind_from_deg = NAN;
  }
  return d;
}

/* The fit is the true state at fix i. */
static void expect_true_state(const fp_descent_t *d, const fp_descent_state_t *s, size_t i)
{
  CHECK(s->i_start == i);
  CHECK_NEAR(s->t_utc_s, d->fix[i].t_utc_s, 0.0, "the start fix's time");
  CHECK_NEAR(s->ve_mps, TRUE_VE, 1e-4, "true velocity");
  CHECK_NEAR(s->vn_mps, TRUE_VN, 1e-4, "true velocity");
  CHECK_NEAR(s->vu_mps, TRUE_VU, 1e-6, "true velocity");
  double e, n;
  fp_descent_offset_m(13.5, -57.5, s->lat_deg, s->lon_deg, &e, &n);
  CHECK_NEAR(e, TRUE_VE * (double)i, 1e-3, "true position");
  CHECK_NEAR(n, TRUE_VN * (double)i, 1e-3, "true position");
  CHECK_NEAR(s->height_m, 10000.0 + TRUE_VU * (double)i, 1e-6, "true height");
}

/* The deployment fit of d (a 15 s window) is the true state at fix i. */
static void expect_deployment_at(const fp_descent_t *d, size_t i)
{
  fp_descent_state_t s;
  fp_error_t err;
  CHECK_OK(fp_descent_fit_deployment(d, 15.0, &s, &err));
  expect_true_state(d, &s, i);
}

TEST_CASE(deployment_clean_start_is_the_window_fit)
{
  fp_descent_t d = true_track();
  fp_descent_state_t a, b;
  fp_error_t err;
  CHECK_OK(fp_descent_fit_deployment(&d, 15.0, &a, &err));
  CHECK_OK(fp_descent_fit_state(&d, 2000.0, 2015.0, 2000.0, &b, &err));
  expect_true_state(&d, &a, 0);
  /* bit for bit the fit of the first 15 s, as before the rule */
  CHECK(memcmp(&a, &b, sizeof a) == 0);
  CHECK(a.n_rejected == 0 && a.n_steps == 15);
  fp_descent_free(&d);
}

TEST_CASE(deployment_skips_stale_repeats_and_jump)
{
  /* The first 30 fixes repeat a position 40 km away while the height
   * falls (a GPS not yet locked), then the true track. */
  fp_descent_t d = true_track();
  double lat, lon;
  fp_descent_offset_position(13.5, -57.5, -30000.0, 26000.0, &lat, &lon);
  for (size_t i = 0; i < 30; i++) {
    d.fix[i].lat_deg = lat;
    d.fix[i].lon_deg = lon;
  }
  fp_descent_state_t s;
  fp_error_t err;
  CHECK_OK(fp_descent_fit_deployment(&d, 15.0, &s, &err));
  expect_true_state(&d, &s, 30);
  /* the window of the first 15 s alone has no step that is not stale */
  CHECK(fp_descent_fit_state(&d, 2000.0, 2015.0, 2000.0, &s, &err) == FP_ERR_MISSING);
  fp_descent_free(&d);
}

TEST_CASE(deployment_skips_extrapolated_run_then_jump)
{
  /* A receiver extrapolating an old velocity (-40, 35) m/s from a point
   * 5 km off for 8 fixes, holding it for 2, then locking on the track. */
  fp_descent_t d = true_track();
  for (size_t i = 0; i < 10; i++) {
    double t = (double)(i < 8 ? i : 7);
    fp_descent_offset_position(13.5, -57.5, 4000.0 - 40.0 * t, -3000.0 + 35.0 * t,
                               &d.fix[i].lat_deg, &d.fix[i].lon_deg);
  }
  expect_deployment_at(&d, 10);
  fp_descent_free(&d);
}

TEST_CASE(deployment_after_release_transient_and_wild_fix)
{
  /* The sonde leaves the aircraft at 120 m/s east and sheds it over 5 s
   * (its fixes real, ahead of a settled track), and one wild fix 2 km off
   * 20 s later, which the rest of the track outvotes. */
  fp_descent_t d = true_track();
  const double extra[6] = { 120.0, 60.0, 30.0, 15.0, 7.0, 0.0 }; /* m/s, step k */
  double ahead = 0.0;
  for (size_t k = 0; k < 6; k++)
    ahead += extra[k];
  /* fix i is the true track shifted back by what the transient has still
   * to add after it, so from fix 6 on it is the true track */
  for (size_t i = 0; i < 6; i++) {
    double rest = 0.0;
    for (size_t k = i; k < 6; k++)
      rest += extra[k];
    double t = (double)i;
    fp_descent_offset_position(13.5, -57.5, TRUE_VE * t - rest, TRUE_VN * t,
                               &d.fix[i].lat_deg, &d.fix[i].lon_deg);
  }
  CHECK(ahead > 200.0);
  fp_descent_offset_position(13.5, -57.5, 2000.0, 0.0, &d.fix[26].lat_deg, &d.fix[26].lon_deg);
  /* the step out of fix 4 is 7 m/s too fast, beyond the window's 2 m/s
   * cut: the first settled step is fix 5's */
  expect_deployment_at(&d, 5);
  fp_descent_free(&d);
}

TEST_CASE(deployment_refused_when_nothing_passes)
{
  /* Stale for the whole search: no deployment, an error naming the
   * descent and the first fix's line. */
  fp_descent_t d = true_track();
  for (size_t i = 0; i < 150; i++) {
    d.fix[i].lat_deg = 13.0;
    d.fix[i].lon_deg = -57.0;
  }
  fp_descent_state_t s = { .i_start = 777 };
  fp_error_t err;
  CHECK(fp_descent_fit_deployment(&d, 15.0, &s, &err) == FP_ERR_MISSING);
  CHECK(strstr(err.msg, "SYN_2: line 4: no fix within 120 s") != NULL);
  CHECK(strstr(err.msg, "stale") != NULL);
  CHECK(s.i_start == 777); /* untouched */
  fp_descent_free(&d);
}

TEST_CASE(sounding_drift_skips_release_transient)
{
  /* The transient's 100+ m/s are the aircraft's, not the wind: the top
   * bin of a sounding from drift alone holds the track's 8.5 m/s. */
  fp_descent_t d = true_track();
  for (size_t i = 0; i < 4; i++) {
    double t = (double)i;
    fp_descent_offset_position(13.5, -57.5, TRUE_VE * t - 100.0 * (double)(4 - i),
                               TRUE_VN * t, &d.fix[i].lat_deg, &d.fix[i].lon_deg);
  }
  wind_profile_t w;
  fp_error_t err;
  CHECK_OK(fp_descent_sounding(&d, 50.0, &w, NULL, &err));
  for (size_t k = 0; k < w.n; k++)
    CHECK_NEAR(w.level[k].speed_mps, hypot(TRUE_VE, TRUE_VN), 1e-3, "the drift");
  CHECK(w.level[w.n - 1].alt_msl_m < 10000.0 + TRUE_VU * 4.0 + 50.0);
  fp_descent_free(&d);
}
