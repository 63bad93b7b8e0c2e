/* Circles around sample positions: the smallest enclosing circle with a free
 * centre (Welzl's algorithm) and the weighted coverage radius. */
#ifndef TRAJ_CIRCLE_H
#define TRAJ_CIRCLE_H

#include <stdbool.h>
#include <stddef.h>

/* Smallest circle holding every point (x[i], y[i]), i < n; exact (Welzl,
 * expected linear time; the points are visited in a fixed pseudo-random
 * order so the result is reproducible).  `scratch` has room for n indices. */
void circle_min_enclosing(const double *x, const double *y, size_t n, size_t *scratch,
                          double *cx, double *cy, double *r);

/* Smallest radius around (cx, cy) holding weighted fraction p of the points
 * (weights w, any positive scale).  `scratch` has room for 2 n doubles. */
double circle_coverage_radius(const double *x, const double *y, const double *w, size_t n,
                              double cx, double cy, double p, double *scratch);

/* The points' distances from (cx, cy) with their weights as pairs
 * (pairs[2 i] distance, pairs[2 i + 1] weight), sorted by distance; `pairs`
 * has room for 2 n doubles.  Returns the total weight. */
double circle_sorted_distances(const double *x, const double *y, const double *w, size_t n,
                               double cx, double cy, double *pairs);

/* The weighted q-quantile of sorted pairs (total weight `total`): the
 * smallest distance whose cumulative weight reaches q total; NAN for none. */
double circle_sorted_quantile(const double *pairs, size_t n, double total, double q);

/* circle_sorted_quantile() at each of q[0 .. m) (any order) into out[],
 * in one pass over the pairs; `order` has room for m indices. */
void circle_sorted_quantiles(const double *pairs, size_t n, double total, const double *q,
                             size_t m, size_t *order, double *out);

/*
 * Distribution-free ranks of a two-sided confidence-`conf` interval for the
 * p-quantile of n independent samples: with B ~ Binomial(n, p) the number of
 * samples below the quantile, [X_(l), X_(u)] covers it with probability
 * P(l <= B < u) >= conf, taking the largest l with P(B < l) <= (1 - conf) / 2
 * and the smallest u with P(B >= u) <= (1 - conf) / 2.  *l = 0 when even
 * X_(1) is too high ((1 - p)^n > (1 - conf) / 2), *u = 0 when even X_(n) is
 * too low (p^n > (1 - conf) / 2): too few samples in that tail.
 */
void circle_quantile_ranks(long n, double p, double conf, long *l, long *u);

/*
 * Containment radii with a control variate (docs/model.md, "Tails: a
 * control variate").  k samples: d[i] the distance, s[i] a surrogate's
 * distance of the same sample, w[i] its weight; m cheap points: sm[j] the
 * surrogate's distance, vm[j] its weight, estimating G(r) = P(S <= r).
 * The CDF of D is estimated as
 *   F^(r) = G^(r) + sum_i w_i (1[d_i <= r] - 1[s_i <= r]) / sum_i w_i,
 * with se(r)^2 the sum of the two terms' self-normalised variances, on nb
 * bins over the largest distance (interpolated linearly inside a bin).  For
 * each probability q[j], on the monotone rearrangement of F^ (F^ need not
 * be monotone): r[j] = the length of {r : F^(r) < q}; the interval by test
 * inversion on the rearranged bands, lo[j] = the length of {r : F^(r) +
 * z se(r) < q}, hi[j] = that of {r : F^(r) - z se(r) <= q}.  A bound is NAN
 * when it is not formed:
 * lo at zero, hi never reached or with fewer than min_beyond of the first
 * k_fit samples (those whose s is the surrogate's own) beyond it.  scratch: CIRCLE_CONTROL_SCRATCH(nb) doubles.  False (outputs
 * untouched) when a distance or weight is negative, NaN or infinite, or
 * the weights sum to nothing.
 */
#define CIRCLE_CONTROL_SCRATCH(nb) (7 * (size_t)(nb) + 3)
bool circle_control_quantiles(const double *d, const double *s, const double *w, size_t k,
                              const double *sm, const double *vm, size_t m, const double *q,
                              size_t nq, double z, size_t nb, size_t k_fit, size_t min_beyond,
                              double *scratch,
                              double *r, double *lo, double *hi);

#endif
