/*
 * Text: the bounded string copy, the one way the code copies a C string or
 * a fixed-size IDL string into a fixed-size buffer; and the one reading of
 * a command-line value as a number in a range.  No DDS here.
 */
#ifndef FP_TEXT_H
#define FP_TEXT_H

#include <stdbool.h>
#include <stddef.h>

/* src into dst[size] (size >= 1), truncated to size - 1 bytes and always
 * terminated; NULL src gives "".  Reads at most size - 1 bytes of src, so
 * a fixed-size string from the wire that lacks its terminator is safe. */
void fp_strcpy(char *dst, size_t size, const char *src);

/* The whole of text (not empty, nothing after the number) as a number in
 * [lo, hi] (NaN never is): true with *out set; false, *out unchanged,
 * otherwise.  The caller says what and where in its own message. */
bool fp_parse_double(const char *text, double lo, double hi, double *out);
/* The same for a whole number in base 10 (one beyond long's range is
 * refused, not clamped). */
bool fp_parse_long(const char *text, long lo, long hi, long *out);

#endif
