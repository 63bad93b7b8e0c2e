fp_add_unit_test(test_geodesy SOURCES test_geodesy.c LIBS fp_common)
