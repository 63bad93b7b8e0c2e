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
#include "fuzz_wind_check.h"

#include "fp/wind.h"

static void check_profile(const wind_profile_t *w)
{
  fp_error_t err;
  FZ_CHECK(wind_validate(w, "fuzz.wind", &err) == FP_OK);
  fz_check_wind_levels(w);
  for (size_t k = 0; k < w->n; k++) {
    const wind_level_t *l = &w->level[k];
    if (w->has_thermo) {
      FZ_CHECK_IN(l->temp_k, WIND_TEMP_MIN_K, WIND_TEMP_MAX_K);
      FZ_CHECK_IN(l->pressure_pa, WIND_PRESS_MIN_PA, WIND_PRESS_MAX_PA);
      if (k > 0)
        FZ_CHECK(l->pressure_pa < w->level[k - 1].pressure_pa);
    } else {
      FZ_CHECK(isnan(l->temp_k) && isnan(l->pressure_pa));
    }
  }
  /* The interpolation stays finite everywhere, beyond the ends too. */
  double e, n;
  wind_at(w, 0.5 * (w->level[0].alt_msl_m + w->level[w->n - 1].alt_msl_m), &e, &n);
  FZ_CHECK(isfinite(e) && isfinite(n) && hypot(e, n) <= WIND_SPEED_MAX_MPS * (1.0 + 1e-12));
  wind_at(w, WIND_ALT_MAX_M + 1.0, &e, &n);
  FZ_CHECK(isfinite(e) && isfinite(n));
}

static fp_status_t parse(const char *text, void *out, fp_error_t *err)
{
  return wind_parse(text, "fuzz.wind", out, err);
}

static void check(const void *out) { check_profile(out); }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  static wind_profile_t w, before;
  return fz_text_target(data, size, parse, check, &w, &before, sizeof w);
}
