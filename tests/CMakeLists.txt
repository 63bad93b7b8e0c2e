# Tests: unit/ mirrors the libraries (no DDS), cli/ drives the executables.
add_compile_definitions(FP_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_subdirectory(unit)
