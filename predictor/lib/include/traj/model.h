/*
 * The descent model: bodies, their drag and mass schedules, the local frame
 * and the air, built once from a validated mission, and the equations of
 * motion of one body (Zou 2024, eq. (3)-(6), with L = 0) in the Earth-fixed
 * local East-North-Up frame (docs/model.md derives the equivalence with the
 * paper's spherical form; tests/unit/test_descent.c checks it numerically).
 *
 * Invariant of a traj_scenario_t from traj_scenario_create(): body[0] is the
 * capsule, body[1..] the parts in mission order; each body's phases cover
 * [t_first_s, infinity) without gaps, and inside a phase the drag area and
 * mass are smooth in time (every jump and every inflation start/end is a
 * phase boundary, so the integrator can restart there).
 */
#ifndef TRAJ_MODEL_H
#define TRAJ_MODEL_H

#include <stdbool.h>

#include "fp/geodesy.h"
#include "fp/mission.h"
#include "fp/status.h"
#include "fp/wind_error.h"
#include "traj/air.h"

#define TRAJ_MAX_PHASES 32
#define TRAJ_MAX_BODIES (1 + MISSION_MAX_PARTS)

typedef struct traj_phase {
  double t_start_s, t_end_s;  /* [start, end); end = INFINITY for the last */
  double mass_kg;             /* mass of everything attached in this phase */
  double cds_body_m2;         /* drag area that does not inflate */
  double cds_a_m2, cds_b_m2;  /* canopy drag area at t_a and from t_b on (eq. 5) */
  double t_a_s, t_b_s;        /* inflation interval (t_f1, t_f); t_a = t_b: none */
  double exponent;            /* n of eq. (5) */
  double ma_coeff_m3;         /* K_a pi D0^3 of eq. (6) for the canopy, 0 for none */
  double cds_full_m2;         /* canopy's full drag area, scales m_a while inflating */
} traj_phase_t;

typedef struct traj_body {
  char name[MISSION_NAME_LEN];
  double t_first_s;           /* when it starts falling on its own */
  int n_phases;
  traj_phase_t phase[TRAJ_MAX_PHASES];
  int part_index;             /* -1 for the capsule, else index in mission parts */
} traj_body_t;

/* Per-sample perturbations of the model (the uncertain factors that are not
 * part of the initial state; issue 3 fills them from the sampler). */
typedef struct traj_sample {
  double dmass_kg;     /* added to every phase mass of the body */
  double cd_scale;     /* multiplies every drag area */
  double rho_scale;    /* multiplies the density profile */
  double wind_scale;   /* multiplies the wind speed profile */
  double wind_dir_deg; /* rotates the wind profile clockwise (meteorological sense) */
  /* additive wind error toward east and north, in units of the air table's
   * sigma(h) (standard-normal deviates with uncertainty.wind_model =
   * "sounding", 0 otherwise): wind += (wind_err_e, wind_err_n) sigma(h) */
  double wind_err_e, wind_err_n;
} traj_sample_t;

/* The unperturbed sample: no change to the model. */
extern const traj_sample_t traj_sample_nominal;

/*
 * A smooth vector field of the local position p = (e, n, u), replaced by its
 * second-order Taylor model about the origin: c + L p + sum of quadratic
 * terms (ee, nn, uu, en, eu, nu).  Within 60 km of the origin the neglected
 * third-order terms are ~ (d/R)^3 relative: 1e-6 (tests/unit/test_descent.c).
 */
typedef struct traj_field2 {
  double c[3];
  double lin[3][3];
  double quad[3][6];
} traj_field2_t;

static inline void traj_field2_eval(const traj_field2_t *m, const double p[3], double out[3])
{
  double q[6] = { p[0] * p[0], p[1] * p[1], p[2] * p[2], p[0] * p[1], p[0] * p[2], p[1] * p[2] };
  for (int i = 0; i < 3; i++) {
    double v = m->c[i] + m->lin[i][0] * p[0] + m->lin[i][1] * p[1] + m->lin[i][2] * p[2];
    for (int k = 0; k < 6; k++)
      v += m->quad[i][k] * q[k];
    out[i] = v;
  }
}

/* Effective gravity, local east and local north (9 outputs) together, laid
 * out monomial by monomial so the evaluation vectorises across outputs; the
 * same models as the three traj_field2_t. */
#define TRAJ_FIELDS_W 10 /* 9 outputs padded to an even width for SIMD */
typedef struct traj_fields {
  double c[TRAJ_FIELDS_W];
  double m[9][TRAJ_FIELDS_W]; /* m[k][i]: output i's coefficient of monomial k
                                 of (e, n, u, ee, nn, uu, en, eu, nu) */
} traj_fields_t;

static inline void traj_fields_eval(const traj_fields_t *f, const double p[3],
                                    double out[TRAJ_FIELDS_W])
{
  const double x[9] = { p[0], p[1], p[2], p[0] * p[0], p[1] * p[1], p[2] * p[2],
                        p[0] * p[1], p[0] * p[2], p[1] * p[2] };
  for (int i = 0; i < TRAJ_FIELDS_W; i++)
    out[i] = f->c[i];
  for (int k = 0; k < 9; k++)
    for (int i = 0; i < TRAJ_FIELDS_W; i++)
      out[i] += f->m[k][i] * x[k];
}

typedef struct traj_scenario {
  geo_frame_t frame;          /* origin: ground point below deployment, at site altitude */
  double site_alt_msl_m;
  traj_air_t air;             /* owned */
  bool earth_rotation;        /* Coriolis term; gravity always includes the centrifugal part */
  bool printed_added_mass;    /* eq. (4) as printed instead of the consistent form */
  int n_bodies;
  traj_body_t body[TRAJ_MAX_BODIES];
  double y0[6];               /* nominal deployment state: ENU position m, velocity m/s */
  traj_field2_t gravity;      /* effective gravity (J2 + centrifugal) in the frame's axes */
  traj_field2_t east_axis, north_axis; /* the body's local east and north unit vectors */
  traj_fields_t fields;       /* the three above in one, for the right-hand side */
  mission_method_t method;    /* ERK table */
  double rtol, atol_pos_m, atol_vel_mps;
  int max_steps;
  double max_descent_s;
  /* uncertainty.wind_model = "sounding": the wind-error model behind the air
   * table's sigma column, the sounding's age and distance, and the k_eff
   * the column holds (over the deployment's layer); NULL in paper mode */
  const wind_error_model_t *wind_err_model;
  double wind_err_age_s, wind_err_dist_m, wind_err_k;
  /* its deviate wind_error_deviate() tabulated on [0, 3] (traj/air.h) */
  double wind_dev_tab[TRAJ_WIND_DEV_N];
} traj_scenario_t;

/* Build the scenario from a validated mission.  Allocates the air table;
 * release with traj_scenario_destroy().  On error *s is left destroyed. */
fp_status_t traj_scenario_create(traj_scenario_t *s, const mission_t *m, fp_error_t *err);
void traj_scenario_destroy(traj_scenario_t *s);

/* The mission of file `config` (NULL: the embedded default; mission_load())
 * into *m and its scenario into *s: FP_OK, or the first failure's code with
 * err set. */
fp_status_t traj_scenario_load(const char *config, mission_t *m, traj_scenario_t *s,
                               fp_error_t *err);

/* Index of the body with this name, or -1. */
int traj_scenario_find_body(const traj_scenario_t *s, const char *name);

/* ENU state (relative to s->frame) of a body at a geodetic point with an
 * Earth-relative speed, flight-path angle and compass azimuth. */
void traj_state_from_geodetic(const traj_scenario_t *s, double lat_deg, double lon_deg,
                              double alt_msl_m, double speed_mps, double flight_path_deg,
                              double azimuth_deg, double y[6]);

/* ENU state (relative to s->frame) of a tracked body: geodetic position and
 * velocity components along the local east, north and up there. */
void traj_state_from_track(const traj_scenario_t *s, double lat_deg, double lon_deg,
                           double alt_m, double ve_mps, double vn_mps, double vu_mps,
                           double y[6]);

/* Height of an ENU position above the site altitude. */
static inline double traj_height_agl(const traj_scenario_t *s, const double p[3])
{
  return geo_frame_height(&s->frame, p);
}

/* Exact versions of the fields the scenario models to second order: effective
 * gravity at ENU offset p, and the local east and north unit vectors there
 * (local east exact from the ECEF position, up the ellipsoid normal, north =
 * up x east), all in the frame's axes. */
void traj_exact_gravity(const geo_frame_t *f, const double p[3], double g[3]);
void traj_exact_local_axes(const geo_frame_t *f, const double p[3], double east[3],
                           double north[3]);

/* Drag area (both parts, before cd_scale) and added mass of a phase at time
 * t and density rho (eq. 5 and 6). */
void traj_phase_drag(const traj_phase_t *ph, double t, double rho, double *cds_m2,
                     double *added_mass_kg);

/* Time derivative of one body's state y = (e, n, u, ve, vn, vu) at time t
 * in phase `ph` with perturbation `smp`: drag against the air-relative
 * velocity, effective gravity (J2 gravitation + centrifugal, whose plumb line
 * is the geodetic vertical) and, with earth_rotation, the Coriolis term. */
void traj_deriv(const traj_scenario_t *s, const traj_phase_t *ph, const traj_sample_t *smp,
                double t, const double y[6], double dy[6]);

#endif
