/*
 * fp/text.h: the bounded copy always terminates and never reads past its
 * bound; a number is read from the whole text and only within its range,
 * and a refused one leaves the output as it was.
 */
#include <limits.h>
#include <math.h>
#include <string.h>

#include "fp/text.h"
#include "harness.h"

TEST_CASE(bounded_copy_truncates_and_terminates)
{
  char dst[6];
  fp_strcpy(dst, sizeof dst, "capsule");
  CHECK(strcmp(dst, "capsu") == 0);
  fp_strcpy(dst, sizeof dst, NULL);
  CHECK(dst[0] == '\0');
  const char unterminated[3] = { 'a', 'b', 'c' }; /* a wire string without its NUL */
  char small[3];
  fp_strcpy(small, sizeof small, unterminated);
  CHECK(strcmp(small, "ab") == 0);
}

TEST_CASE(numbers_from_the_whole_text_within_the_range)
{
  double d = 7.25;
  CHECK(fp_parse_double("2.385", 0.0, 10.0, &d) && d == 2.385);
  CHECK(fp_parse_double("1e1", 0.0, 10.0, &d) && d == 10.0); /* the bounds are inside */
  d = 7.25;
  const char *bad_d[] = { "", "2.385x", "x", "10.0001", "-0.5", "nan", "inf", "1e999" };
  for (size_t i = 0; i < sizeof bad_d / sizeof bad_d[0]; i++) {
    if (fp_parse_double(bad_d[i], 0.0, 10.0, &d))
      harness_fail(__FILE__, __LINE__, "'%s' read as %g", bad_d[i], d);
    CHECK(d == 7.25); /* unchanged */
  }
  long n = 42;
  CHECK(fp_parse_long("-17", -20, 20, &n) && n == -17);
  CHECK(fp_parse_long("20", -20, 20, &n) && n == 20);
  n = 42;
  const char *bad_n[] = { "", "21", "-21", "3.5", "7 ", "0x10", "99999999999999999999999" };
  for (size_t i = 0; i < sizeof bad_n / sizeof bad_n[0]; i++) {
    if (fp_parse_long(bad_n[i], -20, 20, &n))
      harness_fail(__FILE__, __LINE__, "'%s' read as %ld", bad_n[i], n);
    CHECK(n == 42);
  }
  /* the whole long range; beyond it refused, not clamped to LONG_MAX */
  CHECK(fp_parse_long("9223372036854775807", 0, LONG_MAX, &n) && n == LONG_MAX);
  n = 42;
  CHECK(!fp_parse_long("9223372036854775808", 0, LONG_MAX, &n) && n == 42);
}
