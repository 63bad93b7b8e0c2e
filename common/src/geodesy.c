/*
 * WGS-84 geodesy (see fp/geodesy.h).  Pure functions; no allocation.
 */
#include "fp/geodesy.h"

#include <math.h>

static const double geo_e2 = GEO_WGS84_F * (2.0 - GEO_WGS84_F);

void geo_lla_to_ecef(double lat, double lon, double h, double ecef[3])
{
  double s = sin(lat), c = cos(lat);
  double n = GEO_WGS84_A / sqrt(1.0 - geo_e2 * s * s);
  ecef[0] = (n + h) * c * cos(lon);
  ecef[1] = (n + h) * c * sin(lon);
  ecef[2] = (n * (1.0 - geo_e2) + h) * s;
}

void geo_ecef_to_lla(const double ecef[3], double *lat, double *lon, double *h)
{
  /* Heikkinen's closed form (Zhu, IEEE TAES 30(3), 1994). */
  const double a = GEO_WGS84_A;
  const double b = a * (1.0 - GEO_WGS84_F);
  const double ep2 = (a * a - b * b) / (b * b);
  double x = ecef[0], y = ecef[1], z = ecef[2];
  double p = hypot(x, y);
  double ff = 54.0 * b * b * z * z;
  double g = p * p + (1.0 - geo_e2) * z * z - geo_e2 * (a * a - b * b);
  double c = geo_e2 * geo_e2 * ff * p * p / (g * g * g);
  double s = cbrt(1.0 + c + sqrt(c * c + 2.0 * c));
  double k = s + 1.0 + 1.0 / s;
  double pp = ff / (3.0 * k * k * g * g);
  double q = sqrt(1.0 + 2.0 * geo_e2 * geo_e2 * pp);
  double r0 = -(pp * geo_e2 * p) / (1.0 + q)
              + sqrt(0.5 * a * a * (1.0 + 1.0 / q)
                     - pp * (1.0 - geo_e2) * z * z / (q * (1.0 + q))
                     - 0.5 * pp * p * p);
  double t = p - geo_e2 * r0;
  double u = sqrt(t * t + z * z);
  double v = sqrt(t * t + (1.0 - geo_e2) * z * z);
  double z0 = b * b * z / (a * v);
  *h = u * (1.0 - b * b / (a * v));
  *lat = atan2(z + ep2 * z0, p);
  *lon = atan2(y, x);
}

double geo_geocentric_lat(const double ecef[3])
{
  return atan2(ecef[2], hypot(ecef[0], ecef[1]));
}

void geo_frame_init(geo_frame_t *f, double lat, double lon, double h)
{
  double sl = sin(lat), cl = cos(lat), so = sin(lon), co = cos(lon);
  double w = sqrt(1.0 - geo_e2 * sl * sl);
  f->lat = lat;
  f->lon = lon;
  f->h = h;
  geo_lla_to_ecef(lat, lon, h, f->r0);
  f->rot[0][0] = -so;      f->rot[0][1] = co;       f->rot[0][2] = 0.0;
  f->rot[1][0] = -sl * co; f->rot[1][1] = -sl * so; f->rot[1][2] = cl;
  f->rot[2][0] = cl * co;  f->rot[2][1] = cl * so;  f->rot[2][2] = sl;
  f->r_east_m = GEO_WGS84_A / w + h;
  f->r_north_m = GEO_WGS84_A * (1.0 - geo_e2) / (w * w * w) + h;
  f->r_mean_m = sqrt(f->r_east_m * f->r_north_m);
  f->inv_r_east = 1.0 / f->r_east_m;
  f->inv_r_north = 1.0 / f->r_north_m;
  f->inv_r_mean = 1.0 / f->r_mean_m;
  f->omega_enu[0] = 0.0;
  f->omega_enu[1] = GEO_WGS84_OMEGA * cl;
  f->omega_enu[2] = GEO_WGS84_OMEGA * sl;
}







void geo_enu_to_lla_deg(const geo_frame_t *f, const double enu[3], double *lat_deg,
                        double *lon_deg, double *alt_m)
{
  double ecef[3], lat, lon, h;
  geo_frame_to_ecef(f, enu, ecef);
  geo_ecef_to_lla(ecef, &lat, &lon, &h);
  *lat_deg = lat / GEO_DEG;
  *lon_deg = lon / GEO_DEG;
  if (alt_m)
    *alt_m = h;
}

void geo_lla_deg_to_enu(const geo_frame_t *f, double lat_deg, double lon_deg, double alt_m,
                        double enu[3])
{
  double ecef[3];
  geo_lla_to_ecef(lat_deg * GEO_DEG, lon_deg * GEO_DEG, alt_m, ecef);
  geo_frame_from_ecef(f, ecef, enu);
}

void geo_frame_point(const geo_frame_t *f, double east_m, double north_m, double h_m,
                     double *lat_deg, double *lon_deg, double *alt_m)
{
  /* the frame's up coordinate u at which the height above the origin is
   * h_m: geo_frame_height(u) = u + O(d^2 / R), so a fixed-point step per
   * iteration gains a factor d / R; three are plenty within 300 km */
  double enu[3] = { east_m, north_m, h_m };
  for (int i = 0; i < 3; i++)
    enu[2] += h_m - geo_frame_height(f, enu);
  geo_enu_to_lla_deg(f, enu, lat_deg, lon_deg, alt_m);
}
