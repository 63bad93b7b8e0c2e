/*
 * Bounded string copy: the one way the code copies a C string or a
 * fixed-size IDL string into a fixed-size buffer.  No DDS here.
 */
#ifndef FP_TEXT_H
#define FP_TEXT_H

#include <stddef.h>

/* src into dst[size] (size >= 1), truncated to size - 1 bytes and always
 * terminated; NULL src gives "".  Reads at most size - 1 bytes of src, so
 * a fixed-size string from the wire that lacks its terminator is safe. */
void fp_strcpy(char *dst, size_t size, const char *src);

#endif
