/*
 * The NodeStatus naming rule (fp/node.h, docs/topics.md): in partition
 * fp.status.ROLE a node may be called ROLE or ROLE-..., nothing else.
 */
#include "harness.h"

#include <string.h>

#include "fp/node.h"

static bool allowed(const char *part, const char *node)
{
  char why[200];
  return fpn_status_name_check(part, node, why, sizeof why) == NULL;
}

TEST_CASE(a_role_reports_only_as_itself)
{
  CHECK(allowed("fp.status.predictor", "predictor"));
  CHECK(allowed("fp.status.predictor", "predictor-b"));
  CHECK(allowed("fp.status.safety_monitor", "safety_monitor-a"));
  CHECK(!allowed("fp.status.route_planner", "predictor"));       /* another role */
  CHECK(!allowed("fp.status.predictor", "predictorx"));          /* not a ROLE- name */
  CHECK(!allowed("fp.status.predictor", "predictor-"));          /* nothing after the dash */
  CHECK(!allowed("fp.status.predictor", "predicto"));
  CHECK(!allowed("fp.status.", "predictor"));                    /* no role */
  CHECK(!allowed("", "predictor"));                              /* the default partition */
  CHECK(!allowed("fp.status.*", "predictor"));                   /* a pattern is no role */
  char why[200];
  const char *r = fpn_status_name_check("fp.status.route_planner", "predictor", why, sizeof why);
  CHECK(r && strstr(r, "'predictor'") && strstr(r, "fp.status.route_planner"));
}
