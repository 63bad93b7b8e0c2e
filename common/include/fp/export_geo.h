/*
 * Circles on the WGS-84 ellipsoid as the exports draw them
 * (common/src/export_geo.c).  A point of a pipeline's frame is placed by
 * geo_frame_point() (fp/geodesy.h).
 */
#ifndef FP_EXPORT_GEO_H
#define FP_EXPORT_GEO_H

#include <stddef.h>

/* Ring of nv + 1 points (the last equal to the first) counter-clockwise
 * about (lat_deg, lon_deg), each at radius_m along the ellipsoid from the
 * centre (to 0.1 mm below 50 km, 1 mm at 100 km): the direction's
 * normal-section radius R (Euler) gives the tangent-plane distance
 * R tan(radius / R), which the normal projection maps back to radius. */
void exp_circle_ring(double lat_deg, double lon_deg, double radius_m, unsigned nv,
                     double (*lonlat)[2]);

/* A circle covering every circle (x, y, r) given: an upper bound of the
 * smallest, by the Badoiu-Clarkson iteration on the circles' farthest
 * points; the radius returned is always max |c - c_i| + r_i for the centre
 * returned, so the cover holds whatever the iteration's accuracy.  n >= 1. */
void exp_cover_circles(const double (*c)[3], size_t n, double *x, double *y, double *r);

#endif
