# route: the search-route study at the working altitude (no DDS).
add_library(route STATIC lib/src/route.c)
target_include_directories(route PUBLIC lib/include)
target_link_libraries(route PUBLIC ${MATH_LIBRARY})
