/*
 * Mission configuration: everything that describes one recovery (bodies,
 * drag models, stage sequence, deployment state, site, wind, physics options
 * and integrator settings), read from a libconfig file and validated.
 *
 * Invariant of a mission_t returned by mission_load_*(): every value is
 * finite and within the documented range (docs/configuration.md), stages are
 * in time order and do not overlap, part names are unique, and `wind` holds
 * a validated sounding.  Plain data: copy it freely.
 */
#ifndef FP_MISSION_H
#define FP_MISSION_H

#include <stdbool.h>

#include "fp/status.h"
#include "fp/wind.h"

#define MISSION_NAME_LEN 48
#define MISSION_MAX_STAGES 8
#define MISSION_MAX_PARTS 4
#define MISSION_PATH_LEN 512
/* Altitude levels of a pipeline (= fp::MAX_PIPELINE_LEVELS): a mission whose
 * pipeline.level_step_m would need more is rejected, never cut. */
#define MISSION_MAX_LEVELS 512
#define MISSION_MAX_CONTAINMENT 8 /* pipeline.containment_probabilities entries */

/* One canopy stage on the capsule: its drag area grows from the previous
 * stage's (same canopy) or 0 (new canopy) at start_s to cds_m2 at
 * inflated_s, by eq. (5) with `exponent`.  A new canopy replaces the old one. */
typedef struct mission_stage {
  char canopy[MISSION_NAME_LEN];
  double start_s;         /* t_f1, s after the deployment command */
  double inflated_s;      /* t_f */
  double cds_m2;          /* (C_d S)_2 */
  double exponent;        /* n of eq. (5) */
  double d0_m;            /* nominal diameter D_0 of eq. (6) */
  double added_mass_coeff;/* K_a of eq. (6) */
} mission_stage_t;

/* A part that separates from the capsule and then falls on its own. */
typedef struct mission_part {
  char name[MISSION_NAME_LEN];
  double mass_kg;
  double cds_m2;          /* drag area after separation */
  double separation_s;
  double d0_m;            /* 0 for no canopy (no added mass) */
  double added_mass_coeff;
} mission_part_t;

typedef enum mission_added_mass_form {
  MISSION_ADDED_MASS_CONSISTENT, /* (m + m_a) a = D + m g */
  MISSION_ADDED_MASS_PRINTED     /* eq. (4) as printed: a = D/(m + m_a) + g */
} mission_added_mass_form_t;

typedef enum mission_method {
  MISSION_METHOD_DORMAND_PRINCE,   /* ARKODE ERKStep, Dormand-Prince 5(4), 7 stages */
  MISSION_METHOD_BOGACKI_SHAMPINE  /* ARKODE ERKStep, Bogacki-Shampine 3(2), 4 stages */
} mission_method_t;

/* The eleven uncertain factors of Zou 2024 section 2.2, in Table 3 order. */
typedef enum mission_factor {
  MF_ALTITUDE, MF_LONGITUDE, MF_LATITUDE, MF_SPEED, MF_FLIGHT_PATH, MF_AZIMUTH,
  MF_MASS, MF_DRAG_COEFF, MF_DENSITY, MF_WIND_DIR, MF_WIND_SPEED, MF_COUNT
} mission_factor_t;

typedef enum mission_sampler {
  MISSION_SAMPLER_HALTON, /* the paper's: Halton points in the box, weights f_0 */
  MISSION_SAMPLER_MC,     /* pseudo-random points in the box, weights f_0 */
  MISSION_SAMPLER_RQMC    /* replicates of Halton points with random digit scrambling */
} mission_sampler_t;

/* How the points of the unit cube become samples of f_0 (docs/model.md). */
typedef enum mission_estimator {
  MISSION_ESTIMATOR_F0,   /* each coordinate through its factor's inverse truncated-normal
                             CDF: distributed as f_0, equal weights (the default) */
  MISSION_ESTIMATOR_PAPER /* the paper's: uniform in the +-3 sigma box, weights f_0 */
} mission_estimator_t;

/* Which pipeline radius the safety monitor and route planner decide on
 * (docs/topics.md, "The decision"). */
typedef enum mission_decision_pipeline {
  MISSION_DECISION_ENVELOPE,    /* the paper's: holding every trajectory (the default) */
  MISSION_DECISION_CONTAINMENT  /* the upper confidence bound of the containment radius at
                                   decision.probability */
} mission_decision_pipeline_t;

/* The mission's key on the bus (DeploymentEvent.mission): fits fp::NAME_LEN. */
#define MISSION_KEY_LEN 33

/* What the two wind factors mean (docs/configuration.md, uncertainty.wind_model). */
typedef enum mission_wind_model {
  MISSION_WIND_PAPER,   /* the paper's: the profile rotated (psi_w) and scaled (V_w) */
  MISSION_WIND_SOUNDING /* additive east and north errors, sigma from the sounding's age,
                           distance and height (fp/wind_error.h) */
} mission_wind_model_t;

typedef struct mission {
  char name[128];
  char key[MISSION_KEY_LEN];         /* DeploymentEvent.mission it accepts ("key") */
  char source[MISSION_PATH_LEN];     /* file it came from, or "builtin:NAME" */
  struct {
    char name[MISSION_NAME_LEN];
    double latitude_deg, longitude_deg, altitude_m;
  } site;
  struct {
    double latitude_deg, longitude_deg, altitude_m; /* geodetic, above the ellipsoid */
    double speed_mps;        /* Earth-relative */
    double flight_path_deg;  /* gamma, positive above the horizontal */
    double azimuth_deg;      /* compass: clockwise from north; paper psi = 90 - azimuth */
    double t_utc_s;          /* when (UTC s since 1970); NAN: not stated */
  } deployment;
  struct {
    char name[MISSION_NAME_LEN];
    double mass_kg;          /* capsule with its main chute */
    double cds_m2;           /* the capsule body's own drag area, in every stage */
  } capsule;
  int n_stages;
  mission_stage_t stage[MISSION_MAX_STAGES];
  int n_parts;
  mission_part_t part[MISSION_MAX_PARTS];
  struct {
    bool earth_rotation;
    mission_added_mass_form_t added_mass_form;
  } model;
  struct {
    mission_method_t method;
    double rtol;
    double atol_pos_m, atol_vel_mps;
    int max_steps;           /* per trajectory */
    double max_descent_s;    /* a body not landed by then is an error */
  } integrator;
  /* 3-sigma half-widths of the factors (normal, truncated at 3 sigma); 0
   * makes a factor certain.  Units: m, deg, deg, m/s, deg, deg, kg, relative,
   * relative, deg (rotation of the whole wind profile), relative. */
  double three_sigma[MF_COUNT];
  /* sounding: the two wind factors become standard-normal east and north
   * wind errors (truncated at 3), scaled by the wind-error model's sigma;
   * their three_sigma keys are then unused.  Needs the deployment's time and
   * the sounding's time and place. */
  mission_wind_model_t wind_model;
  /* The descent-rate factor's trend in height, a prior of the learning from
   * the track only (docs/model.md, "The descent-rate factor's trend"):
   * ln k(h) = level + b ln(rho(h) / rho(site)), b normal with this mean and
   * 3 sigma; 0 and 0 (the default): no trend, the factor one level. */
  double rate_trend, rate_trend_3sigma;
  /* Learning from the track (docs/model.md, "Learning from the track"):
   * true (the default) lets a body's tracked history update the factors it
   * reveals; false re-predicts from the newest (smoothed) state only, with
   * the prior's spread, and states nothing learned.  `--no-learn` of
   * `predictor run`, `hindcast` and `mission-from-descent` sets it. */
  bool learn;
  struct {
    double level_step_m;      /* altitude grid above the site */
    int samples;              /* N of the paper (N - 2 sampled + 2 OD schemes) */
    mission_sampler_t sampler;
    mission_estimator_t method; /* "f0" (default) or "paper" */
    int seed;                 /* for mc and rqmc */
    int rqmc_replicates;      /* independent scramblings for the error estimate */
    double coverage_probability;
    /* containment radii per level: each in (0, 1), strictly ascending */
    double containment_p[MISSION_MAX_CONTAINMENT];
    int n_containment;
    int threads;
    /* Adaptive sample size (docs/model.md, "Adaptive sample size"): with
     * target_rel_ci set (finite), sampling goes on in randomised batches
     * until the target_probability containment radius's relative
     * half-width at the ground and the working altitude is at most
     * target_rel_ci, time_budget_s (NAN: none) runs out, or max_samples is
     * reached.  NAN: unset; set values are checked: rel_ci in (0, 1],
     * budget in (0, 86400], probability in (0, 1). */
    double target_rel_ci;
    double target_probability;
    double time_budget_s;
    /* the tails' defensive mixture (docs/model.md, "Tails"): a fraction of
     * the points from f_0 widened tail_widen times; 0: none */
    double tail_fraction;
    double tail_widen;
    /* containment radii with a control variate (method f0), else the
     * weighted quantiles alone */
    bool containment_control;
    int max_samples;          /* the adaptive N's ceiling, >= samples; 0: automatic
                                 (offline 20000, run what FlightPipeline holds) */
  } pipeline;
  /* The search-route study (Zou 2024 section 3) at the helicopters' working
   * altitude; the predictor also publishes every part's sample crossings of
   * that altitude for the route planner's sample-based risk. */
  struct {
    double working_h_agl_m;   /* a multiple of pipeline.level_step_m */
    double speed_kmh;         /* helicopter ground speed */
    double step_deg;          /* direction step of the candidate start points */
    double separation_m;      /* "near": horizontal distance to a part */
    double keep_margin_s;     /* a published route is replaced by one arriving this much earlier */
  } route;
  struct {
    mission_decision_pipeline_t pipeline;
    double probability;       /* CONTAINMENT: one of pipeline.containment_p */
    /* an AT RISK verdict is released (safe by distance) only beyond
     * max(release_margin_fraction * radius, release_margin_min_m) outside */
    double release_margin_fraction;
    double release_margin_min_m;
  } decision;
  char wind_file[MISSION_PATH_LEN]; /* as resolved (path or builtin:NAME) */
  wind_profile_t wind;
} mission_t;

/* Load and validate a mission file; the wind file is resolved relative to
 * the mission file's directory.  On error *m is unchanged. */
fp_status_t mission_load_file(const char *path, mission_t *m, fp_error_t *err);

/* Load the mission embedded in the executables at build time (the default,
 * deploy/missions/change5-default.cfg, with its wind file). */
fp_status_t mission_load_builtin(mission_t *m, fp_error_t *err);

/* The file at path, or the embedded mission when path is NULL (a process's
 * --config). */
fp_status_t mission_load(const char *path, mission_t *m, fp_error_t *err);

/* Load from text already in memory; `source` names it in messages and
 * `dir` resolves relative wind paths ("builtin:" for the embedded files). */
fp_status_t mission_load_text(const char *text, const char *source, const char *dir,
                              mission_t *m, fp_error_t *err);

/* Cross-field checks (stage order, times, names); called by the loaders. */
fp_status_t mission_validate(const mission_t *m, fp_error_t *err);

/* Name of the embedded default mission, for messages. */
#define MISSION_BUILTIN_NAME "builtin:change5-default.cfg"

/* Embedded files (generated at build time from deploy/missions/). */
const char *mission_builtin_file(const char *name);

#endif
