# Interoperability with another DDS implementation: a Fast DDS 2.9 client
# (C++, this test alone) whose types fastddsgen generates at build time from
# the same idl/flight_pipeline.idl, run by test_fastdds among the real
# processes.  Without Fast DDS (tools/install-deps --test installs fastddsgen,
# libfastrtps-dev, libfastcdr-dev) the test case is still
# registered and skips, or fails under FP_REQUIRE_ALL=1.
include(CheckLanguage)
check_language(CXX)
find_program(FASTDDSGEN fastddsgen)
set(FP_FASTDDS_CLIENT "")
if(CMAKE_CXX_COMPILER AND FASTDDSGEN)
  enable_language(CXX)
  find_package(fastcdr QUIET)
  find_package(fastrtps 2.9 QUIET)
endif()
if(fastcdr_FOUND AND fastrtps_FOUND)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
  set(idl ${PROJECT_SOURCE_DIR}/idl/flight_pipeline.idl)
  set(gen_src ${gen}/flight_pipeline.cxx ${gen}/flight_pipelinePubSubTypes.cxx)
  add_custom_command(OUTPUT ${gen_src} ${gen}/flight_pipeline.h ${gen}/flight_pipelinePubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND ${FASTDDSGEN} -replace -d ${gen} ${idl}
    DEPENDS ${idl} COMMENT "fastddsgen ${idl}" VERBATIM)
  # The generated headers as a target of their own that the client depends
  # on: fastdds_client.cpp includes them, and with the Makefile generator an
  # object has no dependency on a header the first build has not yet scanned,
  # so `-j2` could compile it while fastddsgen still runs ("No such file").
  add_custom_target(fastdds_types DEPENDS ${gen_src} ${gen}/flight_pipeline.h
    ${gen}/flight_pipelinePubSubTypes.h)
  add_executable(fastdds_client fastdds_client.cpp ${gen_src})
  add_dependencies(fastdds_client fastdds_types)
  # A foreign implementation's client: none of the project's C flags (its
  # warnings are C-only, its sanitizers would report Fast DDS's own at-exit
  # allocations); C++'s own warnings on our source, none on generated code.
  set_property(TARGET fastdds_client PROPERTY COMPILE_OPTIONS "")
  set_property(TARGET fastdds_client PROPERTY LINK_OPTIONS "")
  set_source_files_properties(fastdds_client.cpp PROPERTIES COMPILE_OPTIONS
    "-Wall;-Wextra;-Wshadow;$<$<BOOL:${WERROR}>:-Werror>")
  set_source_files_properties(${gen_src} PROPERTIES COMPILE_OPTIONS "-w")
  set_target_properties(fastdds_client PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON)
  target_include_directories(fastdds_client PRIVATE ${gen})
  target_link_libraries(fastdds_client PRIVATE fastrtps fastcdr)
  set(FP_FASTDDS_CLIENT $<TARGET_FILE:fastdds_client>)
else()
  message(STATUS "Fast DDS 2.9 or fastddsgen not found: test_fastdds will skip "
          "(tools/install-deps --test installs them)")
endif()

fp_add_unit_test(test_fastdds SOURCES test_fastdds.c ../integration/itest.c LIBS fp_node
  TIMEOUT 180)
target_include_directories(test_fastdds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../integration)
target_compile_definitions(test_fastdds PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>"
  SAFETY_EXE="$<TARGET_FILE:safety_monitor>" ROUTE_EXE="$<TARGET_FILE:route_planner>"
  FASTDDS_CLIENT="${FP_FASTDDS_CLIENT}")
add_dependencies(test_fastdds predictor safety_monitor route_planner)
if(TARGET fastdds_client)
  add_dependencies(test_fastdds fastdds_client)
endif()
