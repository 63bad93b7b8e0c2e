/* Enclosing and coverage circles (see traj/circle.h). */
#include "traj/circle.h"

#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

/* The measure of {r in [0, nb h] : g(r) < 0} (<= 0 when `le`), g(r) =
 * F^(r) - (p + k se(r)) known at the bins' upper edges and interpolated
 * linearly from g(0) = -p (F^(0) = se(0) = 0): the radius at which the
 * monotone rearrangement of F^ + ... crosses p (Chernozhukov, Fernandez-Val
 * and Galichon 2010).  F^ need not be monotone (the correction term rises
 * and falls again between a sample's two distances), and its first crossing
 * would then be biased low; the rearrangement is not. */
static double below_measure(const double *f, const double *se, size_t nb, double h, double p,
                            double k, bool le)
{
  double g0 = -p, m = 0.0;
  for (size_t b = 0; b < nb; b++) {
    double g = f[b] - (p + k * se[b]);
    bool in0 = le ? g0 <= 0.0 : g0 < 0.0, in1 = le ? g <= 0.0 : g < 0.0;
    if (in0 && in1)
      m += h;
    else if (in0 != in1) {
      /* the share of the bin on g's negative side */
      double t = g != g0 ? -g0 / (g - g0) : 0.5;
      t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
      m += h * (in0 ? t : 1.0 - t);
    }
    g0 = g;
  }
  return m;
}

static size_t bin_of(double x, double ih, size_t nb)
{
  size_t b = (size_t)(x * ih);
  return b < nb ? b : nb - 1;
}

/* (circle.h) */
bool circle_control_quantiles(const double *d, const double *s, const double *w, size_t k,
                              const double *sm, const double *vm, size_t m, const double *q,
                              size_t nq, double z, size_t nb, size_t k_fit, size_t min_beyond,
                              double *scratch,
                              double *r, double *lo, double *hi)
{
  double rmax = 0.0, v = 0.0, v2 = 0.0, wt = 0.0, w2t = 0.0;
  /* every distance finite and >= 0, every weight too (the binning needs
   * them; NaN fails the tests) */
  for (size_t i = 0; i < k; i++) {
    if (!(d[i] >= 0.0 && s[i] >= 0.0 && w[i] >= 0.0 && d[i] + s[i] + w[i] < (double)INFINITY))
      return false;
    rmax = d[i] > rmax ? d[i] : rmax;
    rmax = s[i] > rmax ? s[i] : rmax;
    wt += w[i];
    w2t += w[i] * w[i];
  }
  for (size_t j = 0; j < m; j++) {
    if (!(sm[j] >= 0.0 && vm[j] >= 0.0 && sm[j] + vm[j] < (double)INFINITY))
      return false;
    rmax = sm[j] > rmax ? sm[j] : rmax;
    v += vm[j];
    v2 += vm[j] * vm[j];
  }
  if (!(rmax > 0.0 && isfinite(rmax)) || !(wt > 0.0) || !(v > 0.0) || nb < 1)
    return false;
  double h = rmax * (1.0 + 1e-9) / (double)nb, ih = 1.0 / h;
  double *gv = scratch, *gv2 = gv + nb, *f = gv2 + nb, *se = f + nb;
  double *c1 = se + nb, *c2 = c1 + nb + 1, *c3 = c2 + nb + 1;
  memset(gv, 0, 2 * nb * sizeof(double));
  memset(c1, 0, 3 * (nb + 1) * sizeof(double));
  for (size_t j = 0; j < m; j++) {
    size_t b = bin_of(sm[j], ih, nb);
    gv[b] += vm[j];
    gv2[b] += vm[j] * vm[j];
  }
  /* delta_i(r) = 1[d_i <= r] - 1[s_i <= r]: +1 on [bin d, bin s), -1 on
   * [bin s, bin d); difference arrays of w delta, w^2 delta, w^2 delta^2 */
  for (size_t i = 0; i < k; i++) {
    size_t bd = bin_of(d[i], ih, nb), bs = bin_of(s[i], ih, nb);
    if (bd == bs)
      continue;
    double sg = bd < bs ? 1.0 : -1.0, ww = w[i] * w[i];
    size_t a = bd < bs ? bd : bs, b = bd < bs ? bs : bd;
    c1[a] += sg * w[i];
    c1[b] -= sg * w[i];
    c2[a] += sg * ww;
    c2[b] -= sg * ww;
    c3[a] += ww;
    c3[b] -= ww;
  }
  /* F^ and se at the bins' upper edges */
  double g1 = 0.0, g2 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  for (size_t b = 0; b < nb; b++) {
    g1 += gv[b];
    g2 += gv2[b];
    s1 += c1[b];
    s2 += c2[b];
    s3 += c3[b];
    double g = g1 / v, dbar = s1 / wt;
    /* self-normalised variances: sum v^2 (1[s <= r] - G)^2 / V^2 and
     * sum w^2 (delta - dbar)^2 / W^2 */
    double var_m = ((1.0 - g) * (1.0 - g) * g2 + g * g * (v2 - g2)) / (v * v);
    double var_n = (s3 - 2.0 * dbar * s2 + dbar * dbar * w2t) / (wt * wt);
    f[b] = g + dbar;
    se[b] = sqrt((var_m > 0.0 ? var_m : 0.0) + (var_n > 0.0 ? var_n : 0.0));
  }
  f[nb - 1] = 1.0; /* every distance lies below the last edge */
  for (size_t j = 0; j < nq; j++) {
    r[j] = below_measure(f, se, nb, h, q[j], 0.0, false);
    lo[j] = below_measure(f, se, nb, h, q[j], -z, false);
    hi[j] = below_measure(f, se, nb, h, q[j], z, true);
    /* a lower bound at zero is no bound, nor an upper bound the band never
     * passes; an upper bound needs trajectories beyond it, which check the
     * surrogate there */
    if (!(lo[j] > 0.0))
      lo[j] = (double)NAN;
    if (f[nb - 1] - z * se[nb - 1] <= q[j])
      hi[j] = (double)NAN;
    size_t beyond = 0;
    for (size_t i = 0; i < k_fit && i < k && !isnan(hi[j]); i++)
      beyond += d[i] > hi[j];
    if (beyond < min_beyond)
      hi[j] = (double)NAN;
  }
  return true;
}
