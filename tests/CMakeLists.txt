# Tests: unit/ mirrors the libraries (no DDS), cli/ drives the executables.
add_compile_definitions(FP_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_subdirectory(unit)
if(FP_FUZZ)
  add_subdirectory(fuzz)
endif()
fp_add_unit_test(test_predictor_cli SOURCES cli/test_predictor_cli.c LIBS PkgConfig::JSONC)
target_compile_definitions(test_predictor_cli PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>"
  SIM_EXE="$<TARGET_FILE:telemetry_sim>" MONITOR_EXE="$<TARGET_FILE:fp_monitor>")
add_dependencies(test_predictor_cli predictor telemetry_sim fp_monitor)

# Integration: the real predictor process on a private DDS domain (loopback).
fp_add_unit_test(test_predictor_dds SOURCES integration/test_predictor_dds.c
  integration/itest.c LIBS fp_node TIMEOUT 120)
target_compile_definitions(test_predictor_dds PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>"
  SIM_EXE="$<TARGET_FILE:telemetry_sim>")
add_dependencies(test_predictor_dds predictor telemetry_sim)
fp_add_unit_test(test_safety_dds SOURCES integration/test_safety_dds.c integration/itest.c
  LIBS fp_node TIMEOUT 120)
target_compile_definitions(test_safety_dds PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>"
  SAFETY_EXE="$<TARGET_FILE:safety_monitor>")
add_dependencies(test_safety_dds predictor safety_monitor)
fp_add_unit_test(test_route_dds SOURCES integration/test_route_dds.c integration/itest.c
  LIBS fp_node route TIMEOUT 120)
target_compile_definitions(test_route_dds PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>"
  ROUTE_EXE="$<TARGET_FILE:route_planner>" SIM_EXE="$<TARGET_FILE:telemetry_sim>"
  SAFETY_EXE="$<TARGET_FILE:safety_monitor>")
add_dependencies(test_route_dds predictor route_planner telemetry_sim safety_monitor)

fp_add_unit_test(test_node_status SOURCES integration/test_node_status.c LIBS fp_node)

# Interoperability: a Fast DDS client among the real processes.
if(NOT FP_FUZZ)
  add_subdirectory(interop)
endif()

# Fault and security tests on a simulated range in network namespaces (root).
add_executable(fp_forge integration/fp_forge.c)
target_link_libraries(fp_forge PRIVATE fp_node)
fp_add_unit_test(test_range_netns SOURCES integration/test_range_netns.c integration/itest.c
  integration/range.c LIBS fp_node TIMEOUT 120)
target_compile_definitions(test_range_netns PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>"
  SAFETY_EXE="$<TARGET_FILE:safety_monitor>" ROUTE_EXE="$<TARGET_FILE:route_planner>"
  SIM_EXE="$<TARGET_FILE:telemetry_sim>" MONITOR_EXE="$<TARGET_FILE:fp_monitor>"
  FORGE_EXE="$<TARGET_FILE:fp_forge>" FP_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
add_dependencies(test_range_netns predictor safety_monitor route_planner telemetry_sim
  fp_monitor fp_forge)

# Deployment: the install step into a staging root, and the shipped Cyclone
# configurations against their generator.
add_test(NAME deploy.install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_install.sh
  ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(deploy.install PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
add_test(NAME deploy.configs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_configs.sh
  ${PROJECT_SOURCE_DIR})
