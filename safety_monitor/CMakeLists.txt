# safety: the helicopter safe-airspace decision (no DDS).
add_library(safety STATIC lib/src/safety.c)
target_include_directories(safety PUBLIC lib/include)
target_link_libraries(safety PUBLIC fp_common ${MATH_LIBRARY})

# The safety monitor process (the only code here touching DDS).
add_executable(safety_monitor src/main.c src/node_io.c)
target_link_libraries(safety_monitor PRIVATE safety fp_node)
