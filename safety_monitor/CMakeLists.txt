# safety: the helicopter safe-airspace decision (no DDS).
add_library(safety STATIC lib/src/safety.c)
target_include_directories(safety PUBLIC lib/include)
target_link_libraries(safety PUBLIC fp_common ${MATH_LIBRARY})
