/* Samplers (see traj/sampler.h). */
#include "traj/sampler.h"

#include <gsl/gsl_qrng.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>

#define SAMP_RQMC_MAX_DIM 64
#define SAMP_DIGITS 54 /* base-2 digits of a double; fewer are used for larger bases */

static const unsigned primes[SAMP_RQMC_MAX_DIM] = {
  2,   3,   5,   7,   11,  13,  17,  19,  23,  29,  31,  37,  41,  43,  47,  53,
  59,  61,  67,  71,  73,  79,  83,  89,  97,  101, 103, 107, 109, 113, 127, 131,
  137, 139, 149, 151, 157, 163, 167, 173, 179, 181, 191, 193, 197, 199, 211, 223,
  227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277, 281, 283, 293, 307, 311
};

struct samp {
  mission_sampler_t kind;
  unsigned dim;
  gsl_qrng *q;
  gsl_rng *r;
  unsigned long index;   /* rqmc: next Halton index of this replicate */
  /* rqmc: perm[k][j][d], a random permutation of the base-b digits for
   * dimension k and digit position j; new for every replicate */
  unsigned short (*perm)[SAMP_DIGITS][320];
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
  if (kind == MISSION_SAMPLER_RQMC && dim > SAMP_RQMC_MAX_DIM) {
    fp_fail(err, FP_ERR_ARG, "sampler: rqmc supports at most %d dimensions, not %u",
            SAMP_RQMC_MAX_DIM, dim);
    free(s);
    return NULL;
  }
  if (kind == MISSION_SAMPLER_HALTON)
    s->q = gsl_qrng_alloc(gsl_qrng_halton, dim);
  if (kind == MISSION_SAMPLER_RQMC)
    s->perm = malloc(dim * sizeof *s->perm);
  s->r = gsl_rng_alloc(gsl_rng_mt19937);
  if ((kind == MISSION_SAMPLER_HALTON && !s->q) || (kind == MISSION_SAMPLER_RQMC && !s->perm) ||
      !s->r) {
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
  free(s->perm);
  free(s);
}

void samp_next_replicate(samp_t *s)
{
  if (s->kind != MISSION_SAMPLER_RQMC)
    return;
  /* Fisher-Yates with GSL's generator: one permutation per dimension and
   * digit position, so every digit of every coordinate is scrambled. */
  for (unsigned k = 0; k < s->dim; k++) {
    unsigned b = primes[k];
    for (int j = 0; j < SAMP_DIGITS; j++) {
      unsigned short *p = s->perm[k][j];
      for (unsigned d = 0; d < b; d++)
        p[d] = (unsigned short)d;
      for (unsigned d = b - 1; d > 0; d--) {
        unsigned e = (unsigned)gsl_rng_uniform_int(s->r, d + 1);
        unsigned short t = p[d];
        p[d] = p[e];
        p[e] = t;
      }
    }
  }
  s->index = 1;
}

/* Scrambled radical inverse of i in base primes[k]: the digits of i, each
 * through its position's permutation, read after the radix point; the
 * permuted zeros beyond i's last digit continue the expansion to double
 * precision, which makes the point uniform over its elementary interval. */
static double scrambled_radical_inverse(const samp_t *s, unsigned k, unsigned long i)
{
  unsigned b = primes[k];
  double inv_b = 1.0 / (double)b, f = inv_b, x = 0.0;
  for (int j = 0; j < SAMP_DIGITS && f > 1e-17; j++) {
    unsigned d = (unsigned)(i % b);
    i /= b;
    x += (double)s->perm[k][j][d] * f;
    f *= inv_b;
  }
  return x < 1.0 ? x : 1.0 - 1e-16;
}

void samp_points(samp_t *s, size_t n, double *x)
{
  for (size_t i = 0; i < n; i++) {
    double *p = x + i * s->dim;
    if (s->kind == MISSION_SAMPLER_MC) {
      for (unsigned k = 0; k < s->dim; k++)
        p[k] = gsl_rng_uniform(s->r);
    } else if (s->kind == MISSION_SAMPLER_RQMC) {
      for (unsigned k = 0; k < s->dim; k++)
        p[k] = scrambled_radical_inverse(s, k, s->index);
      s->index++;
    } else {
      gsl_qrng_get(s->q, p);
    }
  }
}
