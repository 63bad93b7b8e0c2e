/* The route study (see route/route.h). */
#include "route/route.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const double deg = 3.14159265358979323846 / 180.0;

double route_risk_printed(double ae, double an, double be, double bn, const double (*p)[2],
                          size_t np, int n)
{
  if (n < 2)
    n = 2;
  if (n % 2)
    n++;
  double len = hypot(be - ae, bn - an), h = len / n, sum = 0.0;
  for (int i = 0; i <= n; i++) {
    double f = (double)i / n, e = ae + f * (be - ae), no = an + f * (bn - an), d = 0.0;
    for (size_t k = 0; k < np; k++)
      d += hypot(e - p[k][0], no - p[k][1]); /* Zou 2024, eq. (17): d2 + d3 */
    double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * d;
  }
  return sum * h / 3.0;
}

/* Far root s >= 0 of |L + s u - C| = R, or -1 when the ray misses. */
static double exit_distance(double le, double ln, double ue, double un, const route_circle_t *c)
{
  double de = le - c->east_m, dn = ln - c->north_m;
  double b = de * ue + dn * un, cc = de * de + dn * dn - c->radius_m * c->radius_m;
  double disc = b * b - cc;
  if (disc < 0.0)
    return -1.0;
  double s = -b + sqrt(disc);
  return s >= 0.0 ? s : -1.0;
}

/* Earliest time at which the flight from S (leaving at t0, speed v, toward
 * L) is inside circle c, or INFINITY if never. */
static double first_entry(double se, double sn, double le, double ln, double t0, double v,
                          const route_circle_t *c)
{
  double len = hypot(le - se, ln - sn);
  if (len == 0.0)
    return hypot(se - c->east_m, sn - c->north_m) < c->radius_m ? t0 : (double)INFINITY;
  double ue = (le - se) / len, un = (ln - sn) / len;
  double de = se - c->east_m, dn = sn - c->north_m;
  double b = de * ue + dn * un, cc = de * de + dn * dn - c->radius_m * c->radius_m;
  double disc = b * b - cc;
  if (disc <= 0.0)
    return INFINITY;
  double s1 = -b - sqrt(disc), s2 = -b + sqrt(disc);
  if (s2 <= 0.0 || s1 >= len)
    return INFINITY;
  return t0 + fmax(s1, 0.0) / v;
}

void route_candidate(const route_input_t *in, double bearing_deg, route_candidate_t *out)
{
  memset(out, 0, sizeof *out);
  out->bearing_deg = fmod(bearing_deg + 360.0, 360.0);
  double ue = sin(bearing_deg * deg), un = cos(bearing_deg * deg);
  /* the outer boundary of the union along this ray: the farthest exit */
  double s = 0.0;
  for (size_t k = 0; k < in->n; k++)
    s = fmax(s, exit_distance(in->land_east_m, in->land_north_m, ue, un, &in->c[k]));
  out->start_east_m = in->land_east_m + s * ue;
  out->start_north_m = in->land_north_m + s * un;
  out->distance_m = s;
  out->heading_deg = fmod(out->bearing_deg + 180.0, 360.0);
  out->flight_time_s = s / in->speed_mps;
  /* leave when the capsule can no longer be at the working altitude */
  out->depart_s = in->c[0].safe_time_s;
  out->arrive_s = out->depart_s + out->flight_time_s;
  out->margin_expected_s = in->expected_landing_s - out->arrive_s;
  double parts[ROUTE_MAX_BODIES][2];
  size_t np = 0;
  for (size_t k = 1; k < in->n; k++) {
    parts[np][0] = in->c[k].east_m;
    parts[np][1] = in->c[k].north_m;
    np++;
  }
  out->risk_printed = route_risk_printed(out->start_east_m, out->start_north_m, in->land_east_m,
                                         in->land_north_m, (const double(*)[2])parts, np, 400);
  out->valid = true;
  for (size_t k = 1; k < in->n; k++) {
    double t = first_entry(out->start_east_m, out->start_north_m, in->land_east_m,
                           in->land_north_m, out->depart_s, in->speed_mps, &in->c[k]);
    /* never inside a part's pipeline before that part's safe time */
    if (t < in->c[k].safe_time_s) {
      out->valid = false;
      snprintf(out->why, sizeof out->why,
               "enters body %zu's pipeline at %.0f s, before its safe time %.0f s", k, t,
               in->c[k].safe_time_s);
      return;
    }
  }
}

bool route_plan(const route_input_t *in, route_candidate_t *best, route_candidate_t *due_east)
{
  route_candidate(in, 90.0, due_east);
  bool found = false;
  double step = in->step_deg > 0.0 ? in->step_deg : 0.5;
  route_candidate_t c;
  memset(best, 0, sizeof *best);
  for (double b = 0.0; b < 360.0 - 1e-9; b += step) {
    route_candidate(in, b, &c);
    if (!c.valid) {
      if (!found)
        *best = c;
      continue;
    }
    if (!found || c.flight_time_s < best->flight_time_s - 1e-9 ||
        (fabs(c.flight_time_s - best->flight_time_s) <= 1e-9 &&
         c.risk_printed < best->risk_printed)) {
      *best = c;
      found = true;
    }
  }
  return found;
}
