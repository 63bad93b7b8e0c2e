/* Enclosing and coverage circles (see traj/circle.h). */
#include "traj/circle.h"

#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdlib.h>

typedef struct { double x, y, r; } circ_t;

static inline double dist(double dx, double dy)
{
  return sqrt(dx * dx + dy * dy); /* libm's hypot guards overflow we cannot have */
}

static circ_t from2(double ax, double ay, double bx, double by)
{
  circ_t c = { 0.5 * (ax + bx), 0.5 * (ay + by), 0.5 * dist(ax - bx, ay - by) };
  return c;
}

static circ_t from3(double ax, double ay, double bx, double by, double cx, double cy)
{
  double bxp = bx - ax, byp = by - ay, cxp = cx - ax, cyp = cy - ay;
  double d = 2.0 * (bxp * cyp - byp * cxp);
  if (fabs(d) < 1e-12 * (bxp * bxp + byp * byp + cxp * cxp + cyp * cyp)) {
    /* collinear: the circle on the farthest pair */
    circ_t c1 = from2(ax, ay, bx, by), c2 = from2(ax, ay, cx, cy), c3 = from2(bx, by, cx, cy);
    circ_t c = c1.r > c2.r ? c1 : c2;
    return c.r > c3.r ? c : c3;
  }
  double b2 = bxp * bxp + byp * byp, c2 = cxp * cxp + cyp * cyp;
  double ux = (cyp * b2 - byp * c2) / d, uy = (bxp * c2 - cxp * b2) / d;
  circ_t c = { ax + ux, ay + uy, dist(ux, uy) };
  return c;
}

static int inside(const circ_t *c, double x, double y)
{
  return dist(x - c->x, y - c->y) <= c->r * (1.0 + 1e-12) + 1e-9;
}

void circle_min_enclosing(const double *x, const double *y, size_t n, size_t *idx,
                          double *cx, double *cy, double *r)
{
  if (n == 0) {
    *cx = *cy = *r = NAN;
    return;
  }
  for (size_t i = 0; i < n; i++)
    idx[i] = i;
  /* Fixed-seed shuffle (xorshift): expected O(n), reproducible. */
  unsigned long long st = 0x9E3779B97F4A7C15ULL;
  for (size_t i = n - 1; i > 0; i--) {
    st ^= st << 13;
    st ^= st >> 7;
    st ^= st << 17;
    size_t j = (size_t)(st % (i + 1));
    size_t t = idx[i];
    idx[i] = idx[j];
    idx[j] = t;
  }
  circ_t c = { x[idx[0]], y[idx[0]], 0.0 };
  for (size_t i = 1; i < n; i++) {
    size_t p = idx[i];
    if (inside(&c, x[p], y[p]))
      continue;
    c = (circ_t){ x[p], y[p], 0.0 };
    for (size_t j = 0; j < i; j++) {
      size_t q = idx[j];
      if (inside(&c, x[q], y[q]))
        continue;
      c = from2(x[p], y[p], x[q], y[q]);
      for (size_t k = 0; k < j; k++) {
        size_t s = idx[k];
        if (!inside(&c, x[s], y[s]))
          c = from3(x[p], y[p], x[q], y[q], x[s], y[s]);
      }
    }
  }
  *cx = c.x;
  *cy = c.y;
  *r = c.r;
}

static int cmp_pair(const void *a, const void *b)
{
  const double *p = a, *q = b;
  return (p[0] > q[0]) - (p[0] < q[0]);
}

double circle_sorted_distances(const double *x, const double *y, const double *w, size_t n,
                               double cx, double cy, double *pairs)
{
  double total = 0.0;
  for (size_t i = 0; i < n; i++) {
    pairs[2 * i] = dist(x[i] - cx, y[i] - cy);
    pairs[2 * i + 1] = w[i];
    total += w[i];
  }
  if (n > 1)
    qsort(pairs, n, 2 * sizeof *pairs, cmp_pair);
  return total;
}

double circle_sorted_quantile(const double *pairs, size_t n, double total, double q)
{
  if (n == 0 || !(total > 0.0))
    return NAN;
  double acc = 0.0;
  for (size_t i = 0; i < n; i++) {
    acc += pairs[2 * i + 1];
    if (acc >= q * total * (1.0 - 1e-12))
      return pairs[2 * i];
  }
  return pairs[2 * (n - 1)];
}

void circle_sorted_quantiles(const double *pairs, size_t n, double total, const double *q,
                             size_t m, size_t *order, double *out)
{
  /* insertion sort of the (few) targets, then one sweep */
  for (size_t a = 0; a < m; a++) {
    size_t b = a;
    for (; b > 0 && q[order[b - 1]] > q[a]; b--)
      order[b] = order[b - 1];
    order[b] = a;
  }
  if (n == 0 || !(total > 0.0)) {
    for (size_t a = 0; a < m; a++)
      out[a] = NAN;
    return;
  }
  double acc = 0.0;
  size_t i = 0, a = 0;
  for (; i < n && a < m; i++) {
    acc += pairs[2 * i + 1];
    while (a < m && acc >= q[order[a]] * total * (1.0 - 1e-12))
      out[order[a++]] = pairs[2 * i];
  }
  for (; a < m; a++)
    out[order[a]] = pairs[2 * (n - 1)];
}

double circle_coverage_radius(const double *x, const double *y, const double *w, size_t n,
                              double cx, double cy, double p, double *scratch)
{
  double total = circle_sorted_distances(x, y, w, n, cx, cy, scratch);
  return circle_sorted_quantile(scratch, n, total, p);
}

void circle_quantile_ranks(long n, double p, double conf, long *l, long *u)
{
  double a2 = 0.5 * (1.0 - conf);
  *l = *u = 0;
  if (n < 1)
    return;
  unsigned nn = (unsigned)n;
  /* l - 1 = the largest k in [0, n - 1] with P(B <= k) <= a2 */
  if (gsl_cdf_binomial_P(0, p, nn) <= a2) {
    long lo = 0, hi = n - 1; /* P(B <= lo) <= a2 holds */
    while (lo < hi) {
      long mid = lo + (hi - lo + 1) / 2;
      if (gsl_cdf_binomial_P((unsigned)mid, p, nn) <= a2)
        lo = mid;
      else
        hi = mid - 1;
    }
    *l = lo + 1;
  }
  /* u - 1 = the smallest k in [0, n - 1] with P(B > k) <= a2 */
  if (gsl_cdf_binomial_Q((unsigned)(n - 1), p, nn) <= a2) {
    long lo = 0, hi = n - 1; /* P(B > hi) <= a2 holds */
    while (lo < hi) {
      long mid = lo + (hi - lo) / 2;
      if (gsl_cdf_binomial_Q((unsigned)mid, p, nn) <= a2)
        hi = mid;
      else
        lo = mid + 1;
    }
    *u = hi + 1;
  }
}
