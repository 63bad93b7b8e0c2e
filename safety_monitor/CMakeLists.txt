# safety: the helicopter safe-airspace decision (no DDS).
add_library(safety STATIC lib/src/safety.c)
target_include_directories(safety PUBLIC lib/include)
target_link_libraries(safety PUBLIC fp_common ${MATH_LIBRARY})

# Receiving pipelines and helicopter states from DDS, validated; shared with
# the route planner.
add_library(safety_io STATIC src/node_io.c)
target_include_directories(safety_io PUBLIC src)
target_link_libraries(safety_io PUBLIC safety fp_node)

# The safety monitor process (the only code here touching DDS).
add_executable(safety_monitor src/main.c)
target_link_libraries(safety_monitor PRIVATE safety_io)
