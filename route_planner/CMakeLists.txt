# route: the search-route study at the working altitude (no DDS).
add_library(route STATIC lib/src/route.c)
target_include_directories(route PUBLIC lib/include)
target_link_libraries(route PUBLIC fp_common ${MATH_LIBRARY})

# The route planner node's IDL conversions (RouteRequest in, SearchRoute out;
# node code: DDS types), a library of their own so that tests and the fuzz
# target exercise the very same code.  Pipelines and helicopter states come
# through fp_node's monitor_io (shared with the safety monitor).
add_library(route_io STATIC src/node_io.c)
target_include_directories(route_io PUBLIC src)
target_link_libraries(route_io PUBLIC route fp_node)

# The route planner process (the only code here touching DDS).
add_executable(route_planner src/main.c)
target_link_libraries(route_planner PRIVATE route_io)
