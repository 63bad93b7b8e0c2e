# Installation for a range computer: binaries, systemd units, the default
# mission, Cyclone configurations, the PKI and configuration scripts, and the
# documentation.  Two routes (docs/operations.md): tools/install runs
# `cmake --install` on a build, and tools/package makes Debian packages of
# the same install rules (Packaging.cmake, CPack).  Every rule names the
# package (CPack component) it belongs to.  Site configuration lives in
# FP_ETCDIR: tools/install writes it on the build route; the packages ship
# its defaults as conffiles (rules marked EXCLUDE_FROM_ALL, so a plain
# `cmake --install` never writes /etc).
include(GNUInstallDirs)
set(FP_ETCDIR "/etc/flight-pipeline" CACHE PATH "Site configuration directory")
set(FP_DATADIR "${CMAKE_INSTALL_DATADIR}/flight-pipeline")

# component: the programs in it
set(FP_PKG_PROGRAMS_common fp_monitor)
set(FP_PKG_PROGRAMS_predictor predictor)
set(FP_PKG_PROGRAMS_safety_monitor safety_monitor)
set(FP_PKG_PROGRAMS_route_planner route_planner)
set(FP_PKG_PROGRAMS_tools telemetry_sim fp_replay fp_route_study fp_latency fp_advisory_bench fp_barrage)
foreach(comp common predictor safety_monitor route_planner tools)
  install(TARGETS ${FP_PKG_PROGRAMS_${comp}} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    COMPONENT ${comp})
endforeach()

# The units name the binaries and documentation where they are installed:
# written at install time from the prefix of that install (`cmake --install
# --prefix P`, or /usr inside a package), not the configured one.
# the situation display's unit belongs to its package (component display)
set(FP_UNIT_COMPONENT_predictor predictor)
set(FP_UNIT_COMPONENT_safety_monitor safety_monitor)
set(FP_UNIT_COMPONENT_route_planner route_planner)
set(FP_UNIT_COMPONENT_situation_display display)
foreach(role predictor safety_monitor route_planner situation_display)
  string(REPLACE "_" "-" unit "fp-${role}")
  install(CODE "
    set(FP_ETCDIR \"${FP_ETCDIR}\")
    set(FP_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
    set(FP_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/doc/flight-pipeline\")
    set(dest \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/${unit}.service\")
    message(STATUS \"Installing: \${dest}\")
    configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/${unit}.service.in\" \"\${dest}\" @ONLY)
    list(APPEND CMAKE_INSTALL_MANIFEST_FILES \"\${dest}\")"
    COMPONENT ${FP_UNIT_COMPONENT_${role}})
endforeach()

install(DIRECTORY missions/ DESTINATION ${FP_DATADIR}/missions COMPONENT common)
install(DIRECTORY cyclonedds/ DESTINATION ${FP_DATADIR}/cyclonedds COMPONENT common)
install(PROGRAMS dds-config security/make-dev-pki DESTINATION ${FP_DATADIR} COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/flight-pipeline
  COMPONENT common)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/flight-pipeline
  COMPONENT common)

include(${CMAKE_CURRENT_SOURCE_DIR}/Packaging.cmake)
