/* File helpers (see fp/fileutil.h). */
#define _POSIX_C_SOURCE 200809L
#include "fp/fileutil.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

fp_status_t fp_read_text_file(const char *path, size_t max_bytes, char **text,
                              fp_error_t *err)
{
  FILE *f = fopen(path, "rb");
  if (!f)
    return fp_fail(err, FP_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
  char *buf = malloc(max_bytes + 1);
  if (!buf) {
    fclose(f);
    return fp_fail(err, FP_ERR_NOMEM, "%s: out of memory", path);
  }
  size_t n = fread(buf, 1, max_bytes + 1, f);
  int bad = ferror(f);
  fclose(f);
  if (bad) {
    free(buf);
    return fp_fail(err, FP_ERR_IO, "%s: read error", path);
  }
  if (n > max_bytes) {
    free(buf);
    return fp_fail(err, FP_ERR_RANGE, "%s: larger than %zu bytes", path, max_bytes);
  }
  if (memchr(buf, '\0', n)) {
    free(buf);
    return fp_fail(err, FP_ERR_SYNTAX, "%s: contains a NUL byte (not a text file)", path);
  }
  buf[n] = '\0';
  *text = buf;
  return FP_OK;
}

/* fsync the directory holding `path`, so that a rename into it survives a
 * power loss (rename(2) alone is only atomic, not durable). */
static fp_status_t sync_dir(const char *path, fp_error_t *err)
{
  char dir[4096];
  fp_dirname(path, dir, sizeof dir);
  int dfd = open(dir, O_RDONLY | O_DIRECTORY);
  if (dfd < 0)
    return fp_fail(err, FP_ERR_IO, "%s: cannot open directory %s: %s", path, dir,
                   strerror(errno));
  int bad = fsync(dfd) != 0 ? errno : 0;
  int cbad = close(dfd) != 0 ? errno : 0;
  if (bad || cbad)
    return fp_fail(err, FP_ERR_IO, "%s: cannot sync directory %s: %s", path, dir,
                   strerror(bad ? bad : cbad));
  return FP_OK;
}

/* fsync and close fd (always closed, whatever fsync says); the first
 * error's errno, 0 when both succeeded. */
static int sync_close(int fd)
{
  int e = fsync(fd) != 0 ? errno : 0;
  if (close(fd) != 0 && !e)
    e = errno;
  return e;
}

/* rename tmp to path (tmp removed on failure), then sync the directory */
static fp_status_t place(const char *tmp, const char *path, fp_error_t *err)
{
  if (rename(tmp, path) != 0) {
    int e = errno;
    unlink(tmp);
    return fp_fail(err, FP_ERR_IO, "%s: cannot rename into place: %s", path, strerror(e));
  }
  return sync_dir(path, err);
}

fp_status_t fp_commit_file(const char *tmp, const char *path, fp_error_t *err)
{
  int fd = open(tmp, O_RDONLY);
  if (fd < 0) {
    int e = errno;
    unlink(tmp);
    return fp_fail(err, FP_ERR_IO, "%s: cannot open to sync: %s", tmp, strerror(e));
  }
  int e = sync_close(fd);
  if (e) {
    unlink(tmp);
    return fp_fail(err, FP_ERR_IO, "%s: cannot flush: %s", tmp, strerror(e));
  }
  return place(tmp, path, err);
}

fp_status_t fp_write_file_atomic(const char *path, const char *data, size_t len,
                                 fp_error_t *err)
{
  char tmp[4096];
  int k = snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
  if (k < 0 || (size_t)k >= sizeof tmp)
    return fp_fail(err, FP_ERR_ARG, "%s: path too long", path);
  int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0)
    return fp_fail(err, FP_ERR_IO, "%s: cannot create: %s", tmp, strerror(errno));
  size_t off = 0;
  while (off < len) {
    ssize_t w = write(fd, data + off, len - off);
    if (w < 0) {
      if (errno == EINTR)
        continue;
      int e = errno;
      close(fd);
      unlink(tmp);
      return fp_fail(err, FP_ERR_IO, "%s: write failed: %s", tmp, strerror(e));
    }
    off += (size_t)w;
  }
  int e = sync_close(fd);
  if (e) {
    unlink(tmp);
    return fp_fail(err, FP_ERR_IO, "%s: cannot flush: %s", tmp, strerror(e));
  }
  return place(tmp, path, err);
}

void fp_dirname(const char *path, char *dir, size_t dirlen)
{
  const char *slash = strrchr(path, '/');
  if (!slash) {
    snprintf(dir, dirlen, ".");
    return;
  }
  size_t n = (size_t)(slash - path);
  if (n == 0)
    n = 1; /* "/file" */
  if (n >= dirlen)
    n = dirlen - 1;
  memcpy(dir, path, n);
  dir[n] = '\0';
}

fp_status_t fp_check_output_path(const char *path, fp_error_t *err)
{
  if (!*path)
    return fp_fail(err, FP_ERR_ARG, "'': an empty file name");
  char dir[4096];
  fp_dirname(path, dir, sizeof dir);
  struct stat st;
  if (stat(dir, &st) != 0)
    return fp_fail(err, FP_ERR_IO, "%s: directory %s: %s", path, dir, strerror(errno));
  if (!S_ISDIR(st.st_mode))
    return fp_fail(err, FP_ERR_IO, "%s: %s is not a directory", path, dir);
  if (access(dir, W_OK | X_OK) != 0)
    return fp_fail(err, FP_ERR_IO, "%s: directory %s is not writable: %s", path, dir,
                   strerror(errno));
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
    return fp_fail(err, FP_ERR_IO, "%s: is a directory", path);
  return FP_OK;
}
