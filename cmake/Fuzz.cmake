# libFuzzer build (-DFP_FUZZ=ON, clang only; tools/fuzz drives it).  Every
# object is compiled with coverage instrumentation for the fuzzer plus
# AddressSanitizer and UndefinedBehaviorSanitizer, so a bug in a library the
# target calls is found where it happens; only the fuzz targets link the
# fuzzer's main().  The normal (gcc) build never includes any of this.
if(FP_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FP_FUZZ=ON needs clang (CC=clang), not ${CMAKE_C_COMPILER_ID}")
  endif()
  if(SANITIZER)
    message(FATAL_ERROR "FP_FUZZ=ON sets its own sanitizers; leave SANITIZER empty")
  endif()
  set(FP_FUZZ_SANITIZERS address,undefined)
  add_compile_options(-fsanitize=fuzzer-no-link,${FP_FUZZ_SANITIZERS}
                      -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FP_FUZZ_SANITIZERS})
  add_custom_target(fuzz COMMENT "All fuzz targets built")
endif()

# fp_add_fuzz_target(NAME [SOURCES extra.c...] LIBS lib...): the fuzz
# target NAME from tests/fuzz/NAME.c (which defines LLVMFuzzerTestOneInput)
# and the extra sources under test (a node's node_io.c, whose folder is put
# on the include path).  With FP_FUZZ: the libFuzzer executable, part of the
# `fuzz` target (tools/fuzz replays with it, tools/fuzz-campaign mutates).
# Without: NAME_replay, the same target linked with tests/fuzz/replay_main.c,
# and the CTest entry fuzz.replay.NAME, which feeds it every committed input
# of tests/fuzz/corpus/NAME/ and tests/fuzz/regressions/NAME/ once.
function(fp_add_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(FP_FUZZ)
    set(exe ${name})
    add_executable(${exe} ${name}.c ${F_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz ${exe})
  else()
    set(exe ${name}_replay)
    add_executable(${exe} ${name}.c replay_main.c ${F_SOURCES})
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set(reg ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    # a target's first regression makes its folder: configure again then
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
    if(IS_DIRECTORY ${reg})
      list(APPEND inputs ${reg})
    endif()
    add_test(NAME fuzz.replay.${name} COMMAND ${exe} ${inputs})
    set_tests_properties(fuzz.replay.${name} PROPERTIES TIMEOUT 60
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(src ${F_SOURCES})
    get_filename_component(dir ${src} DIRECTORY)
    target_include_directories(${exe} PRIVATE ${dir})
  endforeach()
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
endfunction()
