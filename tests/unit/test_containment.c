/*
 * Containment radii (issue 11): per body and level, the radius about the
 * expected position holding probability p, with its 95 % order-statistic
 * interval (docs/model.md, "Containment radii").  Checked against a
 * computation of this file's own (its own sort, weighted quantile and
 * binomial tail sums), and on 2-D Gaussians whose containment radius is
 * analytic (Rayleigh: r_p = sigma sqrt(-2 ln(1 - p))), where the interval
 * must cover the truth at its stated rate.
 */
#include "harness.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <stdlib.h>
#include <string.h>

#include "traj/circle.h"
#include "traj/pipeline.h"

#define CONF 0.95

typedef struct dw { double d, w; } dw_t;

static int cmp_dw(const void *a, const void *b)
{
  const dw_t *x = a, *y = b;
  return (x->d > y->d) - (x->d < y->d);
}

/* Weighted q-quantile of sorted (d, w): the first d whose cumulative
 * weight reaches q of the total. */
static double wquantile(const dw_t *s, size_t n, double q)
{
  double tot = 0.0, acc = 0.0;
  for (size_t i = 0; i < n; i++)
    tot += s[i].w;
  for (size_t i = 0; i < n; i++) {
    acc += s[i].w;
    if (acc >= q * tot * (1.0 - 1e-12))
      return s[i].d;
  }
  return s[n - 1].d;
}

/* Ranks of the distribution-free interval by direct binomial sums:
 * l = the largest l >= 1 with P(B <= l - 1) <= a/2, u = the smallest u <= n
 * with P(B >= u) <= a/2, B ~ Bin(n, p); 0 when there is none. */
static void ranks(long n, double p, long *l, long *u)
{
  double a2 = 0.5 * (1.0 - CONF);
  double *pmf = malloc((size_t)(n + 1) * sizeof *pmf);
  for (long k = 0; k <= n; k++)
    pmf[k] = exp(lgamma((double)n + 1.0) - lgamma((double)k + 1.0) -
                 lgamma((double)(n - k) + 1.0) + (double)k * log(p) +
                 (double)(n - k) * log1p(-p));
  *l = 0;
  double cdf = 0.0; /* P(B <= l - 1) */
  for (long lc = 1; lc <= n; lc++) {
    cdf += pmf[lc - 1];
    if (cdf <= a2)
      *l = lc;
    else
      break;
  }
  *u = 0;
  double tail = 0.0; /* P(B >= uc) */
  for (long uc = n; uc >= 1; uc--) {
    tail += pmf[uc];
    if (tail <= a2)
      *u = uc;
    else
      break;
  }
  free(pmf);
}

static mission_t mis;
static traj_scenario_t sc;

/* Every reached level of every body against the independent computation. */
/* The tail mixture's interval (docs/model.md, "Tails") from the test's own
 * sort: the distances at which |F(r) - p| <= z se_p(r) first holds and
 * first fails above, se_p(r)^2 = sum w^2 (1[d <= r] - p)^2 / (sum w)^2. */
static void inversion(const dw_t *s, size_t k, double pc, double *lo, double *hi)
{
  const double z = 1.959963984540054;
  double sw = 0.0, w2 = 0.0, cw = 0.0, cw2 = 0.0;
  for (size_t i = 0; i < k; i++) {
    sw += s[i].w;
    w2 += s[i].w * s[i].w;
  }
  *lo = *hi = NAN;
  for (size_t i = 0; i < k; i++) {
    cw += s[i].w;
    cw2 += s[i].w * s[i].w;
    if (i + 1 < k && s[i + 1].d == s[i].d)
      continue;
    double f = cw / sw, v = 0.0;
    /* the variance term by term, as written: below r the indicator is 1 */
    v = (1.0 - pc) * (1.0 - pc) * cw2 + pc * pc * (w2 - cw2);
    double se = sqrt(v) / sw;
    if (isnan(*lo) && f >= pc - z * se)
      *lo = s[i].d;
    if (f > pc + z * se) {
      *hi = s[i].d;
      /* fewer than 5 effective samples beyond it: no bound (the normal
       * approximation needs both sides); summed here from the far end */
      double tw = 0.0, tw2 = 0.0;
      for (size_t q = k; q-- > i + 1;) {
        tw += s[q].w;
        tw2 += s[q].w * s[q].w;
      }
      if (!(tw2 > 0.0 && tw * tw / tw2 >= 5.0))
        *hi = NAN;
      return;
    }
  }
}

static void check_against_independent(mission_estimator_t method, mission_sampler_t sampler,
                                      bool mixture)
{
  fp_error_t err;
  if (mission_load_builtin(&mis, &err) != FP_OK) {
    harness_fail(__FILE__, __LINE__, "%s", err.msg);
    return;
  }
  CHECK_OK(traj_scenario_create(&sc, &mis, &err));
  pipe_request_t rq = pipe_request_from_mission(&mis);
  rq.method = method;
  rq.sampler = sampler;
  /* the weighted quantiles themselves (the control variate's fallback;
   * its own tests follow) */
  rq.containment_control = false;
  if (!mixture)
    rq.tail_fraction = 0.0;
  bool mix = mixture && method == MISSION_ESTIMATOR_F0;
  CHECK(!mix || rq.tail_fraction > 0.0); /* the default */
  CHECK(rq.n_containment == 5 && rq.containment_p[2] == 0.97);
  pipe_t *p = pipe_create(&sc, &mis, rq.samples, 2, &err);
  CHECK(p != NULL);
  const pipe_result_t *r = NULL;
  if (!p || pipe_compute(p, &rq, &r, &err) != FP_OK) {
    harness_fail(__FILE__, __LINE__, "pipeline: %s", err.msg);
    pipe_destroy(p);
    traj_scenario_destroy(&sc);
    return;
  }
  int checked = 0, no_upper = 0;
  dw_t *s = malloc((size_t)rq.samples * sizeof *s);
  for (int b = 0; b < r->n_bodies; b++) {
    const pipe_body_t *pb = &r->body[b];
    pipe_samples_t sm = pipe_get_samples(p, b);
    for (size_t j = 0; j < pb->n_levels; j++) {
      const pipe_level_t *lv = &pb->level[j];
      if (lv->state != PIPE_LEVEL_REACHED) {
        CHECK(lv->n_containment == 0);
        continue;
      }
      CHECK(lv->n_containment == 5);
      /* the crossings' distances from the expected position, sorted here */
      size_t k = 0;
      double sw = 0.0, sw2 = 0.0;
      for (size_t i = 0; i < sm.n; i++) {
        if (isnan(sm.lev_t[i * sm.n_levels + j]))
          continue;
        s[k].d = hypot(sm.lev_e[i * sm.n_levels + j] - lv->east_m,
                       sm.lev_n[i * sm.n_levels + j] - lv->north_m);
        s[k].w = sm.weight[i];
        sw += s[k].w;
        sw2 += s[k].w * s[k].w;
        k++;
      }
      CHECK(k == (size_t)lv->n_crossing);
      qsort(s, k, sizeof *s, cmp_dw);
      long n = (long)floor(sw * sw / sw2 + 1e-6); /* Kish's effective size */
      for (int c = 0; c < lv->n_containment; c++) {
        const pipe_containment_t *o = &lv->containment[c];
        double pc = rq.containment_p[c];
        CHECK(o->probability == pc && o->n_eff == n);
        CHECK_NEAR(o->radius_m, wquantile(s, k, pc), 1e-9, "weighted quantile");
        if (mix) {
          double lo, hi;
          inversion(s, k, pc, &lo, &hi);
          CHECK(o->no_lower == (isnan(lo) || lo <= s[0].d) && o->no_upper == isnan(hi));
          if (!o->no_lower)
            CHECK_NEAR(o->radius_lo_m, fmin(lo, o->radius_m), 1e-9, "lower, inversion");
          if (!o->no_upper)
            CHECK_NEAR(o->radius_hi_m, fmax(hi, o->radius_m), 1e-9, "upper, inversion");
          no_upper += o->no_upper;
          checked++;
          continue;
        }
        long l, u;
        ranks(n, pc, &l, &u);
        /* the ranks' fractions never past p (a weighted set's n can be so
         * small that X_(n) is the lower bound); no change for equal weights */
        double ql = fmin((double)l / (double)n, pc), qu = fmax((double)u / (double)n, pc);
        CHECK(o->no_lower == (l == 0) && o->no_upper == (u == 0));
        if (l > 0)
          CHECK_NEAR(o->radius_lo_m, wquantile(s, k, ql), 1e-9, "lower");
        else
          CHECK(isnan(o->radius_lo_m));
        if (u > 0)
          CHECK_NEAR(o->radius_hi_m, wquantile(s, k, qu), 1e-9, "upper");
        else
          CHECK(isnan(o->radius_hi_m));
        /* the upper bound exists exactly when p^n <= (1 - conf) / 2 */
        CHECK(o->no_upper == (pow(pc, (double)n) > 0.5 * (1.0 - CONF)));
        if (!o->no_lower)
          CHECK(o->radius_lo_m <= o->radius_m);
        if (!o->no_upper)
          CHECK(o->radius_hi_m >= o->radius_m);
        CHECK(o->radius_m <= lv->radius_m + 1e-9); /* never beyond the envelope */
        if (c > 0)
          CHECK(o->radius_m >= lv->containment[c - 1].radius_m);
        no_upper += o->no_upper;
        checked++;
      }
      /* the coverage radius is the same quantile at its own p */
      CHECK_NEAR(lv->coverage_radius_m, wquantile(s, k, rq.coverage_probability), 1e-9,
                 "coverage radius");
    }
  }
  free(s);
  CHECK(checked > 500);
  if (mix) {
    /* the tails sampled densely: every body's 0.99 radius at the site has
     * both bounds at N = 500 (equal weights: 0.9973's upper bound needs
     * 1365 samples; with the mixture it needs 5 effective samples beyond
     * it, which N = 500 seldom has), from at least N / 2 effective samples */
    for (int b = 0; b < r->n_bodies; b++) {
      const pipe_containment_t *o = &r->body[b].level[0].containment[3];
      CHECK(!o->no_lower && !o->no_upper);
      CHECK(o->radius_lo_m < o->radius_m && o->radius_m < o->radius_hi_m);
      CHECK(r->body[b].effective_samples >= 0.5 * (rq.samples - 2));
    }
  } else if (method == MISSION_ESTIMATOR_F0) {
    /* equal weights: n is the number of sampled crossings (498 at the
     * site); 0.9973 needs 1365 of them for its upper bound */
    CHECK(r->body[0].level[0].containment[0].n_eff == rq.samples - 2);
    CHECK(r->body[0].level[0].containment[4].no_upper);
    CHECK(!r->body[0].level[0].containment[3].no_upper);
  }
  CHECK(mix || no_upper > 0);
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

TEST_CASE(containment_matches_independent_quantiles_f0)
{
  /* the default: the tails' mixture and its interval */
  check_against_independent(MISSION_ESTIMATOR_F0, MISSION_SAMPLER_RQMC, true);
}

TEST_CASE(containment_matches_independent_quantiles_f0_equal_weights)
{
  /* tail_fraction = 0: equal weights, the order-statistic interval */
  check_against_independent(MISSION_ESTIMATOR_F0, MISSION_SAMPLER_RQMC, false);
}

TEST_CASE(containment_matches_independent_quantiles_paper)
{
  /* f_0-weighted: the interval's n is Kish's effective size, a handful */
  check_against_independent(MISSION_ESTIMATOR_PAPER, MISSION_SAMPLER_HALTON, true);
}

/* The library's chain (sorted distances about the sample mean, ranks,
 * quantiles at l/n, u/n) on n iid 2-D Gaussian points, `reps` times:
 * how often the interval covers the Rayleigh radius, and the median
 * relative error of the estimate. */
static void rayleigh(size_t n, int reps, double pc, int *covered, int *formed, double *med_rel)
{
  const double sigma = 300.0, truth = sigma * sqrt(-2.0 * log1p(-pc));
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(g, 20261215);
  double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *w = malloc(n * sizeof *w);
  double *pairs = malloc(2 * n * sizeof *pairs), *rel = malloc((size_t)reps * sizeof *rel);
  long l, u;
  circle_quantile_ranks((long)n, pc, CONF, &l, &u);
  long l2, u2;
  ranks((long)n, pc, &l2, &u2);
  CHECK(l == l2 && u == u2); /* the library's ranks against direct sums */
  *covered = *formed = 0;
  for (int r = 0; r < reps; r++) {
    double mx = 0.0, my = 0.0;
    for (size_t i = 0; i < n; i++) {
      x[i] = 5000.0 + gsl_ran_gaussian(g, sigma);
      y[i] = -1200.0 + gsl_ran_gaussian(g, sigma);
      w[i] = 1.0;
      mx += x[i] / (double)n;
      my += y[i] / (double)n;
    }
    double tot = circle_sorted_distances(x, y, w, n, mx, my, pairs);
    double est = circle_sorted_quantile(pairs, n, tot, pc);
    rel[r] = est / truth - 1.0;
    if (l < 1 || u < 1)
      continue;
    (*formed)++;
    double lo = circle_sorted_quantile(pairs, n, tot, (double)l / (double)n);
    double hi = circle_sorted_quantile(pairs, n, tot, (double)u / (double)n);
    CHECK(lo == pairs[2 * (l - 1)] && hi == pairs[2 * (u - 1)]); /* X_(l), X_(u) */
    /* the same with the pipeline's clamp to p: unchanged for equal weights */
    CHECK(lo == circle_sorted_quantile(pairs, n, tot, fmin((double)l / (double)n, pc)));
    CHECK(hi == circle_sorted_quantile(pairs, n, tot, fmax((double)u / (double)n, pc)));
    *covered += lo <= truth && truth <= hi;
  }
  /* median of the relative errors */
  for (int a = 1; a < reps; a++)
    for (int b = a; b > 0 && rel[b - 1] > rel[b]; b--) {
      double t = rel[b];
      rel[b] = rel[b - 1];
      rel[b - 1] = t;
    }
  *med_rel = rel[reps / 2];
  free(x);
  free(y);
  free(w);
  free(pairs);
  free(rel);
  gsl_rng_free(g);
}

TEST_CASE(interval_covers_rayleigh_radius)
{
  static const double ps[] = { 0.5, 0.9, 0.97, 0.99, 0.9973 };
  const int reps = 400;
  for (int k = 0; k < 5; k++) {
    int cov, formed;
    double med;
    /* at the default N (498 sampled): all but 0.9973's upper bound */
    rayleigh(498, reps, ps[k], &cov, &formed, &med);
    if (ps[k] < 0.99) {
      CHECK(formed == reps);
      /* 95 % nominal; 0.92 is 2.9 binomial standard deviations below */
      if (!(cov >= 0.92 * reps))
        harness_fail(__FILE__, __LINE__, "p = %g, n = 498: covered %d of %d", ps[k], cov,
                     reps);
    }
    if (ps[k] == 0.9973)
      CHECK(formed == 0);
    printf("p = %-6g n =  498: covered %3d of %d formed, median error %+.2f %%\n", ps[k], cov,
           formed, 100.0 * med);
    CHECK(fabs(med) < 0.03);
    /* with enough samples in the tail every bound forms and covers */
    rayleigh(4000, reps, ps[k], &cov, &formed, &med);
    CHECK(formed == reps);
    printf("p = %-6g n = 4000: covered %3d of %d formed, median error %+.2f %%\n", ps[k], cov,
           formed, 100.0 * med);
    if (!(cov >= 0.92 * reps))
      harness_fail(__FILE__, __LINE__, "p = %g, n = 4000: covered %d of %d", ps[k], cov, reps);
    CHECK(fabs(med) < 0.01);
  }
}

/* The control variate (circle_control_quantiles) on n 2-D Gaussian
 * points Y_i (sigma each axis) seen through a residual: d_i = |Y_i + e_i|,
 * e_i ~ N(0, tau^2) per axis, so D is Rayleigh with sigma' = sqrt(sigma^2
 * + tau^2), while the surrogate s_i = scale |Y_i| and the m cheap points
 * scale |Y_j| know only Y.  As in the pipeline, half of the points (and of
 * the cheap ones) come from Y widened twice, and all weigh f / ((1 - a) f
 * + a g) (the balance heuristic).  `reps` draws: coverage of the analytic
 * radius, bounds formed, RMS relative error; and the plain weighted
 * quantile's RMS error on the same d for comparison. */
static double mixture_draw(gsl_rng *g, double sigma, bool widened, double *a, double *b)
{
  const double lambda = 2.0, alpha = 0.5;
  double sd = widened ? lambda * sigma : sigma;
  *a = gsl_ran_gaussian(g, sd);
  *b = gsl_ran_gaussian(g, sd);
  double r2 = (*a * *a + *b * *b) / (sigma * sigma);
  double g_over_f = exp(-0.5 * r2 * (1.0 / (lambda * lambda) - 1.0)) / (lambda * lambda);
  return 1.0 / ((1.0 - alpha) + alpha * g_over_f);
}
static void control_rayleigh(size_t n, size_t m, int reps, double tau, double scale, double pc,
                             int *covered, int *formed, double *rms, double *rms_plain)
{
  const double sigma = 300.0, sp = sqrt(sigma * sigma + tau * tau);
  const double truth = sp * sqrt(-2.0 * log1p(-pc));
  gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(g, 20261218);
  double *d = malloc(n * sizeof *d), *s = malloc(n * sizeof *s), *w = malloc(n * sizeof *w);
  double *sm = malloc(m * sizeof *sm), *vm = malloc(m * sizeof *vm);
  double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *pairs = malloc(2 * n * sizeof *pairs);
  double *scratch = malloc(CIRCLE_CONTROL_SCRATCH(512) * sizeof *scratch);
  *covered = *formed = 0;
  double e2 = 0.0, e2p = 0.0;
  for (int r = 0; r < reps; r++) {
    for (size_t i = 0; i < n; i++) {
      double a, b;
      w[i] = mixture_draw(g, sigma, i >= n / 2, &a, &b);
      x[i] = a + gsl_ran_gaussian(g, tau);
      y[i] = b + gsl_ran_gaussian(g, tau);
      d[i] = hypot(x[i], y[i]);
      s[i] = scale * hypot(a, b);
    }
    for (size_t j = 0; j < m; j++) {
      double a, b;
      vm[j] = mixture_draw(g, sigma, j >= m / 2, &a, &b);
      sm[j] = scale * hypot(a, b);
    }
    double q = pc, est, lo, hi;
    CHECK(circle_control_quantiles(d, s, w, n, sm, vm, m, &q, 1, 1.959963984540054, 512, n, 3,
                                   scratch, &est, &lo, &hi));
    e2 += (est / truth - 1.0) * (est / truth - 1.0);
    double tot = circle_sorted_distances(x, y, w, n, 0.0, 0.0, pairs);
    double plain = circle_sorted_quantile(pairs, n, tot, pc);
    e2p += (plain / truth - 1.0) * (plain / truth - 1.0);
    if (isnan(lo) || isnan(hi))
      continue;
    CHECK(lo <= est && est <= hi);
    (*formed)++;
    *covered += lo <= truth && truth <= hi;
  }
  *rms = sqrt(e2 / reps);
  *rms_plain = sqrt(e2p / reps);
  free(d);
  free(s);
  free(w);
  free(sm);
  free(vm);
  free(x);
  free(y);
  free(pairs);
  free(scratch);
  gsl_rng_free(g);
}

TEST_CASE(control_variate_covers_rayleigh_radius)
{
  /* the pipeline's sizes: 498 trajectories, 2048 cheap points; a fit
   * 5 % of sigma off (the default mission's is 25 m in about 1.4 km) */
  static const double ps[] = { 0.5, 0.9, 0.97, 0.99, 0.9973 };
  const int reps = 400;
  for (int k = 0; k < 5; k++) {
    int cov, formed;
    double rms, rms_plain;
    control_rayleigh(498, 2048, reps, 15.0, 1.0, ps[k], &cov, &formed, &rms, &rms_plain);
    printf("control, p = %-6g: covered %3d of %d formed of %d, RMS error %.2f %% (the "
           "quantile alone %.2f %%)\n", ps[k], cov, formed, reps, 100.0 * rms, 100.0 * rms_plain);
    CHECK(formed >= 0.95 * reps);
    /* 95 % nominal; 0.92 is 2.9 binomial standard deviations below */
    if (!(cov >= 0.92 * formed))
      harness_fail(__FILE__, __LINE__, "p = %g: covered %d of %d", ps[k], cov, formed);
    /* the cheap points carry the distribution: more accurate than the
     * weighted quantile of the same draws (1.5 to 1.7 times here) */
    CHECK(rms < 0.8 * rms_plain);
    CHECK(rms < 0.025);
  }
  /* a surrogate 30 % too large and a poor fit (tau = sigma / 3): the
   * correction keeps the interval honest, only wider (and the estimate
   * worse than the quantile alone: a control must fit to help) */
  for (int k = 0; k < 5; k++) {
    int cov, formed;
    double rms, rms_plain;
    control_rayleigh(498, 2048, reps, 100.0, 1.3, ps[k], &cov, &formed, &rms, &rms_plain);
    printf("poor fit, p = %-6g: covered %3d of %d formed of %d, RMS error %.2f %% (the "
           "quantile alone %.2f %%)\n", ps[k], cov, formed, reps, 100.0 * rms, 100.0 * rms_plain);
    if (!(cov >= 0.92 * formed))
      harness_fail(__FILE__, __LINE__, "poor fit, p = %g: covered %d of %d", ps[k], cov, formed);
    CHECK(formed >= 0.95 * reps);
  }
}

/* tests/data/reference_containment.txt (fp_reference, independent of the
 * pipeline's sampler, estimator and integrator settings): per body name
 * and probability the ground containment radius.  Returns how many read. */
static int read_reference(char names[][32], double *pr, double *rr, int max)
{
  FILE *f = fopen(FP_TEST_SOURCE_DIR "/data/reference_containment.txt", "r");
  CHECK(f != NULL);
  if (!f)
    return 0;
  char line[256];
  int n = 0;
  while (n < max && fgets(line, sizeof line, f)) {
    double lo, hi;
    if (line[0] == '#' ||
        sscanf(line, "%31s %lf %lf %lf %lf", names[n], &pr[n], &rr[n], &lo, &hi) != 5)
      continue;
    n++;
  }
  fclose(f);
  return n;
}

TEST_CASE(control_variate_refuses_values_it_cannot_bin)
{
  /* a NaN, infinite or negative distance or weight anywhere: false, the
   * outputs untouched (the caller then keeps the weighted quantile) */
  double d[4] = { 1, 2, 3, 4 }, s[4] = { 1, 2, 3, 4 }, w[4] = { 1, 1, 1, 1 };
  double sm[4] = { 1, 2, 3, 4 }, vm[4] = { 1, 1, 1, 1 }, q = 0.5, r = -7, lo = -7, hi = -7;
  double scratch[CIRCLE_CONTROL_SCRATCH(16)];
  CHECK(circle_control_quantiles(d, s, w, 4, sm, vm, 4, &q, 1, 1.96, 16, 4, 0, scratch, &r, &lo,
                                 &hi));
  CHECK(r > 1.0 && r < 4.0);
  static const double bad[] = { NAN, INFINITY, -INFINITY, -1.0 };
  double *arrays[] = { d, s, w, sm, vm };
  for (size_t a = 0; a < 5; a++)
    for (size_t b = 0; b < 4; b++) {
      double keep = arrays[a][2];
      arrays[a][2] = bad[b];
      r = lo = hi = -7;
      CHECK(!circle_control_quantiles(d, s, w, 4, sm, vm, 4, &q, 1, 1.96, 16, 4, 0, scratch, &r,
                                      &lo, &hi));
      CHECK(r == -7 && lo == -7 && hi == -7);
      arrays[a][2] = keep;
    }
}

TEST_CASE(control_variate_matches_the_independent_reference)
{
  /* The default pipeline (N = 500, the mixture and the control variate)
   * over seeds 1-10 against fp_reference's radii at the site: every body
   * and probability within 3 % RMS, the 0.97 and 0.9973 intervals formed
   * and covering the reference in at least 8 of 10. */
  enum { SEEDS = 10, MAXREF = 64 };
  char names[MAXREF][32];
  double pr[MAXREF], rr[MAXREF];
  int nref = read_reference(names, pr, rr, MAXREF);
  CHECK(nref >= 15);
  fp_error_t err;
  CHECK_OK(mission_load_builtin(&mis, &err));
  CHECK_OK(traj_scenario_create(&sc, &mis, &err));
  pipe_request_t rq = pipe_request_from_mission(&mis);
  CHECK(rq.containment_control && rq.tail_fraction > 0.0 && rq.samples == 500);
  pipe_t *p = pipe_create(&sc, &mis, rq.samples, 2, &err);
  CHECK(p != NULL);
  double e2[MAXREF] = { 0 };
  int formed[MAXREF] = { 0 }, covered[MAXREF] = { 0 }, used[MAXREF] = { 0 };
  for (unsigned long seed = 1; p && seed <= SEEDS; seed++) {
    rq.seed = seed;
    const pipe_result_t *r = NULL;
    CHECK_OK(pipe_compute(p, &rq, &r, &err));
    if (!r)
      break;
    for (int b = 0; b < r->n_bodies; b++) {
      /* at every level, whichever estimator served it, what the consumers
       * accept (pv_validate): 0 <= lo <= r <= hi <= the envelope, radii
       * rising with p */
      for (size_t j = 0; j < r->body[b].n_levels; j++) {
        const pipe_level_t *lj = &r->body[b].level[j];
        for (int c = 0; lj->state == PIPE_LEVEL_REACHED && c < lj->n_containment; c++) {
          const pipe_containment_t *o = &lj->containment[c];
          CHECK(o->radius_m >= 0.0 && o->radius_m <= lj->radius_m);
          CHECK(o->no_lower || (o->radius_lo_m >= 0.0 && o->radius_lo_m <= o->radius_m));
          CHECK(o->no_upper || (o->radius_hi_m >= o->radius_m && o->radius_hi_m <= lj->radius_m));
          CHECK(c == 0 || o->radius_m >= lj->containment[c - 1].radius_m);
        }
      }
      const pipe_level_t *l = &r->body[b].level[0];
      CHECK(l->h_agl_m == 0.0 && l->containment_control);
      for (int c = 0; c < l->n_containment; c++)
        for (int k = 0; k < nref; k++) {
          if (strcmp(names[k], r->body[b].name) != 0 || pr[k] != l->containment[c].probability)
            continue;
          const pipe_containment_t *o = &l->containment[c];
          double e = o->radius_m / rr[k] - 1.0;
          e2[k] += e * e;
          used[k]++;
          bool f = !o->no_lower && !o->no_upper;
          formed[k] += f;
          covered[k] += f && o->radius_lo_m <= rr[k] && rr[k] <= o->radius_hi_m;
        }
    }
  }
  for (int k = 0; k < nref; k++) {
    if (!used[k])
      continue;
    double rms = sqrt(e2[k] / used[k]);
    printf("%-8s p = %-6g reference %7.1f m: RMS error %.2f %%, formed %d, covering %d of %d\n",
           names[k], pr[k], rr[k], 100.0 * rms, formed[k], covered[k], used[k]);
    CHECK(used[k] == SEEDS);
    CHECK(rms <= 0.03);
    if (pr[k] == 0.97 || pr[k] == 0.9973) {
      CHECK(formed[k] >= 8);
      CHECK(covered[k] >= 8);
    }
  }
  pipe_destroy(p);
  traj_scenario_destroy(&sc);
}

TEST_CASE(ranks_match_direct_binomial_sums)
{
  static const long ns[] = { 1, 7, 20, 100, 498, 1364, 1365, 5000 };
  static const double ps[] = { 0.01, 0.5, 0.9, 0.97, 0.99, 0.9973 };
  for (size_t a = 0; a < sizeof ns / sizeof ns[0]; a++)
    for (size_t b = 0; b < sizeof ps / sizeof ps[0]; b++) {
      long l, u, l2, u2;
      circle_quantile_ranks(ns[a], ps[b], CONF, &l, &u);
      ranks(ns[a], ps[b], &l2, &u2);
      if (l != l2 || u != u2)
        harness_fail(__FILE__, __LINE__, "n = %ld, p = %g: ranks %ld, %ld; direct %ld, %ld",
                     ns[a], ps[b], l, u, l2, u2);
    }
  /* 0.9973's upper bound needs n >= ln(0.025) / ln(0.9973) = 1364.5 */
  long l, u;
  circle_quantile_ranks(1364, 0.9973, CONF, &l, &u);
  CHECK(u == 0);
  circle_quantile_ranks(1365, 0.9973, CONF, &l, &u);
  CHECK(u == 1365);
}
