/* Project-compiled serial vector kernels (see nvec_fast.h).  Same semantics
 * as SUNDIALS' N_V*_Serial functions of the same names. */
#include "nvec_fast.h"

static void fast_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(x);
  const sunrealtype *xd = NV_DATA_S(x), *yd = NV_DATA_S(y);
  sunrealtype *zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; i++)
    zd[i] = a * xd[i] + b * yd[i];
}

static void fast_scale(sunrealtype c, N_Vector x, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(x);
  const sunrealtype *xd = NV_DATA_S(x);
  sunrealtype *zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; i++)
    zd[i] = c * xd[i];
}

static void fast_const(sunrealtype c, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(z);
  sunrealtype *zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; i++)
    zd[i] = c;
}

/* z = sum_j c[j] x[j]; z may be x[0] (SUNDIALS allows it). */
static int fast_linearcombination(int nv, sunrealtype *c, N_Vector *x, N_Vector z)
{
  sunindextype n = NV_LENGTH_S(z);
  sunrealtype *zd = NV_DATA_S(z);
  if (nv < 1)
    return -1;
  const sunrealtype *x0 = NV_DATA_S(x[0]);
  if (x[0] == z) {
    for (sunindextype i = 0; i < n; i++) {
      sunrealtype s = c[0] * zd[i];
      for (int j = 1; j < nv; j++)
        s += c[j] * NV_DATA_S(x[j])[i];
      zd[i] = s;
    }
    return 0;
  }
  for (sunindextype i = 0; i < n; i++)
    zd[i] = c[0] * x0[i];
  for (int j = 1; j < nv; j++) {
    const sunrealtype *xj = NV_DATA_S(x[j]);
    sunrealtype cj = c[j];
    for (sunindextype i = 0; i < n; i++)
      zd[i] += cj * xj[i];
  }
  return 0;
}

/* z[j] = a[j] x + y[j] */
static int fast_scaleaddmulti(int nv, sunrealtype *a, N_Vector x, N_Vector *y, N_Vector *z)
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
