# traj: the descent physics (no DDS): atmosphere, air table, model, integrator.
add_library(traj STATIC
  lib/src/atmosphere.c lib/src/air.c lib/src/model.c lib/src/descent.c
  lib/src/nominal.c lib/src/nvec_fast.c lib/src/uncertainty.c lib/src/sampler.c
  lib/src/odesign.c lib/src/circle.c lib/src/pipeline.c lib/src/pipe_batch.c lib/src/tracking.c
  lib/src/pipe_stats.c lib/src/pipe_design.c lib/src/pipe_crossings.c
  lib/src/pipe_control.c lib/src/sim_descent.c)
target_include_directories(traj PUBLIC lib/include PRIVATE lib/src)
# Let the batched right-hand side vectorise: `#pragma omp simd` without the
# OpenMP runtime, and sqrt without errno (nothing here reads errno after it).
target_compile_options(traj PRIVATE -fopenmp-simd -fno-math-errno)
# ISO C mode turns off floating-point contraction; the integrator's hot loops
# allow it, so their x86-64-v3 clones use FMA (docs/performance.md).
set_source_files_properties(lib/src/descent.c lib/src/nvec_fast.c PROPERTIES
  COMPILE_OPTIONS -ffp-contract=fast)
find_package(Threads REQUIRED)
target_link_libraries(traj PUBLIC fp_common SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  PkgConfig::GSL Threads::Threads
  ${MATH_LIBRARY})

# The predictor node's IDL conversions (node code: DDS types), a library of
# their own so that tests and fuzz targets exercise the very same code.
add_library(predictor_io STATIC src/node_io.c)
target_include_directories(predictor_io PUBLIC src)
target_link_libraries(predictor_io PUBLIC traj fp_node)

# The predictor executable: offline commands and `run` on DDS.
add_executable(predictor src/main.c src/nominal.c src/bench.c src/offline.c src/study.c
  src/cli.c src/run.c src/exports.c src/plot.c src/hindcast.c)
# The hindcast's core (no DDS), a library of its own for its tests.
add_library(hindcast_core STATIC src/hindcast_core.c)
target_include_directories(hindcast_core PUBLIC src)
target_link_libraries(hindcast_core PUBLIC traj)
target_link_libraries(predictor PRIVATE predictor_io hindcast_core PkgConfig::JSONC)
