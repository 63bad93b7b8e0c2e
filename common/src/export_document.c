/*
 * The exports' composition (fp/export.h): the containment circles beside
 * the envelopes, and the choice of writer, as the predictor's offline
 * exports and the display's live ones both need them.
 */
#include "fp/export.h"

void exp_add_containment(exp_input_t *in, double p, exp_circle_t *circles, size_t cap)
{
  size_t n = exp_containment_circles(in, p, circles, cap);
  in->circle = circles;
  in->n_circles = n;
}

fp_status_t exp_document(const exp_input_t *in, exp_doc_t doc, double block_m, exp_buf_t *out,
                         fp_error_t *err)
{
  switch (doc) {
  case EXP_DOC_GEOJSON: return exp_geojson(in, out, err);
  case EXP_DOC_KML: return exp_kml(in, out, err);
  case EXP_DOC_AIRSPACE: return exp_airspace(in, block_m, out, err);
  case EXP_N_DOCS: break;
  }
  return fp_fail(err, FP_ERR_ARG, "export: document %d unknown", (int)doc);
}
