/*
 * Test helper: the geodetic point at ENU (e, n) of the frame with origin
 * (olat, olon, oalt) in degrees and metres, h above the origin's height
 * along the local vertical (the up coordinate corrected for the Earth's
 * curvature, three fixed-point steps).  Header-only: unit tests (no DDS)
 * and integration tests share it.
 */
#ifndef FP_TEST_GEO_POINT_H
#define FP_TEST_GEO_POINT_H

#include "fp/geodesy.h"

static inline void test_geo_point(double olat, double olon, double oalt, double e, double n,
                                  double h, double *lat, double *lon, double *alt)
{
  geo_frame_t f;
  geo_frame_init(&f, olat * GEO_DEG, olon * GEO_DEG, oalt);
  double u = h;
  for (int it = 0; it < 3; it++) {
    double p[3] = { e, n, u };
    u += h - geo_frame_height(&f, p);
  }
  double enu[3] = { e, n, u }, ecef[3];
  geo_frame_to_ecef(&f, enu, ecef);
  geo_ecef_to_lla(ecef, lat, lon, alt);
  *lat /= GEO_DEG;
  *lon /= GEO_DEG;
}

#endif
