/*
 * fp_write_file_atomic() and fp_commit_file() (common/src/fileutil.c): a
 * write reaches the file, the directory is synced, and every failing step
 * (fsync, close, rename, the directory's fsync) is reported naming the
 * path and leaves the old file as it was.  The failures are injected by
 * wrapping the system calls at link time (-Wl,--wrap, tests/unit/
 * CMakeLists.txt): the n-th call of a wrapped function fails with EIO.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fp/fileutil.h"
#include "harness.h"

int __real_fsync(int fd);
int __real_close(int fd);
int __real_rename(const char *from, const char *to);
int __wrap_fsync(int fd);
int __wrap_close(int fd);
int __wrap_rename(const char *from, const char *to);

/* calls seen since the last reset, and which call (1-based) fails; 0: none */
static int n_fsync, n_close, n_rename, fail_fsync, fail_close, fail_rename;
static int fsync_fds[8];

static void reset(void)
{
  n_fsync = n_close = n_rename = fail_fsync = fail_close = fail_rename = 0;
  memset(fsync_fds, -1, sizeof fsync_fds);
}

int __wrap_fsync(int fd)
{
  if (n_fsync < 8)
    fsync_fds[n_fsync] = fd;
  if (++n_fsync == fail_fsync) {
    errno = EIO;
    return -1;
  }
  return __real_fsync(fd);
}

int __wrap_close(int fd)
{
  int rc = __real_close(fd); /* the descriptor is released either way, as close(2) does */
  if (++n_close == fail_close) {
    errno = EIO;
    return -1;
  }
  return rc;
}

int __wrap_rename(const char *from, const char *to)
{
  if (++n_rename == fail_rename) {
    errno = EIO;
    return -1;
  }
  return __real_rename(from, to);
}

static char dir[64];

static void make_dir(void)
{
  snprintf(dir, sizeof dir, "/tmp/fp-fileutil-XXXXXX");
  CHECK(mkdtemp(dir) != NULL);
}

/* how many entries (other than . and ..) the test directory holds */
static int entries(void)
{
  DIR *d = opendir(dir);
  int n = 0;
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
      n++;
  if (d)
    closedir(d);
  return n;
}

static void slurp(const char *path, char *buf, size_t cap)
{
  char *t = NULL;
  fp_error_t err;
  buf[0] = '\0';
  if (fp_read_text_file(path, cap - 1, &t, &err) == FP_OK) {
    snprintf(buf, cap, "%s", t);
    free(t);
  }
}

static void cleanup(const char *path)
{
  unlink(path);
  rmdir(dir);
}

/* Open descriptors of this process, to see that none leaks on a failure. */
static int open_fds(void)
{
  DIR *d = opendir("/proc/self/fd");
  int n = 0;
  struct dirent *e;
  while (d && (e = readdir(d)))
    if (e->d_name[0] != '.')
      n++;
  if (d)
    closedir(d);
  return n;
}

TEST_CASE(writes_syncs_the_file_then_the_directory)
{
  make_dir();
  char path[128], got[64];
  snprintf(path, sizeof path, "%s/out.json", dir);
  reset();
  fp_error_t err;
  CHECK(fp_write_file_atomic(path, "{\"a\": 2.385}\n", 13, &err) == FP_OK);
  slurp(path, got, sizeof got);
  CHECK(strcmp(got, "{\"a\": 2.385}\n") == 0);
  CHECK(n_fsync == 2); /* the file's data, then the directory's entry */
  CHECK(n_rename == 1);
  CHECK(n_close == 2);
  CHECK(fsync_fds[0] >= 0 && fsync_fds[1] >= 0);
  CHECK(entries() == 1); /* no temporary left */
  cleanup(path);
}

/* Each failing step, in turn: reported with the path, the old file intact,
 * no temporary and no descriptor left behind. */
TEST_CASE(every_failing_step_changes_nothing)
{
  make_dir();
  char path[128], got[64];
  snprintf(path, sizeof path, "%s/out.json", dir);
  fp_error_t err;
  reset();
  CHECK(fp_write_file_atomic(path, "old\n", 4, &err) == FP_OK);
  struct { const char *what; int *fail; const char *says; } step[] = {
    { "fsync of the file", &fail_fsync, "cannot flush" },
    { "close of the file", &fail_close, "cannot flush" },
    { "rename", &fail_rename, "cannot rename into place" },
  };
  for (size_t i = 0; i < sizeof step / sizeof step[0]; i++) {
    reset();
    *step[i].fail = 1;
    int fds = open_fds();
    err.msg[0] = '\0';
    CHECK(fp_write_file_atomic(path, "new\n", 4, &err) == FP_ERR_IO);
    if (!strstr(err.msg, path) || !strstr(err.msg, step[i].says))
      harness_fail(__FILE__, __LINE__, "%s: message '%s'", step[i].what, err.msg);
    slurp(path, got, sizeof got);
    if (strcmp(got, "old\n") != 0)
      harness_fail(__FILE__, __LINE__, "%s: the file changed to '%s'", step[i].what, got);
    CHECK(entries() == 1);
    CHECK(open_fds() == fds);
    if (step[i].fail == &fail_fsync)
      CHECK(n_close == 1); /* closed although fsync failed */
  }
  cleanup(path);
}

/* The directory's fsync fails: reported (the new file is in place, but its
 * name may not survive a power loss, and the caller must hear it). */
TEST_CASE(a_failed_directory_sync_is_reported)
{
  make_dir();
  char path[128];
  snprintf(path, sizeof path, "%s/out.json", dir);
  fp_error_t err;
  reset();
  fail_fsync = 2;
  int fds = open_fds();
  CHECK(fp_write_file_atomic(path, "new\n", 4, &err) == FP_ERR_IO);
  CHECK(strstr(err.msg, "cannot sync directory") != NULL);
  CHECK(strstr(err.msg, dir) != NULL);
  CHECK(open_fds() == fds);
  CHECK(entries() == 1);
  cleanup(path);
}

/* fp_commit_file: a file written by stdio put in place the same way. */
TEST_CASE(commit_syncs_renames_and_fails_cleanly)
{
  make_dir();
  char path[128], tmp[160], got[64];
  snprintf(path, sizeof path, "%s/plot.svg", dir);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  fp_error_t err;
  for (int fail = 0; fail <= 2; fail++) {
    FILE *f = fopen(tmp, "w");
    CHECK(f != NULL);
    if (!f)
      break;
    fprintf(f, "<svg/>%d\n", fail);
    reset();
    CHECK(fclose(f) == 0);
    reset();
    if (fail == 1)
      fail_fsync = 1;
    if (fail == 2)
      fail_rename = 1;
    fp_status_t st = fp_commit_file(tmp, path, &err);
    CHECK(access(tmp, F_OK) != 0); /* the temporary is gone either way */
    slurp(path, got, sizeof got);
    if (fail == 0) {
      CHECK(st == FP_OK);
      CHECK(n_fsync == 2);
      CHECK(strcmp(got, "<svg/>0\n") == 0);
    } else {
      CHECK(st == FP_ERR_IO);
      CHECK(strstr(err.msg, dir) != NULL);
      CHECK(strcmp(got, "<svg/>0\n") == 0); /* the first one still */
    }
  }
  cleanup(path);
}
