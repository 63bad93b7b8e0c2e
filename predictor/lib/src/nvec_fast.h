/*
 * Optimised kernels for the serial N_Vector operations that ARKODE's explicit
 * stepper spends its time in.  Debian's libsundials is built at -O0 (see
 * docs/performance.md), so these replace the entries of a vector's operations
 * table with the same arithmetic compiled with the project's flags.  Clones
 * made by SUNDIALS copy the table, so installing on the template vector
 * before creating the integrator covers every internal vector.
 */
#ifndef TRAJ_NVEC_FAST_H
#define TRAJ_NVEC_FAST_H

#include <nvector/nvector_serial.h>

void traj_nvec_fast_install(N_Vector v);

#endif
