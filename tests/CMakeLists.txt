# Tests: unit/ mirrors the libraries (no DDS), cli/ drives the executables.
add_compile_definitions(FP_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_subdirectory(unit)
fp_add_unit_test(test_predictor_cli SOURCES cli/test_predictor_cli.c LIBS PkgConfig::JSONC)
target_compile_definitions(test_predictor_cli PRIVATE PREDICTOR_EXE="$<TARGET_FILE:predictor>")
add_dependencies(test_predictor_cli predictor)
