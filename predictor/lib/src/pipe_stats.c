/*
 * Flight pipelines (traj/pipeline.h): the Koopman expectation, Zou 2024
 * eq. (16), E[g] = sum_i g^(i) f_0^(i) / sum_i f_0^(i), with weights
 * f_0 / q up to a common factor (q the samples' density: equal weights for
 * the default estimator, f_0 for the paper's box); the randomised
 * replicates' jackknife standard errors; the effective sample size.
 */
#include <math.h>
#include <stdint.h>

#include "pipe_internal.h"

/* Sums of eq. (16) over samples [a, b) that cross level j (j = SIZE_MAX:
 * landing): w = sum f0, and sum f0 g for g = east, north, time. */
static void koopman_sums(const pipe_t *p, const body_store_t *st, size_t a, size_t b,
                         size_t j, double sums[4])
{
  size_t L = p->n_levels;
  double sw = 0.0, se = 0.0, sn = 0.0, stt = 0.0;
  for (size_t i = a; i < b; i++) {
    double ti = j == SIZE_MAX ? st->land_t[i] : st->lev_t[i * L + j];
    if (isnan(ti))
      continue;
    double w = st->weight[i];
    double ei = j == SIZE_MAX ? st->land_e[i] : st->lev_e[i * L + j];
    double ni = j == SIZE_MAX ? st->land_n[i] : st->lev_n[i * L + j];
    sw += w;      /* eq. (16): denominator sum f_0^(i) */
    se += w * ei; /* eq. (16): numerator sum g^(i) f_0^(i) */
    sn += w * ni;
    stt += w * ti;
  }
  sums[0] = sw;
  sums[1] = se;
  sums[2] = sn;
  sums[3] = stt;
}

/* Zou 2024, eq. (16): E[g] = sum g f0 / sum f0 over samples [a, b). */
void pipe_koopman_mean(const pipe_t *p, const body_store_t *st, size_t a, size_t b,
                         size_t j, double *e, double *n, double *t, double *wsum)
{
  double s[4];
  koopman_sums(p, st, a, b, j, s);
  *wsum = s[0];
  *e = s[0] > 0 ? s[1] / s[0] : (double)NAN; /* eq. (16) */
  *n = s[0] > 0 ? s[2] / s[0] : (double)NAN;
  *t = s[0] > 0 ? s[3] / s[0] : (double)NAN;
}

/* Replicate r of `reps` over ns samples starts here: sizes differ by at
 * most one, so that every one of the N - 2 samples is used. */
size_t pipe_rep_start(size_t ns, int reps, int r)
{
  return ns * (size_t)r / (size_t)reps;
}

/* Eq. (16) over the sampled set.  With p->n_reps > 1 replicates (p->rep_off[],
 * each an independent randomisation), the estimate pools them (one ratio of sums:
 * averaging the replicates' own ratios would keep each small replicate's
 * ratio bias) and its standard error is the jackknife over replicates. */
void pipe_expectation(const pipe_t *p, const body_store_t *st, size_t j, double *const out[3],
                      double *const se[3], double *wsum)
{
  enum { MAXR = PIPE_MAX_REPLICATES };
  double tot[4] = { 0, 0, 0, 0 }, part[MAXR][4];
  int R = p->n_reps > MAXR ? MAXR : p->n_reps;
  for (int r = 0; r < R; r++) {
    koopman_sums(p, st, p->rep_off[r], p->rep_off[r + 1], j, part[r]);
    for (int k = 0; k < 4; k++)
      tot[k] += part[r][k];
  }
  *wsum = tot[0];
  for (int k = 0; k < 3; k++) {
    *out[k] = tot[0] > 0 ? tot[k + 1] / tot[0] : (double)NAN; /* eq. (16), pooled */
    *se[k] = (double)NAN;
  }
  if (R < 2 || !(tot[0] > 0))
    return;
  for (int k = 0; k < 3; k++) {
    double loo[MAXR], mean = 0.0, ss = 0.0;
    bool ok = true;
    for (int r = 0; r < R && ok; r++) {
      double w = tot[0] - part[r][0];
      ok = w > 0;
      loo[r] = ok ? (tot[k + 1] - part[r][k + 1]) / w : 0.0;
      mean += loo[r];
    }
    if (!ok)
      continue;
    mean /= R;
    for (int r = 0; r < R; r++)
      ss += (loo[r] - mean) * (loo[r] - mean);
    /* jackknife variance (R - 1)/R sum (loo_r - mean)^2 of the ratio (not the paper's) */
    *se[k] = sqrt((double)(R - 1) / R * ss);
  }
}

/* Kish's effective sample size (sum w)^2 / sum w^2 of the weighted sampled
 * set, per body of the computation (not the paper's: it measures how many
 * of the N - 2 samples eq. (16) really uses); and each body's weight sum,
 * eq. (16)'s denominator, for the levels' reach probabilities. */
void pipe_effective_samples(pipe_t *p, size_t ns)
{
  for (int b = 0; b < p->result.n_bodies; b++) {
    double w = 0.0, w2 = 0.0;
    for (size_t i = 0; p->run[b] && i < ns; i++) {
      w += p->st[b].weight[i];
      w2 += p->st[b].weight[i] * p->st[b].weight[i];
    }
    p->weight_sum[b] = w;
    p->result.body[b].effective_samples = w2 > 0.0 ? w * w / w2 : (double)NAN;
  }
}
