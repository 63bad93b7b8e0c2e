/* Samplers (see traj/sampler.h). */
#include "traj/sampler.h"

#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>

struct samp {
  mission_sampler_t kind;
  unsigned dim;
  gsl_qrng *q;
  gsl_rng *r;
  double shift[1229];
};

const char *samp_name(mission_sampler_t kind)
{
  switch (kind) {
  case MISSION_SAMPLER_HALTON: return "halton";
  case MISSION_SAMPLER_MC: return "mc";
  case MISSION_SAMPLER_RQMC: return "rqmc";
  }
  return "?";
}

samp_t *samp_create(mission_sampler_t kind, unsigned dim, unsigned long seed, fp_error_t *err)
{
  if (dim < 1 || dim > 1229) {
    fp_fail(err, FP_ERR_ARG, "sampler: dimension %u outside 1..1229", dim);
    return NULL;
  }
  samp_t *s = calloc(1, sizeof *s);
  if (!s) {
    fp_fail(err, FP_ERR_NOMEM, "sampler: out of memory");
    return NULL;
  }
  s->kind = kind;
  s->dim = dim;
  if (kind != MISSION_SAMPLER_MC)
    s->q = gsl_qrng_alloc(gsl_qrng_halton, dim);
  s->r = gsl_rng_alloc(gsl_rng_mt19937);
  if ((kind != MISSION_SAMPLER_MC && !s->q) || !s->r) {
    fp_fail(err, FP_ERR_NOMEM, "sampler: cannot allocate the GSL generators");
    samp_destroy(s);
    return NULL;
  }
  gsl_rng_set(s->r, seed);
  return s;
}

void samp_destroy(samp_t *s)
{
  if (!s)
    return;
  if (s->q)
    gsl_qrng_free(s->q);
  if (s->r)
    gsl_rng_free(s->r);
  free(s);
}

void samp_next_replicate(samp_t *s)
{
  if (s->kind != MISSION_SAMPLER_RQMC)
    return;
  gsl_qrng_init(s->q);
  for (unsigned k = 0; k < s->dim; k++)
    s->shift[k] = gsl_rng_uniform(s->r);
}

void samp_points(samp_t *s, size_t n, double *x)
{
  for (size_t i = 0; i < n; i++) {
    double *p = x + i * s->dim;
    if (s->kind == MISSION_SAMPLER_MC) {
      for (unsigned k = 0; k < s->dim; k++)
        p[k] = gsl_rng_uniform(s->r);
      continue;
    }
    gsl_qrng_get(s->q, p);
    if (s->kind == MISSION_SAMPLER_RQMC)
      for (unsigned k = 0; k < s->dim; k++) {
        double v = p[k] + s->shift[k];
        p[k] = v >= 1.0 ? v - 1.0 : v;
      }
  }
}
