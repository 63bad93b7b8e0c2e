# Debian packages of the install rules (CPack DEB, one package per
# component; tools/package builds them, docs/operations.md "The package
# route"):
#   flight-pipeline-common          fp_monitor, dds-config, make-dev-pki, the
#                                   default mission and Cyclone configurations,
#                                   the documentation, the user flightpipe and
#                                   /etc/flight-pipeline (mission, wind,
#                                   cyclonedds.xml, flight-pipeline.env)
#   flight-pipeline-predictor       predictor, fp-predictor.service, predictor.env
#   flight-pipeline-safety-monitor  safety_monitor, its unit and .env
#   flight-pipeline-route-planner   route_planner, its unit and .env
#   flight-pipeline-tools           telemetry_sim and the measuring tools
#   flight-pipeline-display         situation_display, its web page,
#                                   fp-situation-display.service and its .env
# A range computer installs common and the packages of its roles.  Depends:
# the shared libraries the binaries link (dpkg-shlibdeps: SUNDIALS, Cyclone
# DDS with its security plugins, GSL, libconfig, json-c, libc), and
# flight-pipeline-common of the same version; never a -dev package
# (tests/deploy/test_package_deps.sh).  Everything under /etc is a conffile:
# dpkg keeps a site's edits over an upgrade.
set(FP_PACKAGE_RELEASE 1 CACHE STRING "Debian revision of the packages (tools/package --release)")

# /etc/flight-pipeline: the defaults tools/install writes on the build route
# (single host, domain 0, strength 0), in the packages only
set(etc ${CMAKE_CURRENT_BINARY_DIR}/etc)
file(WRITE ${etc}/flight-pipeline.env
  "# Every flight-pipeline process on this computer (systemd EnvironmentFile).\n"
  "FP_DOMAIN=0\n"
  "FP_MISSION=${FP_ETCDIR}/mission.cfg\n"
  "CYCLONEDDS_URI=file://${FP_ETCDIR}/cyclonedds.xml\n")
configure_file(missions/change5-default.cfg ${etc}/mission.cfg COPYONLY)
configure_file(missions/siziwang-dec-synthetic.wind ${etc}/siziwang-dec-synthetic.wind COPYONLY)
configure_file(cyclonedds/single-host.xml ${etc}/cyclonedds.xml COPYONLY)
install(FILES ${etc}/flight-pipeline.env ${etc}/mission.cfg ${etc}/siziwang-dec-synthetic.wind
  ${etc}/cyclonedds.xml DESTINATION ${FP_ETCDIR} COMPONENT common EXCLUDE_FROM_ALL)
set(conffiles_common flight-pipeline.env mission.cfg siziwang-dec-synthetic.wind cyclonedds.xml)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME flight-pipeline)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Flight-pipeline maintainers <flight-pipeline@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL common predictor safety_monitor route_planner tools display)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE ${FP_PACKAGE_RELEASE})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)  # role -> flight-pipeline-common (= version)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_COMMON_PACKAGE_NAME flight-pipeline-common)
set(CPACK_COMPONENT_COMMON_DESCRIPTION "Flight pipeline: monitor, configuration and documentation
 What every computer of a capsule recovery range running the flight-pipeline
 processes shares: the topic monitor fp_monitor, the Cyclone DDS configuration
 generator and examples, the development PKI script, the default mission, the
 system user flightpipe and the site configuration in /etc/flight-pipeline.")
# make-dev-pki uses the openssl command
set(CPACK_DEBIAN_COMMON_PACKAGE_RECOMMENDS openssl)
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME flight-pipeline-tools)
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "Flight pipeline: telemetry simulator and measuring tools
 telemetry_sim (simulated range telemetry), fp_replay (a recorded descent
 replayed as range telemetry), fp_route_study, fp_latency, fp_advisory_bench
 and fp_barrage.")
set(CPACK_COMPONENT_TOOLS_DEPENDS common)
set(CPACK_DEBIAN_DISPLAY_PACKAGE_NAME flight-pipeline-display)
set(CPACK_COMPONENT_DISPLAY_DESCRIPTION "Flight pipeline: situation display (a web page of the range)
 situation_display subscribes to the pipelines, advisories, routes, tracks,
 helicopters and node status and serves one page with live updates
 (libmicrohttpd; http://127.0.0.1:8080/ by default; no internet needed),
 and its systemd unit fp-situation-display.service (not enabled on install:
 systemctl enable --now fp-situation-display.service).")
set(CPACK_COMPONENT_DISPLAY_DEPENDS common)
# its unit, options file and maintainer scripts (as the roles' below, with
# the component display)
file(WRITE ${etc}/situation_display.env
  "# Options of situation_display on this computer (see 'situation_display --help').\n"
  "# --http ADDR:PORT: where the page is served (127.0.0.1: this computer only;\n"
  "# a range LAN address to show it on the officers' screens).\n"
  "FP_ARGS=\"--http 127.0.0.1:8080 --node-name situation_display\"\n")
install(FILES ${etc}/situation_display.env DESTINATION ${FP_ETCDIR} COMPONENT display
  EXCLUDE_FROM_ALL)
set(conffiles_display situation_display.env)
set(UNIT fp-situation-display.service)
set(ctl ${CMAKE_CURRENT_BINARY_DIR}/debian/display)
foreach(script postinst prerm postrm)
  configure_file(debian/role.${script}.in ${ctl}/${script} @ONLY
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                     WORLD_READ WORLD_EXECUTE)
endforeach()
set(CPACK_DEBIAN_DISPLAY_PACKAGE_CONTROL_EXTRA ${ctl}/conffiles ${ctl}/postinst ${ctl}/prerm
  ${ctl}/postrm)

set(FP_ROLE_TEXT_predictor "flight pipelines of every body")
set(FP_ROLE_TEXT_safety_monitor "per-helicopter safety advisories")
set(FP_ROLE_TEXT_route_planner "per-helicopter search routes")
foreach(role predictor safety_monitor route_planner)
  string(TOUPPER ${role} C)
  string(REPLACE "_" "-" dash ${role})
  set(UNIT fp-${dash}.service)
  set(ROLE ${role})
  file(WRITE ${etc}/${role}.env
    "# Options of ${role} on this computer (see '${role} --help'; predictor: 'predictor run --help').\n"
    "# A hot standby runs a second copy on another computer with a lower --strength\n"
    "# and its own --node-name (docs/operations.md, \"Redundancy\").\n"
    "FP_ARGS=\"--strength 0 --node-name ${role}\"\n")
  install(FILES ${etc}/${role}.env DESTINATION ${FP_ETCDIR} COMPONENT ${role} EXCLUDE_FROM_ALL)
  set(conffiles_${role} ${role}.env)
  set(ctl ${CMAKE_CURRENT_BINARY_DIR}/debian/${role})
  foreach(script postinst prerm postrm)
    configure_file(debian/role.${script}.in ${ctl}/${script} @ONLY
      FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                       WORLD_READ WORLD_EXECUTE)
  endforeach()
  set(CPACK_DEBIAN_${C}_PACKAGE_NAME flight-pipeline-${dash})
  set(CPACK_COMPONENT_${C}_DESCRIPTION "Flight pipeline: ${role} (${FP_ROLE_TEXT_${role}})
 The ${role} process of a capsule recovery range and its systemd unit
 ${UNIT} (not enabled on install: systemctl enable --now ${UNIT}).")
  set(CPACK_COMPONENT_${C}_DEPENDS common)
  set(CPACK_DEBIAN_${C}_PACKAGE_CONTROL_EXTRA ${ctl}/conffiles ${ctl}/postinst ${ctl}/prerm
    ${ctl}/postrm)
endforeach()
set(ctl ${CMAKE_CURRENT_BINARY_DIR}/debian/common)
configure_file(debian/common.postinst.in ${ctl}/postinst @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                   WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_COMMON_PACKAGE_CONTROL_EXTRA ${ctl}/conffiles ${ctl}/postinst)
foreach(comp common predictor safety_monitor route_planner display)
  list(TRANSFORM conffiles_${comp} PREPEND "${FP_ETCDIR}/")
  list(JOIN conffiles_${comp} "\n" text)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/debian/${comp}/conffiles "${text}\n")
endforeach()
include(CPack)
