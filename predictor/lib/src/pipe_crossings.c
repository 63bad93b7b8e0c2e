/*
 * Flight pipelines (traj/pipeline.h), Zou 2024 section 2 step 3 per
 * altitude level: every trajectory's crossing of the level, the pipeline
 * radius (the circle about the eq. (16) expected position holding every
 * crossing) and safe time (the latest crossing), and beside them the
 * containment radii at stated probabilities with their distribution-free
 * intervals (docs/model.md, "Containment radii"; not the paper's); and
 * pipe_crossings(), a level's crossings for the callers.
 */
#include <math.h>
#include <stdint.h>

#include "pipe_internal.h"
#include "traj/circle.h"

/* Containment radii of a level from its crossings' sorted distances, and
 * the coverage radius at cover_p beside them. */
static void containment(pipe_level_scratch_t *ls, const pipe_request_t *rq, const double *pairs,
                        size_t k, double total, double n_eff, pipe_level_t *lv)
{
  enum { MQ = 3 * MISSION_MAX_CONTAINMENT + 1 };
  double q[MQ], r[MQ];
  size_t order[MQ], m = 0;
  /* n of the interval: Kish's effective size, = k for equal weights */
  long n = (long)floor(n_eff * (1.0 + 1e-9)); /* (not the paper's: docs/model.md) */
  int nc = rq->n_containment;
  lv->n_containment = nc;
  q[m++] = rq->coverage_probability;
  for (int c = 0; c < nc; c++) {
    double pc = rq->containment_p[c];
    struct rank_entry *re = &ls->rank[c][(size_t)n % PIPE_RANK_CACHE];
    if (re->n != n || re->p != pc) { /* calloc'd: p = 0 matches no probability */
      circle_quantile_ranks(n, pc, PIPE_CONTAINMENT_CONFIDENCE, &re->l, &re->u);
      re->n = n;
      re->p = pc;
    }
    long l = re->l, u = re->u;
    pipe_containment_t *o = &lv->containment[c];
    o->probability = pc;
    o->n_eff = n;
    o->no_lower = l < 1;
    o->no_upper = u < 1;
    /* the ranks as fractions of the n effective samples, on the weighted
     * distribution, never past p: for equal weights exactly the order
     * statistics X_(l), X_(u) (l <= ceil(n p) <= u there) */
    q[m++] = pc;
    q[m++] = o->no_lower ? 0.0 : fmin((double)l / (double)n, pc);
    q[m++] = o->no_upper ? 0.0 : fmax((double)u / (double)n, pc);
  }
  circle_sorted_quantiles(pairs, k, total, q, m, order, r);
  if (rq->method == MISSION_ESTIMATOR_F0 && rq->tail_fraction > 0.0) {
    /* The tail mixture's unequal weights: the importance-sampling interval
     * by test inversion (docs/model.md, "Tails"): the radii r at which
     * F(r) = p is not rejected, |F^(r) - p| <= z se_p(r), with F^ the
     * weighted CDF and se_p(r)^2 = sum_i w_i^2 (1[d_i <= r] - p)^2 / (sum w)^2
     * (Glynn 1996; p (1 - p) / n for equal weights).  One pass over the
     * sorted distances; a bound the crossings never reach cannot be formed. */
    static const double z = 1.959963984540054; /* Phi^-1(0.975): PIPE_CONTAINMENT_CONFIDENCE */
    double w2all = 0.0;
    for (size_t i = 0; i < k; i++)
      w2all += pairs[2 * i + 1] * pairs[2 * i + 1];
    lv->coverage_radius_m = r[0];
    for (int c = 0; c < nc; c++) {
      double pc = rq->containment_p[c], cw = 0.0, cw2 = 0.0;
      double lo = (double)NAN, hi = (double)NAN, tail_ess = 0.0;
      for (size_t i = 0; i < k && isnan(hi); i++) {
        double w = pairs[2 * i + 1];
        cw += w;
        cw2 += w * w;
        /* ties: judge a distance after its last sample */
        if (i + 1 < k && pairs[2 * (i + 1)] == pairs[2 * i])
          continue;
        double f = cw / total;
        double se = sqrt((1.0 - pc) * (1.0 - pc) * cw2 + pc * pc * (w2all - cw2)) / total;
        if (isnan(lo) && f >= pc - z * se)
          lo = pairs[2 * i];
        if (f > pc + z * se) {
          hi = pairs[2 * i];
          /* the samples beyond it, as an effective count (Kish) */
          double tw = total - cw, tw2 = w2all - cw2;
          tail_ess = tw2 > 0.0 ? tw * tw / tw2 : 0.0;
        }
      }
      pipe_containment_t *o = &lv->containment[c];
      o->radius_m = r[1 + 3 * c];
      /* a lower bound at the smallest distance is no bound */
      o->no_lower = isnan(lo) || lo <= pairs[0];
      /* the normal approximation needs samples on both sides of the
       * bound: with fewer than PIPE_TAIL_MIN_ESS effective samples beyond
       * it (at small N the largest distance itself passes the test, and
       * the largest of 60 samples lies below the 0.9973 quantile 85 % of
       * the time) the upper bound cannot be formed */
      o->no_upper = isnan(hi) || tail_ess < PIPE_TAIL_MIN_ESS;
      o->radius_lo_m = o->no_lower ? (double)NAN : fmin(lo, o->radius_m);
      o->radius_hi_m = o->no_upper ? (double)NAN : fmax(hi, o->radius_m);
    }
    return;
  }
  lv->coverage_radius_m = r[0];
  for (int c = 0; c < nc; c++) {
    pipe_containment_t *o = &lv->containment[c];
    o->radius_m = r[1 + 3 * c];
    o->radius_lo_m = o->no_lower ? (double)NAN : r[2 + 3 * c];
    o->radius_hi_m = o->no_upper ? (double)NAN : r[3 + 3 * c];
  }
}

void pipe_level_stats(pipe_t *p, pipe_level_scratch_t *ls, int b, size_t ntot,
                      const pipe_request_t *rq, pipe_level_t *lv, size_t j)
{
  const body_store_t *st = &p->st[b];
  size_t L = p->n_levels;
  double wsum, wall = p->weight_sum[b];
  pipe_expectation(p, st, j, /* eq. (16) at level j */
                   (double *const[3]){ &lv->east_m, &lv->north_m, &lv->expected_time_s },
                   (double *const[3]){ &lv->east_se_m, &lv->north_se_m, &lv->time_se_s }, &wsum);
  lv->h_agl_m = p->h[j];
  lv->fraction = wall > 0 ? wsum / wall : (double)NAN; /* eq. (16) of g = 1[reaches j] */
  size_t k = 0, k_sampled = 0;
  double safe = -INFINITY, early = INFINITY, rmax = 0.0;
  for (size_t i = 0; i < ntot; i++) {
    double t = st->lev_t[i * L + j];
    if (isnan(t))
      continue;
    double x = st->lev_e[i * L + j], y = st->lev_n[i * L + j];
    ls->px[k] = x;
    ls->py[k] = y;
    ls->pw[k] = st->weight[i];
    k++;
    k_sampled += i < p->n_sampled;
    safe = fmax(safe, t); /* section 2 step 3: safe time t_h = latest crossing */
    early = fmin(early, t);
    double ex = x - lv->east_m, ny = y - lv->north_m;
    if (!isnan(lv->east_m)) /* step 3: pipeline radius about the eq. (16) position */
      rmax = fmax(rmax, sqrt(ex * ex + ny * ny));
  }
  lv->n_crossing = (int)k;
  if (k > 0 && isnan(lv->east_m)) {
    /* Only the design's extreme schemes reach this level: centre on their
     * own eq. (16) mean so that the level still has a radius. */
    pipe_koopman_mean(p, st, 0, ntot, j, &lv->east_m, &lv->north_m, &lv->expected_time_s,
                      &wsum);
    rmax = 0.0;
    for (size_t i = 0; i < k; i++) {
      double ex = ls->px[i] - lv->east_m, ny = ls->py[i] - lv->north_m;
      rmax = fmax(rmax, sqrt(ex * ex + ny * ny));
    }
  }
  lv->passed_time_s = (double)NAN;
  lv->n_containment = 0;
  lv->containment_control = false;
  if (k == 0) {
    /* No trajectory here: above the tracked body it has passed this level,
     * at the latest when it was tracked below it; otherwise it never is
     * here.  Each state says so itself; the figures say nothing. */
    bool passed = p->unc_run.track && p->h[j] > p->track_h0_m;
    lv->state = passed ? PIPE_LEVEL_PASSED : PIPE_LEVEL_NOT_REACHED;
    if (passed)
      lv->passed_time_s = p->first_t0_s;
    lv->east_m = lv->north_m = lv->expected_time_s = (double)NAN;
    lv->radius_m = lv->safe_time_s = lv->earliest_time_s = (double)NAN;
    lv->mec_radius_m = lv->mec_east_m = lv->mec_north_m = lv->coverage_radius_m = (double)NAN;
    lv->fraction = 0.0;
    return;
  }
  lv->state = PIPE_LEVEL_REACHED;
  lv->radius_m = rmax;
  lv->safe_time_s = safe;
  lv->earliest_time_s = early;
  circle_min_enclosing(ls->px, ls->py, k, ls->iscratch, &lv->mec_east_m, &lv->mec_north_m,
                       &lv->mec_radius_m);
  double total = 0.0, w2 = 0.0;
  for (size_t i = 0; i < k; i++) {
    total += ls->pw[i];
    w2 += ls->pw[i] * ls->pw[i];
  }
  double n_eff = w2 > 0.0 ? total * total / w2 : 0.0;
  /* the control variate where every sampled trajectory reaches the level
   * (pipe_control.c), else the weighted quantiles alone, for which one
   * sort serves the coverage radius and the containment radii */
  if (k_sampled == p->n_sampled &&
      pipe_control_containment(p, ls, rq, k, lv->east_m, lv->north_m, n_eff, lv))
    return;
  total = circle_sorted_distances(ls->px, ls->py, ls->pw, k, lv->east_m, lv->north_m,
                                  ls->scratch);
  containment(ls, rq, ls->scratch, k, total, n_eff, lv);
}

size_t pipe_crossings(const pipe_t *p, int b, double h_agl_m, pipe_crossing_t *out,
                      size_t max)
{
  const body_store_t *st = &p->st[b];
  size_t L = p->n_levels, j = SIZE_MAX;
  if (b < 0 || b >= p->result.n_bodies || !p->run[b])
    return 0;
  for (size_t k = 0; k < L; k++)
    if (fabs(p->result.body[b].level[k].h_agl_m - h_agl_m) < 1e-6)
      j = k;
  double wsum = p->weight_sum[b];
  if (j == SIZE_MAX || !(wsum > 0.0))
    return 0;
  size_t n = 0;
  for (size_t i = 0; i < p->n_sampled && n < max; i++) {
    const double *t = st->lev_t + i * L;
    if (isnan(t[j]))
      continue;
    /* a trajectory that starts inside the band enters it at its start */
    double t_in = j + 1 < L && !isnan(t[j + 1]) ? t[j + 1] : t[j];
    double t_out = j > 0 && !isnan(t[j - 1]) ? t[j - 1] : t[j];
    out[n++] = (pipe_crossing_t){ t_in, t_out, st->lev_e[i * L + j], st->lev_n[i * L + j],
                                  st->weight[i] / wsum };
  }
  return n;
}
