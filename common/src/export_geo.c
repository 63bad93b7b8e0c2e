/*
 * The exports' geometry on the ellipsoid (fp/export_geo.h): a circle's
 * ring of vertices at its radius along the ellipsoid, and a circle covering
 * several (the airspace blocks).
 */
#define _POSIX_C_SOURCE 200809L
#include "fp/export_geo.h"

#include "fp/geodesy.h"

#include <math.h>
#include <string.h>

void exp_circle_ring(double lat_deg, double lon_deg, double radius_m, unsigned nv,
                     double (*lonlat)[2])
{
  geo_frame_t g;
  geo_frame_init(&g, lat_deg * GEO_DEG, lon_deg * GEO_DEG, 0.0);
  for (unsigned k = 0; k < nv; k++) {
    /* counter-clockwise from east in the (lon, lat) plane */
    double a = 2.0 * GEO_PI * (double)k / (double)nv;
    double ce = cos(a), cn = sin(a);
    /* Euler: the normal section's radius in that direction */
    double rs = 1.0 / (cn * cn * g.inv_r_north + ce * ce * g.inv_r_east);
    double t = rs * tan(radius_m / rs);
    double enu[3] = { t * ce, t * cn, 0.0 };
    geo_enu_to_lla_deg(&g, enu, &lonlat[k][1], &lonlat[k][0], NULL);
  }
  lonlat[nv][0] = lonlat[0][0];
  lonlat[nv][1] = lonlat[0][1];
}

void exp_cover_circles(const double (*c)[3], size_t n, double *x, double *y, double *r)
{
  double cx = c[0][0], cy = c[0][1];
  double best_x = cx, best_y = cy, best_r = INFINITY;
  for (int it = 1; it <= 400; it++) {
    double far_d = -1.0, fx = cx, fy = cy, rad = 0.0;
    for (size_t i = 0; i < n; i++) {
      double dx = c[i][0] - cx, dy = c[i][1] - cy, d = hypot(dx, dy);
      double reach = d + c[i][2];
      if (reach > rad)
        rad = reach;
      if (reach > far_d) {
        far_d = reach;
        /* the circle's point farthest from the centre */
        fx = d > 0.0 ? c[i][0] + dx / d * c[i][2] : c[i][0] + c[i][2];
        fy = d > 0.0 ? c[i][1] + dy / d * c[i][2] : c[i][1];
      }
    }
    if (rad < best_r) {
      best_r = rad;
      best_x = cx;
      best_y = cy;
    }
    /* Badoiu-Clarkson: step 1/(it+1) toward the farthest point */
    cx += (fx - cx) / (it + 1);
    cy += (fy - cy) / (it + 1);
  }
  *x = best_x;
  *y = best_y;
  *r = best_r;
}
