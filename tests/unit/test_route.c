/* The route study on hand-made geometries with known answers, and eq. (17)
 * as printed against its closed-form integral. */
#include "harness.h"

#include <string.h>

#include "route/route.h"

static route_input_t base(void)
{
  route_input_t in;
  memset(&in, 0, sizeof in);
  in.n = 1;
  in.c[0] = (route_circle_t){ 0.0, 0.0, 1000.0, 400.0 }; /* capsule around the landing point */
  in.expected_landing_s = 500.0;
  in.latest_landing_s = 650.0;
  in.speed_mps = 50.0;
  in.step_deg = 0.5;
  return in;
}

TEST_CASE(single_circle_every_direction_alike)
{
  route_input_t in = base();
  route_candidate_t c;
  for (double b = 0.0; b < 360.0; b += 37.3) {
    route_candidate(&in, b, &c);
    CHECK(c.valid);
    CHECK_NEAR(c.distance_m, 1000.0, 1e-9, "radius of a circle centred on the target");
    CHECK_NEAR(c.flight_time_s, 20.0, 1e-9, "1000 m at 50 m/s");
    CHECK_NEAR(c.depart_s, 400.0, 0.0, "the capsule's safe time");
    CHECK_NEAR(c.margin_expected_s, 80.0, 1e-9, "500 - 420");
    CHECK_NEAR(fmod(c.heading_deg - c.bearing_deg + 360.0, 360.0), 180.0, 1e-9,
               "flies back toward the target");
  }
}

TEST_CASE(union_boundary_and_known_optimum)
{
  route_input_t in = base();
  in.n = 2;
  in.c[1] = (route_circle_t){ 3000.0, 0.0, 2500.0, 0.0 }; /* a part east, already safe */
  route_candidate_t best, east;
  CHECK(route_plan(&in, &best, &east));
  CHECK_NEAR(east.distance_m, 5500.0, 1e-6, "the part's far edge due east");
  CHECK_NEAR(best.distance_m, 1000.0, 1e-6, "only the capsule circle westward");
  CHECK(best.flight_time_s < east.flight_time_s);
  /* among the equally short ones, the lowest printed risk (the paper's
   * index, which prefers starts near the parts) */
  route_candidate_t c;
  for (double b = 0.0; b < 360.0; b += 0.5) {
    route_candidate(&in, b, &c);
    if (c.valid && fabs(c.distance_m - 1000.0) < 1e-6)
      CHECK(best.risk_printed <= c.risk_printed + 1e-9);
  }
}

TEST_CASE(never_through_a_pipeline_before_its_safe_time)
{
  route_input_t in = base();
  in.n = 2;
  in.c[1] = (route_circle_t){ 0.0, 3000.0, 1500.0, 1e4 }; /* a part north, not safe for long */
  route_candidate_t c, best, east;
  route_candidate(&in, 0.0, &c); /* due north: starts on the part's far edge */
  CHECK(!c.valid && strstr(c.why, "before its safe time"));
  route_candidate(&in, 180.0, &c); /* due south: clear */
  CHECK(c.valid);
  CHECK(route_plan(&in, &best, &east));
  CHECK(best.valid && east.valid);
  /* the chosen start is outside the part's circle and its flight misses it */
  double de = best.start_east_m - 0.0, dn = best.start_north_m - 3000.0;
  CHECK(hypot(de, dn) > 1500.0);
  /* once the part is safe, north is allowed again */
  in.c[1].safe_time_s = 100.0;
  route_candidate(&in, 0.0, &c);
  CHECK(c.valid);
  /* a part over everything and never safe: no route */
  in.c[1] = (route_circle_t){ 0.0, 0.0, 5000.0, 1e9 };
  CHECK(!route_plan(&in, &best, &east));
  CHECK(strlen(best.why) > 0);
}

static double F(double x, double b)
{
  /* the antiderivative of sqrt(x^2 + b^2) */
  return 0.5 * (x * sqrt(x * x + b * b) + b * b * asinh(x / fabs(b)));
}

TEST_CASE(printed_risk_matches_closed_form)
{
  const double p[2][2] = { { 1000.0, 700.0 }, { 2385.0, -1170.0 } };
  double r = route_risk_printed(0.0, 0.0, 4000.0, 0.0, p, 2, 400);
  double exact = (F(4000.0 - 1000.0, 700.0) - F(-1000.0, 700.0)) +
                 (F(4000.0 - 2385.0, -1170.0) - F(-2385.0, -1170.0));
  CHECK_NEAR(r / exact, 1.0, 1e-9, "Simpson on 400 intervals of a smooth integrand");
  /* as printed, the index grows with distance from the parts */
  const double far[1][2] = { { 1000.0, 7000.0 } }, near[1][2] = { { 1000.0, 70.0 } };
  CHECK(route_risk_printed(0, 0, 4000, 0, far, 1, 400) >
        route_risk_printed(0, 0, 4000, 0, near, 1, 400));
}
