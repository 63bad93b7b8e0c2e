# The route planner process (the only code here touching DDS); it receives
# pipelines and helicopter states through fp_node's monitor_io (shared with
# the safety monitor), plans with the search-route study of fp_common
# (route/route.h, shared with the predictor's offline exports), and judges
# them with the safety decision's rules.
add_executable(route_planner src/main.c)
target_link_libraries(route_planner PRIVATE safety fp_node)
