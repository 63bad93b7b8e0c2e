/*
 * The descent-rate factor's trend in ln rho on recorded descents (see
 * wind_fit.h, wf_rate_fit()).
 */
#include "wind_fit.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fp/descent_mission.h"
#include "fp/text.h"

/* One descent's windows: slope of y on x by least squares; its profile
 * offsets (y and x minus their means below 500 m) per 1 km bin into
 * sums.  false when it has too few windows or too little span. */
static bool descent_slope(const fp_descent_t *d, double *slope, double by[WF_RATE_BINS],
                          double bx[WF_RATE_BINS], size_t bn[WF_RATE_BINS])
{
  fp_descent_mission_opts_t o = fp_descent_mission_defaults();
  fp_descent_state_t st;
  size_t i0 = 0;
  if (fp_descent_fit_deployment(d, o.fit_window_s, &st, NULL) == FP_OK)
    i0 = st.i_start;
  double t0 = d->fix[i0].t_utc_s + WF_RATE_SETTLE_S;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, xmin = INFINITY, xmax = -INFINITY;
  double low_y = 0, low_x = 0;
  size_t nw = 0, nlow = 0;
  double wy[2048], wx[2048], wh[2048];
  size_t i = i0;
  while (i < d->n && d->fix[i].t_utc_s < t0)
    i++;
  while (i + 1 < d->n && nw < 2048) {
    const fp_descent_fix_t *a = &d->fix[i];
    size_t j = i + 1;
    while (j < d->n && d->fix[j].t_utc_s - a->t_utc_s < WF_RATE_WINDOW_S)
      j++;
    if (j >= d->n)
      break;
    const fp_descent_fix_t *b = &d->fix[j];
    i = j;
    double T = b->t_utc_s - a->t_utc_s, v = (a->height_m - b->height_m) / T;
    if (T > 3.0 * WF_RATE_WINDOW_S || !(v > 2.0) || !(a->pressure_pa > 0.0) ||
        !(b->pressure_pa > 0.0) || !(a->temperature_k > 0.0) || !(b->temperature_k > 0.0))
      continue;
    double x = 0.5 * (log(a->pressure_pa / a->temperature_k) +
                      log(b->pressure_pa / b->temperature_k));
    double y = -2.0 * log(v) - x;
    wy[nw] = y;
    wx[nw] = x;
    wh[nw] = 0.5 * (a->height_m + b->height_m);
    nw++;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    xmin = fmin(xmin, x);
    xmax = fmax(xmax, x);
    if (wh[nw - 1] < 500.0) {
      low_y += y;
      low_x += x;
      nlow++;
    }
  }
  if (nw < WF_RATE_MIN_WINDOWS || xmax - xmin < WF_RATE_MIN_SPAN)
    return false;
  double nn = (double)nw, den = sxx - sx * sx / nn;
  *slope = (sxy - sx * sy / nn) / den;
  if (nlow > 0) {
    low_y /= (double)nlow;
    low_x /= (double)nlow;
    for (size_t k = 0; k < nw; k++) {
      int bi = (int)floor(wh[k] / 1000.0);
      if (bi < 0 || bi >= WF_RATE_BINS)
        continue;
      by[bi] += wy[k] - low_y;
      bx[bi] += wx[k] - low_x;
      bn[bi]++;
    }
  }
  return true;
}

void wf_rate_fit(const fp_descent_t *d, size_t n, wf_rate_fit_t *out)
{
  memset(out, 0, sizeof *out);
  double sum_f[WF_MAX_FLIGHTS] = { 0 }, sq_f[WF_MAX_FLIGHTS] = { 0 };
  double s = 0, s2 = 0;
  /* the descents' slopes and flights; per bin, each descent's mean offset */
  double bsum[WF_RATE_BINS] = { 0 }, bsq[WF_RATE_BINS] = { 0 }, bxs[WF_RATE_BINS] = { 0 };
  enum { MAXD = 4096 };
  static double slope[MAXD];
  static int flight[MAXD];
  size_t nd = 0;
  for (size_t i = 0; i < n && nd < MAXD; i++) {
    double by[WF_RATE_BINS] = { 0 }, bx[WF_RATE_BINS] = { 0 }, b;
    size_t bn[WF_RATE_BINS] = { 0 };
    if (!descent_slope(&d[i], &b, by, bx, bn))
      continue;
    char f[32];
    wf_flight_of(d[i].name, f);
    int k = 0;
    while (k < out->n_flights && strcmp(out->flight_name[k], f) != 0)
      k++;
    if (k == out->n_flights) {
      if (k == WF_MAX_FLIGHTS)
        continue;
      fp_strcpy(out->flight_name[k], sizeof out->flight_name[k], f);
      out->n_flights++;
    }
    slope[nd] = b;
    flight[nd] = k;
    nd++;
    sum_f[k] += b;
    sq_f[k] += b * b;
    out->flight_n[k]++;
    s += b;
    s2 += b * b;
    for (int q = 0; q < WF_RATE_BINS; q++)
      if (bn[q] > 0) {
        double m = by[q] / (double)bn[q];
        bsum[q] += m;
        bsq[q] += m * m;
        bxs[q] += bx[q] / (double)bn[q];
        out->bin_n[q]++;
      }
  }
  out->n_descents = nd;
  if (nd == 0)
    return;
  double N = (double)nd;
  out->slope_mean = s / N;
  out->slope_sd = nd > 1 ? sqrt(fmax(0.0, (s2 - s * s / N) / (N - 1.0))) : 0.0;
  double r2 = 0.0;
  size_t nr = 0;
  for (int k = 0; k < out->n_flights; k++) {
    out->flight_mean[k] = sum_f[k] / (double)out->flight_n[k];
    double rest = N - (double)out->flight_n[k];
    out->flight_heldout_mean[k] = rest > 0 ? (s - sum_f[k]) / rest : out->slope_mean;
    double m = out->flight_heldout_mean[k], rk = 0.0;
    for (size_t i = 0; i < nd; i++)
      if (flight[i] == k)
        rk += (slope[i] - m) * (slope[i] - m);
    out->flight_heldout_rms[k] = sqrt(rk / (double)out->flight_n[k]);
    r2 += rk;
    nr += out->flight_n[k];
  }
  out->heldout_rms = sqrt(r2 / (double)nr);
  for (int q = 0; q < WF_RATE_BINS; q++)
    if (out->bin_n[q] > 0) {
      double bn = (double)out->bin_n[q];
      out->bin_dy[q] = bsum[q] / bn;
      out->bin_dx[q] = bxs[q] / bn;
      out->bin_sd[q] = bn > 1 ? sqrt(fmax(0.0, (bsq[q] - bsum[q] * bsum[q] / bn) / (bn - 1.0)))
                              : 0.0;
    }
}
