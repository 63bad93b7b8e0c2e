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
  f->omega_enu[0] = 0.0;
  f->omega_enu[1] = GEO_WGS84_OMEGA * cl;
  f->omega_enu[2] = GEO_WGS84_OMEGA * sl;
}

void geo_frame_vec_to_ecef(const geo_frame_t *f, const double enu[3], double ecef[3])
{
  for (int i = 0; i < 3; i++)
    ecef[i] = f->rot[0][i] * enu[0] + f->rot[1][i] * enu[1] + f->rot[2][i] * enu[2];
}

void geo_frame_vec_from_ecef(const geo_frame_t *f, const double ecef[3], double enu[3])
{
  for (int i = 0; i < 3; i++)
    enu[i] = f->rot[i][0] * ecef[0] + f->rot[i][1] * ecef[1] + f->rot[i][2] * ecef[2];
}

void geo_frame_to_ecef(const geo_frame_t *f, const double enu[3], double ecef[3])
{
  geo_frame_vec_to_ecef(f, enu, ecef);
  for (int i = 0; i < 3; i++)
    ecef[i] += f->r0[i];
}

void geo_frame_from_ecef(const geo_frame_t *f, const double ecef[3], double enu[3])
{
  double d[3] = { ecef[0] - f->r0[0], ecef[1] - f->r0[1], ecef[2] - f->r0[2] };
  geo_frame_vec_from_ecef(f, d, enu);
}

double geo_frame_height(const geo_frame_t *f, const double enu[3])
{
  /* On a sphere of radius R: h = u + d^2 / (sqrt(d^2 + (R+u)^2) + R + u),
   * written so that nothing cancels.  d^2/R becomes the sum over the two
   * principal directions of the ellipsoid's curvature. */
  double r = sqrt(f->r_east_m * f->r_north_m);
  double k = enu[0] * enu[0] / f->r_east_m + enu[1] * enu[1] / f->r_north_m;
  double s = 1.0 + enu[2] / r;
  return enu[2] + k / (s + sqrt(s * s + k / r));
}

void geo_gravity_ecef(const double ecef[3], bool centrifugal, double g[3])
{
  double x = ecef[0], y = ecef[1], z = ecef[2];
  double r2 = x * x + y * y + z * z;
  double r = sqrt(r2);
  double mu_r3 = GEO_WGS84_GM / (r2 * r);
  double zr2 = z * z / r2;
  double j = 1.5 * GEO_WGS84_J2 * GEO_WGS84_A * GEO_WGS84_A / r2;
  double cxy = 1.0 + j * (1.0 - 5.0 * zr2);
  double cz = 1.0 + j * (3.0 - 5.0 * zr2);
  g[0] = -mu_r3 * x * cxy;
  g[1] = -mu_r3 * y * cxy;
  g[2] = -mu_r3 * z * cz;
  if (centrifugal) {
    double w2 = GEO_WGS84_OMEGA * GEO_WGS84_OMEGA;
    g[0] += w2 * x;
    g[1] += w2 * y;
  }
}
