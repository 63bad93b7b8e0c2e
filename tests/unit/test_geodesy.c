/* WGS-84 geodesy: reference points, round trips, the local frame's height
 * formula against the exact conversion, and gravity against normal gravity. */
#include "harness.h"

#include "fp/geodesy.h"

static const double b_wgs84 = 6356752.314245; /* semi-minor axis, NIMA TR8350.2 */

TEST_CASE(reference_points)
{
  double e[3];
  geo_lla_to_ecef(0.0, 0.0, 0.0, e);
  CHECK_NEAR(e[0], GEO_WGS84_A, 1e-6, "equator on the prime meridian is (a, 0, 0)");
  CHECK_NEAR(e[1], 0.0, 1e-6, "exact");
  geo_lla_to_ecef(90.0 * GEO_DEG, 0.0, 0.0, e);
  CHECK_NEAR(e[2], b_wgs84, 1e-3, "north pole is (0, 0, b); b quoted to 1e-6 m");
  geo_lla_to_ecef(0.0, 90.0 * GEO_DEG, 1234.5, e);
  CHECK_NEAR(e[1], GEO_WGS84_A + 1234.5, 1e-6, "equator at 90 E, height along y");
  double lat, lon, h, p[3] = { 0.0, 0.0, -b_wgs84 - 10.0 };
  geo_ecef_to_lla(p, &lat, &lon, &h);
  CHECK_NEAR(lat, -90.0 * GEO_DEG, 1e-12, "south pole");
  CHECK_NEAR(h, 10.0, 1e-3, "10 m above the south pole");
}

TEST_CASE(round_trip)
{
  int n = 0;
  for (double lat = -88.5; lat <= 88.5; lat += 7.3)
    for (double lon = -179.0; lon <= 180.0; lon += 23.7)
      for (double h = -300.0; h <= 35000.0; h += 8765.4) {
        double e[3], la, lo, hh;
        geo_lla_to_ecef(lat * GEO_DEG, lon * GEO_DEG, h, e);
        geo_ecef_to_lla(e, &la, &lo, &hh);
        CHECK_NEAR(la, lat * GEO_DEG, 1e-11, "closed form is exact to ~1e-12 rad");
        CHECK_NEAR(lo, lon * GEO_DEG, 1e-12, "atan2");
        CHECK_NEAR(hh, h, 1e-4, "closed form is exact to ~1e-5 m near the surface");
        n++;
      }
  CHECK(n > 500);
}

TEST_CASE(frame_round_trip_and_axes)
{
  geo_frame_t f;
  geo_frame_init(&f, 42.03 * GEO_DEG, 111.36 * GEO_DEG, 1260.0);
  double enu[3] = { 12345.6, -2345.7, 8765.4 }, ecef[3], back[3];
  geo_frame_to_ecef(&f, enu, ecef);
  geo_frame_from_ecef(&f, ecef, back);
  for (int i = 0; i < 3; i++)
    CHECK_NEAR(back[i], enu[i], 1e-7, "orthonormal rotation, double rounding at 6e6 m");
  /* A point straight up the normal has ENU (0, 0, dh). */
  double up[3], e2[3];
  geo_lla_to_ecef(42.03 * GEO_DEG, 111.36 * GEO_DEG, 1260.0 + 9740.0, up);
  geo_frame_from_ecef(&f, up, e2);
  CHECK_NEAR(e2[0], 0.0, 1e-7, "up is the ellipsoid normal");
  CHECK_NEAR(e2[1], 0.0, 1e-7, "up is the ellipsoid normal");
  CHECK_NEAR(e2[2], 9740.0, 1e-7, "height along the normal");
  /* A point 0.01 deg further north lies north (not east) of the origin. */
  double n1[3], e3[3];
  geo_lla_to_ecef(42.04 * GEO_DEG, 111.36 * GEO_DEG, 1260.0, n1);
  geo_frame_from_ecef(&f, n1, e3);
  CHECK(e3[1] > 1100.0 && e3[1] < 1120.0); /* 0.01 deg of latitude is ~1111 m */
  CHECK_NEAR(e3[0], 0.0, 1e-6, "same meridian");
}

TEST_CASE(frame_height_matches_exact)
{
  geo_frame_t f;
  geo_frame_init(&f, 42.03 * GEO_DEG, 111.36 * GEO_DEG, 1260.0);
  double worst = 0.0;
  for (double e = -50e3; e <= 50e3; e += 4321.0)
    for (double n = -50e3; n <= 50e3; n += 3456.0)
      for (double u = -500.0; u <= 15000.0; u += 2345.0) {
        if (hypot(e, n) > 50e3)
          continue;
        double p[3] = { e, n, u }, ecef[3], lat, lon, h;
        geo_frame_to_ecef(&f, p, ecef);
        geo_ecef_to_lla(ecef, &lat, &lon, &h);
        double d = fabs(geo_frame_height(&f, p) - (h - 1260.0));
        if (d > worst)
          worst = d;
      }
  CHECK_NEAR(worst, 0.0, 0.01, "osculating-surface height: documented 1 cm within 50 km");
}

TEST_CASE(gravity_matches_normal_gravity)
{
  /* Somigliana normal gravity on the WGS-84 ellipsoid (NIMA TR8350.2):
   * 9.7803253359 m/s^2 at the equator, 9.8321849378 at the poles.  A J2-only
   * field is good to the J4 term, ~1e-5 relative. */
  double e[3], g[3];
  geo_lla_to_ecef(0.0, 0.3, 0.0, e);
  geo_gravity_ecef(e, true, g);
  CHECK_NEAR(sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), 9.7803253359, 2e-4,
             "J2 truncation");
  geo_lla_to_ecef(90.0 * GEO_DEG, 0.0, 0.0, e);
  geo_gravity_ecef(e, true, g);
  CHECK_NEAR(sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), 9.8321849378, 2e-4,
             "J2 truncation");
  /* At 42 deg the effective gravity is along the ellipsoid normal. */
  geo_frame_t f;
  geo_frame_init(&f, 42.0 * GEO_DEG, 111.0 * GEO_DEG, 1260.0);
  geo_gravity_ecef(f.r0, true, g);
  double genu[3];
  geo_frame_vec_from_ecef(&f, g, genu);
  CHECK(fabs(genu[0]) < 1e-9);
  CHECK(fabs(genu[1]) / fabs(genu[2]) < 2e-5); /* deflection of the vertical < 4" */
  /* Without the centrifugal term the field points off the normal by ~0.1 deg. */
  geo_gravity_ecef(f.r0, false, g);
  geo_frame_vec_from_ecef(&f, g, genu);
  CHECK(fabs(genu[1]) / fabs(genu[2]) > 1e-3);
}
