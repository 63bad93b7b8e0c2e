/*
 * Test helper: the geodetic point at ENU (e, n) of the frame with origin
 * (olat, olon, oalt) in degrees and metres, h above the origin's height
 * along the local vertical: geo_frame_point() (fp/geodesy.h) with the
 * origin given in degrees.  Header-only: unit tests (no DDS)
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
  geo_frame_point(&f, e, n, h, lat, lon, alt);
}

#endif
