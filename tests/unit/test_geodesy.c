#include "harness.h"
#include "fp/geodesy.h"
TEST_CASE(placeholder) { CHECK(1); }
