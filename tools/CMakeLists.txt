# Tools around the processes: the telemetry simulator and the topic monitor.
add_executable(telemetry_sim telemetry_sim/main.c)
target_link_libraries(telemetry_sim PRIVATE traj fp_node PkgConfig::GSL)
add_executable(fp_monitor monitor/main.c)
target_link_libraries(fp_monitor PRIVATE fp_node)
add_executable(fp_latency latency/main.c)
target_link_libraries(fp_latency PRIVATE fp_node)
add_executable(fp_advisory_bench advisory_bench/main.c)
target_link_libraries(fp_advisory_bench PRIVATE fp_node ${MATH_LIBRARY})
