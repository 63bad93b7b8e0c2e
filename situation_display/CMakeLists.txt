# display_scene: the situation picture and its JSON snapshot (no DDS).
add_library(display_scene STATIC lib/src/scene.c lib/src/scene_validate.c
  lib/src/scene_nodata.c lib/src/scene_render.c)
target_include_directories(display_scene PUBLIC lib/include PRIVATE lib/src)
target_link_libraries(display_scene PUBLIC fp_common PkgConfig::JSONC ${MATH_LIBRARY})

# The display process: the DDS node (main.c, node_io.c) and its HTTP side
# (http.c, libmicrohttpd).  The page's files install under
# share/flight-pipeline/www; from a build tree it serves the source tree's.
include(GNUInstallDirs)
find_package(Threads REQUIRED)
add_executable(situation_display src/main.c src/node_io.c src/http.c src/live_export.c)
target_include_directories(situation_display PRIVATE src)
target_link_libraries(situation_display PRIVATE display_scene fp_node PkgConfig::MHD
  Threads::Threads)
file(RELATIVE_PATH www_rel ${CMAKE_INSTALL_FULL_BINDIR}
  ${CMAKE_INSTALL_FULL_DATADIR}/flight-pipeline/www)
target_compile_definitions(situation_display PRIVATE DISPLAY_WWW_INSTALLED="${www_rel}"
  DISPLAY_WWW_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/www"
  DISPLAY_BUILD_DIR="${CMAKE_CURRENT_BINARY_DIR}")
install(TARGETS situation_display RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  COMPONENT display)
install(FILES www/index.html www/style.css www/app.js
  DESTINATION ${CMAKE_INSTALL_DATADIR}/flight-pipeline/www COMPONENT display)
