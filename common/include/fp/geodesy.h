/*
 * WGS-84 geodesy for the flight-pipeline system: geodetic <-> Earth-fixed
 * (ECEF) conversions, the local East-North-Up frame of a ground point, height
 * above that point's ellipsoid height without cancellation, and gravity.
 *
 * Angles are radians, lengths metres, unless a name says otherwise.  The
 * paper's ground frame O-xyz is Up-East-North; this module stores vectors as
 * (east, north, up) and the output code names each component, so the order is
 * never implicit outside this file.
 */
#ifndef FP_GEODESY_H
#define FP_GEODESY_H

#include <math.h>
#include <stdbool.h>

#define GEO_WGS84_A 6378137.0                 /* semi-major axis, m */
#define GEO_WGS84_F (1.0 / 298.257223563)     /* flattening */
#define GEO_WGS84_GM 3.986004418e14           /* m^3/s^2, with atmosphere */
#define GEO_WGS84_OMEGA 7.292115e-5           /* Earth rotation, rad/s */
#define GEO_WGS84_J2 1.08262982131e-3         /* = -sqrt(5) * C20, EGM96 */

/* 1 / (1 - e^2): scales z in the ellipsoid normal (x, y, z / (1 - e^2)). */
#define GEO_WGS84_INV_1ME2 (1.0 / (1.0 - GEO_WGS84_F * (2.0 - GEO_WGS84_F)))

#define GEO_PI 3.14159265358979323846
#define GEO_DEG (GEO_PI / 180.0)

/* Geodetic (lat, lon, h above the ellipsoid) to ECEF. */
void geo_lla_to_ecef(double lat, double lon, double h, double ecef[3]);

/* ECEF to geodetic, closed form (Heikkinen 1982 as given by Zhu 1993);
 * exact to better than 1 mm and 1e-10 rad anywhere near the Earth's surface. */
void geo_ecef_to_lla(const double ecef[3], double *lat, double *lon, double *h);

/* Geocentric latitude of an ECEF point. */
double geo_geocentric_lat(const double ecef[3]);

/*
 * Local frame at a ground point.  Invariant: rows of `rot` are the ECEF unit
 * vectors of east, north and up at (lat, lon); `r0` is the point in ECEF.
 */
typedef struct geo_frame {
  double lat, lon, h;        /* origin, geodetic */
  double r0[3];              /* origin, ECEF */
  double rot[3][3];          /* ECEF -> ENU rotation (rows east, north, up) */
  double r_east_m;           /* prime-vertical radius N + h */
  double r_north_m;          /* meridian radius M + h */
  double r_mean_m;           /* sqrt of their product (Gaussian mean radius) */
  double inv_r_east, inv_r_north, inv_r_mean;
  double omega_enu[3];       /* Earth rotation vector in ENU, rad/s */
} geo_frame_t;

void geo_frame_init(geo_frame_t *f, double lat, double lon, double h);
/* Rotate a vector (not a position) between ENU and ECEF axes.  Inline: the
 * equations of motion call these several times per evaluation. */
static inline void geo_frame_vec_to_ecef(const geo_frame_t *f, const double enu[3],
                                         double ecef[3])
{
  for (int i = 0; i < 3; i++)
    ecef[i] = f->rot[0][i] * enu[0] + f->rot[1][i] * enu[1] + f->rot[2][i] * enu[2];
}

static inline void geo_frame_vec_from_ecef(const geo_frame_t *f, const double ecef[3],
                                           double enu[3])
{
  for (int i = 0; i < 3; i++)
    enu[i] = f->rot[i][0] * ecef[0] + f->rot[i][1] * ecef[1] + f->rot[i][2] * ecef[2];
}

/* ENU offset from the origin <-> ECEF position. */
static inline void geo_frame_to_ecef(const geo_frame_t *f, const double enu[3], double ecef[3])
{
  geo_frame_vec_to_ecef(f, enu, ecef);
  for (int i = 0; i < 3; i++)
    ecef[i] += f->r0[i];
}

static inline void geo_frame_from_ecef(const geo_frame_t *f, const double ecef[3],
                                       double enu[3])
{
  double d[3] = { ecef[0] - f->r0[0], ecef[1] - f->r0[1], ecef[2] - f->r0[2] };
  geo_frame_vec_from_ecef(f, d, enu);
}

/*
 * Height above the origin's ellipsoid height of the point at ENU offset
 * `enu`, from the offset itself (no |r| - R cancellation): the ellipsoid is
 * replaced near the origin by its osculating surface with radii r_east_m and
 * r_north_m.  Within 50 km of the origin and 15 km up it agrees with
 * geo_ecef_to_lla to better than 1 cm (tests/unit/test_geodesy.c).
 */
static inline double geo_frame_height(const geo_frame_t *f, const double enu[3])
{
  /* On a sphere of radius R: h = u + d^2 / (sqrt(d^2 + (R+u)^2) + R + u),
   * written so that nothing cancels.  d^2/R becomes the sum over the two
   * principal directions of the ellipsoid's curvature. */
  double k = enu[0] * enu[0] * f->inv_r_east + enu[1] * enu[1] * f->inv_r_north;
  double s = 1.0 + enu[2] * f->inv_r_mean;
  return enu[2] + k / (s + sqrt(s * s + k * f->inv_r_mean));
}

/*
 * The one conversion between a frame's ENU offsets and geodetic degrees
 * (every process and tool uses these, none writes its own).
 */

/* ENU offset `enu` of frame f (as given: no height correction) to geodetic
 * latitude and longitude in degrees and the height above the ellipsoid
 * (alt_m may be NULL). */
void geo_enu_to_lla_deg(const geo_frame_t *f, const double enu[3], double *lat_deg,
                        double *lon_deg, double *alt_m);

/* Geodetic degrees and height above the ellipsoid to frame f's ENU offset. */
void geo_lla_deg_to_enu(const geo_frame_t *f, double lat_deg, double lon_deg, double alt_m,
                        double enu[3]);

/* The geodetic position of the point east_m, north_m of frame f's origin at
 * h_m above the origin's height along the point's own vertical (the up
 * coordinate corrected for the Earth's curvature by geo_frame_height(), so
 * that the normal's tilt away from the origin is accounted for).  alt_m
 * (may be NULL): its height above the ellipsoid. */
void geo_frame_point(const geo_frame_t *f, double east_m, double north_m, double h_m,
                     double *lat_deg, double *lon_deg, double *alt_m);

/*
 * Gravity at an ECEF point: WGS-84 GM with the J2 zonal term, plus the
 * centrifugal acceleration when `centrifugal` is true.  Output in ECEF, m/s^2.
 * With both, the magnitude on the ellipsoid matches WGS-84 normal gravity
 * (9.7803 m/s^2 at the equator, 9.8322 at the poles) to about 1e-5 relative.
 */
static inline void geo_gravity_ecef(const double ecef[3], bool centrifugal, double g[3])
{
  double x = ecef[0], y = ecef[1], z = ecef[2];
  double r2 = x * x + y * y + z * z;
  double inv_r2 = 1.0 / r2;
  double mu_r3 = GEO_WGS84_GM * inv_r2 * sqrt(inv_r2);
  double zr2 = z * z * inv_r2;
  double j = 1.5 * GEO_WGS84_J2 * GEO_WGS84_A * GEO_WGS84_A * inv_r2;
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

#endif
