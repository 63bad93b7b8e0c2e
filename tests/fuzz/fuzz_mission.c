/*
 * Fuzz target: the mission parser and validator (common/src/mission.c) on
 * arbitrary text, as mission_load_text() reads a --config file.  The wind
 * file is resolved among the embedded files ("builtin:" directory), so a run
 * touches no file system.
 * Invariants: never a crash, leak or undefined behaviour; on FP_OK the
 * mission passes mission_validate() again and every value is finite and in
 * its documented range (docs/configuration.md); on error the output is
 * unchanged and the message is filled.
 */
#include "fuzz_input.h"
#include "fuzz_wind_check.h"

#include "fp/limits.h"
#include "fp/mission.h"


static void check_mission(const mission_t *m)
{
  fp_error_t err;
  FZ_CHECK(mission_validate(m, &err) == FP_OK);
  FZ_CHECK(fz_terminated(m->name, sizeof m->name) && fz_terminated(m->source, sizeof m->source));
  FZ_CHECK(fz_terminated(m->site.name, sizeof m->site.name));
  FZ_CHECK(fz_terminated(m->capsule.name, sizeof m->capsule.name));
  FZ_CHECK(fz_terminated(m->wind_file, sizeof m->wind_file));
  FZ_CHECK_IN(m->site.latitude_deg, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG);
  FZ_CHECK_IN(m->site.longitude_deg, -FP_LON_MAX_DEG, FP_LON_MAX_DEG);
  FZ_CHECK_IN(m->site.altitude_m, FP_SITE_ALT_MIN_M, FP_SITE_ALT_MAX_M);
  FZ_CHECK_IN(m->deployment.latitude_deg, -FP_LAT_MAX_DEG, FP_LAT_MAX_DEG);
  FZ_CHECK_IN(m->deployment.longitude_deg, -FP_LON_MAX_DEG, FP_LON_MAX_DEG);
  FZ_CHECK_IN(m->deployment.altitude_m, m->site.altitude_m + 200.0, FP_DEPLOY_ALT_MAX_M);
  FZ_CHECK_IN(m->deployment.speed_mps, 1.0, FP_SPEED_MAX_MPS);
  FZ_CHECK_IN(m->deployment.flight_path_deg, -90.0, 30.0);
  FZ_CHECK_IN(m->deployment.azimuth_deg, 0.0, 360.0);
  FZ_CHECK_IN(m->capsule.mass_kg, 1.0, 20000.0);
  FZ_CHECK_IN(m->capsule.cds_m2, 0.0, 100.0);
  FZ_CHECK(m->n_stages >= 1 && m->n_stages <= MISSION_MAX_STAGES);
  for (int i = 0; i < m->n_stages; i++) {
    const mission_stage_t *s = &m->stage[i];
    FZ_CHECK(fz_terminated(s->canopy, sizeof s->canopy));
    FZ_CHECK_IN(s->start_s, 0.0, 3600.0);
    FZ_CHECK_IN(s->inflated_s, s->start_s, 3600.0);
    if (i > 0)
      FZ_CHECK(s->start_s >= m->stage[i - 1].inflated_s);
    FZ_CHECK_IN(s->cds_m2, 0.01, 2000.0);
    FZ_CHECK_IN(s->exponent, 0.1, 12.0);
    FZ_CHECK_IN(s->d0_m, 0.0, 100.0);
    FZ_CHECK_IN(s->added_mass_coeff, 0.0, 2.0);
  }
  FZ_CHECK(m->n_parts >= 0 && m->n_parts <= MISSION_MAX_PARTS);
  for (int i = 0; i < m->n_parts; i++) {
    const mission_part_t *p = &m->part[i];
    FZ_CHECK(fz_terminated(p->name, sizeof p->name));
    FZ_CHECK(strcmp(p->name, m->capsule.name) != 0);
    for (int j = 0; j < i; j++)
      FZ_CHECK(strcmp(p->name, m->part[j].name) != 0);
    FZ_CHECK_IN(p->mass_kg, 0.01, 10000.0);
    FZ_CHECK_IN(p->cds_m2, 0.001, 2000.0);
    FZ_CHECK_IN(p->separation_s, 0.0, m->integrator.max_descent_s);
    FZ_CHECK_IN(p->d0_m, 0.0, 100.0);
    FZ_CHECK_IN(p->added_mass_coeff, 0.0, 2.0);
  }
  FZ_CHECK(m->model.added_mass_form == MISSION_ADDED_MASS_CONSISTENT ||
           m->model.added_mass_form == MISSION_ADDED_MASS_PRINTED);
  FZ_CHECK(m->integrator.method == MISSION_METHOD_DORMAND_PRINCE ||
           m->integrator.method == MISSION_METHOD_BOGACKI_SHAMPINE);
  FZ_CHECK_IN(m->integrator.rtol, 1e-12, 1e-2);
  FZ_CHECK_IN(m->integrator.atol_pos_m, 1e-9, 10.0);
  FZ_CHECK_IN(m->integrator.atol_vel_mps, 1e-10, 1.0);
  FZ_CHECK(m->integrator.max_steps >= 100 && m->integrator.max_steps <= 10000000);
  FZ_CHECK_IN(m->integrator.max_descent_s, 10.0, 86400.0);
  for (int k = 0; k < MF_COUNT; k++)
    FZ_CHECK_IN(m->three_sigma[k], 0.0, 3000.0);
  FZ_CHECK_IN(m->pipeline.level_step_m, 10.0, 5000.0);
  FZ_CHECK(m->pipeline.samples >= FP_SAMPLES_MIN && m->pipeline.samples <= FP_SAMPLES_MAX);
  FZ_CHECK(m->pipeline.sampler == MISSION_SAMPLER_HALTON ||
           m->pipeline.sampler == MISSION_SAMPLER_MC ||
           m->pipeline.sampler == MISSION_SAMPLER_RQMC);
  FZ_CHECK(m->pipeline.seed >= 0);
  FZ_CHECK(m->pipeline.rqmc_replicates >= 2 && m->pipeline.rqmc_replicates <= 1000);
  FZ_CHECK_IN(m->pipeline.coverage_probability, 0.5, 1.0);
  FZ_CHECK(m->pipeline.n_containment >= 1 && m->pipeline.n_containment <= MISSION_MAX_CONTAINMENT);
  for (int k = 0; k < m->pipeline.n_containment; k++)
    FZ_CHECK(m->pipeline.containment_p[k] > 0.0 && m->pipeline.containment_p[k] < 1.0 &&
             (k == 0 || m->pipeline.containment_p[k] > m->pipeline.containment_p[k - 1]));
  FZ_CHECK(m->pipeline.threads >= 1 && m->pipeline.threads <= 16);
  FZ_CHECK_IN(m->route.working_h_agl_m, 100.0,
              m->deployment.altitude_m - m->site.altitude_m);
  FZ_CHECK_IN(m->route.speed_kmh, 20.0, 600.0);
  FZ_CHECK_IN(m->route.step_deg, 0.01, 10.0);
  FZ_CHECK_IN(m->route.separation_m, 10.0, 20000.0);
  /* the decision's definition: p in (0, 1), and one the pipelines carry
   * when it is read */
  FZ_CHECK(m->decision.pipeline == MISSION_DECISION_ENVELOPE ||
           m->decision.pipeline == MISSION_DECISION_CONTAINMENT);
  FZ_CHECK(m->decision.probability > 0.0 && m->decision.probability < 1.0);
  bool listed = false;
  for (int k = 0; k < m->pipeline.n_containment; k++)
    listed = listed || m->pipeline.containment_p[k] == m->decision.probability;
  FZ_CHECK(m->decision.pipeline == MISSION_DECISION_ENVELOPE || listed);
  fz_check_wind_levels(&m->wind);
}

static fp_status_t parse(const char *text, void *out, fp_error_t *err)
{
  return mission_load_text(text, "fuzz.cfg", "builtin:", out, err);
}

static void check(const void *out) { check_mission(out); }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  static mission_t m, before;
  return fz_text_target(data, size, parse, check, &m, &before, sizeof m);
}
