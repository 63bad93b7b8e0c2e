# fp_common: what two or more processes need (geodesy, status codes, files,
# configuration and mission loading, wind soundings, the received pipeline,
# its exports, and the search-route study the route planner and the
# predictor's offline exports share, route/route.h).  No DDS here.
set(FP_BUILTIN_FILES
  ${PROJECT_SOURCE_DIR}/deploy/missions/change5-default.cfg
  ${PROJECT_SOURCE_DIR}/deploy/missions/siziwang-dec-synthetic.wind)
set(builtin_c ${CMAKE_CURRENT_BINARY_DIR}/builtin_files.c)
string(REPLACE ";" "|" builtin_list "${FP_BUILTIN_FILES}")
add_custom_command(
  OUTPUT ${builtin_c}
  COMMAND ${CMAKE_COMMAND} -DOUT=${builtin_c} "-DFILES=${builtin_list}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${FP_BUILTIN_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding the default mission"
  VERBATIM)

add_library(fp_common STATIC
  src/status.c src/geodesy.c src/fileutil.c src/cfg.c src/wind.c src/wind_error.c
  src/wind_error_default.c src/mission.c
  src/clock.c src/text.c src/pipeview.c
  src/export_text.c src/export_time.c src/export_geo.c src/export_levels.c
  src/export_geojson.c src/export_kml.c src/export_airspace.c
  src/export_document.c
  src/calm.c src/route.c src/descent_file.c src/descent_mission.c
  ${builtin_c})
target_include_directories(fp_common PUBLIC include)
target_link_libraries(fp_common PUBLIC PkgConfig::LIBCONFIG PkgConfig::GSL ${MATH_LIBRARY})
# The generated table's byte lists are not worth warning about.
set_source_files_properties(${builtin_c} PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")

# fp_node: node plumbing (participant, QoS profiles, signals, reject
# counters).  DDS code: linked only by the process executables.
add_library(fp_node STATIC src/node.c src/node_loop.c src/node_publisher.c src/monitor_io.c)
target_include_directories(fp_node PUBLIC include)
target_link_libraries(fp_node PUBLIC fp_idl fp_common CycloneDDS::ddsc)
