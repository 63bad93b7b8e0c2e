/*
 * Fuzz target: the wind-sounding parser (common/src/wind.c) on arbitrary
 * text, as wind_load_file() reads a .wind file.
 * Invariants: never a crash, leak or undefined behaviour; on FP_OK the
 * profile passes wind_validate(), has 1 to WIND_MAX_LEVELS levels with
 * strictly ascending altitudes and finite, in-range values (temperature and
 * pressure NaN exactly when the rows had 3 columns, pressure falling with
 * altitude otherwise); on error the output is unchanged and the message is
 * filled.
 */
#include "fuzz_input.h"

#include "fp/wind.h"

static void check_profile(const wind_profile_t *w)
{
  fp_error_t err;
  FZ_CHECK(wind_validate(w, "fuzz.wind", &err) == FP_OK);
  FZ_CHECK(w->n >= 1 && w->n <= WIND_MAX_LEVELS);
  for (size_t k = 0; k < w->n; k++) {
    const wind_level_t *l = &w->level[k];
    FZ_CHECK_IN(l->alt_msl_m, WIND_ALT_MIN_M, WIND_ALT_MAX_M);
    FZ_CHECK_IN(l->speed_mps, 0.0, WIND_SPEED_MAX_MPS);
    FZ_CHECK_IN(l->dir_from_deg, 0.0, 360.0);
    if (w->has_thermo) {
      FZ_CHECK_IN(l->temp_k, WIND_TEMP_MIN_K, WIND_TEMP_MAX_K);
      FZ_CHECK_IN(l->pressure_pa, WIND_PRESS_MIN_PA, WIND_PRESS_MAX_PA);
    } else {
      FZ_CHECK(isnan(l->temp_k) && isnan(l->pressure_pa));
    }
    if (k > 0) {
      FZ_CHECK(l->alt_msl_m > w->level[k - 1].alt_msl_m);
      if (w->has_thermo)
        FZ_CHECK(l->pressure_pa < w->level[k - 1].pressure_pa);
    }
  }
  /* The interpolation stays finite everywhere, beyond the ends too. */
  double e, n;
  wind_at(w, 0.5 * (w->level[0].alt_msl_m + w->level[w->n - 1].alt_msl_m), &e, &n);
  FZ_CHECK(isfinite(e) && isfinite(n) && hypot(e, n) <= WIND_SPEED_MAX_MPS * (1.0 + 1e-12));
  wind_at(w, WIND_ALT_MAX_M + 1.0, &e, &n);
  FZ_CHECK(isfinite(e) && isfinite(n));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char *text = fz_text(data, size);
  static wind_profile_t w, before;
  memset(&w, 0xa5, sizeof w);
  before = w;
  fp_error_t err = { FP_OK, "" };
  fp_status_t rc = wind_parse(text, "fuzz.wind", &w, &err);
  if (rc == FP_OK) {
    check_profile(&w);
  } else {
    FZ_CHECK(rc > FP_OK && rc < FP_STATUS_COUNT);
    FZ_CHECK(err.code == rc && err.msg[0] != '\0' && fz_terminated(err.msg, sizeof err.msg));
    FZ_CHECK(memcmp(&w, &before, sizeof w) == 0);
  }
  free(text);
  return 0;
}
