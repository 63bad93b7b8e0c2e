/*
 * A simulated tracked descent (traj/sim_descent.h): the off-model truth
 * integrated once at create, then its noisy 1 Hz fixes one by one.
 * Invariant: y holds 6 states per whole second 0 .. n - 1, NAN where the
 * body is not in the air; next is the second of the next fix to look at.
 */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "traj/descent.h"
#include "traj/sim_descent.h"
#include "traj/uncertainty.h"

struct sim_descent {
  sim_descent_opts_t opt;
  int n;        /* whole seconds 0 .. n - 1 */
  int next;     /* the next second to look at for a fix */
  double *y;    /* n * 6 truth states */
  gsl_rng *rng;
};

void sim_descent_destroy(sim_descent_t *sd)
{
  if (!sd)
    return;
  gsl_rng_free(sd->rng);
  free(sd->y);
  free(sd);
}

/* The truth into sd->y at the times t (n of them, t scratch). */
static fp_status_t integrate_truth(sim_descent_t *sd, const traj_scenario_t *s,
                                   const mission_t *m, double *t, fp_error_t *err)
{
  const int b = sd->opt.body, n = sd->n;
  unc_model_t u;
  unc_init(&u, m);
  double dev[MF_COUNT] = { 0 }, y0[6];
  dev[MF_DRAG_COEFF] = SIM_DESCENT_DRAG_DEV;
  dev[MF_WIND_SPEED] = SIM_DESCENT_WIND_SPEED_DEV;
  dev[MF_WIND_DIR] = SIM_DESCENT_WIND_DIR_DEG;
  traj_sample_t smp;
  unc_apply(&u, s, dev, y0, &smp);
  traj_integrator_t *it = traj_integrator_create(1, err);
  if (!it)
    return err ? err->code : FP_ERR_NOMEM;
  for (int k = 0; k < n; k++)
    t[k] = (double)k;
  traj_result_t res;
  traj_times_t tm = { (size_t)n, t, sd->y };
  /* the capsule from deployment; a part from its separation off it */
  fp_status_t rc = traj_integrate_ex(it, s, 0, 0.0, 1, y0, &smp, &res, NULL, &tm, err);
  if (rc == FP_OK && b > 0) {
    double ys[6], tf = s->body[b].t_first_s;
    memcpy(ys, res.sep_state[b - 1], sizeof ys);
    for (int k = 0; k < n; k++)
      t[k] = fmax(tf, (double)k);
    traj_sample_t sp = smp;
    sp.dmass_kg = 0.0; /* the mass factor is the capsule's */
    rc = traj_integrate_ex(it, s, b, tf, 1, ys, &sp, &res, NULL, &tm, err);
    for (int k = 0; rc == FP_OK && k < n; k++)
      if (!((double)k > tf))
        sd->y[6 * k] = (double)NAN;
  }
  traj_integrator_destroy(it);
  return rc;
}

sim_descent_t *sim_descent_create(const traj_scenario_t *s, const mission_t *m,
                                  const sim_descent_opts_t *opt, fp_error_t *err)
{
  if (!s || !m || !opt) {
    fp_fail(err, FP_ERR_ARG, "sim_descent_create: NULL argument");
    return NULL;
  }
  if (opt->body < 0 || opt->body >= s->n_bodies) {
    fp_fail(err, FP_ERR_ARG, "sim_descent_create: body %d: the scenario has %d", opt->body,
            s->n_bodies);
    return NULL;
  }
  if (opt->last_s < 1 || opt->last_s == INT_MAX) {
    fp_fail(err, FP_ERR_RANGE, "sim_descent_create: last_s %d: expected 1 or more",
            opt->last_s);
    return NULL;
  }
  if (!(opt->pos_sigma_m > 0.0 && isfinite(opt->pos_sigma_m)) ||
      !(opt->vel_sigma_mps > 0.0 && isfinite(opt->vel_sigma_mps))) {
    fp_fail(err, FP_ERR_RANGE, "sim_descent_create: sigmas %g m, %g m/s: expected finite "
            "and > 0", opt->pos_sigma_m, opt->vel_sigma_mps);
    return NULL;
  }
  sim_descent_t *sd = calloc(1, sizeof *sd);
  double *t = NULL;
  if (!sd)
    goto nomem;
  sd->opt = *opt;
  sd->n = opt->last_s + 1;
  sd->next = 1;
  sd->y = malloc((size_t)sd->n * 6 * sizeof *sd->y);
  t = malloc((size_t)sd->n * sizeof *t);
  sd->rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!sd->y || !t || !sd->rng)
    goto nomem;
  gsl_rng_set(sd->rng, opt->seed);
  if (integrate_truth(sd, s, m, t, err) != FP_OK) {
    free(t);
    sim_descent_destroy(sd);
    return NULL;
  }
  free(t);
  return sd;
nomem:
  free(t);
  sim_descent_destroy(sd);
  fp_fail(err, FP_ERR_NOMEM, "sim_descent_create: out of memory");
  return NULL;
}

bool sim_descent_next(sim_descent_t *sd, tracking_fix_t *f)
{
  while (sd->next < sd->n && isnan(sd->y[6 * sd->next]))
    sd->next++;
  if (sd->next >= sd->n)
    return false;
  const int k = sd->next++;
  *f = (tracking_fix_t){ .t_s = (double)k, .pos_sigma_m = sd->opt.pos_sigma_m,
                         .vel_sigma_mps = sd->opt.vel_sigma_mps };
  for (int j = 0; j < 6; j++)
    f->y[j] = sd->y[6 * k + j] +
              gsl_ran_gaussian(sd->rng, j < 3 ? sd->opt.pos_sigma_m : sd->opt.vel_sigma_mps);
  return true;
}
