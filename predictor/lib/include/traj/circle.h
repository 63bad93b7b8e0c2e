/* Circles around sample positions: the smallest enclosing circle with a free
 * centre (Welzl's algorithm) and the weighted coverage radius. */
#ifndef TRAJ_CIRCLE_H
#define TRAJ_CIRCLE_H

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

#endif
