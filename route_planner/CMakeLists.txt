# route: the search-route study at the working altitude (no DDS).
add_library(route STATIC lib/src/route.c)
target_include_directories(route PUBLIC lib/include)
target_link_libraries(route PUBLIC fp_common ${MATH_LIBRARY})

# The route planner process (the only code here touching DDS); it receives
# pipelines and helicopter states through fp_node's monitor_io (shared with
# the safety monitor), and judges them with the safety decision's rules.
add_executable(route_planner src/main.c)
target_link_libraries(route_planner PRIVATE route safety fp_node)
