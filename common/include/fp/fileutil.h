/* Small file helpers: read a whole text file; write a file atomically
 * (temporary name in the same directory, then rename, as Redis rdbSave). */
#ifndef FP_FILEUTIL_H
#define FP_FILEUTIL_H

#include <stddef.h>

#include "fp/status.h"

/* Read `path` into a new NUL-terminated buffer (*text, caller frees).
 * Fails for files larger than max_bytes or containing NUL bytes. */
fp_status_t fp_read_text_file(const char *path, size_t max_bytes, char **text,
                              fp_error_t *err);

/* Write `len` bytes to `path` atomically and durably: a temporary file in
 * the same directory is written, fsync'ed and closed (closed even when
 * fsync fails), renamed into place, then the directory is fsync'ed.
 * Readers see the old file or the whole new one, never a part.  On error
 * (FP_ERR_IO naming the path and the failing step) the temporary file is
 * removed and `path` is unchanged, except after a failed directory sync,
 * when the new file is in place but may not survive a power loss. */
fp_status_t fp_write_file_atomic(const char *path, const char *data, size_t len,
                                 fp_error_t *err);

/* Put an already written and closed temporary file `tmp` in place as
 * `path`, as fp_write_file_atomic() does: fsync tmp, close, rename, fsync
 * the directory.  For writers that produce the file themselves (stdio,
 * gnuplot).  On error tmp is removed and FP_ERR_IO names the step. */
fp_status_t fp_commit_file(const char *tmp, const char *path, fp_error_t *err);

/* `path` can be created or replaced by fp_write_file_atomic(): its
 * directory exists, is a directory and is writable, and path is not a
 * directory.  FP_ERR_IO naming the directory (or the path) otherwise; for
 * checking an output option before any computation. */
fp_status_t fp_check_output_path(const char *path, fp_error_t *err);

/* Directory part of a path into `dir` ("." when there is none). */
void fp_dirname(const char *path, char *dir, size_t dirlen);

#endif
