/* US Standard Atmosphere 1976 against its published geometric-altitude
 * table (NOAA-S/T 76-1562, Table I), 5 significant figures. */
#include "harness.h"

#include "traj/atmosphere.h"

static const struct { double z, t, p, rho; } table[] = {
  { 0.0, 288.150, 101325.0, 1.2250 },
  { 1000.0, 281.651, 89876.0, 1.1117 },
  { 2000.0, 275.154, 79501.0, 1.0066 },
  { 5000.0, 255.676, 54048.0, 0.73643 },
  { 10000.0, 223.252, 26500.0, 0.41351 },
  { 11000.0, 216.774, 22700.0, 0.36480 },
  { 15000.0, 216.650, 12111.0, 0.19476 },
  { 20000.0, 216.650, 5529.3, 0.088910 },
  { 25000.0, 221.552, 2549.2, 0.040084 },
  { 30000.0, 226.509, 1197.0, 0.018410 },
  { 50000.0, 270.650, 79.779, 0.0010269 },
};

TEST_CASE(table_values)
{
  for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
    double t, p, rho;
    CHECK_OK(atmo_us76(table[i].z, &t, &p, &rho));
    CHECK_NEAR(t, table[i].t, 1e-3, "table gives 3 decimals of K");
    CHECK_NEAR(p / table[i].p, 1.0, 1e-4, "5 significant figures");
    CHECK_NEAR(rho / table[i].rho, 1.0, 1e-4, "5 significant figures");
  }
}

TEST_CASE(out_of_range)
{
  double t = 1.0, p = 2.0, rho = 3.0;
  CHECK(atmo_us76(86001.0, &t, &p, &rho) == FP_ERR_RANGE);
  CHECK(atmo_us76(-5001.0, &t, &p, &rho) == FP_ERR_RANGE);
  CHECK(atmo_us76(NAN, &t, &p, &rho) == FP_ERR_RANGE);
  CHECK(t == 1.0 && p == 2.0 && rho == 3.0); /* outputs unchanged */
}
