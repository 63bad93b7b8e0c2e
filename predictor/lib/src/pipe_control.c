/*
 * Containment radii with a control variate (docs/model.md, "Tails: a
 * control variate"; not the paper's).  At a level every sampled trajectory
 * reaches, the crossings' horizontal position is fitted by least squares as
 * linear in features of the standardised factors z: the factors, and the
 * wind's two factors times every factor (x ~ a + B phi(z)); the fit's
 * distance from the level's expected position c, s(z) = |a + B phi(z) - c|,
 * is known for any z without integrating, so its distribution G(r) =
 * P_f0(s <= r) is
 * estimated from PIPE_CONTROL_PER_SAMPLE cheap points per trajectory (at
 * least PIPE_CONTROL_MIN_POINTS) of the same mixture, and
 * only the fit's error is left to the N trajectories:
 *
 *   F^(r) = G^(r) + sum_i w_i (1[d_i <= r] - 1[s_i <= r]) / sum_i w_i
 *
 * (Hesterberg & Nelson 1998, control variates for probabilities; G^ an
 * independent estimate, so the two variances add).  d_i is the sample's
 * distance from c, w_i its eq. (16) weight.  F^ is unbiased whatever the
 * fit; a good fit makes the bracket rarely non-zero, so the tails rest on
 * the cheap points.  The radius is where the monotone rearrangement of F^
 * reaches p; the interval is the test inversion |F^(r) - p| <= z se(r), as
 * for the weighted quantile (pipe_crossings.c), on the rearranged bands,
 * with se(r)^2 the sum of the two parts (circle_control_quantiles).
 * Distances are binned (PIPE_CONTROL_BINS over the largest distance) and
 * F^ interpolated linearly inside a bin.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipe_internal.h"
#include "simd.h"
#include "traj/circle.h"
#include "traj/sampler.h"

static const double z95 = 1.959963984540054; /* Phi^-1(0.975): PIPE_CONTAINMENT_CONFIDENCE */

bool pipe_control_wanted(const pipe_request_t *rq)
{
  return rq->containment_control && rq->method == MISSION_ESTIMATOR_F0;
}

/* (pipe_internal.h) */
bool pipe_cholesky(double *a, int n)
{
  for (int j = 0; j < n; j++) {
    double d = a[j * n + j];
    for (int k = 0; k < j; k++)
      d -= a[j * n + k] * a[j * n + k];
    if (!(d > 1e-12 * (1.0 + fabs(a[j * n + j]))))
      return false;
    d = sqrt(d);
    a[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      double s = a[i * n + j];
      for (int k = 0; k < j; k++)
        s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / d;
    }
  }
  return true;
}

/* The regressors: every factor, and the products of the widened factors
 * (the wind's direction and speed, whose drift turns and scales with the
 * descent) with every factor, squares included. */
static void features_set(pipe_control_t *c, const unc_model_t *u, unsigned mask)
{
  int dim = u->dim, n = 0;
  for (int k = 0; k < dim; k++) {
    c->fa[n] = k;
    c->fb[n++] = -1;
  }
  for (int k = 0; k < dim; k++) {
    if (!(mask >> u->factor[k] & 1u))
      continue;
    for (int j = 0; j < dim; j++) {
      /* a product of two widened factors once */
      if (((mask >> u->factor[j] & 1u) && j < k) || n >= PIPE_CONTROL_MAX_FEATURES)
        continue;
      c->fa[n] = k;
      c->fb[n++] = j;
    }
  }
  c->nf = n;
}

/* Features of the standardised factors z (dim) into out[f * stride]. */
static void features_of(const pipe_control_t *c, const double *z, double *out, size_t stride)
{
  for (int f = 0; f < c->nf; f++)
    out[(size_t)f * stride] = c->fb[f] < 0 ? z[c->fa[f]] : z[c->fa[f]] * z[c->fb[f]];
}

/* The standardised factors z = dev / sigma of a sample's deviations. */
static void standardise(const unc_model_t *u, const double dev[MF_COUNT], double z[MF_COUNT])
{
  for (int k = 0; k < u->dim; k++) {
    int f = u->factor[k];
    z[k] = 3.0 * dev[f] / u->three_sigma[f];
  }
}

/* What the cheap points depend on: the seed, their number, the factors and
 * features, the mixture (zeroed first, so that keys compare bytewise). */
static void control_key(const pipe_t *p, const pipe_request_t *rq, size_t m,
                        struct pipe_control_key *k)
{
  bool mix = rq->tail_fraction > 0.0;
  memset(k, 0, sizeof *k);
  k->seed = rq->seed;
  k->m = m;
  k->dim = p->unc_run.dim;
  k->nf = p->cv.nf;
  memcpy(k->factor, p->unc_run.factor, sizeof k->factor);
  k->alpha = rq->tail_fraction;
  k->lambda = mix ? rq->tail_widen : 0.0;
  k->mask = rq->tail_factors; /* the features' and the mixture's */
}

/* The cheap points: PIPE_CONTROL_POINTS(ns) of the samples' own mixture, one
 * scrambled-Halton replicate seeded from the request's seed, standardised,
 * with their weights f_0 / q.  Kept while their key stays. */
static bool control_points(pipe_t *p, const pipe_request_t *rq, size_t ns)
{
  pipe_control_t *c = &p->cv;
  int dim = p->unc_run.dim;
  bool mix = rq->tail_fraction > 0.0;
  size_t M = PIPE_CONTROL_POINTS(ns);
  struct pipe_control_key key;
  control_key(p, rq, M, &key);
  if (c->m_valid && memcmp(&key, &c->key, sizeof key) == 0)
    return true;
  c->m_valid = false;
  fp_error_t err;
  /* its own stream: the samples' replicates use the seed itself */
  samp_t *sm = samp_create(MISSION_SAMPLER_RQMC, (unsigned)dim, rq->seed * 2654435761ul + 97ul,
                           &err);
  if (!sm)
    return false;
  samp_next_replicate(sm);
  size_t ng = mix ? (size_t)llround(rq->tail_fraction * (double)M) : 0;
  double al = (double)ng / (double)M, x[MF_COUNT];
  for (size_t m = 0; m < M; m++) {
    double dev[MF_COUNT], lr = 0.0;
    samp_points(sm, 1, x);
    if (m >= M - ng)
      lr = unc_sample_widened(&p->unc_run, rq->tail_widen, rq->tail_factors, x, dev);
    else {
      unc_from_unit_f0(&p->unc_run, x, dev);
      if (mix)
        lr = unc_log_widened_ratio(&p->unc_run, rq->tail_widen, rq->tail_factors, dev);
    }
    double z[MF_COUNT];
    standardise(&p->unc_run, dev, z);
    features_of(c, z, c->zm + m, M);
    c->vm[m] = mix ? 1.0 / ((1.0 - al) + al * exp(lr)) : 1.0;
  }
  samp_destroy(sm);
  c->m = M;
  c->key = key;
  c->m_valid = true;
  return true;
}

void pipe_control_warm(pipe_t *p, const pipe_request_t *rq, size_t ns)
{
  if (!pipe_control_wanted(rq) || p->unc_run.dim < 1)
    return;
  features_set(&p->cv, &p->unc_run, rq->tail_factors);
  (void)control_points(p, rq, ns);
}

void pipe_control_prepare(pipe_t *p, const pipe_request_t *rq, size_t ns)
{
  pipe_control_t *c = &p->cv;
  int dim = p->unc_run.dim;
  c->ready = false;
  if (!pipe_control_wanted(rq) || dim < 1)
    return;
  features_set(c, &p->unc_run, rq->tail_factors);
  int q = c->nf + 1;
  if (ns < (size_t)(8 * q) || !control_points(p, rq, ns))
    return;
  /* the sampled set's features, component-major */
  for (size_t i = 0; i < ns; i++) {
    double z[MF_COUNT];
    standardise(&p->unc_run, p->dev + i * MF_COUNT, z);
    features_of(c, z, c->zs + i, ns);
  }
  /* least squares with an intercept: P = (Z'Z)^-1 Z' (q x ns), so that a
   * level's coefficients are P x.  Z = [1 phi(z)]. */
  double a[(PIPE_CONTROL_MAX_FEATURES + 1) * (PIPE_CONTROL_MAX_FEATURES + 1)] = { 0 };
  for (int r = 0; r < q; r++)
    for (int s = 0; s <= r; s++) {
      double acc = 0.0;
      const double *zr = r ? c->zs + (size_t)(r - 1) * ns : NULL;
      const double *zc = s ? c->zs + (size_t)(s - 1) * ns : NULL;
      for (size_t i = 0; i < ns; i++)
        acc += (zr ? zr[i] : 1.0) * (zc ? zc[i] : 1.0);
      a[r * q + s] = a[s * q + r] = acc;
    }
  if (!pipe_cholesky(a, q))
    return;
  for (size_t i = 0; i < ns; i++) {
    double y[PIPE_CONTROL_MAX_FEATURES + 1];
    /* solve L L' y = z_i (z_i with its leading 1) */
    for (int r = 0; r < q; r++) {
      double s = r ? c->zs[(size_t)(r - 1) * ns + i] : 1.0;
      for (int k = 0; k < r; k++)
        s -= a[r * q + k] * y[k];
      y[r] = s / a[r * q + r];
    }
    for (int r = q - 1; r >= 0; r--) {
      double s = y[r];
      for (int k = r + 1; k < q; k++)
        s -= a[k * q + r] * y[k];
      y[r] = s / a[r * q + r];
    }
    for (int r = 0; r < q; r++)
      c->proj[i * (size_t)q + (size_t)r] = y[r];
  }
  c->ns = ns;
  c->ready = true;
}

/* The fit's coefficients P x of one level: proj sample-major (q per
 * sample), so that the inner loop runs over the coefficients. */
static TRAJ_SIMD void fit_coefficients(const double *restrict proj, size_t ns, int q,
                                       const double *restrict x, const double *restrict y,
                                       double *restrict ae, double *restrict an)
{
  for (int r = 0; r < q; r++)
    ae[r] = an[r] = 0.0;
  for (size_t i = 0; i < ns; i++) {
    const double *restrict pi = proj + i * (size_t)q;
    double xi = x[i], yi = y[i];
    for (int r = 0; r < q; r++) {
      ae[r] += pi[r] * xi;
      an[r] += pi[r] * yi;
    }
  }
}

/* The fit's distance |a + sum_r b_r x_r| (coefficients ae, an: intercept
 * first, then one per feature) of n points whose nf features lie at
 * feat[r * stride + i], into out; ue, un: PIPE_CONTROL_BLOCK scratch each. */
static TRAJ_SIMD void fit_distances(const double *feat, size_t stride, size_t n, int nf,
                                    const double *ae, const double *an, double *restrict ue,
                                    double *restrict un, double *restrict out)
{
  for (size_t i0 = 0; i0 < n; i0 += PIPE_CONTROL_BLOCK) {
    size_t m = n - i0 < PIPE_CONTROL_BLOCK ? n - i0 : PIPE_CONTROL_BLOCK;
    for (size_t i = 0; i < m; i++) {
      ue[i] = ae[0];
      un[i] = an[0];
    }
    for (int r = 1; r <= nf; r++) {
      const double *restrict z = feat + (size_t)(r - 1) * stride + i0;
      double be = ae[r], bn = an[r];
      for (size_t i = 0; i < m; i++) {
        ue[i] += be * z[i];
        un[i] += bn * z[i];
      }
    }
    for (size_t i = 0; i < m; i++)
      out[i0 + i] = sqrt(ue[i] * ue[i] + un[i] * un[i]);
  }
}

bool pipe_control_containment(pipe_t *p, pipe_level_scratch_t *ls, const pipe_request_t *rq,
                              size_t k, double ce, double cn, double n_eff, pipe_level_t *lv)
{
  const pipe_control_t *c = &p->cv;
  size_t ns = c->ns, M = c->m;
  int dim = c->nf;
  if (!c->ready || k < ns)
    return false;
  /* the fit x ~ a + B phi(z) of this level (samples [0, ns) are the sampled set,
   * in order: the caller checked that every one crosses) */
  double ae[PIPE_CONTROL_MAX_FEATURES + 1], an[PIPE_CONTROL_MAX_FEATURES + 1];
  fit_coefficients(c->proj, ns, dim + 1, ls->px, ls->py, ae, an);
  ae[0] -= ce;
  an[0] -= cn;
  /* the surrogate distance of every sample and of every cheap point */
  struct pipe_control_scratch *cs = &ls->cv;
  double *ue = cs->ue, *un = cs->un;
  fit_distances(c->zs, ns, ns, dim, ae, an, ue, un, cs->s);
  for (size_t i = 0; i < k; i++) {
    double dx = ls->px[i] - ce, dy = ls->py[i] - cn;
    cs->d[i] = sqrt(dx * dx + dy * dy);
    /* the design's schemes (after the sampled set) have no fit: their
     * distance stands for itself, and their weight is negligible */
    if (i >= ns)
      cs->s[i] = cs->d[i];
  }
  double *me = cs->me;
  fit_distances(c->zm, M, M, dim, ae, an, ue, un, me);
  /* the coverage radius's probability first, then the containment's */
  enum { MQ = MISSION_MAX_CONTAINMENT + 1 };
  double q[MQ], r[MQ], lo[MQ], hi[MQ];
  int nc = rq->n_containment;
  q[0] = rq->coverage_probability;
  for (int j = 0; j < nc; j++)
    q[1 + j] = rq->containment_p[j];
  if (!circle_control_quantiles(cs->d, cs->s, ls->pw, k, me, c->vm, M, q, (size_t)nc + 1, z95,
                                PIPE_CONTROL_BINS, ns, PIPE_CONTROL_MIN_BEYOND, cs->bins, r, lo, hi))
    return false;
  /* a radius beyond every trajectory and the design's corners (the
   * envelope) would rest on the fit's extrapolation alone: the weighted
   * quantile serves that level instead */
  for (int j = 0; j <= nc; j++)
    if (!(r[j] <= lv->radius_m))
      return false;
  lv->coverage_radius_m = r[0];
  lv->n_containment = nc;
  for (int j = 0; j < nc; j++) {
    pipe_containment_t *o = &lv->containment[j];
    o->probability = q[1 + j];
    o->n_eff = (long)floor(n_eff * (1.0 + 1e-9));
    o->radius_m = r[1 + j];
    o->no_lower = isnan(lo[1 + j]);
    o->no_upper = isnan(hi[1 + j]);
    o->radius_lo_m = o->no_lower ? (double)NAN : fmin(lo[1 + j], o->radius_m);
    o->radius_hi_m = o->no_upper ? (double)NAN : fmax(hi[1 + j], o->radius_m);
  }
  lv->containment_control = true;
  return true;
}
