fp_add_unit_test(test_geodesy SOURCES test_geodesy.c LIBS fp_common)
fp_add_unit_test(test_wind SOURCES test_wind.c LIBS fp_common)
fp_add_unit_test(test_mission SOURCES test_mission.c LIBS fp_common)
fp_add_unit_test(test_text SOURCES test_text.c LIBS fp_common)
fp_add_unit_test(test_atmosphere SOURCES test_atmosphere.c LIBS traj)
fp_add_unit_test(test_descent SOURCES test_descent.c LIBS traj PkgConfig::GSL TIMEOUT 120)
fp_add_unit_test(test_pipeline SOURCES test_pipeline.c LIBS traj PkgConfig::GSL TIMEOUT 300)
fp_add_unit_test(test_containment SOURCES test_containment.c LIBS traj PkgConfig::GSL TIMEOUT 120)
fp_add_unit_test(test_tracking SOURCES test_tracking.c LIBS traj PkgConfig::GSL TIMEOUT 300)
# The simulated tracked descent of the benchmarks and studies (traj/sim_descent.h).
fp_add_unit_test(test_sim_descent SOURCES test_sim_descent.c LIBS traj TIMEOUT 120)
fp_add_unit_test(test_safety SOURCES test_safety.c LIBS safety)
fp_add_unit_test(test_route SOURCES test_route.c LIBS fp_common)
# The route planner's RouteRequest and SearchRoute conversions (node_io.c).
fp_add_unit_test(test_route_io SOURCES test_route_io.c LIBS route_io)
# The IDL <-> struct conversions (generated types, no DDS traffic).
fp_add_unit_test(test_topics SOURCES test_topics.c LIBS predictor_io fp_node)
# The node skeleton's options and exit statuses (common/src/node_loop.c).
fp_add_unit_test(test_node_loop SOURCES test_node_loop.c LIBS fp_node)
# The route planner and the safety monitor agree (a property test over random pipelines).
# 82-90 s per case plain on a busy 2-core machine (issue 19): more than half of 120
fp_add_unit_test(test_route_safety SOURCES test_route_safety.c LIBS safety TIMEOUT 600)
# fp_monitor --timeline: what the demo's console shows and counts.
fp_add_unit_test(test_timeline SOURCES test_timeline.c ${PROJECT_SOURCE_DIR}/tools/monitor/timeline.c
                 LIBS fp_node)
target_include_directories(test_timeline PRIVATE ${PROJECT_SOURCE_DIR}/tools/monitor)
# The GeoJSON, KML and airspace exports (common/src/export.c).
fp_add_unit_test(test_export SOURCES test_export.c LIBS fp_common PkgConfig::JSONC)
# The situation display's scene and snapshot (no DDS).
fp_add_unit_test(test_scene SOURCES test_scene.c LIBS display_scene)
# Atomic, durable writes (common/src/fileutil.c): fsync, close and rename
# fail on request through link-time wrappers.
fp_add_unit_test(test_fileutil SOURCES test_fileutil.c LIBS fp_common)
target_link_options(test_fileutil PRIVATE -Wl,--wrap=fsync -Wl,--wrap=close -Wl,--wrap=rename)
# pipe_compute() keeps its previous result on error; the integrator fails on
# request through a link-time wrapper.
fp_add_unit_test(test_pipeline_keep SOURCES test_pipeline_keep.c LIBS traj)
target_link_options(test_pipeline_keep PRIVATE -Wl,--wrap=traj_integrate)
# The consumers' conversions: the safety monitor's advisory out, the
# display's inputs in, and the one track rule shared with the predictor.
fp_add_unit_test(test_consumer_io SOURCES test_consumer_io.c
                 ${PROJECT_SOURCE_DIR}/safety_monitor/src/node_io.c
                 ${PROJECT_SOURCE_DIR}/situation_display/src/node_io.c
                 LIBS predictor_io safety display_scene fp_node)
fp_add_unit_test(test_descent_file SOURCES test_descent_file.c LIBS fp_common)
fp_add_unit_test(test_wind_error SOURCES test_wind_error.c LIBS traj wind_fit PkgConfig::GSL TIMEOUT 120)
# The hindcast's core on shared real descents (predictor/src/hindcast_core.c).
fp_add_unit_test(test_hindcast SOURCES test_hindcast.c LIBS hindcast_core TIMEOUT 120)
