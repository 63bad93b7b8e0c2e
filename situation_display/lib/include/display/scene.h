/*
 * The situation picture the display serves: the latest state of every body
 * (pipeline, track), every helicopter (state, advisory, search route) and
 * every node (NodeStatus, liveliness), rendered to one JSON snapshot
 * (docs/display.md has its schema).  No DDS here: the node converts the
 * topics into these plain structs (situation_display/src/node_io.c).
 *
 * Invariant: what the display cannot use is never drawn as valid.  Each
 * input of a body or a helicopter has an explicit state: never received,
 * usable, or its latest sample rejected (with the reason); a body or
 * helicopter whose input is not usable is "no_data" in the snapshot, with
 * the reason, and its figures are left out rather than shown stale.
 */
#ifndef DISPLAY_SCENE_H
#define DISPLAY_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fp/mission.h"
#include "fp/pipeview.h"
#include "fp/status.h"

#define SCENE_MAX_HELIS 64
#define SCENE_MAX_NODES 16
#define SCENE_MAX_REJECTS 32
#define SCENE_MAX_ADVICE 8
#define SCENE_NAME_LEN 33
#define SCENE_TEXT_LEN 257
#define SCENE_WHY_LEN 320

/* What the display holds of one input. */
typedef enum scene_input {
  SCENE_NEVER,     /* nothing received */
  SCENE_USABLE,    /* the latest sample passed validation */
  SCENE_REJECTED   /* the latest sample was rejected: `why` says why */
} scene_input_t;

typedef struct scene_track {
  double t_utc_s;
  double lat_deg, lon_deg, alt_m;
  double vel_east_mps, vel_north_mps, vel_up_mps;
  double pos_sigma_m;
} scene_track_t;

typedef enum scene_verdict {
  SCENE_SAFE_BY_TIME, SCENE_SAFE_BY_DISTANCE, SCENE_AT_RISK, SCENE_NO_DATA
} scene_verdict_t;

typedef struct scene_advice {
  char body[SCENE_NAME_LEN];
  scene_verdict_t verdict;
  char reason[SCENE_TEXT_LEN];
  double time_until_safe_s, distance_m, radius_m, margin_m, escape_heading_deg;
} scene_advice_t;

typedef struct scene_advisory {
  unsigned long long seq;
  double t_utc_s, h_agl_m;
  scene_verdict_t overall;
  double escape_heading_deg;  /* of the nearest at-risk body; NaN when none */
  pv_definition_t definition; /* the pipeline definition the verdicts used */
  size_t n;
  scene_advice_t body[SCENE_MAX_ADVICE];
} scene_advisory_t;

typedef enum scene_route_status { SCENE_ROUTE_OK, SCENE_ROUTE_NONE, SCENE_ROUTE_NO_DATA }
    scene_route_status_t;

typedef struct scene_route {
  unsigned long long seq;
  scene_route_status_t status;
  char text[SCENE_TEXT_LEN];
  double t_utc_s, t_origin_utc_s;
  bool from_helicopter;
  /* ROUTE_OK only (NaN otherwise, never read) */
  double start_lat_deg, start_lon_deg, landing_lat_deg, landing_lon_deg;
  double heading_deg, depart_time_s, arrive_time_s, margin_expected_s;
} scene_route_t;

typedef struct scene_node {
  char node[SCENE_NAME_LEN];
  double t_utc_s;            /* its own time stamp */
  double heard_mono_s;       /* when the display last heard it (monotonic) */
  char health[SCENE_NAME_LEN], clock[SCENE_NAME_LEN];
  unsigned long long accepted, written, write_failed;
  size_t n_rejects;
  struct { char reason[SCENE_NAME_LEN]; unsigned long long count; } reject[SCENE_MAX_REJECTS];
  char detail[SCENE_TEXT_LEN];
} scene_node_t;

typedef struct scene_body {
  char name[SCENE_NAME_LEN];
  scene_input_t pipe_in;
  char pipe_why[SCENE_WHY_LEN];
  pv_pipeline_t pipe;        /* pipe_in == SCENE_USABLE only */
  scene_input_t track_in;
  char track_why[SCENE_WHY_LEN];
  scene_track_t track;
} scene_body_t;

typedef struct scene_heli {
  char id[SCENE_NAME_LEN];   /* empty: free slot */
  double heard_s;            /* newest input, the display's clock */
  scene_input_t state_in, adv_in, route_in;
  char state_why[SCENE_WHY_LEN], adv_why[SCENE_WHY_LEN], route_why[SCENE_WHY_LEN];
  pv_heli_t state;
  scene_advisory_t adv;
  scene_route_t route;
} scene_heli_t;

typedef struct scene {
  char mission[128];
  char site_name[SCENE_NAME_LEN];
  double site_lat_deg, site_lon_deg, site_alt_m;
  double working_h_agl_m, level_step_m;
  bool decision_containment;      /* the mission's decision definition */
  double decision_probability;    /* its probability (and the circles drawn) */
  double max_age_s, max_skew_s;
  size_t n_bodies;
  scene_body_t body[PV_MAX_BODIES];
  scene_heli_t heli[SCENE_MAX_HELIS];
  size_t n_nodes;
  scene_node_t node[SCENE_MAX_NODES];
  /* liveliness of the writers of FlightPipeline, SafetyAdvisory, SearchRoute */
  bool predictor_alive, monitor_alive, planner_alive;
} scene_t;

/* A scene of mission m's bodies (the capsule first), nothing received;
 * pipelines and helicopters older than max_age_s are no data, message times
 * more than max_skew_s ahead are too.  NULL when out of memory.  The caller
 * owns it; scene_destroy(NULL) is a no-op. */
scene_t *scene_create(const mission_t *m, double max_age_s, double max_skew_s);
void scene_destroy(scene_t *s);

/* Body index of name, or -1 when not a body of the mission. */
int scene_body_index(const scene_t *s, const char *name);

/* A validated pipeline (fp/monitor_io.h mio_pipeline_from_msg) of body k,
 * copied.  The display's store keeps what the last sample said. */
void scene_set_pipeline(scene_t *s, size_t k, const pv_pipeline_t *p);
/* Body k's latest pipeline sample was rejected: no data, with why. */
void scene_reject_pipeline(scene_t *s, size_t k, const char *why);

/* Validate a track (finite, in range, not ahead of now_utc_s by more than
 * max_skew_s); FP_OK or an error naming the field. */
fp_status_t scene_track_validate(const scene_t *s, const scene_track_t *t, double now_utc_s,
                                 const char *src, fp_error_t *err);
void scene_set_track(scene_t *s, size_t k, const scene_track_t *t);
void scene_reject_track(scene_t *s, size_t k, const char *why);

/* The helicopter slot of id, taken if new (a free slot, else the stalest
 * not heard within max_age_s), heard at now_s; NULL when every slot is held
 * by a helicopter heard within max_age_s. */
scene_heli_t *scene_heli(scene_t *s, const char *id, double now_s);

/* Validate an advisory or a route: every enum in range, every figure the
 * display draws finite and in range.  FP_OK or an error naming the field. */
fp_status_t scene_advisory_validate(const scene_advisory_t *a, const char *src,
                                    fp_error_t *err);
fp_status_t scene_route_validate(const scene_route_t *r, const char *src, fp_error_t *err);

/* A NodeStatus, by node name (a new node takes a slot; false when all are
 * taken). */
bool scene_set_node(scene_t *s, const scene_node_t *n);

/* Why body k is no data at now_s (never received, its latest sample
 * rejected, the predictor lost, the pipeline not usable: failed, a plan,
 * stale, from the future), in buf or a constant text; NULL when usable. */
const char *scene_body_no_data(const scene_t *s, size_t k, double now_s, char *buf, size_t len);

/* Forget helicopters not heard within max_age_s; how many. */
size_t scene_expire(scene_t *s, double now_s);

/* "SAFE_BY_TIME", "SAFE_BY_DISTANCE", "AT_RISK", "NO_DATA". */
const char *scene_verdict_name(scene_verdict_t v);

/* The clock the snapshot states. */
typedef struct scene_clock {
  double now_utc_s;          /* the display's clock */
  double scale;              /* its simulated seconds per second (1: system) */
  const char *desc;          /* fp_clock_describe */
  double mono_s;             /* monotonic now, for the nodes' ages */
} scene_clock_t;

/*
 * The snapshot (docs/display.md): a JSON text, NUL-terminated, in a new
 * allocation the caller frees (*out, *len without the NUL), numbered seq.
 * Positions in the pipelines' local frames become latitude and longitude on
 * WGS-84.  FP_ERR_NOMEM (nothing allocated) when json-c fails.
 */
fp_status_t scene_render(const scene_t *s, const scene_clock_t *c, uint64_t seq, char **out,
                         size_t *len, fp_error_t *err);

/* The geodetic point at (east, north) of the frame at (olat, olon, oalt),
 * h above the origin's height along the local vertical (degrees). */
void scene_enu_to_ll(double olat_deg, double olon_deg, double oalt_m, double east_m,
                     double north_m, double h_m, double *lat_deg, double *lon_deg);

#endif
