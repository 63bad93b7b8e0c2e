/*
 * Point sets in the unit cube for the pipeline's samples: the paper's Halton
 * sequence (GSL gsl_qrng_halton, first points, no skip or leap), plain
 * pseudo-random points (GSL mt19937, seeded), and randomised QMC: scrambled
 * Halton points, every digit of every coordinate passed through a random
 * permutation of its base's digits (one per dimension and digit position,
 * drawn anew for each replicate), whose replicates are independent unbiased
 * estimates and so give an error estimate.  GSL's generators have no
 * scrambling, so the scrambled radical inverse is written here.
 */
#ifndef TRAJ_SAMPLER_H
#define TRAJ_SAMPLER_H

#include <stddef.h>

#include "fp/mission.h"
#include "fp/status.h"

typedef struct samp samp_t;

/* NULL on failure (err filled).  dim 1..1229 (rqmc: 1..64). */
samp_t *samp_create(mission_sampler_t kind, unsigned dim, unsigned long seed, fp_error_t *err);
void samp_destroy(samp_t *s);

/* Write the next n points (n * dim coordinates, point-major) into x.  For
 * rqmc, each replicate is a fresh scrambling of the Halton points from index
 * 1: call samp_next_replicate() before each replicate's points. */
void samp_points(samp_t *s, size_t n, double *x);
void samp_next_replicate(samp_t *s);

const char *samp_name(mission_sampler_t kind);

#endif
