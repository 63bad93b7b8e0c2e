/* Project-compiled serial vector kernels (see nvec_fast.h).  Same semantics
 * as SUNDIALS' N_V*_Serial functions of the same names. */
#include "nvec_fast.h"
#include "simd.h"

TRAJ_SIMD static void fast_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(x);
  const sunrealtype *xd = NV_DATA_S(x), *yd = NV_DATA_S(y);
  sunrealtype *zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; i++)
    zd[i] = a * xd[i] + b * yd[i];
}

TRAJ_SIMD static void fast_scale(sunrealtype c, N_Vector x, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(x);
  const sunrealtype *xd = NV_DATA_S(x);
  sunrealtype *zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; i++)
    zd[i] = c * xd[i];
}

TRAJ_SIMD static void fast_const(sunrealtype c, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(z);
  sunrealtype *zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; i++)
    zd[i] = c;
}

/* z = sum_j c[j] x[j]; z may be x[0] (SUNDIALS allows it).  Terms are
 * taken two vectors at a time so z is read and written half as often. */
TRAJ_SIMD static int fast_linearcombination(int nv, sunrealtype *c, N_Vector *x, N_Vector z)
{
  enum { MAXV = 32 };
  if (nv < 1 || nv > MAXV)
    return -1;
  sunindextype n = NV_LENGTH_S(z);
  sunrealtype *zd = NV_DATA_S(z);
  const sunrealtype *xd[MAXV];
  for (int j = 0; j < nv; j++)
    xd[j] = NV_DATA_S(x[j]);
  const sunrealtype *x0 = xd[0];
  sunrealtype c0 = c[0];
  int j = 1;
  if (nv >= 2) {
    const sunrealtype *x1 = xd[1];
    sunrealtype c1 = c[1];
    for (sunindextype i = 0; i < n; i++)
      zd[i] = c0 * x0[i] + c1 * x1[i];
    j = 2;
  } else {
    for (sunindextype i = 0; i < n; i++)
      zd[i] = c0 * x0[i];
  }
  for (; j + 1 < nv; j += 2) {
    const sunrealtype *xa = xd[j], *xb = xd[j + 1];
    sunrealtype ca = c[j], cb = c[j + 1];
    for (sunindextype i = 0; i < n; i++)
      zd[i] += ca * xa[i] + cb * xb[i];
  }
  if (j < nv) {
    const sunrealtype *xa = xd[j];
    sunrealtype ca = c[j];
    for (sunindextype i = 0; i < n; i++)
      zd[i] += ca * xa[i];
  }
  return 0;
}

/* z[j] = a[j] x + y[j] */
TRAJ_SIMD static int fast_scaleaddmulti(int nv, sunrealtype *a, N_Vector x, N_Vector *y, N_Vector *z)
{
  sunindextype n = NV_LENGTH_S(x);
  const sunrealtype *xd = NV_DATA_S(x);
  for (int j = 0; j < nv; j++) {
    const sunrealtype *yd = NV_DATA_S(y[j]);
    sunrealtype *zd = NV_DATA_S(z[j]);
    for (sunindextype i = 0; i < n; i++)
      zd[i] = a[j] * xd[i] + yd[i];
  }
  return 0;
}

void traj_nvec_fast_install(N_Vector v)
{
  v->ops->nvlinearsum = fast_linearsum;
  v->ops->nvscale = fast_scale;
  v->ops->nvconst = fast_const;
  v->ops->nvlinearcombination = fast_linearcombination;
  v->ops->nvscaleaddmulti = fast_scaleaddmulti;
}
