/* JSON helpers for the predictor's output files. */
#include <json-c/json.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "fp/fileutil.h"

json_object *json_num(double v)
{
  return isfinite(v) ? json_object_new_double(v) : NULL; /* NULL serialises as null */
}

int json_write_atomic(const char *path, json_object *root)
{
  json_c_set_serialization_double_format("%.10g", JSON_C_OPTION_THREAD);
  const char *text = json_object_to_json_string_ext(root, JSON_C_TO_STRING_PRETTY |
                                                              JSON_C_TO_STRING_NOSLASHESCAPE);
  fp_error_t err;
  if (fp_write_file_atomic(path, text, strlen(text), &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  return 0;
}
