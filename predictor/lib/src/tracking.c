/*
 * Re-prediction from tracking (traj/tracking.h): per-body fix histories,
 * their validation, and the pipe request they call for.
 * Invariant: a body's ring holds only accepted fixes, strictly increasing
 * in time, the newest at (head + count - 1) % capacity.
 */
#include "traj/tracking.h"

#include "fp/wind_error.h"
#include "pipe_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The innovation gate (docs/model.md, "Learning from the track"): a fix is
 * an outlier when its position lies more than GATE_SIGMA standard
 * deviations from the last fix extrapolated at the last fix's velocity,
 * the spread being both fixes' position errors, the velocity's error times
 * the interval and an unmodelled acceleration of GATE_ACCEL_MPS2 (a
 * capsule's deceleration at a canopy's opening, 2 g) times half the
 * interval squared; after RESYNC_AFTER outliers in a row the track itself
 * has moved (the gate would lock it out forever): the next fix restarts
 * the body's history. */
#define GATE_SIGMA 5.0
#define GATE_ACCEL_MPS2 19.6
#define RESYNC_AFTER 5

typedef struct body_track {
  tracking_fix_t *fix; /* ring of capacity entries */
  int head, count;
  long rejected;
  int outliers_in_row;
  tracking_learned_t learned;
  /* the posterior mean wind error over the remaining fall, rq->learn's */
  double grid_h[TRACKING_GRID], grid_e[TRACKING_GRID], grid_n[TRACKING_GRID];
  /* with a trend prior: ln k over the remaining fall minus its mean */
  double grid_r[TRACKING_GRID];
} body_track_t;

/* One velocity window of a body's steady fall. */
typedef struct window {
  double h_m;               /* mean height above the site */
  double h_end_m, t_end_s;  /* the height and time of its newest fix */
  double v_down_mps;        /* descent rate */
  double v_e_mps, v_n_mps;  /* horizontal velocity along local east and north */
  double sigma_v_mps;       /* from the fixes' stated position errors */
  double lnk, sig_lnk;      /* ln of the descent-rate factor it implies */
  double wind_e_mps, wind_n_mps; /* the prior's mean wind there (the air table's) */
  double sig_w_mps;         /* the wind error's prior sigma there */
  int phase, fixes;
} window_t;

struct tracking {
  int capacity;
  body_track_t body[TRAJ_MAX_BODIES];
  /* workspace of the learning, one body at a time */
  window_t *win;            /* TRACKING_MAX_WINDOWS */
  double *mat, *kmat;       /* TRACKING_MAX_WINDOWS^2: lambda K + R factored, K */
  double *hh, *ss, *ya, *yb, *one, *alpha, *alpha2, *kv, *noise, *xr; /* TRACKING_MAX_WINDOWS each */
};

const char *tracking_reason(tracking_verdict_t v)
{
  switch (v) {
  case TRACKING_ACCEPTED: return NULL;
  case TRACKING_STALE: return "track_stale";
  case TRACKING_SPEED: return "track_speed";
  case TRACKING_CLIMB: return "track_climb";
  case TRACKING_OUTLIER: return "track_outlier";
  case TRACKING_BAD_ARG: return "track_invalid";
  }
  return "track_invalid";
}

tracking_t *tracking_create(int capacity, fp_error_t *err)
{
  if (capacity < 2) {
    fp_fail(err, FP_ERR_ARG, "tracking: capacity %d fixes per body, at least 2", capacity);
    return NULL;
  }
  tracking_t *tr = calloc(1, sizeof *tr);
  if (!tr) {
    fp_fail(err, FP_ERR_NOMEM, "tracking: out of memory");
    return NULL;
  }
  tr->capacity = capacity;
  size_t nw = TRACKING_MAX_WINDOWS;
  tr->win = calloc(nw, sizeof *tr->win);
  tr->mat = calloc(nw * nw, sizeof *tr->mat);
  tr->kmat = calloc(nw * nw, sizeof *tr->kmat);
  double **vec[] = { &tr->hh, &tr->ss,     &tr->ya, &tr->yb,   &tr->one,
                     &tr->alpha, &tr->alpha2, &tr->kv, &tr->noise, &tr->xr };
  bool ok = tr->win && tr->mat && tr->kmat;
  for (size_t k = 0; k < sizeof vec / sizeof vec[0]; k++)
    ok = (*vec[k] = calloc(nw, sizeof(double))) && ok;
  if (!ok) {
    tracking_destroy(tr);
    fp_fail(err, FP_ERR_NOMEM, "tracking: out of memory");
    return NULL;
  }
  for (int b = 0; b < TRAJ_MAX_BODIES; b++) {
    tr->body[b].fix = calloc((size_t)capacity, sizeof *tr->body[b].fix);
    if (!tr->body[b].fix) {
      tracking_destroy(tr);
      fp_fail(err, FP_ERR_NOMEM, "tracking: out of memory for %d fixes per body", capacity);
      return NULL;
    }
  }
  return tr;
}

void tracking_destroy(tracking_t *tr)
{
  if (!tr)
    return;
  for (int b = 0; b < TRAJ_MAX_BODIES; b++)
    free(tr->body[b].fix);
  free(tr->win);
  free(tr->mat);
  free(tr->kmat);
  free(tr->hh);
  free(tr->ss);
  free(tr->ya);
  free(tr->yb);
  free(tr->one);
  free(tr->alpha);
  free(tr->alpha2);
  free(tr->kv);
  free(tr->noise);
  free(tr->xr);
  free(tr);
}

static void body_reset(body_track_t *bt)
{
  bt->head = bt->count = 0;
  bt->rejected = 0;
  bt->outliers_in_row = 0;
  memset(&bt->learned, 0, sizeof bt->learned);
}

const tracking_learned_t *tracking_learned(const tracking_t *tr, int body)
{
  static const tracking_learned_t none;
  return tr && body >= 0 && body < TRAJ_MAX_BODIES ? &tr->body[body].learned : &none;
}

void tracking_reset(tracking_t *tr)
{
  for (int b = 0; b < TRAJ_MAX_BODIES; b++)
    body_reset(&tr->body[b]);
}

/* The i-th kept fix of a body, oldest first. */
static const tracking_fix_t *fix_at(const tracking_t *tr, const body_track_t *bt, int i)
{
  return &bt->fix[(bt->head + i) % tr->capacity];
}

const tracking_fix_t *tracking_last(const tracking_t *tr, int body)
{
  if (!tr || body < 0 || body >= TRAJ_MAX_BODIES || tr->body[body].count == 0)
    return NULL;
  const body_track_t *bt = &tr->body[body];
  return fix_at(tr, bt, bt->count - 1);
}

int tracking_count(const tracking_t *tr, int body)
{
  return tr && body >= 0 && body < TRAJ_MAX_BODIES ? tr->body[body].count : 0;
}

long tracking_rejected(const tracking_t *tr, int body)
{
  return tr && body >= 0 && body < TRAJ_MAX_BODIES ? tr->body[body].rejected : 0;
}

static void push(tracking_t *tr, body_track_t *bt, const tracking_fix_t *f)
{
  if (bt->count == tr->capacity) {
    bt->head = (bt->head + 1) % tr->capacity;
    bt->count--;
  }
  bt->fix[(bt->head + bt->count) % tr->capacity] = *f;
  bt->count++;
}

static tracking_verdict_t reject(body_track_t *bt, tracking_verdict_t v)
{
  bt->rejected++;
  return v;
}

tracking_verdict_t tracking_add_fix(tracking_t *tr, const traj_scenario_t *s, int body,
                                    const tracking_fix_t *f, fp_error_t *err)
{
  if (!tr || !s || !f || body < 0 || body >= s->n_bodies) {
    fp_fail(err, FP_ERR_ARG, "tracking: fix of body %d: no such body", body);
    return TRACKING_BAD_ARG;
  }
  body_track_t *bt = &tr->body[body];
  const char *name = s->body[body].name;
  bool finite = isfinite(f->t_s);
  for (int k = 0; k < 6; k++)
    finite = finite && isfinite(f->y[k]);
  if (!finite || !(f->pos_sigma_m > 0.0) || !(f->vel_sigma_mps > 0.0) ||
      !isfinite(f->pos_sigma_m) || !isfinite(f->vel_sigma_mps)) {
    fp_fail(err, FP_ERR_ARG, "tracking: fix of %s at %g s: a non-finite value or a sigma not "
            "> 0 (position %g m, velocity %g m/s)", name, f->t_s, f->pos_sigma_m,
            f->vel_sigma_mps);
    return reject(bt, TRACKING_BAD_ARG);
  }
  if (bt->count == 0) {
    push(tr, bt, f);
    return TRACKING_ACCEPTED;
  }
  const tracking_fix_t *l = fix_at(tr, bt, bt->count - 1);
  double dt = f->t_s - l->t_s;
  if (!(dt > 0.0)) {
    fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is not newer than %.3f s", name,
            f->t_s, l->t_s);
    return reject(bt, TRACKING_STALE);
  }
  double d[3], dist2 = 0.0;
  for (int k = 0; k < 3; k++) {
    d[k] = f->y[k] - l->y[k];
    dist2 += d[k] * d[k];
  }
  double slack = 3.0 * (f->pos_sigma_m + l->pos_sigma_m);
  double speed = (sqrt(dist2) - slack) / dt;
  if (speed > TRACKING_MAX_SPEED_MPS) {
    fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is %.0f m from the fix %.3f s "
            "before: beyond both fixes' 3 sigma, %.0f m/s (at most %g m/s)", name, f->t_s,
            sqrt(dist2), dt, speed, TRACKING_MAX_SPEED_MPS);
    return reject(bt, TRACKING_SPEED);
  }
  double sig_pair = sqrt(f->pos_sigma_m * f->pos_sigma_m + l->pos_sigma_m * l->pos_sigma_m);
  double climb = traj_height_agl(s, f->y) - traj_height_agl(s, l->y);
  double allowed = 3.0 * sig_pair + fmax(0.0, l->y[5]) * dt; /* still climbing: a ballistic arc */
  if (climb > allowed) {
    fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is %.1f m higher than the fix "
            "%.3f s before (a falling body; at most %.1f m: 3 sigma of both)", name, f->t_s,
            climb, dt, allowed);
    return reject(bt, TRACKING_CLIMB);
  }
  /* the innovation gate */
  double sv = l->vel_sigma_mps * dt, sa = 0.5 * GATE_ACCEL_MPS2 * dt * dt;
  double sig = sqrt(sig_pair * sig_pair + sv * sv + sa * sa);
  double inn2 = 0.0;
  for (int k = 0; k < 3; k++) {
    double e = d[k] - l->y[3 + k] * dt;
    inn2 += e * e;
  }
  double inn = sqrt(inn2);
  if (inn > GATE_SIGMA * sig) {
    if (++bt->outliers_in_row <= RESYNC_AFTER) {
      fp_fail(err, FP_ERR_RANGE, "tracking: fix of %s at %.3f s is %.0f m from where the track "
              "says it should be (%.1f sigma; gate %g sigma of %.1f m)", name, f->t_s, inn,
              inn / sig, GATE_SIGMA, sig);
      return reject(bt, TRACKING_OUTLIER);
    }
    /* the track has moved: start the body's history again from this fix */
    long rejected = bt->rejected;
    body_reset(bt);
    bt->rejected = rejected;
  }
  bt->outliers_in_row = 0;
  push(tr, bt, f);
  return TRACKING_ACCEPTED;
}


/* ---- Learning (docs/model.md, "Learning from the track") ---- */

static int phase_at(const traj_body_t *b, double t)
{
  for (int k = 0; k < b->n_phases; k++)
    if (t >= b->phase[k].t_start_s && t < b->phase[k].t_end_s)
      return k;
  return -1;
}

static double gravity_at(const traj_scenario_t *s, const double p[3])
{
  double g[3];
  traj_field2_eval(&s->gravity, p, g);
  return sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}

/* The air at height h above the site: density, wind east, north. */
static void air_at(const traj_scenario_t *s, double h_m, double air[TRAJ_AIR_COLS])
{
  traj_air_at(&s->air, h_m + s->site_alt_msl_m, air);
}

/* The model's steady descent rate of phase ph at time t at p: drag equals
 * weight, 1/2 rho v^2 C_d S = m g (Zou 2024, eq. (3) at equilibrium), so
 * v^2 = 2 m g / (rho C_d S) and a factor k on C_d rho / m makes it
 * v / sqrt(k).  NAN where there is no drag. */
static double terminal_speed(const traj_scenario_t *s, const traj_phase_t *ph, double t,
                             const double p[3])
{
  double air[TRAJ_AIR_COLS], cds, ma;
  air_at(s, traj_height_agl(s, p), air);
  traj_phase_drag(ph, t, air[0], &cds, &ma);
  if (!(cds > 0.0) || !(air[0] > 0.0) || !(ph->mass_kg > 0.0))
    return NAN;
  return sqrt(2.0 * ph->mass_kg * gravity_at(s, p) / (air[0] * cds));
}

/* The wind error's prior sigma per horizontal component: under the
 * sounding model the fitted pointwise sigma(age, dist, h) (fp/wind_error.h):
 * the air table's column over the k_eff it holds.  Not the column itself:
 * k_eff (about 0.4 for a 10 km fall) scales one deviate shared by every
 * height to the variance of the height-averaged error, which the
 * regression's own correlation in height already accounts for; taken as
 * the pointwise sigma it made every real track look 2-3 sigma off, and the
 * consistency check inflated the prior 2-11 times in variance, widening
 * the circles of the rest of the fall (docs/model.md, "Real descents").
 * Under the paper's relative factors the error W ((1 +
 * dV) e^{i dpsi} - 1) ~ W (dV + i dpsi) has variance |W|^2 (sigma_V^2 +
 * sigma_psi^2), half per component. */
static double wind_prior_sigma(const traj_scenario_t *s, const mission_t *m,
                               const double air[TRAJ_AIR_COLS])
{
  if (s->wind_err_model)
    return fmax(TRACKING_WIND_SIGMA_FLOOR_MPS,
                s->wind_err_k > 0.0 ? air[3] / s->wind_err_k : air[3]);
  double sv = m->three_sigma[MF_WIND_SPEED] / 3.0;
  double sd = m->three_sigma[MF_WIND_DIR] / 3.0 * GEO_DEG;
  return fmax(TRACKING_WIND_SIGMA_FLOOR_MPS,
              hypot(air[1], air[2]) * sqrt(0.5 * (sv * sv + sd * sd)));
}

/* The mixed layer of the sounding model (fp/wind_error.h; docs/model.md,
 * "The mixed layer"): NULL under the paper's factors or without a layer. */
static const wind_error_model_t *mixed_layer(const traj_scenario_t *s)
{
  return s->wind_err_model && s->wind_err_model->ml_depth_m > 0.0 ? s->wind_err_model : NULL;
}

static void reverse(window_t *w, int a, int b)
{
  for (b--; a < b; a++, b--) {
    window_t t = w[a];
    w[a] = w[b];
    w[b] = t;
  }
}

/* The body's velocity windows into tr->win (the newest TRACKING_MAX_WINDOWS,
 * in no particular order); returns how many, *fixes the fixes they span. */
static int make_windows(tracking_t *tr, const traj_scenario_t *s, const mission_t *m, int body,
                        int *fixes)
{
  const body_track_t *bt = &tr->body[body];
  const traj_body_t *tb = &s->body[body];
  int nw = 0, used = 0, i = 0;
  while (i < bt->count - 1) {
    const tracking_fix_t *a = fix_at(tr, bt, i);
    int j = i + 1;
    while (j < bt->count && fix_at(tr, bt, j)->t_s - a->t_s < TRACKING_WINDOW_S)
      j++;
    if (j >= bt->count)
      break;
    const tracking_fix_t *b = fix_at(tr, bt, j);
    int from = i;
    i = j; /* the next window starts where this one ends */
    double T = b->t_s - a->t_s;
    if (T > TRACKING_WINDOW_MAX_S)
      continue; /* a gap: no window over fixes that are not there */
    int ka = phase_at(tb, a->t_s), kb = phase_at(tb, b->t_s);
    if (ka < 0 || ka != kb)
      continue;
    const traj_phase_t *ph = &tb->phase[ka];
    double pm[3], tm = 0.5 * (a->t_s + b->t_s);
    for (int k = 0; k < 3; k++)
      pm[k] = 0.5 * (a->y[k] + b->y[k]);
    double vt = terminal_speed(s, ph, tm, pm);
    if (!isfinite(vt))
      continue;
    /* steady: TRACKING_SETTLE_TAU time constants v_t / g after the phase
     * began or its canopy filled */
    double settle = TRACKING_SETTLE_TAU * vt / gravity_at(s, pm);
    if (a->t_s < fmax(ph->t_start_s, ph->t_b_s) + settle)
      continue;
    double ha = traj_height_agl(s, a->y), hb = traj_height_agl(s, b->y);
    /* the window's mean velocity: from the positions at its ends, or the
     * mean of the fixes' own velocities, whichever states the smaller
     * error (a tracker's Doppler velocity beats noisy positions; the
     * swing averages out of both over the window) */
    double v[3], ea[3], na[3], air[TRAJ_AIR_COLS], vm[3] = { 0, 0, 0 }, svm2 = 0.0;
    for (int q = from; q <= j; q++) {
      const tracking_fix_t *f = fix_at(tr, bt, q);
      for (int k = 0; k < 3; k++)
        vm[k] += f->y[3 + k];
      svm2 += f->vel_sigma_mps * f->vel_sigma_mps;
    }
    double m_fix = (double)(j - from + 1);
    double svm = sqrt(svm2) / m_fix; /* the mean's, errors independent */
    double spd = sqrt(a->pos_sigma_m * a->pos_sigma_m + b->pos_sigma_m * b->pos_sigma_m) / T;
    bool by_vel = svm < spd;
    for (int k = 0; k < 3; k++)
      v[k] = by_vel ? vm[k] / m_fix : (b->y[k] - a->y[k]) / T;
    traj_field2_eval(&s->east_axis, pm, ea);
    traj_field2_eval(&s->north_axis, pm, na);
    /* down along the local vertical (the frame's up tilts by d / R) */
    double up[3] = { ea[1] * na[2] - ea[2] * na[1], ea[2] * na[0] - ea[0] * na[2],
                     ea[0] * na[1] - ea[1] * na[0] };
    double vdown = -(v[0] * up[0] + v[1] * up[1] + v[2] * up[2]);
    if (!(vdown > 0.2 * vt))
      continue; /* not a steady fall: a factor of 25 lies beyond any prior */
    window_t *w = &tr->win[nw % TRACKING_MAX_WINDOWS];
    w->h_m = 0.5 * (ha + hb);
    w->h_end_m = hb;
    w->t_end_s = b->t_s;
    air_at(s, w->h_m, air);
    w->v_down_mps = vdown;
    w->v_e_mps = v[0] * ea[0] + v[1] * ea[1] + v[2] * ea[2];
    w->v_n_mps = v[0] * na[0] + v[1] * na[1] + v[2] * na[2];
    w->sigma_v_mps = by_vel ? svm : spd;
    w->lnk = 2.0 * log(vt / vdown);
    w->sig_lnk = 2.0 * w->sigma_v_mps / vdown;
    /* the prior's mean wind: the sounding's, in the mixed layer with its
     * shear damped (traj_air_set_mixed_layer() made the table so) */
    w->wind_e_mps = air[1];
    w->wind_n_mps = air[2];
    w->sig_w_mps = wind_prior_sigma(s, m, air);
    w->phase = ka;
    w->fixes = j - from;
    nw++;
  }
  int n = nw < TRACKING_MAX_WINDOWS ? nw : TRACKING_MAX_WINDOWS;
  for (int k = 0; k < n; k++)
    used += tr->win[k].fixes;
  *fixes = n > 0 ? used + 1 : 0;
  /* back in time order (the ring of windows may have wrapped; order
   * matters to the noise estimate only): rotate by three reversals */
  if (nw > TRACKING_MAX_WINDOWS) {
    int start = nw % TRACKING_MAX_WINDOWS;
    reverse(tr->win, 0, start);
    reverse(tr->win, start, n);
    reverse(tr->win, 0, n);
  }
  return n;
}

/* x = L^-1 b (forward), in place. */
static void forward(const double *l, int n, double *x)
{
  for (int i = 0; i < n; i++) {
    double v = x[i];
    for (int k = 0; k < i; k++)
      v -= l[i * n + k] * x[k];
    x[i] = v / l[i * n + i];
  }
}

/* x = L^-T b (backward), in place. */
static void backward(const double *l, int n, double *x)
{
  for (int i = n - 1; i >= 0; i--) {
    double v = x[i];
    for (int k = i + 1; k < n; k++)
      v -= l[k * n + i] * x[k];
    x[i] = v / l[i * n + i];
  }
}

/* The prior covariance in height: c0 + c1 rho(|h1 - h2|), rho the Matern
 * 3/2 correlation (1 + x) e^-x, x = sqrt 3 d / L (smooth in height: an
 * exponential's roughness would let the value at a height rest on its
 * nearest window alone), times s1 s2 when scaled (the wind error's sigma
 * varies with height); unscaled, plus c2 s1 s2: a linear trend in the
 * covariate s (the descent-rate factor's in ln rho; c2 = 0: none). */
typedef struct kern {
  double c0, c1, c2, len_m;
  bool scaled;
  /* when set, rho is the wind error model's Matern 3/2 with its fitted
   * length per height (wind_error_corr_m32(); heights MSL: + site_msl_m) */
  const wind_error_model_t *wm;
  double site_msl_m;
  /* when set (with wm), the mixed layer's correlation instead
   * (wind_error_ml_corr()) */
  const wind_error_model_t *ml;
} kern_t;

static double kern(const kern_t *k, double h1, double s1, double h2, double s2)
{
  double r = k->ml   ? k->c0 + k->c1 * wind_error_ml_corr(k->ml, h1, h2, k->site_msl_m)
             : k->wm ? k->c0 + k->c1 * wind_error_corr_m32(k->wm, h1 + k->site_msl_m,
                                                        h2 + k->site_msl_m)
                    : k->c0 + k->c1 * wind_error_matern32(h1 - h2, k->len_m);
  return k->scaled ? s1 * s2 * r : r + k->c2 * s1 * s2;
}

/* Maximum inflation of a prior's variance by the consistency check. */
#define MAX_INFLATION 1000.0

/*
 * Gaussian regression in height of one or two columns of observations y1,
 * y2 (n, at heights h with prior sigmas sg, for a scaled kernel) with
 * noise variances nv, prior covariance K (kernel *k).  The prior is made
 * consistent with the innovations, only ever inflated (a track
 * contradicting the prior widens it, never narrows it): first by the
 * sum of the innovations, (sum y)^2 = 1^T (lc K + R) 1 solved for lc (a
 * bias every window shares is one degree of freedom among n, which the
 * normalised innovation squared alone would dilute); then by lambda, the fixed
 * point lambda <- lambda q of the normalised innovation squared q = y^T
 * (lambda K + R)^-1 y / (columns n) until q <= 1.  *k leaves inflated
 * by lc; *lambda the factor of the whole (gp_at() takes both), *infl
 * the largest factor of any part.  Leaves lambda K + R factored in tr->mat
 * and (lambda K + R)^-1 y in tr->alpha (tr->alpha2).  false when the
 * matrix is not positive definite.
 */
static bool gp_fit(tracking_t *tr, int n, const double *h, const double *sg, const double *nv,
                   const double *y1, const double *y2, kern_t *k, double *lambda, double *infl)
{
  kern_t kc = *k, kl = *k;
  kc.c1 = 0.0; /* the part every height shares: the level and the trend */
  kl.c0 = kl.c2 = 0.0;
  double kc1 = 0.0, kl1 = 0.0, r1 = 0.0;
  for (int i = 0; i < n; i++) {
    for (int j = 0; j <= i; j++) {
      double f = i == j ? 1.0 : 2.0;
      kc1 += f * kern(&kc, h[i], sg[i], h[j], sg[j]);
      kl1 += f * kern(&kl, h[i], sg[i], h[j], sg[j]);
    }
    r1 += nv[i];
  }
  int cols = y2 ? 2 : 1;
  double lc = 0.0;
  for (int c = 0; c < cols; c++) {
    const double *y = c ? y2 : y1;
    double sy = 0.0;
    for (int i = 0; i < n; i++)
      sy += y[i];
    lc += kc1 + kl1 > 0.0 ? (sy * sy - r1) / (kc1 + kl1) / cols : 0.0;
  }
  /* a contradiction in the part every height shares says the prior's
   * scale is wrong: we cannot tell a bias at every height from a prior too
   * narrow at every height, so all of it is inflated */
  lc = fmin(MAX_INFLATION, fmax(1.0, lc));
  k->c0 *= lc;
  k->c1 *= lc;
  k->c2 *= lc;
  for (int i = 0; i < n; i++)
    for (int j = 0; j <= i; j++)
      tr->kmat[i * n + j] = kern(k, h[i], sg[i], h[j], sg[j]);
  double lam = 1.0;
  for (int it = 0; it < 12; it++) {
    for (int i = 0; i < n; i++) {
      for (int j = 0; j <= i; j++)
        tr->mat[i * n + j] = lam * tr->kmat[i * n + j];
      tr->mat[i * n + i] += nv[i];
    }
    if (!pipe_cholesky(tr->mat, n))
      return false;
    double q = 0.0;
    for (int c = 0; c < cols; c++) {
      double *al = c ? tr->alpha2 : tr->alpha;
      memcpy(al, c ? y2 : y1, (size_t)n * sizeof *al);
      forward(tr->mat, n, al);
      for (int i = 0; i < n; i++)
        q += al[i] * al[i];
      backward(tr->mat, n, al);
    }
    q /= (double)(cols * n);
    double next = fmin(MAX_INFLATION, lam * q);
    if (next <= lam * (1.0 + 1e-3) || it == 11)
      break; /* consistent (only ever inflated, never deflated) */
    lam = next;
  }
  *lambda = lam;
  *infl = lc * lam;
  return true;
}

/* Posterior mean(s) and variance at height hs (prior sigma ss) after gp_fit. */
static void gp_at(tracking_t *tr, int n, const double *h, const double *sg, const kern_t *k,
                  double lam, double hs, double ss, bool two, double *m1, double *m2,
                  double *var)
{
  double *kv = tr->kv;
  *m1 = *m2 = 0.0;
  for (int i = 0; i < n; i++) {
    kv[i] = lam * kern(k, hs, ss, h[i], sg[i]);
    *m1 += kv[i] * tr->alpha[i];
    if (two)
      *m2 += kv[i] * tr->alpha2[i];
  }
  forward(tr->mat, n, kv);
  double v = lam * kern(k, hs, ss, hs, ss);
  for (int i = 0; i < n; i++)
    v -= kv[i] * kv[i];
  *var = fmax(v, 0.0);
}

/* After gp_fit: the posterior variance of sum_g w_g f(h_g) over the grid
 * (heights gh, covariates gx, weights gw), f the regressed function:
 * w^T K_gg w - |L^-1 K_dg w|^2, both lam-scaled. */
static double weighted_mean_var(tracking_t *tr, int n, const double *h, const double *sg,
                                const kern_t *k, double lam, int ng, const double *gh,
                                const double *gx, const double *gw)
{
  double *u = tr->kv, prior = 0.0;
  for (int i = 0; i < n; i++) {
    u[i] = 0.0;
    for (int g = 0; g < ng; g++)
      u[i] += gw[g] * lam * kern(k, gh[g], gx[g], h[i], sg[i]);
  }
  for (int g = 0; g < ng; g++)
    for (int q = 0; q < ng; q++)
      prior += gw[g] * gw[q] * lam * kern(k, gh[g], gx[g], gh[q], gx[q]);
  forward(tr->mat, n, u);
  for (int i = 0; i < n; i++)
    prior -= u[i] * u[i];
  return fmax(prior, 0.0);
}

/* The empirical noise of a series of window values x (in time order):
 * half the mean squared difference of neighbours, the Allan variance,
 * which holds the fixes' correlated errors (a swing under the canopy)
 * whatever their law; 0 with fewer than two. */
static double allan_var(const window_t *w, int n, int which)
{
  double s2 = 0.0;
  int c = 0;
  for (int i = 1; i < n; i++) {
    if (w[i].phase != w[i - 1].phase)
      continue;
    double d = which == 0   ? w[i].lnk - w[i - 1].lnk
               : which == 1 ? (w[i].v_e_mps - w[i].wind_e_mps) -
                                  (w[i - 1].v_e_mps - w[i - 1].wind_e_mps)
                            : (w[i].v_n_mps - w[i].wind_n_mps) -
                                  (w[i - 1].v_n_mps - w[i - 1].wind_n_mps);
    s2 += d * d;
    c++;
  }
  return c ? 0.5 * s2 / c : 0.0;
}

/* The heights of the remaining fall below h_m (TRACKING_GRID_STEP_M...:
 * fixed to the site) into gh, h_m the last, and each one's share of the
 * fall's length (the trapezoid rule's weights) into gl; returns how many.
 * A smooth function of the body's height: as the body falls, only the
 * last interval shrinks, and a node it passes leaves with weight 0. */
static int site_grid(double h_m, double gh[TRACKING_GRID], double gl[TRACKING_GRID])
{
  int n = 0;
  double z = 0.0, step = TRACKING_GRID_STEP_M;
  while (n < TRACKING_GRID - 1 && z < h_m - 0.01) {
    gh[n++] = z;
    z += step;
    step *= TRACKING_GRID_GROWTH;
  }
  gh[n++] = h_m;
  for (int g = 0; g < n; g++)
    gl[g] = 0.5 * ((g + 1 < n ? gh[g + 1] : gh[g]) - (g > 0 ? gh[g - 1] : gh[g]));
  return n;
}

/* Learn body b's factors from its windows into bt->learned and rq->learn. */
static void learn(tracking_t *tr, const traj_scenario_t *s, const mission_t *m, int body,
                  pipe_request_t *rq)
{
  body_track_t *bt = &tr->body[body];
  tracking_learned_t *L = &bt->learned;
  memset(L, 0, sizeof *L);
  memset(&rq->learn, 0, sizeof rq->learn);
  L->fixes_rejected = bt->rejected;
  L->rate_factor = 1.0;
  L->wind_ratio = 1.0;
  L->rate_inflation = L->wind_inflation = 1.0;
  int fixes = 0, n = make_windows(tr, s, m, body, &fixes);
  const tracking_fix_t *last = fix_at(tr, bt, bt->count - 1);
  const traj_body_t *tb = &s->body[body];
  int kp = phase_at(tb, last->t_s);
  /* the mass factor is the capsule's; a part's mass is known (pipe_batch.c) */
  double mass = kp >= 0 && tb->part_index < 0 ? tb->phase[kp].mass_kg : 0.0;
  double scd = m->three_sigma[MF_DRAG_COEFF] / 3.0, srho = m->three_sigma[MF_DENSITY] / 3.0;
  double sm = mass > 0.0 ? m->three_sigma[MF_MASS] / 3.0 / mass : 0.0;
  /* ln k = ln cd + ln rho - ln m: drag and mass the same at every height,
   * half of density's error too (the model's factor scales the whole
   * profile), half correlated over TRACKING_RHO_CORR_M */
  /* the trend in ln rho (docs/model.md, "The descent-rate factor's
   * trend"): a drag coefficient that follows the Reynolds number; its
   * prior mean b0 is the prior's mean of ln k, its variance the kernel's c2
   * over the covariate x(h) = ln(rho(h) / rho(site)) */
  double b0 = m->rate_trend, sb = m->rate_trend_3sigma / 3.0;
  bool trend = b0 != 0.0 || sb > 0.0;
  double air0[TRAJ_AIR_COLS];
  air_at(s, 0.0, air0);
  kern_t kr = { scd * scd + sm * sm + 0.5 * srho * srho, 0.5 * srho * srho, sb * sb,
                TRACKING_RHO_CORR_M, false, NULL, 0.0, NULL };
  /* the wind error: correlated in height as fitted on real descents, the
   * Matern 3/2 with its length per height (fp/wind_error.h,
   * wind_error_corr_m32(); the paper's factors would make it the same at
   * every height, which real soundings' errors are not; the Matern over the
   * exponential's 709 m carried the error seen too far down: 0.65 at 500 m
   * where the data show 0.2-0.4 below 1.5 km, docs/model.md "Real
   * descents") */
  const wind_error_model_t *wm = s->wind_err_model ? s->wind_err_model : &wind_error_default;
  kern_t kw = { 0.0, 1.0, 0.0, wm->corr_length_m, true, wm, s->site_alt_msl_m, mixed_layer(s) };
  L->rate_prior_sigma = L->rate_sigma = sqrt(kr.c0 + kr.c1);
  L->rate_trend = b0;
  L->rate_trend_sigma = L->rate_trend_prior_sigma = sb;
  double h_now = traj_height_agl(s, last->y);
  /* the remaining fall as the windows know it: from the newest window's
   * end, where the information ends, not from the body, which falls up
   * to one window (TRACKING_WINDOW_S) below it before the next window
   * completes: evaluated from the body, the same windows' posterior lay
   * ever farther above the fall, the ratio rose by 3-4 % per window and
   * fell back at the next (a sawtooth, docs/model.md, "Why the boundary
   * moves between pipelines"), where the track below the window, not yet
   * in one, holds the posterior near the body as tight as at the window's
   * end.  The next window completes within TRACKING_WINDOW_S (and a fix);
   * when none has for longer (a gap, a new phase settling: the
   * information lies too far above), the top moves to the body linearly
   * in time, reaching it TRACKING_WINDOW_MAX_S after the window's end */
  double h_top = h_now;
  if (n > 0) {
    const window_t *wn = &tr->win[n - 1];
    double a = (TRACKING_WINDOW_MAX_S - (last->t_s - wn->t_end_s)) /
               (TRACKING_WINDOW_MAX_S - TRACKING_WINDOW_S - 1.0);
    h_top = h_now + fmax(0.0, wn->h_end_m - h_now) * fmin(1.0, fmax(0.0, a));
  }
  /* its heights (fixed to the site: the same windows give the same
   * posterior there whatever the body's height) and the time spent in
   * each one's share of the fall (~ sqrt rho times its length) */
  double gh[TRACKING_GRID], gw[TRACKING_GRID], gs[TRACKING_GRID], gx[TRACKING_GRID], wsum = 0.0;
  int ng = site_grid(fmax(h_top, 1.0), gh, gw);
  for (int g = 0; g < ng; g++) {
    double air[TRAJ_AIR_COLS];
    air_at(s, gh[g], air);
    gw[g] *= sqrt(air[0]);
    gx[g] = trend ? log(air[0] / air0[0]) : 1.0;
    gs[g] = wind_prior_sigma(s, m, air);
    wsum += gw[g];
  }
  double wp2 = 0.0;
  for (int g = 0; g < ng; g++)
    wp2 += gw[g] * gs[g] * gs[g];
  L->wind_prior_sigma_mps = sqrt(wp2 / wsum);
  L->wind_sigma_mps = L->wind_prior_sigma_mps;
  /* uncertainty.learn = false (--no-learn): the prior, nothing learned */
  if (n == 0 || !m->learn)
    return;
  window_t *w = tr->win;
  double *hh = tr->hh, *ss = tr->ss, *ya = tr->ya, *yb = tr->yb, *one = tr->one;
  double av_r = allan_var(w, n, 0), av_w = 0.5 * (allan_var(w, n, 1) + allan_var(w, n, 2));
  double *xr = trend ? tr->xr : one; /* the rate kernel's covariate */
  for (int i = 0; i < n; i++) {
    double air[TRAJ_AIR_COLS];
    hh[i] = w[i].h_m;
    ss[i] = w[i].sig_w_mps;
    one[i] = 1.0;
    if (trend) {
      air_at(s, w[i].h_m, air);
      xr[i] = log(air[0] / air0[0]);
    }
  }
  /* the descent-rate factor */
  double rmean = 0.0, rvar = L->rate_prior_sigma * L->rate_prior_sigma, lam = 1.0;
  if (L->rate_prior_sigma > 0.0 || trend) {
    for (int i = 0; i < n; i++) {
      ya[i] = w[i].lnk - b0 * (trend ? xr[i] : 0.0); /* less the prior's mean */
      tr->noise[i] = fmax(w[i].sig_lnk * w[i].sig_lnk, av_r);
    }
    double infl;
    if (gp_fit(tr, n, hh, xr, tr->noise, ya, NULL, &kr, &lam, &infl)) {
      double sm1 = 0.0, sm2 = 0.0, sv = 0.0, gm[TRACKING_GRID];
      for (int g = 0; g < ng; g++) {
        double m1, m2, var;
        gp_at(tr, n, hh, xr, &kr, lam, gh[g], gx[g], false, &m1, &m2, &var);
        gm[g] = m1 + (trend ? b0 * gx[g] : 0.0);
        sm1 += gw[g] * gm[g];
        sm2 += gw[g] * gm[g] * gm[g];
        sv += gw[g] * var;
      }
      rmean = sm1 / wsum;
      /* the mixture's variance over the remaining fall: never below the
       * spread of the posterior means -- unless a trend is modelled: then
       * the profile of the means is carried height by height
       * (rq->learn.rate_dlnk), and the sample's one deviate moves ln k at
       * every height at once, so its sigma is that of the time-weighted
       * mean of ln k over the remaining fall (what the landing time
       * integrates), not the mean of the variances: a trend's error grows
       * away from the heights flown like a ramp, whose mean variance
       * overstates the mean's by 4/3 */
      rvar = trend ? weighted_mean_var(tr, n, hh, xr, &kr, lam, ng, gh, gx, gw) / (wsum * wsum)
                   : sv / wsum + fmax(0.0, sm2 / wsum - rmean * rmean);
      L->rate_inflation = infl;
      double m1, m2, var, air[TRAJ_AIR_COLS];
      air_at(s, h_now, air);
      double x_now = trend ? log(air[0] / air0[0]) : 1.0;
      gp_at(tr, n, hh, xr, &kr, lam, h_now, x_now, false, &m1, &m2, &var);
      L->rate_factor = exp(m1 + (trend ? b0 * x_now : 0.0));
      L->rate_sigma = sqrt(var);
      if (trend) {
        for (int g = 0; g < ng; g++) {
          bt->grid_h[g] = gh[g];
          bt->grid_r[g] = gm[g] - rmean;
        }
        rq->learn.n_rate = (size_t)ng;
        rq->learn.rate_h_agl_m = bt->grid_h;
        rq->learn.rate_dlnk = bt->grid_r;
        /* the trend's posterior: cov(b, y_i) = lam c2 x_i, c2 inflated */
        double cb = lam * kr.c2, mb = 0.0, vb = cb;
        for (int i = 0; i < n; i++) {
          tr->kv[i] = cb * xr[i];
          mb += tr->kv[i] * tr->alpha[i];
        }
        forward(tr->mat, n, tr->kv);
        for (int i = 0; i < n; i++)
          vb -= tr->kv[i] * tr->kv[i];
        L->rate_trend = b0 + mb;
        L->rate_trend_sigma = sqrt(fmax(vb, 0.0));
      }
    }
  }
  /* the wind's error: track minus sounding, both components */
  for (int i = 0; i < n; i++) {
    ya[i] = w[i].v_e_mps - w[i].wind_e_mps;
    yb[i] = w[i].v_n_mps - w[i].wind_n_mps;
    tr->noise[i] = fmax(w[i].sigma_v_mps * w[i].sigma_v_mps, av_w);
  }
  double ratio = 1.0;
  lam = 1.0;
  double infl;
  if (gp_fit(tr, n, hh, ss, tr->noise, ya, yb, &kw, &lam, &infl)) {
    double sv = 0.0;
    for (int g = 0; g < ng; g++) {
      double var;
      /* the error on top of the prior's mean (the air table's wind) */
      gp_at(tr, n, hh, ss, &kw, lam, gh[g], gs[g], true, &bt->grid_e[g], &bt->grid_n[g], &var);
      bt->grid_h[g] = gh[g];
      sv += gw[g] * var;
    }
    ratio = sqrt(sv / wp2);
    double air[TRAJ_AIR_COLS], var;
    air_at(s, h_now, air);
    double s_now = wind_prior_sigma(s, m, air);
    gp_at(tr, n, hh, ss, &kw, lam, h_now, s_now, true, &L->wind_east_mps, &L->wind_north_mps,
          &var);
    L->wind_sigma_mps = sqrt(var);
    L->wind_prior_sigma_mps = s_now;
    L->wind_inflation = infl;
    rq->learn.n_wind = (size_t)ng;
    rq->learn.wind_h_agl_m = bt->grid_h;
    rq->learn.wind_east_mps = bt->grid_e;
    rq->learn.wind_north_mps = bt->grid_n;
  }
  L->wind_ratio = ratio;
  L->on = true;
  L->windows = n;
  L->fixes_used = fixes;
  rq->learn.on = true;
  rq->learn.rate_mean = rmean;
  rq->learn.rate_sigma = sqrt(rvar);
  rq->learn.rate_prior_sigma = L->rate_prior_sigma;
  rq->learn.mass_kg = mass;
  rq->learn.wind_ratio = ratio;
}

/* The state the re-prediction starts from: in a steady fall, the fixes of
 * the last TRACKING_WINDOW_S carried to the newest fix's time at their
 * mean velocity and averaged, rather than the newest fix alone (whose
 * error would move every pipeline's expected landing by as much).  Its
 * sigma: the fixes' over sqrt(m), doubled in variance for their errors'
 * correlation over the window (a swing), and never below what the
 * velocity's error adds over the window's mean lag. */
static void smooth_state(tracking_t *tr, const traj_scenario_t *s, int body, pipe_request_t *rq)
{
  const body_track_t *bt = &tr->body[body];
  const traj_body_t *tb = &s->body[body];
  const tracking_fix_t *l = fix_at(tr, bt, bt->count - 1);
  int i0 = bt->count - 1;
  while (i0 > 0 && l->t_s - fix_at(tr, bt, i0 - 1)->t_s <= TRACKING_WINDOW_S)
    i0--;
  int m = bt->count - i0;
  const tracking_fix_t *a = fix_at(tr, bt, i0);
  int ka = phase_at(tb, a->t_s);
  if (m < 3 || ka < 0 || ka != phase_at(tb, l->t_s))
    return;
  const traj_phase_t *ph = &tb->phase[ka];
  double vt = terminal_speed(s, ph, l->t_s, l->y);
  if (!isfinite(vt) || a->t_s < fmax(ph->t_start_s, ph->t_b_s) + TRACKING_SETTLE_TAU * vt /
                                    gravity_at(s, l->y))
    return;
  double v[3] = { 0, 0, 0 }, p[3] = { 0, 0, 0 }, sv2 = 0.0, sp2 = 0.0, lag = 0.0;
  for (int i = i0; i < bt->count; i++) {
    const tracking_fix_t *f = fix_at(tr, bt, i);
    for (int k = 0; k < 3; k++)
      v[k] += f->y[3 + k] / m;
    sv2 += f->vel_sigma_mps * f->vel_sigma_mps;
    sp2 += f->pos_sigma_m * f->pos_sigma_m;
  }
  for (int i = i0; i < bt->count; i++) {
    const tracking_fix_t *f = fix_at(tr, bt, i);
    for (int k = 0; k < 3; k++)
      p[k] += (f->y[k] + v[k] * (l->t_s - f->t_s)) / m;
    lag += (l->t_s - f->t_s) / m;
  }
  double sv = sqrt(2.0 * sv2) / m, sp = sqrt(2.0 * sp2) / m;
  sp = sqrt(sp * sp + sv * lag * sv * lag);
  if (!(sp < l->pos_sigma_m))
    return;
  for (int k = 0; k < 3; k++) {
    rq->track_y[k] = p[k];
    rq->track_y[3 + k] = v[k];
  }
  rq->track_pos_3sigma_m = 3.0 * sp;
  rq->track_vel_3sigma_mps = 3.0 * fmin(sv, l->vel_sigma_mps);
}

fp_status_t tracking_fill_request(tracking_t *tr, const traj_scenario_t *s, const mission_t *m,
                                  int body, pipe_request_t *rq, fp_error_t *err)
{
  const tracking_fix_t *l = tracking_last(tr, body);
  if (!l || !s || !m || body >= s->n_bodies)
    return fp_fail(err, FP_ERR_ARG, "tracking: body %d has no accepted fix to re-predict from",
                   body);
  rq->track_body = body;
  rq->track_t_s = l->t_s;
  memcpy(rq->track_y, l->y, sizeof rq->track_y);
  rq->track_pos_3sigma_m = 3.0 * l->pos_sigma_m;
  rq->track_vel_3sigma_mps = 3.0 * l->vel_sigma_mps;
  smooth_state(tr, s, body, rq);
  learn(tr, s, m, body, rq);
  return FP_OK;
}
