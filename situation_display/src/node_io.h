/*
 * IDL conversions of the display's inputs into the scene's structs, one
 * function per topic (FlightPipeline goes through fp/monitor_io.h's
 * mio_pipeline_from_msg, HelicopterState through mio_heli_from_msg).
 * Node code: includes the IDL types.
 */
#ifndef DISPLAY_NODE_IO_H
#define DISPLAY_NODE_IO_H

#include "display/scene.h"
#include "flight_pipeline.h"

void dio_track_from_msg(const fp_BodyTrack *msg, scene_track_t *out);

/* Convert and validate (scene_advisory_validate); *out unchanged on error. */
fp_status_t dio_advisory_from_msg(const fp_SafetyAdvisory *msg, scene_advisory_t *out,
                                  fp_error_t *err);

/* Convert and validate (scene_route_validate); *out unchanged on error. */
fp_status_t dio_route_from_msg(const fp_SearchRoute *msg, scene_route_t *out, fp_error_t *err);

/* A NodeStatus heard at heard_mono_s. */
void dio_node_from_msg(const fp_NodeStatus *msg, double heard_mono_s, scene_node_t *out);

#endif
