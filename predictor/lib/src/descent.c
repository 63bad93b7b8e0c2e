/*
 * Batched descent integration with ARKODE ERKStep (see traj/descent.h).
 *
 * Main invariant of the stepping loop: between steps, y_prev/t_prev hold the
 * state at the start of the step just taken and h_prev each sample's height
 * there, so every level crossing and the landing lie inside [t_prev, t] and
 * are found on the Hermite interpolant of that step.
 *
 * Layout: the batch state is stored component-major (structure of arrays):
 * component c (east, north, up, v_east, v_north, v_up) of sample i is at
 * c * cap + i, so the vectorised right-hand side reads and writes it
 * in place; the interfaces take and return samples as 6-blocks.
 *
 * Chunks: a call integrates its samples TRAJ_CHUNK at a time (one system of
 * at most 6 TRAJ_CHUNK states), so the vectors stay in cache and the step
 * size, set by the worst sample of the system (the max norm below), is that
 * of a fixed-size batch: the cost per sample does not grow with n.
 */
#include "traj/descent.h"

#include <arkode/arkode_erkstep.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>

#include "model_core.h"
#include "nvec_fast.h"
#include "simd.h"

enum { TRAJ_CHUNK = 128 };

struct traj_integrator {
  size_t max_samples;  /* largest n of a call */
  size_t cap;          /* samples per chunk: min(max_samples, TRAJ_CHUNK) */
  SUNContext ctx;
  N_Vector y;
  void *mem;
  /* per-call context used by the callbacks */
  const traj_scenario_t *s;
  const traj_phase_t *phase;
  const traj_sample_t *samples;
  size_t n;
  bool *frozen;        /* cap */
  double *cw, *sw;     /* cos/sin of each sample's wind rotation */
  /* the samples' factors as arrays, and 1/0 for falling/frozen (rhs_fn) */
  double *rho_s, *wind_s, *dmass, *cd_s, *live;
  double *werr_e, *werr_n; /* additive wind error deviates (traj_sample_t) */
  size_t n_active;
  double *y_prev;      /* 6 * cap, component-major like y */
  double *h_prev;      /* cap */
  size_t *lcur;        /* cap: first level at or above h_prev (levels only) */
  traj_stats_t stats;
  int table;           /* ARKODE table in use */
};

static int table_of(mission_method_t m)
{
  return m == MISSION_METHOD_BOGACKI_SHAMPINE ? ARKODE_BOGACKI_SHAMPINE_4_2_3
                                              : ARKODE_DORMAND_PRINCE_7_4_5;
}

/* Sample i's 6-block from a component-major batch of m samples. */
static inline void gather6(const double *soa, size_t m, size_t i, double out[6])
{
  for (int c = 0; c < 6; c++)
    out[c] = soa[(size_t)c * m + i];
}

static inline void scatter6(double *soa, size_t m, size_t i, const double in[6])
{
  for (int c = 0; c < 6; c++)
    soa[(size_t)c * m + i] = in[c];
}

/* Error norm: the largest over samples of each sample's RMS weighted norm.
 * Installed in the vector's operations table, so ARKODE's clones use it. */
TRAJ_SIMD static sunrealtype norm_max_over_samples(N_Vector x, N_Vector w)
{
  const sunrealtype *restrict xd = NV_DATA_S(x), *restrict wd = NV_DATA_S(w);
  size_t m = (size_t)NV_LENGTH_S(x) / 6;
  double worst = 0.0;
#pragma omp simd reduction(max : worst)
  for (size_t i = 0; i < m; i++) {
    double sum = 0.0;
    for (size_t k = 0; k < 6; k++) {
      double v = xd[k * m + i] * wd[k * m + i];
      sum += v * v;
    }
    worst = sum > worst ? sum : worst;
  }
  return sqrt(worst / 6.0);
}

/* Weights 1/(rtol |y| + atol); 0 for landed samples and unused slots
 * (live[] is 0 there), so they never limit the step. */
TRAJ_SIMD static int ewt_fn(N_Vector y, N_Vector ewt, void *ud)
{
  traj_integrator_t *it = ud;
  const double *restrict yd = NV_DATA_S(y);
  double *restrict w = NV_DATA_S(ewt);
  const double *restrict live = it->live;
  const traj_scenario_t *s = it->s;
  const size_t m = it->cap;
  const double rtol = s->rtol;
  for (size_t k = 0; k < 6; k++) {
    const double atol = k < 3 ? s->atol_pos_m : s->atol_vel_mps;
    const double *restrict yk = yd + k * m;
    double *restrict wk = w + k * m;
#pragma omp simd
    for (size_t i = 0; i < m; i++)
      wk[i] = live[i] / (rtol * fabs(yk[i]) + atol);
  }
  return 0;
}

/*
 * The batched right-hand side: the equations of traj_deriv_inline()
 * (model_core.h), written over structure-of-arrays scratch and without
 * branches so that the compiler vectorises the loop over samples (the phase,
 * and so the drag schedule, is common to the batch; frozen samples are
 * computed and multiplied by 0).  tests/unit/test_descent.c checks it
 * against the scalar form.
 */
TRAJ_SIMD static int rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void *ud)
{
  traj_integrator_t *it = ud;
  const traj_scenario_t *s = it->s;
  const double *yd = NV_DATA_S(y);
  double *d = NV_DATA_S(ydot);
  const size_t n = it->n, M = it->cap;
  double cds_phase, ma_per_rho;
  traj_phase_drag_inline(it->phase, t, 1.0, &cds_phase, &ma_per_rho); /* m_a is linear in rho */
  const double mass_phase = it->phase->mass_kg;
  const double site = s->site_alt_msl_m;
  const traj_air_t *air = &s->air;
  const double alt0 = air->alt0_m, inv_step = air->inv_step;
  const unsigned kmaxu = (unsigned)(air->n - 2);
  const double *nodef = &air->node[0][0];
  const geo_frame_t *f = &s->frame;
  const double ire = f->inv_r_east, irn = f->inv_r_north, irm = f->inv_r_mean;
  const traj_fields_t *F = &s->fields;
  const double om0 = f->omega_enu[0], om1 = f->omega_enu[1], om2 = f->omega_enu[2];
  const double cor = s->earth_rotation ? 2.0 : 0.0;
  const double printed = s->printed_added_mass ? 1.0 : 0.0;
  const double *restrict pe = yd, *restrict pn = pe + M, *restrict pu = pn + M;
  const double *restrict qe = pu + M, *restrict qn = qe + M, *restrict qu = qn + M;
  double *restrict de = d, *restrict dn = de + M, *restrict du = dn + M;
  double *restrict oe = du + M, *restrict on = oe + M, *restrict ou = on + M;
  const double *restrict live = it->live, *restrict rs = it->rho_s, *restrict ws = it->wind_s,
                         *restrict dm = it->dmass, *restrict cs = it->cd_s,
                         *restrict cw = it->cw, *restrict sw = it->sw,
                         *restrict xe = it->werr_e, *restrict xn = it->werr_n;
#pragma omp simd
  for (size_t i = 0; i < n; i++) {
    const double e = pe[i], no = pn[i], u = pu[i], ve = qe[i], vn = qn[i], vu = qu[i];
    /* height above the site (geo_frame_height) */
    double kk = e * e * ire + no * no * irn, sx = 1.0 + u * irm;
    double h = u + kk / (sx + sqrt(sx * sx + kk * irm));
    /* air table (traj_air_at); clamps in branch-free form */
    double x = (site + h - alt0) * inv_step;
    x = 0.5 * (x + fabs(x));
    /* unsigned, so that NaN (converted to INT_MIN) lands on the clamp too */
    unsigned ku = (unsigned)(int)x;
    ku = ku > kmaxu ? kmaxu : ku;
    double wt = x - (double)ku;
    wt = 0.5 * (wt + 1.0 - fabs(wt - 1.0));
    /* indexed, not as a pointer: the gather then vectorises */
    int k = TRAJ_AIR_COLS * (int)ku;
    const int k1 = TRAJ_AIR_COLS;
    double rho = (nodef[k] + wt * (nodef[k + k1] - nodef[k])) * rs[i];
    double ae = nodef[k + 1] + wt * (nodef[k + k1 + 1] - nodef[k + 1]);
    double an = nodef[k + 2] + wt * (nodef[k + k1 + 2] - nodef[k + 2]);
    double asg = nodef[k + 3] + wt * (nodef[k + k1 + 3] - nodef[k + 3]);
    /* rotating the from-direction clockwise rotates the wind vector
     * clockwise; the additive error (sounding wind model) is 0 x 0 otherwise */
    double we = ws[i] * (cw[i] * ae + sw[i] * an) + xe[i] * asg;
    double wn = ws[i] * (-sw[i] * ae + cw[i] * an) + xn[i] * asg;
    /* gravity and the body's local east and north (traj_fields_eval) */
    const double ee = e * e, nn = no * no, uu = u * u, en = e * no, eu = e * u, nu = no * u;
#define TRAJ_FIELD(j)                                                                      \
  (F->c[j] + F->m[0][j] * e + F->m[1][j] * no + F->m[2][j] * u + F->m[3][j] * ee +           \
   F->m[4][j] * nn + F->m[5][j] * uu + F->m[6][j] * en + F->m[7][j] * eu + F->m[8][j] * nu)
    double g0 = TRAJ_FIELD(0), g1 = TRAJ_FIELD(1), g2 = TRAJ_FIELD(2);
    double vre = ve - (we * TRAJ_FIELD(3) + wn * TRAJ_FIELD(6));
    double vrn = vn - (we * TRAJ_FIELD(4) + wn * TRAJ_FIELD(7));
    double vru = vu - (we * TRAJ_FIELD(5) + wn * TRAJ_FIELD(8));
#undef TRAJ_FIELD
    double vrel = sqrt(vre * vre + vrn * vrn + vru * vru);
    double m = mass_phase + dm[i];
    double inv_mt = 1.0 / (m + ma_per_rho * rho);
    /* Zou 2024, eq. (4): drag rho CdS V_rel^2 / 2 against v_r, over m + m_a;
     * gravity over the same (consistent form) or not (printed form) */
    double k_drag = 0.5 * rho * cds_phase * cs[i] * vrel * inv_mt;
    double k_grav = printed + (1.0 - printed) * m * inv_mt;
    /* Coriolis: -2 omega x v */
    oe[i] = live[i] * (-k_drag * vre + k_grav * g0 - cor * (om1 * vu - om2 * vn));
    on[i] = live[i] * (-k_drag * vrn + k_grav * g1 - cor * (om2 * ve - om0 * vu));
    ou[i] = live[i] * (-k_drag * vru + k_grav * g2 - cor * (om0 * vn - om1 * ve));
    de[i] = live[i] * ve;
    dn[i] = live[i] * vn;
    du[i] = live[i] * vu;
  }
  for (size_t c = 0; c < 6; c++)
    for (size_t i = n; i < M; i++)
      d[c * M + i] = 0.0;
  it->stats.rhs_evals += (long)it->n_active;
  return 0;
}

/* (Re)create the ERKStep memory for a Butcher table.  A table of fewer
 * stages set on existing memory with ERKStepSetTableNum leaks the extra
 * stage vectors in SUNDIALS 6.4 (LeakSanitizer), so a change of table makes
 * new memory; creation is cheap next to one batch. */
static int erk_setup(traj_integrator_t *it, int table)
{
  if (it->mem)
    ERKStepFree(&it->mem);
  it->mem = ERKStepCreate(rhs_fn, 0.0, it->y, it->ctx);
  int flag = it->mem ? 0 : -1;
  if (!flag)
    flag = ERKStepSetTableNum(it->mem, (ARKODE_ERKTableID)table);
  if (!flag)
    flag = ERKStepSetInterpolantDegree(it->mem, 3);
  if (!flag)
    flag = ERKStepSetUserData(it->mem, it);
  if (!flag)
    flag = ERKStepWFtolerances(it->mem, ewt_fn);
  it->table = flag ? -1 : table;
  return flag;
}

traj_integrator_t *traj_integrator_create(size_t max_samples, fp_error_t *err)
{
  if (max_samples == 0) {
    fp_fail(err, FP_ERR_ARG, "traj_integrator_create: max_samples must be positive");
    return NULL;
  }
  traj_integrator_t *it = calloc(1, sizeof *it);
  if (!it) {
    fp_fail(err, FP_ERR_NOMEM, "traj_integrator_create: out of memory");
    return NULL;
  }
  it->max_samples = max_samples;
  const size_t cap = max_samples < TRAJ_CHUNK ? max_samples : TRAJ_CHUNK;
  it->cap = cap;
  it->frozen = calloc(cap, sizeof *it->frozen);
  it->cw = calloc(cap, sizeof *it->cw);
  it->sw = calloc(cap, sizeof *it->sw);
  it->y_prev = calloc(6 * cap, sizeof *it->y_prev);
  it->h_prev = calloc(cap, sizeof *it->h_prev);
  it->rho_s = calloc(cap, sizeof(double));
  it->wind_s = calloc(cap, sizeof(double));
  it->werr_e = calloc(cap, sizeof(double));
  it->werr_n = calloc(cap, sizeof(double));
  it->dmass = calloc(cap, sizeof(double));
  it->cd_s = calloc(cap, sizeof(double));
  it->live = calloc(cap, sizeof(double));
  it->lcur = calloc(cap, sizeof *it->lcur);
  if (!it->frozen || !it->cw || !it->sw || !it->y_prev || !it->h_prev || !it->rho_s ||
      !it->wind_s || !it->werr_e || !it->werr_n || !it->dmass || !it->cd_s || !it->live || !it->lcur) {
    fp_fail(err, FP_ERR_NOMEM, "traj_integrator_create: out of memory");
    traj_integrator_destroy(it);
    return NULL;
  }
  if (SUNContext_Create(NULL, &it->ctx) != 0) {
    fp_fail(err, FP_ERR_INTEGRATOR, "SUNContext_Create failed");
    traj_integrator_destroy(it);
    return NULL;
  }
  it->y = N_VNew_Serial((sunindextype)(6 * cap), it->ctx);
  if (!it->y) {
    fp_fail(err, FP_ERR_NOMEM, "N_VNew_Serial(%zu) failed", 6 * cap);
    traj_integrator_destroy(it);
    return NULL;
  }
  N_VConst(0.0, it->y);
  N_VEnableFusedOps_Serial(it->y, SUNTRUE);
  traj_nvec_fast_install(it->y);
  it->y->ops->nvwrmsnorm = norm_max_over_samples;
  int flag = erk_setup(it, ARKODE_BOGACKI_SHAMPINE_4_2_3);
  if (flag) {
    fp_fail(err, FP_ERR_INTEGRATOR, "ERKStep set-up failed (flag %d)", flag);
    traj_integrator_destroy(it);
    return NULL;
  }
  return it;
}

void traj_integrator_destroy(traj_integrator_t *it)
{
  if (!it)
    return;
  if (it->mem)
    ERKStepFree(&it->mem);
  if (it->y)
    N_VDestroy(it->y);
  if (it->ctx)
    SUNContext_Free(&it->ctx);
  free(it->frozen);
  free(it->cw);
  free(it->sw);
  free(it->y_prev);
  free(it->h_prev);
  free(it->rho_s);
  free(it->wind_s);
  free(it->werr_e);
  free(it->werr_n);
  free(it->dmass);
  free(it->cd_s);
  free(it->live);
  free(it->lcur);
  free(it);
}

static int find_phase(const traj_body_t *b, double t);

/* Per-call set-up of the samples' factor arrays that rhs_fn reads. */
static void load_samples(traj_integrator_t *it, size_t n)
{
  for (size_t i = 0; i < n; i++) {
    double a = it->samples[i].wind_dir_deg * GEO_DEG;
    it->cw[i] = cos(a);
    it->sw[i] = sin(a);
    it->rho_s[i] = it->samples[i].rho_scale;
    it->wind_s[i] = it->samples[i].wind_scale;
    it->werr_e[i] = it->samples[i].wind_err_e;
    it->werr_n[i] = it->samples[i].wind_err_n;
    it->dmass[i] = it->samples[i].dmass_kg;
    it->cd_s[i] = it->samples[i].cd_scale;
    it->live[i] = 1.0;
    it->frozen[i] = false;
  }
  for (size_t i = n; i < it->cap; i++) {
    it->live[i] = 0.0;
    it->frozen[i] = true;
  }
}

fp_status_t traj_integrator_eval_rhs(traj_integrator_t *it, const traj_scenario_t *s, int body,
                                     double t, size_t n, const double *y,
                                     const traj_sample_t *samples, double *dy, fp_error_t *err)
{
  if (!it || !s || !y || !samples || !dy || n == 0 || n > it->max_samples || body < 0 ||
      body >= s->n_bodies)
    return fp_fail(err, FP_ERR_ARG, "traj_integrator_eval_rhs: bad arguments");
  const traj_body_t *b = &s->body[body];
  int k = find_phase(b, t);
  if (k < 0)
    return fp_fail(err, FP_ERR_ARG, "traj_integrator_eval_rhs: %s has no phase at %g s",
                   b->name, t);
  N_Vector out = N_VClone(it->y);
  if (!out)
    return fp_fail(err, FP_ERR_NOMEM, "traj_integrator_eval_rhs: out of memory");
  it->s = s;
  it->phase = &b->phase[k];
  for (size_t off = 0; off < n; off += it->cap) {
    size_t nc = n - off < it->cap ? n - off : it->cap;
    it->n = nc;
    it->n_active = nc;
    it->samples = samples + off;
    load_samples(it, nc);
    double *yd = N_VGetArrayPointer(it->y);
    memset(yd, 0, 6 * it->cap * sizeof *yd);
    for (size_t i = 0; i < nc; i++)
      scatter6(yd, it->cap, i, y + 6 * (off + i));
    rhs_fn(t, it->y, out, it);
    for (size_t i = 0; i < nc; i++)
      gather6(N_VGetArrayPointer(out), it->cap, i, dy + 6 * (off + i));
  }
  N_VDestroy(out);
  return FP_OK;
}

traj_stats_t traj_integrator_stats(const traj_integrator_t *it)
{
  return it->stats;
}

/* Cubic Hermite interpolation of position (whose derivative is the velocity
 * held in the state) between a = y(t0) and b = y(t0 + dt), at fraction x. */
static void hermite(const double *a, const double *b, double dt, double x, double p[3],
                    double v[3])
{
  double x2 = x * x, x3 = x2 * x;
  double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x;
  double h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
  double d00 = 6 * x2 - 6 * x, d10 = 3 * x2 - 4 * x + 1;
  double d01 = -6 * x2 + 6 * x, d11 = 3 * x2 - 2 * x;
  for (int k = 0; k < 3; k++) {
    p[k] = h00 * a[k] + h10 * dt * a[3 + k] + h01 * b[k] + h11 * dt * b[3 + k];
    if (v)
      v[k] = (d00 * a[k] + d01 * b[k]) / dt + d10 * a[3 + k] + d11 * b[3 + k];
  }
}

/* Fraction x in (0, 1] of the step at which the height crosses `level`,
 * given height(0) > level >= height(1): Illinois (modified regula falsi). */
static double find_crossing(const traj_scenario_t *s, const double *a, const double *b,
                            double dt, double level, double ha, double hb)
{
  double x0 = 0.0, x1 = 1.0, f0 = ha - level, f1 = hb - level;
  if (f1 == 0.0)
    return 1.0;
  int side = 0;
  double x = 1.0;
  for (int iter = 0; iter < 60; iter++) {
    x = (x0 * f1 - x1 * f0) / (f1 - f0);
    double p[3];
    hermite(a, b, dt, x, p, NULL);
    double fx = traj_height_agl(s, p) - level;
    if (fabs(fx) < 1e-5 || (x1 - x0) * dt < 1e-9) /* 0.01 mm, or 1 ns */
      break;
    if (fx > 0.0) {
      x0 = x;
      f0 = fx;
      if (side == -1)
        f1 *= 0.5;
      side = -1;
    } else {
      x1 = x;
      f1 = fx;
      if (side == 1)
        f0 *= 0.5;
      side = 1;
    }
  }
  return x;
}

static int find_phase(const traj_body_t *b, double t)
{
  for (int k = 0; k < b->n_phases; k++)
    if (t >= b->phase[k].t_start_s && t < b->phase[k].t_end_s)
      return k;
  return -1;
}

/* Process one accepted step for every active sample; returns how many are
 * still falling. */
static size_t after_step(traj_integrator_t *it, double t_prev, double t, const double *y,
                         traj_result_t *res, const traj_levels_t *lv, const traj_times_t *tm)
{
  const traj_scenario_t *s = it->s;
  const size_t m = it->cap;
  double dt = t - t_prev;
  size_t active = 0;
  for (size_t i = 0; i < it->n; i++) {
    if (it->frozen[i])
      continue;
    double a[6], b[6];
    gather6(it->y_prev, m, i, a);
    gather6(y, m, i, b);
    if (tm) {
      /* requested times inside this step (before any landing in it: the
       * landing check below marks later ones NAN by never reaching them) */
      double t_land_cap = t;
      for (size_t k = 0; k < tm->n; k++) {
        double tk = tm->t_s[k];
        if (!(tk > t_prev && tk <= t_land_cap))
          continue;
        double *o = tm->y + (i * tm->n + k) * 6;
        hermite(a, b, dt, (tk - t_prev) / dt, o, o + 3);
      }
    }
    double ha = it->h_prev[i], hb = traj_height_agl(s, b);
    if (lv && lv->n > 0) {
      /* Levels crossed in this step: hb <= L < ha.  lo = the first level
       * at or above hb, walked from the previous step's (a step crosses
       * few levels, so this is a step or two, not a bisection). */
      size_t lo = it->lcur[i];
      while (lo > 0 && lv->h_agl_m[lo - 1] >= hb)
        lo--;
      while (lo < lv->n && lv->h_agl_m[lo] < hb)
        lo++;
      it->lcur[i] = lo;
      for (size_t j = lo; j < lv->n && lv->h_agl_m[j] < ha; j++) {
        double L = lv->h_agl_m[j];
        double x = find_crossing(s, a, b, dt, L, ha, hb), p[3];
        hermite(a, b, dt, x, p, NULL);
        lv->t_s[i * lv->n + j] = t_prev + x * dt;
        lv->east_m[i * lv->n + j] = p[0];
        lv->north_m[i * lv->n + j] = p[1];
      }
    }
    if (hb <= 0.0) {
      double x = find_crossing(s, a, b, dt, 0.0, ha, hb);
      hermite(a, b, dt, x, res[i].land, res[i].vel_land);
      res[i].t_land_s = t_prev + x * dt;
      if (tm) /* times after the landing: the body is on the ground */
        for (size_t k = 0; k < tm->n; k++)
          if (tm->t_s[k] > res[i].t_land_s)
            for (int c = 0; c < 6; c++)
              tm->y[(i * tm->n + k) * 6 + (size_t)c] = NAN;
      it->frozen[i] = true;
      it->live[i] = 0.0;
      continue;
    }
    it->h_prev[i] = hb;
    active++;
  }
  return active;
}

fp_status_t traj_integrate(traj_integrator_t *it, const traj_scenario_t *s, int body,
                           double t0_s, size_t n, const double *y0,
                           const traj_sample_t *samples, traj_result_t *res,
                           const traj_levels_t *levels, fp_error_t *err)
{
  return traj_integrate_ex(it, s, body, t0_s, n, y0, samples, res, levels, NULL, err);
}

static fp_status_t integrate_chunk(traj_integrator_t *it, const traj_body_t *b, int body, int k,
                                   double t0_s, size_t n, const double *y0,
                                   const traj_sample_t *samples, traj_result_t *res,
                                   const traj_levels_t *levels, const traj_times_t *times,
                                   fp_error_t *err);

fp_status_t traj_integrate_ex(traj_integrator_t *it, const traj_scenario_t *s, int body,
                              double t0_s, size_t n, const double *y0,
                              const traj_sample_t *samples, traj_result_t *res,
                              const traj_levels_t *levels, const traj_times_t *times,
                              fp_error_t *err)
{
  if (!it || !s || !y0 || !res || n == 0 || n > it->max_samples)
    return fp_fail(err, FP_ERR_ARG, "traj_integrate: %zu samples for an integrator of %zu",
                   n, it ? it->max_samples : 0);
  if (body < 0 || body >= s->n_bodies)
    return fp_fail(err, FP_ERR_ARG, "traj_integrate: no body %d", body);
  const traj_body_t *b = &s->body[body];
  int k = find_phase(b, t0_s);
  if (k < 0)
    return fp_fail(err, FP_ERR_ARG, "traj_integrate: %s starts at %g s, not %g s", b->name,
                   b->t_first_s, t0_s);
  it->s = s;
  it->stats = (traj_stats_t){ 0, 0 };
  traj_sample_t *own = NULL;
  if (!samples) {
    own = malloc(n * sizeof *own);
    if (!own)
      return fp_fail(err, FP_ERR_NOMEM, "traj_integrate: out of memory");
    for (size_t i = 0; i < n; i++)
      own[i] = traj_sample_nominal;
    it->samples = own;
  }
  if (table_of(s->method) != it->table) {
    int flag = erk_setup(it, table_of(s->method));
    if (flag) {
      free(own);
      return fp_fail(err, FP_ERR_INTEGRATOR, "ERKStep set-up failed (flag %d)", flag);
    }
  }
  const traj_sample_t *all = own ? own : samples;
  for (size_t i = 0; i < n; i++) {
    double h = traj_height_agl(s, y0 + 6 * i);
    res[i].t_land_s = NAN;
    for (int p = 0; p < MISSION_MAX_PARTS; p++)
      for (int c = 0; c < 6; c++)
        res[i].sep_state[p][c] = NAN;
    if (isnan(h)) {
      free(own);
      return fp_fail(err, FP_ERR_ARG, "traj_integrate: %s sample %zu starts at no height",
                     b->name, i);
    }
  }
  if (levels)
    for (size_t j = 1; j < levels->n; j++)
      if (!(levels->h_agl_m[j] > levels->h_agl_m[j - 1])) {
        free(own);
        return fp_fail(err, FP_ERR_ARG, "traj_integrate: level heights must ascend "
                       "(level %zu: %g m after %g m)", j, levels->h_agl_m[j],
                       levels->h_agl_m[j - 1]);
      }
  if (times) {
    for (size_t j = 0; j < n * times->n * 6; j++)
      times->y[j] = NAN;
    for (size_t i = 0; i < n; i++)
      for (size_t q = 0; q < times->n; q++)
        if (times->t_s[q] == t0_s)
          memcpy(times->y + (i * times->n + q) * 6, y0 + 6 * i, 6 * sizeof(double));
  }
  if (levels)
    for (size_t j = 0; j < n * levels->n; j++)
      levels->t_s[j] = levels->east_m[j] = levels->north_m[j] = NAN;
  fp_status_t rc = FP_OK;
  for (size_t off = 0; off < n && rc == FP_OK; off += it->cap) {
    size_t nc = n - off < it->cap ? n - off : it->cap;
    traj_levels_t lv;
    traj_times_t tm;
    if (levels)
      lv = (traj_levels_t){ levels->n, levels->h_agl_m, levels->t_s + off * levels->n,
                            levels->east_m + off * levels->n, levels->north_m + off * levels->n };
    if (times)
      tm = (traj_times_t){ times->n, times->t_s, times->y + off * times->n * 6 };
    rc = integrate_chunk(it, b, body, k, t0_s, nc, y0 + 6 * off, all + off, res + off,
                         levels ? &lv : NULL, times ? &tm : NULL, err);
  }
  free(own);
  return rc;
}

/* One chunk of at most it->cap samples (traj_integrate_ex has checked the
 * arguments and initialised the outputs). */
static fp_status_t integrate_chunk(traj_integrator_t *it, const traj_body_t *b, int body, int k,
                                   double t0_s, size_t n, const double *y0,
                                   const traj_sample_t *samples, traj_result_t *res,
                                   const traj_levels_t *levels, const traj_times_t *times,
                                   fp_error_t *err)
{
  const traj_scenario_t *s = it->s;
  it->n = n;
  it->samples = samples;
  double *yd = N_VGetArrayPointer(it->y);
  memset(yd, 0, 6 * it->cap * sizeof *yd);
  for (size_t i = 0; i < n; i++) {
    scatter6(yd, it->cap, i, y0 + 6 * i);
    it->h_prev[i] = traj_height_agl(s, y0 + 6 * i);
    size_t lo = 0;
    while (levels && lo < levels->n && levels->h_agl_m[lo] < it->h_prev[i])
      lo++;
    it->lcur[i] = lo;
  }
  load_samples(it, n);
  /* A sample that starts at or below the site has landed already (a
   * tracked body near the ground, sampled within its measurement error):
   * it lands where and when it starts, and crosses no level. */
  size_t active = n;
  for (size_t i = 0; i < n; i++)
    if (!(it->h_prev[i] > 0.0)) {
      res[i].t_land_s = t0_s;
      memcpy(res[i].land, y0 + 6 * i, sizeof res[i].land);
      memcpy(res[i].vel_land, y0 + 6 * i + 3, sizeof res[i].vel_land);
      it->frozen[i] = true;
      it->live[i] = 0.0;
      active--;
    }
  memcpy(it->y_prev, yd, 6 * it->cap * sizeof *yd);
  const long steps0 = it->stats.steps; /* integrator.max_steps is per chunk */

  fp_status_t rc = FP_OK;
  double t = t0_s, t_end_all = t0_s + s->max_descent_s;
  it->n_active = active;
  bool restart = true;
  while (active > 0) {
    const traj_phase_t *ph = &b->phase[k];
    double tstop = fmin(ph->t_end_s, t_end_all);
    if (restart) {
      it->phase = ph;
      int flag = ERKStepReInit(it->mem, rhs_fn, t, it->y);
      if (!flag)
        flag = ERKStepSetStopTime(it->mem, tstop);
      if (flag) {
        rc = fp_fail(err, FP_ERR_INTEGRATOR, "%s: ERKStep restart at t = %g s failed "
                     "(flag %d)", b->name, t, flag);
        break;
      }
      restart = false;
    }
    double t_prev = t;
    int flag = ERKStepEvolve(it->mem, tstop, it->y, &t, ARK_ONE_STEP);
    if (flag < 0) {
      /* SUNDIALS 6.4 returns the name in memory of its own malloc */
      char *name = ERKStepGetReturnFlagName(flag);
      rc = fp_fail(err, FP_ERR_INTEGRATOR, "%s: ERKStepEvolve failed at t = %g s (flag "
                   "%d: %s)", b->name, t, flag, name ? name : "?");
      free(name);
      break;
    }
    it->stats.steps++;
    active = after_step(it, t_prev, t, yd, res, levels, times);
    it->n_active = active;
    for (size_t c = 0; c < 6; c++)
      memcpy(it->y_prev + c * it->cap, yd + c * it->cap, n * sizeof *yd);
    if (active == 0)
      break;
    if (it->stats.steps - steps0 >= s->max_steps) {
      rc = fp_fail(err, FP_ERR_NOT_LANDED, "%s: %zu of %zu samples still falling after "
                   "integrator.max_steps = %d steps (t = %.1f s)", b->name, active, n,
                   s->max_steps, t);
      break;
    }
    if (t >= tstop - 1e-9 * fmax(1.0, fabs(tstop))) {
      t = tstop;
      if (tstop >= t_end_all) {
        rc = fp_fail(err, FP_ERR_NOT_LANDED, "%s: %zu of %zu samples still falling %g s "
                     "after t = %g s (integrator.max_descent_s)", b->name, active, n,
                     s->max_descent_s, t0_s);
        break;
      }
      /* Phase boundary: record separations that happen here, then restart. */
      if (body == 0) {
        for (int p = 0; p < s->n_bodies - 1; p++) {
          if (fabs(s->body[1 + p].t_first_s - t) > 1e-9)
            continue;
          for (size_t i = 0; i < n; i++)
            if (!it->frozen[i])
              gather6(yd, it->cap, i, res[i].sep_state[s->body[1 + p].part_index]);
        }
      }
      k++;
      restart = true;
    }
  }
  return rc;
}
