/* Nominal descent of every body (see traj/nominal.h). */
#include "traj/nominal.h"
#include "fp/text.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

size_t traj_km_levels(const traj_scenario_t *s, double *h_agl_m, size_t max)
{
  double top = traj_height_agl(s, s->y0);
  size_t n = 0;
  for (double h = 1000.0; h < top && n < max; h += 1000.0)
    h_agl_m[n++] = h;
  return n;
}

fp_status_t traj_run_nominal(traj_integrator_t *it, const traj_scenario_t *s,
                             const double *h_agl_m, size_t n_levels, traj_nominal_t *out,
                             fp_error_t *err)
{
  if (n_levels > TRAJ_NOMINAL_MAX_LEVELS)
    return fp_fail(err, FP_ERR_ARG, "traj_run_nominal: %zu levels, at most %d", n_levels,
                   TRAJ_NOMINAL_MAX_LEVELS);
  out->n_bodies = s->n_bodies;
  traj_result_t capsule;
  for (int b = 0; b < s->n_bodies; b++) {
    traj_nominal_body_t *nb = &out->body[b];
    fp_strcpy(nb->name, sizeof nb->name, s->body[b].name);
    nb->n_levels = n_levels;
    if (n_levels > 0)
      memcpy(nb->h_agl_m, h_agl_m, n_levels * sizeof *h_agl_m);
    traj_levels_t lv = { n_levels, nb->h_agl_m, nb->t_s, nb->east_m, nb->north_m };
    const double *y0 = s->y0;
    double t0 = 0.0;
    if (b > 0) {
      y0 = capsule.sep_state[s->body[b].part_index];
      t0 = s->body[b].t_first_s;
      if (isnan(y0[0]))
        return fp_fail(err, FP_ERR_ARG, "%s: the capsule landed before %s separated at "
                       "%g s", s->body[b].name, s->body[b].name, t0);
    }
    fp_status_t rc = traj_integrate(it, s, b, t0, 1, y0, NULL, &nb->res,
                                    n_levels > 0 ? &lv : NULL, err);
    if (rc != FP_OK)
      return rc;
    nb->stats = traj_integrator_stats(it);
    if (b == 0)
      capsule = nb->res;
  }
  return FP_OK;
}
