# Tests: unit/ mirrors the libraries (no DDS), cli/ drives the executables.
add_compile_definitions(FP_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_subdirectory(unit)
# the fuzz targets: libFuzzer executables with FP_FUZZ, else their replay of
# the committed corpus and regression inputs as CTest entries fuzz.replay.*
add_subdirectory(fuzz)
# fp_test_uses(test DEFINE=target...): the test executable gets each DEFINE
# as the path of target's executable and is built after target.
function(fp_test_uses name)
  foreach(use IN LISTS ARGN)
    string(FIND "${use}" "=" eq)
    string(SUBSTRING "${use}" 0 ${eq} def)
    math(EXPR after "${eq} + 1")
    string(SUBSTRING "${use}" ${after} -1 exe)
    target_compile_definitions(${name} PRIVATE "${def}=\"$<TARGET_FILE:${exe}>\"")
    add_dependencies(${name} ${exe})
  endforeach()
endfunction()
fp_add_unit_test(test_predictor_cli SOURCES cli/test_predictor_cli.c LIBS PkgConfig::JSONC traj
  TIMEOUT 300)
fp_test_uses(test_predictor_cli PREDICTOR_EXE=predictor SIM_EXE=telemetry_sim
  MONITOR_EXE=fp_monitor)

# Integration: the real predictor process on a private DDS domain (loopback).
fp_add_unit_test(test_predictor_dds SOURCES integration/test_predictor_dds.c
  integration/itest.c LIBS fp_node TIMEOUT 120)
fp_test_uses(test_predictor_dds PREDICTOR_EXE=predictor SIM_EXE=telemetry_sim)
fp_add_unit_test(test_safety_dds SOURCES integration/test_safety_dds.c integration/itest.c
  LIBS fp_node TIMEOUT 120)
fp_test_uses(test_safety_dds PREDICTOR_EXE=predictor SAFETY_EXE=safety_monitor)
fp_add_unit_test(test_route_dds SOURCES integration/test_route_dds.c integration/itest.c
  LIBS fp_node TIMEOUT 120)
fp_test_uses(test_route_dds PREDICTOR_EXE=predictor ROUTE_EXE=route_planner SIM_EXE=telemetry_sim
  SAFETY_EXE=safety_monitor MONITOR_EXE=fp_monitor)

# A recorded descent replayed through the live predictor (tools/replay).
fp_add_unit_test(test_replay_dds SOURCES integration/test_replay_dds.c integration/itest.c
  LIBS fp_node TIMEOUT 180)
fp_test_uses(test_replay_dds PREDICTOR_EXE=predictor REPLAY_EXE=fp_replay SAFETY_EXE=safety_monitor
  ROUTE_EXE=route_planner DISPLAY_EXE=situation_display)

fp_add_unit_test(test_monitor_dds SOURCES integration/test_monitor_dds.c integration/itest.c
  LIBS fp_node PkgConfig::JSONC TIMEOUT 60)
fp_test_uses(test_monitor_dds PREDICTOR_EXE=predictor MONITOR_EXE=fp_monitor)

fp_add_unit_test(test_node_status SOURCES integration/test_node_status.c LIBS fp_node)

# Standard monitoring: tshark's RTPS dissector on a loopback capture of the
# real processes (tools/rtps-summary), and ddsperf ping/pong as a health
# probe; each on a domain of its own (integration/itest.sh).  Exit 77 skips
# (no tshark, no capture rights) unless FP_REQUIRE_ALL=1.
add_test(NAME monitoring.tshark COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_tshark.sh
  ${PROJECT_SOURCE_DIR} $<TARGET_FILE:predictor> $<TARGET_FILE:safety_monitor>
  $<TARGET_FILE:telemetry_sim> $<TARGET_FILE:fp_monitor>)
set_tests_properties(monitoring.tshark PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
add_test(NAME monitoring.ddsperf COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_ddsperf.sh
  ${PROJECT_SOURCE_DIR})
set_tests_properties(monitoring.ddsperf PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# Interoperability: a Fast DDS client among the real processes.
if(NOT FP_FUZZ)
  add_subdirectory(interop)
endif()

# Fault and security tests on a simulated range in network namespaces (root).
add_executable(fp_forge integration/fp_forge.c)
target_link_libraries(fp_forge PRIVATE fp_node)
fp_add_unit_test(test_range_netns SOURCES integration/test_range_netns.c integration/itest.c
  integration/range.c LIBS fp_node TIMEOUT 120)
fp_test_uses(test_range_netns PREDICTOR_EXE=predictor SAFETY_EXE=safety_monitor
  ROUTE_EXE=route_planner SIM_EXE=telemetry_sim MONITOR_EXE=fp_monitor FORGE_EXE=fp_forge)
target_compile_definitions(test_range_netns PRIVATE FP_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")

# Deployment: the install step into a staging root, and the shipped Cyclone
# configurations against their generator.
add_test(NAME deploy.install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_install.sh
  ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# builds and installs into a staging root: 155 s on a busy 2-core machine
# (issue 19), so twice that is not enough margin
set_tests_properties(deploy.install PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
# The Debian packages (deploy/Packaging.cmake) of a plain build: runtime
# dependencies only, and the simulated range from the installed packages
# (root; installs and purges them system-wide: one at a time, alone).
if(NOT SANITIZER)
  add_test(NAME deploy.package_deps COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_package_deps.sh
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # builds the packages: 437 s on a busy 2-core machine (issue 19)
  set_tests_properties(deploy.package_deps PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77
    RESOURCE_LOCK fp_cpack)
  add_test(NAME deploy.package_range COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_package_range.sh
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # 176-497 s on a busy 2-core machine (issue 19)
  set_tests_properties(deploy.package_range PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77
    RESOURCE_LOCK fp_cpack RUN_SERIAL TRUE)
endif()
add_test(NAME deploy.configs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_configs.sh
  ${PROJECT_SOURCE_DIR})

# No reference to a file that does not exist (every docs/... path named).
add_test(NAME docs.links COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_links.sh
  ${PROJECT_SOURCE_DIR})
# 37 s (4 s of CPU) on a busy machine, issue 19
set_tests_properties(docs.links PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# A CLI that tells the truth: each executable's (and tool's) --help exits 0
# and lists exactly the long options of its synopsis in the README; an
# unknown option exits 2 (cli/test_help.sh).
function(fp_cli_help name key exe)
  add_test(NAME cli.help.${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_help.sh
    ${PROJECT_SOURCE_DIR}/README.md "${key}" ${exe} ${ARGN})
  set_tests_properties(cli.help.${name} PROPERTIES TIMEOUT 30)
endfunction()
fp_cli_help(predictor "predictor" $<TARGET_FILE:predictor>)
# The hindcast of the shared descents in tests/data/dropsondes (docs/model.md, "Real descents").
add_test(NAME cli.hindcast COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_hindcast.sh
  $<TARGET_FILE:predictor> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.hindcast PROPERTIES TIMEOUT 300)
foreach(cmd nominal offline study bench run hindcast mission-from-descent)
  fp_cli_help(predictor_${cmd} "predictor ${cmd}" $<TARGET_FILE:predictor> ${cmd})
endforeach()
fp_cli_help(safety_monitor "safety_monitor" $<TARGET_FILE:safety_monitor>)
fp_cli_help(route_planner "route_planner" $<TARGET_FILE:route_planner>)
fp_cli_help(telemetry_sim "telemetry_sim" $<TARGET_FILE:telemetry_sim>)
fp_cli_help(fp_monitor "fp_monitor" $<TARGET_FILE:fp_monitor>)
fp_cli_help(fp_replay "fp_replay" $<TARGET_FILE:fp_replay>)
fp_cli_help(fp_route_study "fp_route_study" $<TARGET_FILE:fp_route_study>)
fp_cli_help(fp_reference "fp_reference" $<TARGET_FILE:fp_reference>)
fp_cli_help(fp_tail_study "fp_tail_study" $<TARGET_FILE:fp_tail_study>)
fp_cli_help(fp_jitter_study "fp_jitter_study" $<TARGET_FILE:fp_jitter_study>)
fp_cli_help(fp_wind_fit "fp_wind_fit" $<TARGET_FILE:fp_wind_fit>)
# fp_reference's containment radii against the recorded large run (cli/test_reference.sh)
add_test(NAME cli.reference.containment COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_reference.sh
  $<TARGET_FILE:fp_reference> ${CMAKE_CURRENT_SOURCE_DIR}/data/reference_containment.txt)
set_tests_properties(cli.reference.containment PROPERTIES TIMEOUT 120)
fp_cli_help(fp_barrage "fp_barrage" $<TARGET_FILE:fp_barrage>)
foreach(tool install package demo bench-latency bench-advisory bench-flood bench-faults
    fuzz fuzz-campaign install-deps pipeline-moves hindcast-paired)
  fp_cli_help(tools_${tool} "tools/${tool}" ${PROJECT_SOURCE_DIR}/tools/${tool})
endforeach()
# tools without a synopsis in the README: --help and exit codes only
foreach(tool test rtps-summary)
  fp_cli_help(tools_${tool} "-" ${PROJECT_SOURCE_DIR}/tools/${tool})
endforeach()

# Tools that cannot rot: each benchmark and study of the README in a short
# form that fails when it measures nothing (cli/test_tools.sh; bench-latency
# and bench-advisory also in docs/performance.md, bench-faults as root).
# The predictor's own benchmark: test_predictor_cli.bench_prints_figures;
# fp_reference: cli.reference.containment; rtps-summary: monitoring.tshark;
# fp_replay: test_replay_dds; fp_monitor: test_monitor_dds and tools.demo
# (its timeline), which also runs tools/pipeline-moves on the demo's logs
# (tools.pipeline_moves on committed logs, whatever the machine's load);
# the fuzzers: fuzz.replay.* (tools/fuzz-campaign is random: not in ctest).
# The flood and the fault figures are the optimised build's: under the
# sanitizers a recomputation can outlast the predictor's 1 s liveliness lease,
# and their verdicts would measure the sanitizers (the fault cases themselves
# run there as test_range_netns.*).
set(fp_tool_cases bench_latency bench_advisory route_study tail_study jitter_study wind_fit
  wind_fit_hindcast pipeline_moves demo)
if(NOT SANITIZER)
  list(APPEND fp_tool_cases bench_flood bench_faults)
endif()
foreach(case ${fp_tool_cases})
  add_test(NAME tools.${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_tools.sh
    ${case} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(tools.${case} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach()
if(NOT SANITIZER)
  # the six fault cases once: about 90 s plain on a busy machine
  set_tests_properties(tools.bench_faults PROPERTIES TIMEOUT 600)
endif()
# tools/demo's short form: about 16 s plain (12 s live)
set_tests_properties(tools.demo PROPERTIES TIMEOUT 300)

# The exports and plots of the default mission, read by independent readers
# (python3's json and xml.etree, GDAL's ogrinfo, xmllint): cli/test_exports.sh.
foreach(case geojson kml airspace plots convergence errors)
  add_test(NAME cli.exports.${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_exports.sh
    $<TARGET_FILE:predictor> ${case})
  set_tests_properties(cli.exports.${case} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach()
# convergence: 2 estimators x 3 samplers x 7 N x 2 seeds, on a 4000 m
# deployment (the default's 11000 m took 597 s of its 600 under ASan on a
# busy machine, issue 19); now 7 s of CPU plain, 467 s wall under ASan
# with the machine's load at 16 on 2 cores: the work is the study's
set_tests_properties(cli.exports.convergence PROPERTIES TIMEOUT 1500)
# The situation display: HTTP paths, NO DATA for a bad pipeline, a stalled
# browser, and the page in headless Chromium among the real processes
# (integration/display_browser.py over the DevTools protocol); the
# screenshots go to display-output/ of this build folder.
fp_add_unit_test(test_display SOURCES integration/test_display.c integration/itest.c
  LIBS fp_node PkgConfig::JSONC TIMEOUT 180)
fp_test_uses(test_display DISPLAY_EXE=situation_display PREDICTOR_EXE=predictor
  SAFETY_EXE=safety_monitor ROUTE_EXE=route_planner SIM_EXE=telemetry_sim)
target_compile_definitions(test_display PRIVATE
  DISPLAY_WWW="${PROJECT_SOURCE_DIR}/situation_display/www"
  DISPLAY_BROWSER_PY="${CMAKE_CURRENT_SOURCE_DIR}/integration/display_browser.py"
  DISPLAY_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/display-output")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/display-output)
fp_cli_help(situation_display "situation_display" $<TARGET_FILE:situation_display>)
fp_cli_help(fp_latency "-" $<TARGET_FILE:fp_latency>)
fp_cli_help(fp_advisory_bench "-" $<TARGET_FILE:fp_advisory_bench>)
fp_cli_help(dds_config "-" ${PROJECT_SOURCE_DIR}/deploy/dds-config)
fp_cli_help(make_dev_pki "-" ${PROJECT_SOURCE_DIR}/deploy/security/make-dev-pki)
