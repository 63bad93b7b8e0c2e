/* L12 orthogonal array and range analysis (see traj/odesign.h). */
#include "traj/odesign.h"

#include <math.h>

void od_l12(int a[OD_RUNS][OD_COLS])
{
  static const int gen[OD_COLS] = { 1, 1, -1, 1, 1, 1, -1, -1, -1, 1, -1 };
  for (int r = 0; r < OD_RUNS - 1; r++)
    for (int c = 0; c < OD_COLS; c++)
      a[r][c] = gen[(c + OD_COLS - r) % OD_COLS] > 0 ? 2 : 1;
  for (int c = 0; c < OD_COLS; c++)
    a[OD_RUNS - 1][c] = 1;
}

void od_range_analysis(const int a[OD_RUNS][OD_COLS], const double y[OD_RUNS],
                       double mean[OD_COLS][2], double range[OD_COLS], int best[OD_COLS])
{
  for (int c = 0; c < OD_COLS; c++) {
    double sum[2] = { 0.0, 0.0 };
    int n[2] = { 0, 0 };
    for (int r = 0; r < OD_RUNS; r++) {
      sum[a[r][c] - 1] += y[r];
      n[a[r][c] - 1]++;
    }
    mean[c][0] = sum[0] / n[0];
    mean[c][1] = sum[1] / n[1];
    range[c] = fabs(mean[c][1] - mean[c][0]);
    best[c] = mean[c][1] > mean[c][0] ? 2 : 1;
  }
}
