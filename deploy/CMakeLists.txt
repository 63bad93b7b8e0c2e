# Installation for a range computer (tools/install drives this): binaries,
# systemd units, the default mission, Cyclone configurations, the PKI and
# configuration scripts, and the documentation.  Site configuration lives in
# FP_ETCDIR, written by tools/install, never by cmake --install.
include(GNUInstallDirs)
set(FP_ETCDIR "/etc/flight-pipeline" CACHE PATH "Site configuration directory")
set(FP_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}")
set(FP_DOCDIR "${CMAKE_INSTALL_FULL_DATADIR}/doc/flight-pipeline")
set(FP_DATADIR "${CMAKE_INSTALL_DATADIR}/flight-pipeline")

install(TARGETS predictor safety_monitor route_planner telemetry_sim fp_monitor fp_route_study
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(unit fp-predictor fp-safety-monitor fp-route-planner)
  configure_file(systemd/${unit}.service.in ${CMAKE_CURRENT_BINARY_DIR}/${unit}.service @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${unit}.service
    DESTINATION ${CMAKE_INSTALL_PREFIX}/lib/systemd/system)
endforeach()
install(DIRECTORY missions/ DESTINATION ${FP_DATADIR}/missions)
install(DIRECTORY cyclonedds/ DESTINATION ${FP_DATADIR}/cyclonedds)
install(PROGRAMS dds-config security/make-dev-pki DESTINATION ${FP_DATADIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${FP_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${FP_DOCDIR})
