/*
 * fp_reference: every body's expected landing under f_0, computed without the
 * project's sampler or estimator code, to cross-check them (docs/model.md,
 * "Convergence against a correct reference").
 *
 * Points: GSL's Sobol sequence (gsl_qrng_sobol), R replicates each shifted by
 * its own uniform random vector modulo 1 (Cranley-Patterson), so the
 * replicate means are independent and unbiased and their spread gives the
 * standard error.  Each coordinate goes through the inverse CDF of the normal
 * truncated at +-3 sigma, built here from gsl_cdf_gaussian_P/Pinv:
 *   dev = Pinv(P(-3 sigma) + u (P(3 sigma) - P(-3 sigma)), sigma),
 * so the points are distributed as f_0 and weigh equally.  The deviations are
 * applied to the deployment state and the model factors as docs/model.md
 * defines them, and each body is integrated with Dormand-Prince at rtol 1e-6
 * (not the mission's integrator settings).
 *
 * Containment radii (docs/model.md, "Containment radii at the site"): the
 * landings of all replicates pooled, each body's distances from its own
 * expected landing (the pooled mean) sorted; the radius at p is the order statistic of rank
 * ceil(n p), since the points weigh equally.  Its 95 % interval is the
 * distribution-free one [X_(l), X_(u)] with P(l <= B < u) >= 0.95 for
 * B ~ Binomial(n, p), the ranks found here from GSL's binomial CDF.  It treats
 * the pooled points as independent, which is conservative for randomised QMC
 * (stratification lowers the spread of the empirical distribution; the
 * replicates' own quantiles, printed beside, show by how much), and ignores
 * the centre's own error (standard error under 0.2 m against radii of km).
 */
#define _POSIX_C_SOURCE 200809L
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <limits.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fp/mission.h"
#include "fp/text.h"
#include "traj/descent.h"
#include "traj/model.h"

enum { BATCH = 512, MAX_PROBS = 8 };
#define CONFIDENCE 0.95

static const char *usage_text =
    "usage: fp_reference [--config FILE] [--points M] [--replicates R] [--seed S]\n"
    "                    [--probabilities LIST]\n"
    "  every body's expected landing (east, north, time) under f_0 with its standard\n"
    "  error: R randomly shifted Sobol sets of M points (default 8192 x 8), inverse\n"
    "  truncated-normal CDFs from GSL, Dormand-Prince at rtol 1e-6\n"
    "  --probabilities LIST  the ground containment radii about each body's expected\n"
    "      landing, with 95 % order-statistic intervals, at these probabilities:\n"
    "      comma-separated, ascending, 1 to 8, each in (0, 1)\n"
    "      (default 0.5,0.9,0.97,0.99,0.9973)\n";

/* One factor's deviation: inverse CDF of N(0, sigma) truncated at +-3 sigma. */
static double trunc_normal_inv(double u, double three_sigma)
{
  double sigma = three_sigma / 3.0;
  double lo = gsl_cdf_gaussian_P(-three_sigma, sigma), hi = gsl_cdf_gaussian_P(three_sigma, sigma);
  double z = gsl_cdf_gaussian_Pinv(lo + u * (hi - lo), sigma);
  return fmin(three_sigma, fmax(-three_sigma, z));
}

static int parse_long(const char *opt, const char *v, long lo, long hi, long *out)
{
  if (!fp_parse_long(v, lo, hi, out)) {
    fprintf(stderr, "fp_reference: %s must be an integer in [%ld, %ld], not '%s'\n", opt, lo,
            hi, v);
    return 2;
  }
  return 0;
}

/* "0.5,0.9,...": 1 to MAX_PROBS values, ascending, each in (0, 1). */
static int parse_probabilities(const char *v, double *p, int *np)
{
  const char *c = v;
  int n = 0;
  for (;;) {
    char *end;
    double x = strtod(c, &end);
    if (end == c || (*end != ',' && *end != '\0') || !(x > 0.0 && x < 1.0)) {
      fprintf(stderr, "fp_reference: --probabilities: item %d of '%s' is not a number in (0, 1)\n",
              n + 1, v);
      return 2;
    }
    if (n == MAX_PROBS) {
      fprintf(stderr, "fp_reference: --probabilities: '%s' has more than %d items\n", v,
              MAX_PROBS);
      return 2;
    }
    if (n > 0 && x <= p[n - 1]) {
      fprintf(stderr, "fp_reference: --probabilities: item %d (%g) of '%s' is not above item %d"
              " (%g): they must ascend\n", n + 1, x, v, n, p[n - 1]);
      return 2;
    }
    p[n++] = x;
    if (*end == '\0')
      break;
    c = end + 1;
  }
  *np = n;
  return 0;
}

/* Bisection between ok (cdf(ok, p, n) <= tail) and bad (not so, or not
 * known), on either side of ok, for a cdf(k, p, n) monotone in k: the k
 * with cdf <= tail next to the first one without. */
static unsigned bisect_tail(double (*cdf)(unsigned, double, unsigned), unsigned n, double p,
                            double tail, unsigned ok, unsigned bad)
{
  for (;;) {
    unsigned lo = ok < bad ? ok : bad, hi = ok < bad ? bad : ok;
    if (hi - lo <= 1)
      return ok;
    unsigned mid = lo + (hi - lo) / 2;
    if (cdf(mid, p, n) <= tail)
      ok = mid;
    else
      bad = mid;
  }
}

/*
 * The 1-based ranks of the distribution-free interval for the p-quantile from
 * n independent samples: B ~ Binomial(n, p) samples fall below the quantile,
 * X_(l) is below it iff B >= l and X_(u) above it iff B < u, so
 *   l = the largest rank with P(B <= l - 1) <= (1 - conf) / 2,
 *   u = the smallest rank with P(B >= u) <= (1 - conf) / 2.
 * *l = 0 (*u = 0) when no rank in [1, n] qualifies: the tail holds too few
 * samples for that bound.
 */
static void order_statistic_ranks(unsigned n, double p, double conf, long *l, long *u)
{
  double tail = 0.5 * (1.0 - conf);
  *l = *u = 0;
  /* P(B <= k) rises with k: the last k in [0, n-1] with it <= tail; P(B <= n) = 1 > tail */
  if (gsl_cdf_binomial_P(0, p, n) <= tail)
    *l = (long)bisect_tail(gsl_cdf_binomial_P, n, p, tail, 0, n) + 1;
  /* P(B >= k + 1) = Q(k) falls with k: the first k in [0, n-1] with it <= tail */
  if (gsl_cdf_binomial_Q(n - 1, p, n) <= tail) {
    unsigned ok = gsl_cdf_binomial_Q(0, p, n) <= tail ? 0 : n - 1; /* Q(n - 1) <= tail */
    *u = (long)bisect_tail(gsl_cdf_binomial_Q, n, p, tail, ok, 0) + 1;
  }
}

/* The smallest 1-based rank whose fraction rank / n reaches p: the p-quantile of
   n equal-weight samples (an integer n p stays that integer). */
static long quantile_rank(size_t n, double p)
{
  long rank = (long)ceil((double)n * p * (1.0 - 1e-15));
  return rank < 1 ? 1 : rank;
}

int main(int argc, char **argv)
{
  const char *config = NULL;
  long points = 8192, reps = 8, seed = 1;
  double prob[MAX_PROBS] = { 0.5, 0.9, 0.97, 0.99, 0.9973 };
  int nprob = 5;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      printf("%s", usage_text);
      return 0;
    }
    if (i + 1 >= argc) {
      fprintf(stderr, "fp_reference: unknown or incomplete option '%s'\n%s", argv[i], usage_text);
      return 2;
    }
    const char *v = argv[++i];
    int rc = 0;
    if (strcmp(argv[i - 1], "--config") == 0)
      config = v;
    else if (strcmp(argv[i - 1], "--points") == 0)
      rc = parse_long("--points", v, 16, 1 << 24, &points);
    else if (strcmp(argv[i - 1], "--replicates") == 0)
      rc = parse_long("--replicates", v, 2, 1000, &reps);
    else if (strcmp(argv[i - 1], "--seed") == 0)
      rc = parse_long("--seed", v, 0, 1L << 30, &seed);
    else if (strcmp(argv[i - 1], "--probabilities") == 0)
      rc = parse_probabilities(v, prob, &nprob);
    else {
      fprintf(stderr, "fp_reference: unknown option '%s'\n%s", argv[i - 1], usage_text);
      return 2;
    }
    if (rc)
      return rc;
  }
  /* every landing is kept for the radii; the binomial CDF takes an unsigned n */
  if (points * reps > (long)(UINT_MAX / 2)) {
    fprintf(stderr, "fp_reference: --points %ld x --replicates %ld = %ld samples, more than the %u"
            " the containment radii can hold\n", points, reps, points * reps, UINT_MAX / 2);
    return 2;
  }
  const size_t ntot = (size_t)(points * reps);
  static mission_t m;
  static traj_scenario_t s;
  fp_error_t err;
  if (traj_scenario_load(config, &m, &s, &err) != FP_OK) {
    fprintf(stderr, "fp_reference: %s\n", err.msg);
    return 1;
  }
  s.method = MISSION_METHOD_DORMAND_PRINCE;
  s.rtol = 1e-6;
  s.max_steps = 10000000;
  int dims[MF_COUNT], nd = 0;
  for (int f = 0; f < MF_COUNT; f++)
    if (m.three_sigma[f] > 0.0)
      dims[nd++] = f;
  const int nb = s.n_bodies;
  traj_integrator_t *it = traj_integrator_create(BATCH, &err);
  gsl_qrng *q = nd > 0 ? gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)nd) : NULL;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  double *y0 = malloc(6 * BATCH * sizeof *y0), *yp = malloc(6 * BATCH * sizeof *yp);
  traj_sample_t *smp = malloc(BATCH * sizeof *smp);
  traj_result_t *res = malloc(BATCH * sizeof *res), *rp = malloc(BATCH * sizeof *rp);
  double (*sum)[TRAJ_MAX_BODIES][3] = calloc((size_t)reps, sizeof *sum);
  /* the pooled landings, east then north per point; the east array later
     holds the distances from the expected landing */
  double *east[TRAJ_MAX_BODIES] = { 0 }, *north[TRAJ_MAX_BODIES] = { 0 };
  double *scratch = malloc((size_t)points * sizeof *scratch);
  bool land_ok = scratch != NULL;
  for (int b = 0; b < nb; b++) {
    east[b] = malloc(ntot * sizeof *east[b]);
    north[b] = malloc(ntot * sizeof *north[b]);
    land_ok = land_ok && east[b] && north[b];
  }
  if (!it || (nd > 0 && !q) || !rng || !y0 || !yp || !smp || !res || !rp || !sum || !land_ok) {
    fprintf(stderr, "fp_reference: set-up failed (%s)\n", it ? "out of memory" : err.msg);
    return 1;
  }
  gsl_rng_set(rng, (unsigned long)seed);
  for (long r = 0; r < reps; r++) {
    double shift[MF_COUNT];
    for (int k = 0; k < nd; k++)
      shift[k] = gsl_rng_uniform(rng);
    gsl_qrng_init(q);
    for (long done = 0; done < points;) {
      size_t n = (size_t)(points - done < BATCH ? points - done : BATCH);
      for (size_t i = 0; i < n; i++) {
        double u[MF_COUNT], dev[MF_COUNT] = { 0 };
        if (nd > 0)
          gsl_qrng_get(q, u);
        for (int k = 0; k < nd; k++) {
          double x = u[k] + shift[k];
          x -= floor(x);
          dev[dims[k]] = trunc_normal_inv(x, m.three_sigma[dims[k]]);
        }
        traj_state_from_geodetic(
            &s, m.deployment.latitude_deg + dev[MF_LATITUDE],
            m.deployment.longitude_deg + dev[MF_LONGITUDE],
            m.deployment.altitude_m + dev[MF_ALTITUDE], m.deployment.speed_mps + dev[MF_SPEED],
            fmin(90.0, fmax(-90.0, m.deployment.flight_path_deg + dev[MF_FLIGHT_PATH])),
            m.deployment.azimuth_deg + dev[MF_AZIMUTH], y0 + 6 * i);
        smp[i] = (traj_sample_t){ .dmass_kg = dev[MF_MASS],
                                  .cd_scale = 1.0 + dev[MF_DRAG_COEFF],
                                  .rho_scale = 1.0 + dev[MF_DENSITY],
                                  .wind_dir_deg = dev[MF_WIND_DIR],
                                  .wind_scale = 1.0 + dev[MF_WIND_SPEED] };
      }
      if (traj_integrate(it, &s, 0, 0.0, n, y0, smp, res, NULL, &err) != FP_OK) {
        fprintf(stderr, "fp_reference: capsule: %s\n", err.msg);
        return 1;
      }
      size_t at = (size_t)(r * points + done);
      for (size_t i = 0; i < n; i++) {
        sum[r][0][0] += res[i].land[0];
        sum[r][0][1] += res[i].land[1];
        sum[r][0][2] += res[i].t_land_s;
        east[0][at + i] = res[i].land[0];
        north[0][at + i] = res[i].land[1];
      }
      for (int b = 1; b < nb; b++) {
        const traj_body_t *body = &s.body[b];
        for (size_t i = 0; i < n; i++) {
          memcpy(yp + 6 * i, res[i].sep_state[body->part_index], 6 * sizeof *yp);
          smp[i].dmass_kg = 0.0; /* the mass factor is the capsule's (docs/model.md) */
        }
        if (traj_integrate(it, &s, b, body->t_first_s, n, yp, smp, rp, NULL, &err) != FP_OK) {
          fprintf(stderr, "fp_reference: %s: %s\n", body->name, err.msg);
          return 1;
        }
        for (size_t i = 0; i < n; i++) {
          sum[r][b][0] += rp[i].land[0];
          sum[r][b][1] += rp[i].land[1];
          sum[r][b][2] += rp[i].t_land_s;
          east[b][at + i] = rp[i].land[0];
          north[b][at + i] = rp[i].land[1];
        }
      }
      done += (long)n;
    }
    fprintf(stderr, "replicate %ld of %ld done\n", r + 1, reps);
  }
  printf("Expected landing under f0: %ld shifted Sobol sets of %ld points (GSL), inverse\n"
         "truncated-normal CDFs (gsl_cdf_gaussian_Pinv), Dormand-Prince rtol 1e-6;\n"
         "standard errors from the spread of the replicate means\n", reps, points);
  printf("body,east_m,north_m,time_s,east_se_m,north_se_m,time_se_s,samples\n");
  double centre[TRAJ_MAX_BODIES][2];
  for (int b = 0; b < nb; b++) {
    double mean[3] = { 0 }, var[3] = { 0 };
    for (long r = 0; r < reps; r++)
      for (int c = 0; c < 3; c++)
        mean[c] += sum[r][b][c] / (double)points / (double)reps;
    centre[b][0] = mean[0];
    centre[b][1] = mean[1];
    for (long r = 0; r < reps; r++)
      for (int c = 0; c < 3; c++) {
        double d = sum[r][b][c] / (double)points - mean[c];
        var[c] += d * d / (double)(reps - 1);
      }
    printf("%s,%.2f,%.2f,%.3f,%.2f,%.2f,%.3f,%ld\n", s.body[b].name, mean[0], mean[1], mean[2],
           sqrt(var[0] / (double)reps), sqrt(var[1] / (double)reps),
           sqrt(var[2] / (double)reps), points * reps);
  }
  printf("\nGround containment radii about each body's expected landing (above): the\n"
         "order statistic of rank ceil(n p) of the %zu pooled distances, 95 %% interval\n"
         "[X_(l), X_(u)] from Binomial(n, p) (points taken as independent: conservative\n"
         "for randomised QMC; the centre's own error is ignored); empty: too few samples.\n"
         "replicate_se_m: the spread of the replicates' own p-quantiles over sqrt(R),\n"
         "to compare with the interval's half-width / 1.96\n",
         ntot);
  printf("body,p,radius_m,radius_lo_m,radius_hi_m,rank,rank_lo,rank_hi,samples,replicate_se_m\n");
  for (int b = 0; b < nb; b++) {
    double *d = east[b];
    for (size_t i = 0; i < ntot; i++)
      d[i] = hypot(east[b][i] - centre[b][0], north[b][i] - centre[b][1]);
    /* each replicate's own p-quantile, for the spread check (not the interval) */
    double repq[MAX_PROBS][2] = { { 0 } };
    for (long r = 0; r < reps; r++) {
      memcpy(scratch, d + r * points, (size_t)points * sizeof *scratch);
      gsl_sort(scratch, 1, (size_t)points);
      for (int k = 0; k < nprob; k++) {
        double x = scratch[quantile_rank((size_t)points, prob[k]) - 1];
        repq[k][0] += x;
        repq[k][1] += x * x;
      }
    }
    gsl_sort(d, 1, ntot);
    for (int k = 0; k < nprob; k++) {
      long rank = quantile_rank(ntot, prob[k]);
      double rm = repq[k][0] / (double)reps;
      double rse = sqrt(fmax(0.0, (repq[k][1] - (double)reps * rm * rm) / (double)(reps - 1)) /
                        (double)reps);
      long l, u;
      order_statistic_ranks((unsigned)ntot, prob[k], CONFIDENCE, &l, &u);
      char lo[32] = "", hi[32] = "";
      if (l > 0)
        snprintf(lo, sizeof lo, "%.1f", d[l - 1]);
      if (u > 0)
        snprintf(hi, sizeof hi, "%.1f", d[u - 1]);
      printf("%s,%g,%.1f,%s,%s,%ld,%ld,%ld,%zu,%.1f\n", s.body[b].name, prob[k], d[rank - 1], lo,
             hi, rank, l, u, ntot, rse);
    }
  }
  free(scratch);
  for (int b = 0; b < nb; b++) {
    free(east[b]);
    free(north[b]);
  }
  free(sum);
  free(rp);
  free(res);
  free(smp);
  free(yp);
  free(y0);
  gsl_rng_free(rng);
  gsl_qrng_free(q);
  traj_integrator_destroy(it);
  traj_scenario_destroy(&s);
  return 0;
}
