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

# fp_add_fuzz_target(NAME [SOURCES extra.c...] LIBS lib...): the libFuzzer
# executable NAME from tests/fuzz/NAME.c (which defines
# LLVMFuzzerTestOneInput) and the extra sources under test (a node's
# node_io.c, whose folder is put on the include path), part of the `fuzz`
# target.  tools/fuzz runs every
# tests/fuzz/fuzz_*.c with the seeds of tests/fuzz/corpus/NAME/.
function(fp_add_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.c ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(src ${F_SOURCES})
    get_filename_component(dir ${src} DIRECTORY)
    target_include_directories(${name} PRIVATE ${dir})
  endforeach()
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz ${name})
endfunction()
