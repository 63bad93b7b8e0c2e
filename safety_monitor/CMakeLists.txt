# safety: the helicopter safe-airspace decision (no DDS).
add_library(safety STATIC lib/src/safety.c)
target_include_directories(safety PUBLIC lib/include)
target_link_libraries(safety PUBLIC fp_common ${MATH_LIBRARY})

# The safety monitor process (the only code here touching DDS); its inputs
# come through fp_node's monitor_io, shared with the route planner.
add_executable(safety_monitor src/main.c src/node_io.c)
target_include_directories(safety_monitor PRIVATE src)
target_link_libraries(safety_monitor PRIVATE safety fp_node)
