/*
 * A recorded descent as a mission: a robust state fit over a window of
 * fixes (the deployment from the first ones, a track's velocity from the
 * last few), and the mission and sounding files for one light body falling
 * from the deployment to the surface below (docs/configuration.md,
 * "A recorded descent as a mission").  Pure: no DDS, no trajectory code.
 */
#ifndef FP_DESCENT_MISSION_H
#define FP_DESCENT_MISSION_H

#include <stddef.h>

#include "fp/descent_file.h"
#include "fp/mission.h"
#include "fp/wind.h"

/* A step between consecutive fixes faster than this (m/s, any component)
 * is no motion of a body under a canopy: it is left out of a fit. */
#define FP_DESCENT_MAX_STEP_MPS 150.0

/* A body's state fitted over a window of fixes. */
typedef struct fp_descent_state {
  double t_utc_s;                /* the reference time of the fit */
  double lat_deg, lon_deg, height_m;
  double ve_mps, vn_mps, vu_mps; /* east, north, up */
  int n_steps;                   /* steps in the window */
  int n_rejected;                /* of them, left out as outliers */
  size_t i_start;                /* the window's first fix */
} fp_descent_state_t;

/* The deployment's search (fp_descent_fit_deployment()): a fix is tried as
 * the first of the deployment only within this long after the descent's
 * first fix, and checked against the fixes this long after it. */
#define FP_DESCENT_DEPLOY_SEARCH_S 120.0
#define FP_DESCENT_DEPLOY_HORIZON_S 60.0
/* A later fix agrees with fix i when it lies within this of where the
 * track's median velocity carries fix i (m, plus m/s times the time
 * between: the swing, the GPS and the wind's change with height). */
#define FP_DESCENT_AGREE_M 100.0
#define FP_DESCENT_AGREE_MPS 5.0

/* Fit position and velocity at t_ref_utc_s from the fixes with times in
 * [t_from, t_to]: each step between consecutive fixes gives a velocity;
 * steps faster than FP_DESCENT_MAX_STEP_MPS, and those further than
 * max(2 m/s, 4 MAD-sigmas) from the componentwise median, are rejected;
 * so are stale steps (the horizontal position repeated exactly while the
 * height changes: a receiver holding its last position);
 * the velocity is the mean of the rest, and the position the median of
 * the fixes carried to t_ref along it, the repeated fixes left out (so a
 * wild first fix moves neither).
 * FP_ERR_MISSING (naming the descent and window) when fewer than two steps
 * remain. */
fp_status_t fp_descent_fit_state(const fp_descent_t *d, double t_from, double t_to,
                                 double t_ref_utc_s, fp_descent_state_t *out,
                                 fp_error_t *err);

/* A recorded descent's deployment: the state at its first fix that passes,
 * fitted (fp_descent_fit_state()) over the window_s after that fix.  A fix
 * i within FP_DESCENT_DEPLOY_SEARCH_S of the first passes when
 *  - it is not stale: its position is not the one of the fix before, and
 *    the fix after it has moved (a GPS not yet locked repeats its last
 *    position while the height falls);
 *  - the step to the next fix is a possible motion (no component faster
 *    than FP_DESCENT_MAX_STEP_MPS);
 *  - it agrees with the track after it: at least half of the fixes within
 *    FP_DESCENT_DEPLOY_HORIZON_S after it lie within FP_DESCENT_AGREE_M +
 *    FP_DESCENT_AGREE_MPS * dt of fix i carried along the median step
 *    velocity of that horizon (a track that relocates when the GPS locks, or
 *    a receiver extrapolating an old velocity, leaves the fixes before the
 *    jump behind; one wild later fix does not);
 *  - its step's horizontal velocity is one the window's fit keeps (within
 *    max(2 m/s, 4 MAD-sigmas) of the window's median: a sonde still
 *    carrying the aircraft's speed has not settled under its canopy).
 * A descent whose first fix passes gets exactly fp_descent_fit_state() over
 * its first window_s.  out->t_utc_s and out->i_start are the fix's time and
 * index.  FP_ERR_MISSING naming the descent, the first fix's line and what
 * failed when no fix within the search passes. */
fp_status_t fp_descent_fit_deployment(const fp_descent_t *d, double window_s,
                                      fp_descent_state_t *out, fp_error_t *err);

/* A recorded descent's track as a tracker would state it (fp_replay and
 * the hindcast use the same): the state at each fix fitted over the
 * FP_DESCENT_TRACK_WINDOW_S before it, with these 1-sigma per axis (GPS
 * position; velocity: the sonde's swing under its canopy). */
#define FP_DESCENT_TRACK_WINDOW_S 5.0
#define FP_DESCENT_TRACK_POS_SIGMA_M 5.0
#define FP_DESCENT_TRACK_VEL_SIGMA_MPS 1.0

/* The state at fix i over the track window (fp_descent_fit_state()). */
fp_status_t fp_descent_track_at(const fp_descent_t *d, size_t i, double window_s,
                                fp_descent_state_t *out, fp_error_t *err);

/* A state's velocity as speed, flight-path angle (above the horizontal)
 * and compass azimuth, the DeploymentEvent's and mission's terms. */
void fp_descent_state_motion(const fp_descent_state_t *s, double *speed_mps,
                             double *flight_path_deg, double *azimuth_deg);

/* What the mission of a recorded descent assumes; defaults from
 * fp_descent_mission_defaults() (docs/configuration.md). */
typedef struct fp_descent_mission_opts {
  double mass_kg;          /* 0.39: a Vaisala RD41 dropsonde */
  double cds_m2;           /* drag area; 0.064: 10 m/s at sea level */
  double fit_window_s;     /* 15: deployment fitted over 15 s from its start fix */
  double bin_m;            /* 50: the sounding's height bins */
  /* 3-sigma half-widths (mission file's `uncertainty`) */
  double position_m;       /* 30: horizontal and vertical */
  double speed_mps;        /* 3 */
  double flight_path_deg;  /* 10 */
  double azimuth_deg;      /* 20 */
  double drag_rel;         /* 0.30 */
  double density_rel;      /* 0.05 */
  double wind_speed_rel;   /* 0.20 */
  double wind_dir_deg;     /* 18 */
  /* the descent-rate factor's trend prior, d ln k / d ln rho (learning
   * only): 0, 0 (none; fp_wind_fit on the shared descents: 0.099, 3 sigma
   * 0.205) */
  double rate_trend, rate_trend_3sigma;
  bool learn;              /* true: learning from the track (--no-learn: false) */
  int samples;             /* 500 */
  mission_wind_model_t wind_model; /* paper; sounding: the fitted wind error */
} fp_descent_mission_opts_t;

fp_descent_mission_opts_t fp_descent_mission_defaults(void);

/* The mission file text for descent d with the sounding file `wind_file`
 * (written into the mission as it is: relative paths resolve against the
 * mission's directory), the deployment `dep` (from fp_descent_fit_state())
 * and the site at sea level below it.  *text is malloc'd (caller frees).
 * FP_ERR_RANGE when the fitted state is outside what a mission accepts
 * (speed 1..400 m/s, flight path -90..30 deg). */
fp_status_t fp_descent_mission_text(const fp_descent_t *d, const fp_descent_state_t *dep,
                                    const char *sounding_name, const char *wind_file,
                                    const fp_descent_mission_opts_t *o, char **text,
                                    fp_error_t *err);

/* Sounding file text (docs/configuration.md, "Wind sounding format"), five
 * columns when the profile has thermodynamics, a comment naming the source
 * and the header keys of its time and place (time_utc_s, lat_deg, lon_deg).  *text is malloc'd (caller frees). */
fp_status_t fp_descent_wind_text(const wind_profile_t *w, const char *source,
                                 const fp_descent_place_t *place, char **text,
                                 fp_error_t *err);

/* The latest descent in list[0..n) of d's platform and UTC day released
 * min_age_s..max_age_s before d (release: the first fix): its index, or -1. */
long fp_descent_predecessor(const fp_descent_t *d, const fp_descent_t *list, size_t n,
                            double min_age_s, double max_age_s);

#endif
