/* Wind soundings: parsing, the meteorological convention, interpolation,
 * and every rejection path (each leaves the caller's profile unchanged). */
#include "harness.h"

#include <string.h>

#include "fp/wind.h"

static const char *good = "# station X\n"
                          "1260  6.0 270   # surface\n"
                          "\n"
                          "5000  20.0 280\n"
                          "11000 50.0 265\n";

TEST_CASE(parse_and_convention)
{
  wind_profile_t w;
  fp_error_t err;
  CHECK_OK(wind_parse(good, "x.wind", &w, &err));
  CHECK(w.n == 3 && !w.has_thermo);
  double e, n;
  wind_components(10.0, 270.0, &e, &n);
  CHECK_NEAR(e, 10.0, 1e-12, "from the west blows toward the east");
  CHECK_NEAR(n, 0.0, 1e-12, "exact");
  wind_components(7.5, 0.0, &e, &n);
  CHECK_NEAR(n, -7.5, 1e-12, "from the north blows toward the south");
  wind_components(4.0, 45.0, &e, &n);
  CHECK_NEAR(e, -4.0 * sqrt(0.5), 1e-12, "from the north-east blows south-west");
  CHECK_NEAR(n, -4.0 * sqrt(0.5), 1e-12, "from the north-east blows south-west");
}

TEST_CASE(interpolation)
{
  wind_profile_t w;
  CHECK_OK(wind_parse(good, "x.wind", &w, NULL));
  double e, n, e0, n0, e1, n1;
  wind_at(&w, 100.0, &e, &n);
  CHECK_NEAR(e, 6.0, 1e-12, "held constant below the lowest level");
  wind_at(&w, 20000.0, &e, &n);
  wind_components(50.0, 265.0, &e1, &n1);
  CHECK_NEAR(e, e1, 1e-12, "held constant above the top");
  /* Components, not speed and direction, are interpolated linearly. */
  wind_components(20.0, 280.0, &e0, &n0);
  double f = (7000.0 - 5000.0) / 6000.0;
  wind_at(&w, 7000.0, &e, &n);
  CHECK_NEAR(e, e0 + f * (e1 - e0), 1e-12, "linear in components");
  CHECK_NEAR(n, n0 + f * (n1 - n0), 1e-12, "linear in components");
}

TEST_CASE(thermo_columns)
{
  wind_profile_t w;
  CHECK_OK(wind_parse("1260 5 270 280.5 87000\n5000 9 270 255.1 54000\n", "t.wind", &w, NULL));
  CHECK(w.has_thermo && w.n == 2);
  CHECK_NEAR(w.level[1].pressure_pa, 54000.0, 0.0, "parsed exactly");
}

static void expect_error(const char *text, fp_status_t code, const char *needle)
{
  wind_profile_t w;
  w.n = 12345;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = wind_parse(text, "bad.wind", &w, &err);
  if (rc != code)
    harness_fail(__FILE__, __LINE__, "'%s': code %d (%s), expected %d", text, rc, err.msg,
                 code);
  if (!strstr(err.msg, needle))
    harness_fail(__FILE__, __LINE__, "message '%s' lacks '%s'", err.msg, needle);
  CHECK(w.n == 12345); /* unchanged */
}

TEST_CASE(rejections)
{
  expect_error("1000 5 270\n900 5 270\n", FP_ERR_ORDER, "bad.wind:2");
  expect_error("1000 5 270\n1000 6 270\n", FP_ERR_DUPLICATE, "appears twice");
  expect_error("1000 5\n", FP_ERR_SYNTAX, "bad.wind:1: 2 columns");
  expect_error("1000 5 270\n2000 5 270 250 50000\n", FP_ERR_SYNTAX, "same columns");
  expect_error("1000 5 27O\n", FP_ERR_SYNTAX, "'27O' is not a number");
  expect_error("1000 nan 270\n", FP_ERR_NONFINITE, "wind speed");
  expect_error("1000 5 inf\n", FP_ERR_NONFINITE, "wind direction");
  expect_error("1000 -1 270\n", FP_ERR_RANGE, "wind speed = -1 m/s is out of range [0, 150]");
  expect_error("1000 5 361\n", FP_ERR_RANGE, "wind direction = 361");
  expect_error("90000 5 270\n", FP_ERR_RANGE, "altitude = 90000");
  expect_error("1000 5 270 100 90000\n", FP_ERR_RANGE, "temperature = 100 K");
  expect_error("1000 5 270 250 200000\n", FP_ERR_RANGE, "pressure = 200000 Pa");
  expect_error("1000 5 270 250 50000\n2000 5 270 250 60000\n", FP_ERR_ORDER,
               "does not fall");
  expect_error("# only comments\n\n", FP_ERR_MISSING, "no data rows");
}

TEST_CASE(validate_struct_and_file)
{
  wind_profile_t w;
  CHECK_OK(wind_parse(good, "x.wind", &w, NULL));
  fp_error_t err;
  CHECK_OK(wind_validate(&w, "topic WindSounding key X", &err));
  w.level[1].speed_mps = NAN;
  CHECK(wind_validate(&w, "topic WindSounding key X", &err) == FP_ERR_NONFINITE);
  CHECK(strstr(err.msg, "topic WindSounding key X: level 1") != NULL);
  w.level[1].speed_mps = 5.0;
  w.level[2].alt_msl_m = 100.0;
  CHECK(wind_validate(&w, "s", &err) == FP_ERR_ORDER);
  w.n = 0;
  CHECK(wind_validate(&w, "s", &err) == FP_ERR_MISSING);
  CHECK(wind_load_file("/nonexistent/x.wind", &w, &err) == FP_ERR_IO);
  CHECK(strstr(err.msg, "/nonexistent/x.wind") != NULL);
  char path[1024];
  snprintf(path, sizeof path, "%s/../deploy/missions/siziwang-dec-synthetic.wind",
           harness_source_dir());
  CHECK_OK(wind_load_file(path, &w, &err));
  CHECK(w.n >= 10);
}

TEST_CASE(time_and_place_header)
{
  wind_profile_t w;
  fp_error_t err;
  CHECK_OK(wind_parse(good, "x.wind", &w, &err));
  CHECK(!wind_has_time(&w) && !wind_has_place(&w) && isnan(w.lat_deg));
  const char *stated = "time_utc_s 1579706302.5  # first fix\n"
                       "lat_deg 13.4125\nlon_deg -57.93\n"
                       "1260  6.0 270\n5000  20.0 280\n";
  CHECK_OK(wind_parse(stated, "x.wind", &w, &err));
  CHECK(wind_has_time(&w) && wind_has_place(&w) && w.n == 2);
  CHECK(w.t_utc_s == 1579706302.5 && w.lat_deg == 13.4125 && w.lon_deg == -57.93);
  CHECK_OK(wind_validate(&w, "s", &err));
  expect_error("time_utc_s 1e11\n1000 5 270\n", FP_ERR_RANGE, "bad.wind:1: time_utc_s");
  expect_error("lat_deg 91\nlon_deg 0\n1000 5 270\n", FP_ERR_RANGE, "lat_deg = 91");
  expect_error("lat_deg 13\nlon_deg -400\n1000 5 270\n", FP_ERR_RANGE, "lon_deg");
  expect_error("lat_deg 13\n1000 5 270\n", FP_ERR_MISSING, "only lat_deg");
  expect_error("1000 5 270\ntime_utc_s 1.5e9\n", FP_ERR_ORDER, "bad.wind:2: time_utc_s after");
  expect_error("time_utc_s 1.5e9\ntime_utc_s 1.6e9\n1000 5 270\n", FP_ERR_DUPLICATE,
               "bad.wind:2: time_utc_s given twice");
  expect_error("time_utc_s soon\n1000 5 270\n", FP_ERR_SYNTAX, "'soon' is not a number");
  expect_error("time_utc_s 1 2\n1000 5 270\n", FP_ERR_SYNTAX, "takes one value");
  /* a struct built by hand: each stated or NAN, lat and lon together */
  CHECK_OK(wind_parse(stated, "x.wind", &w, &err));
  w.lon_deg = NAN;
  CHECK(wind_validate(&w, "WindSounding X", &err) == FP_ERR_MISSING &&
        strstr(err.msg, "WindSounding X"));
  w.lon_deg = -57.9, w.t_utc_s = INFINITY;
  CHECK(wind_validate(&w, "s", &err) == FP_ERR_NONFINITE);
  wind_clear_time_place(&w);
  CHECK_OK(wind_validate(&w, "s", &err));
}
