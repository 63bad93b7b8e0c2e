# libFuzzer targets (built with -DFP_FUZZ=ON; see docs/fuzzing.md).  One line
# per target: tests/fuzz/NAME.c, plus the node sources it exercises.
fp_add_fuzz_target(fuzz_mission LIBS fp_common)
fp_add_fuzz_target(fuzz_wind LIBS fp_common)
fp_add_fuzz_target(fuzz_pio SOURCES ${PROJECT_SOURCE_DIR}/predictor/src/node_io.c
  LIBS traj fp_node)
fp_add_fuzz_target(fuzz_mio LIBS fp_node)
fp_add_fuzz_target(fuzz_safety LIBS safety)
fp_add_fuzz_target(fuzz_rio LIBS route_io)
fp_add_fuzz_target(fuzz_sio SOURCES ${PROJECT_SOURCE_DIR}/safety_monitor/src/node_io.c
  ${PROJECT_SOURCE_DIR}/situation_display/src/node_io.c LIBS safety display_scene fp_node)
fp_add_fuzz_target(fuzz_dio SOURCES ${PROJECT_SOURCE_DIR}/situation_display/src/node_io.c
  LIBS display_scene fp_node)
