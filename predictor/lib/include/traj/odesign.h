/*
 * Orthogonal design of Zou 2024 step 2: the L12(2^11) array and its range
 * analysis.
 */
#ifndef TRAJ_ODESIGN_H
#define TRAJ_ODESIGN_H

#define OD_RUNS 12
#define OD_COLS 11

/* The L12(2^11) array with levels 1 and 2, built as the Plackett-Burman
 * design of 12 runs: cyclic shifts of (+ + - + + + - - - + -) and a row of
 * all minus (- -> level 1, + -> level 2). */
void od_l12(int a[OD_RUNS][OD_COLS]);

/*
 * Range analysis of indicator values y[run]: mean[c][l] is the mean of y
 * over the runs with column c at level l + 1, range[c] = |mean[c][1] -
 * mean[c][0]|, best[c] the level (1 or 2) with the larger mean, i.e. the
 * level combination that maximises an additive indicator.
 */
void od_range_analysis(const int a[OD_RUNS][OD_COLS], const double y[OD_RUNS],
                       double mean[OD_COLS][2], double range[OD_COLS], int best[OD_COLS]);

#endif
