/*
 * The hindcast's core (docs/model.md, "Real descents"): a recorded descent
 * predicted as a range would have predicted it, every step_s from its
 * first fix from its track so far, against its real splash point (its last
 * fix); beside it the two peers of issue 18 computed on the same fixes; and
 * the statistics over many descents.  No DDS, no files written: the CLI
 * (hindcast.c) reads the descents and writes CSV, table and plots.
 *
 * Invariant: every figure of a point comes from fixes at or before its
 * time and from the sounding (another, older descent); the splash point is
 * used only to score.
 */
#ifndef PREDICTOR_HINDCAST_CORE_H
#define PREDICTOR_HINDCAST_CORE_H

#include <stdbool.h>
#include <stddef.h>

#include "fp/descent_mission.h"
#include "fp/mission.h"
#include "traj/model.h"
#include "traj/pipeline.h"

/* The reported times before the splash; report 0 is the first fix. */
#define HC_N_REPORTS 5
extern const double hc_report_ttg_s[HC_N_REPORTS]; /* NAN (first fix), 600, 300, 120, 60 */

/* A sounding's age limits (issue 18, item 3): the latest descent of the
 * same platform and day released 2 to 60 min before. */
#define HC_SOUNDING_MIN_AGE_S 120.0
#define HC_SOUNDING_MAX_AGE_S 3600.0

typedef struct hc_opts {
  fp_descent_mission_opts_t mission;  /* the mission of each descent */
  double step_s;           /* 10: a prediction every step_s from the first fix */
  double track_window_s;   /* 5: a track's velocity fitted over its last 5 s */
  double pos_sigma_m;      /* 5: a track's position 1-sigma, each axis */
  double vel_sigma_mps;    /* 1: its velocity 1-sigma (the swing under the canopy) */
  int threads;             /* 2 */
} hc_opts_t;

hc_opts_t hc_defaults(void);

/* One prediction of one descent. */
typedef struct hc_point {
  double t_utc_s;          /* the newest fix it used */
  double time_to_go_s;     /* splash time - t_utc_s */
  double height_m;
  int report;              /* index into hc_report_ttg_s, or -1 (a step point) */
  double model_err_m;      /* expected landing point to the splash point */
  double model_err_east_m, model_err_north_m; /* its vector, the scenario's east, north */
  double model_time_err_s; /* expected landing time - splash time */
  int n_containment;
  double contain_r_m[MISSION_MAX_CONTAINMENT]; /* ground containment radii */
  bool held[MISSION_MAX_CONTAINMENT];          /* the splash point inside that circle */
  double envelope_r_m;
  bool envelope_held;
  double sondehub_err_m, sondehub_time_err_s;  /* NAN when it cannot be formed */
  double sondehub_err_east_m, sondehub_err_north_m; /* its vector, east, north at the splash */
  /* The paired diagnosis against SondeHub (docs/model.md, "Real descents"):
   * SondeHub's fall from the same fix with the model's expected fall time
   * (its sea-level rate scaled by the two times' ratio), with the model's
   * mean wind (the scenario's air, the mixed layer's mean in it, plus the
   * learned mean wind error), with both, and with the prior's mean wind
   * alone (the air without the learned error); the rate's oracle: the
   * real fall time (the splash's: scored only, never predicted from) with
   * the sounding's wind and with the model's mean wind; NAN with SondeHub's. */
  double sh_model_rate_err_m, sh_model_wind_err_m, sh_model_both_err_m;
  double sh_prior_wind_err_m, sh_true_rate_err_m, sh_model_wind_true_rate_err_m;
  double drift_err_m, drift_time_err_s;
} hc_point_t;

typedef struct hc_descent {
  char name[64], sounding[64];
  double splash_t_utc_s, splash_lat_deg, splash_lon_deg;
  int n_containment;
  double containment_p[MISSION_MAX_CONTAINMENT];
  size_t n;
  hc_point_t *pt;          /* n points in time order, owned */
} hc_descent_t;

/* The descent's model: its mission (fp_descent_mission_text() with `w` as
 * the sounding) loaded and validated into *m.  `sounding_name` names w. */
fp_status_t hc_mission(const fp_descent_t *d, const wind_profile_t *w,
                       const char *sounding_name, const hc_opts_t *o, mission_t *m,
                       fp_descent_state_t *dep, fp_error_t *err);

/* The peers at fix i of d with sounding w (issue 18): the landing point and
 * time.  SondeHub/Tawhiri: the descent rate over the last 10 s reduced to
 * sea level, v0 = |v_z| sqrt(rho(h) / 1.225), then v(h') = v0 sqrt(1.225 /
 * rho(h')) through the sounding's wind in 10 m steps to the surface.  Drift:
 * the last 10 s horizontal velocity times height over descent rate.
 * FP_ERR_RANGE when the fix has no fix 10 s before it or the body is not
 * descending. */
fp_status_t hc_peer_sondehub(const fp_descent_t *d, size_t i, const wind_profile_t *w,
                             double *lat_deg, double *lon_deg, double *t_land_utc_s,
                             fp_error_t *err);
fp_status_t hc_peer_drift(const fp_descent_t *d, size_t i, double *lat_deg, double *lon_deg,
                          double *t_land_utc_s, fp_error_t *err);

/* Evaluate descent d with sounding `snd` (another descent): every fix after
 * the first goes into a traj/tracking.h history as `predictor run` takes a
 * BodyTrack (the state fp_replay would send: fp_descent_track_at() with
 * o's sigmas), and each prediction is the request tracking_fill_request()
 * makes of it, the first fix's from the deployment; with the peers.  On success
 * out->pt is owned by the caller (hc_descent_free()). */
fp_status_t hc_evaluate(const fp_descent_t *d, const fp_descent_t *snd, const hc_opts_t *o,
                        hc_descent_t *out, fp_error_t *err);
void hc_descent_free(hc_descent_t *h);

/* A share with its 95 % Clopper-Pearson interval. */
typedef struct hc_share {
  int k, n;
  double share, lo, hi;
} hc_share_t;
hc_share_t hc_share(int k, int n);

/* The statistics of one reported time before the splash over descents. */
typedef struct hc_row {
  int n;                                   /* descents with that point */
  double model_med_m, model_p90_m;
  double time_med_s;                       /* median |landing-time error| */
  double sondehub_med_m, sondehub_p90_m, sondehub_time_med_s;
  int n_sondehub;
  double drift_med_m, drift_p90_m, drift_time_med_s;
  int n_drift;
  int n_containment;
  double containment_p[MISSION_MAX_CONTAINMENT];
  hc_share_t coverage[MISSION_MAX_CONTAINMENT];
  hc_share_t envelope;
} hc_row_t;

/* Rows for the HC_N_REPORTS reported times over h[0..n).  Medians are
 * the middle order statistic (mean of the two middle), p90 GSL's
 * quantile of the sorted data (linear between order statistics). */
fp_status_t hc_summarise(const hc_descent_t *h, size_t n, hc_row_t rows[HC_N_REPORTS],
                         fp_error_t *err);

#endif
