# The route planner node's IDL conversions (RouteRequest in, SearchRoute out;
# node code: DDS types), a library of their own so that tests and the fuzz
# target exercise the very same code.  Pipelines and helicopter states come
# through fp_node's monitor_io (shared with the safety monitor); the
# search-route study is fp_common's (route/route.h, shared with the
# predictor's offline exports).
add_library(route_io STATIC src/node_io.c)
target_include_directories(route_io PUBLIC src)
target_link_libraries(route_io PUBLIC fp_common fp_node)

# The route planner process (the only code here touching DDS).
add_executable(route_planner src/main.c)
target_link_libraries(route_planner PRIVATE route_io)
