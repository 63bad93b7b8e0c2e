/* fp_monitor --json: a project topic's sample as one JSON object (json.c). */
#ifndef FP_MONITOR_JSON_H
#define FP_MONITOR_JSON_H

#include "fp/node.h"

/* Print {"topic": NAME, "sample": {...every field, IDL names...}} and a
 * newline for sample d of topic t; non-finite numbers are null, enums are
 * their IDL names.  Extra members (may be NULL) are added at the top level
 * (e.g. "rejected": the reason a NodeStatus was not accepted). */
void monitor_print_json(fpn_topic_id_t t, const void *d, const char *rejected);

#endif
