/*
 * The paper's figures as SVG through gnuplot (Debian gnuplot-nox): a script
 * per figure, kept here so that the executable needs no installed data
 * files, fed to gnuplot on its standard input with the CSV the command
 * wrote.  The SVG is written to a temporary name and renamed into place.
 * Columns are read by their header names, so a study that adds columns
 * still plots.
 */
#define _POSIX_C_SOURCE 200809L
#include "exports.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <stdbool.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"
#include "fp/fileutil.h"
#include "fp/text.h"

/* Zou 2024 Fig. 6: the capsule's expected-landing error against N, one
 * series per estimator and sampler (plot_study's blocks: N, RMS error over
 * the seeds). */
static const char convergence_gp[] =
    "set title ttl noenhanced\n"
    "set logscale xy\n"
    "set xlabel 'samples N'\n"
    "set ylabel 'capsule expected landing: RMS error over the seeds (m)'\n"
    "set key outside right\n"
    "set grid\n"
    "plot for [i=1:words(names)] csv index (i-1) using 1:2 with linespoints lw 2 pt (4+i) "
    "title word(names, i)\n";

/* Zou 2024 Fig. 5: the capsule's ground radius against N: the envelope,
 * the containment radii with their 95 % intervals (plot_study's blocks:
 * N, radius, low, high; the envelope's bounds are its radius). */
static const char radius_gp[] =
    "set title ttl noenhanced\n"
    "set logscale x\n"
    "set xlabel 'samples N'\n"
    "set ylabel 'capsule ground-level radius (km)'\n"
    "set yrange [0:*]\n"
    "set key outside right\n"
    "set grid\n"
    "plot for [i=1:words(names)] csv index (i-1) using 1:($2/1000):($3/1000):($4/1000) "
    "with yerrorlines lw 2 pt (4+i) title word(names, i)\n";

/* Radius and safe time against altitude per body (Table 4 as a chart);
 * the CSV holds a block per body, in the order of `names`. */
static const char altitude_gp[] =
    "set datafile separator ','\n"
    "set multiplot layout 1,2 title ttl noenhanced\n"
    "set ylabel 'height above the site (km)'\n"
    "set grid\n"
    "set key bottom right\n"
    "set xlabel 'pipeline radius (km)'\n"
    "plot for [i=1:words(names)] csv index (i-1) using ($3/1000):($2/1000) with lines lw 2 "
    "title word(names, i)\n"
    "set xlabel 'safe time after deployment (s)'\n"
    "set key top right\n"
    "plot for [i=1:words(names)] csv index (i-1) using 4:($2/1000) with lines lw 2 "
    "title word(names, i).' safe'\n"
    "unset multiplot\n";

/* The hindcast (docs/model.md, "Real descents"): the median landing error
 * of the model and the two peers against time to go; stated probability
 * against observed coverage with 95 % intervals, a block per reported time. */
static const char hindcast_error_gp[] =
    "set title ttl noenhanced\n"
    "set xlabel 'time before the splash (s)'\n"
    "set ylabel 'median landing error (m)'\n"
    "set logscale y\n"
    "set xrange [*:*] reverse\n"
    "set key top right\n"
    "set grid\n"
    "plot csv using 1:3 with lines lw 2 title 'model', '' using 1:4 with lines lw 2 "
    "title 'SondeHub method', '' using 1:5 with lines lw 2 title 'velocity extrapolation'\n";

static const char hindcast_coverage_gp[] =
    "set title ttl noenhanced\n"
    "set xlabel 'stated probability of the containment circle'\n"
    "set ylabel 'share of descents whose circle held the splash point'\n"
    "set xrange [0.4:1]\n"
    "set yrange [0:1]\n"
    "set key top left\n"
    "set grid\n"
    "plot x with lines dt 2 lc 'black' title 'as stated', for [i=1:words(names)] csv "
    "index (i-1) using 1:2:3:4 with yerrorlines lw 2 pt (4+i) title word(names, i)\n";

static const char *script_text(const char *name)
{
  if (strcmp(name, "hindcast_error") == 0)
    return hindcast_error_gp;
  if (strcmp(name, "hindcast_coverage") == 0)
    return hindcast_coverage_gp;
  if (strcmp(name, "convergence") == 0)
    return convergence_gp;
  if (strcmp(name, "radius") == 0)
    return radius_gp;
  if (strcmp(name, "altitude") == 0)
    return altitude_gp;
  return NULL;
}

int plot_check(const char *opt, const char *svg_path)
{
  if (cli_check_out(opt, svg_path) != 0)
    return 1;
  const char *path = getenv("PATH");
  char dir[4096];
  for (const char *s = path ? path : ""; *s;) {
    size_t n = strcspn(s, ":");
    if (n > 0 && n < sizeof dir - 10) {
      memcpy(dir, s, n);
      snprintf(dir + n, sizeof dir - n, "/gnuplot");
      if (access(dir, X_OK) == 0)
        return 0;
    }
    s += n;
    if (*s == ':')
      s++;
  }
  fprintf(stderr, "predictor: %s %s: gnuplot is not installed (Debian package gnuplot-nox; "
          "tools/install-deps installs it)\n", opt, svg_path);
  return 1;
}

/* A gnuplot single-quoted string: ' doubled. */
static void put_quoted(FILE *f, const char *s)
{
  fputc('\'', f);
  for (; *s; s++) {
    if (*s == '\'')
      fputc('\'', f);
    if (*s != '\n')
      fputc(*s, f);
  }
  fputc('\'', f);
}

int plot_run(const char *script, const char *csv_path, const char *svg_path, const char *title,
             const char *names)
{
  const char *text = script_text(script);
  if (!text) {
    fprintf(stderr, "predictor: no plot script '%s'\n", script);
    return 1;
  }
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp", svg_path);
  fflush(stdout);
  FILE *gp = popen("exec gnuplot 2>&1", "w");
  if (!gp) {
    fprintf(stderr, "predictor: cannot start gnuplot\n");
    return 1;
  }
  fprintf(gp, "set terminal svg size 960,600 dynamic enhanced font 'sans,12'\nset output ");
  put_quoted(gp, tmp);
  fprintf(gp, "\ncsv = ");
  put_quoted(gp, csv_path);
  fprintf(gp, "\nnames = ");
  put_quoted(gp, names ? names : "");
  fprintf(gp, "\nttl = ");
  put_quoted(gp, title ? title : "");
  fprintf(gp, "\n%s\nset output\n", text);
  int st = pclose(gp);
  if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    fprintf(stderr, "predictor: gnuplot failed (%s %d) on %s\n",
            st != -1 && WIFEXITED(st) ? "exit status" : "status",
            st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : st, csv_path);
    remove(tmp);
    return 1;
  }
  fp_error_t err;
  if (fp_commit_file(tmp, svg_path, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  printf("wrote %s\n", svg_path);
  return 0;
}

/* The CSV's fields of one line (commas; no quoting in the studies' CSV),
 * in place; how many. */
static size_t split(char *line, char **f, size_t max)
{
  size_t n = 0;
  line[strcspn(line, "\r\n")] = '\0';
  for (char *p = line; n < max;) {
    f[n++] = p;
    char *c = strchr(p, ',');
    if (!c)
      break;
    *c = '\0';
    p = c + 1;
  }
  return n;
}

static int column_of(char **hdr, size_t n, const char *name)
{
  for (size_t i = 0; i < n; i++)
    if (strcmp(hdr[i], name) == 0)
      return (int)i;
  return -1;
}

#define PS_MAX_SERIES 16
#define PS_MAX_POINTS 64

/* The study's CSV at csv_path, reduced to the figure's series for the
 * capsule (the first body), plotted by script convergence or radius. */
int plot_study(const char *script, const char *csv_path, const char *svg_path, const char *title)
{
  bool conv = strcmp(script, "convergence") == 0;
  FILE *in = fopen(csv_path, "r");
  if (!in) {
    fprintf(stderr, "predictor: %s: cannot read\n", csv_path);
    return 1;
  }
  static char line[4096];
  char *hdr[32], *f[32];
  size_t nh = fgets(line, sizeof line, in) ? split(line, hdr, 32) : 0;
  static char hbuf[4096];
  /* the header's names stay in hbuf (line is reused) */
  size_t off = 0;
  for (size_t i = 0; i < nh; i++) {
    size_t l = strlen(hdr[i]);
    memcpy(hbuf + off, hdr[i], l + 1);
    hdr[i] = hbuf + off;
    off += l + 1;
  }
  int c_n = column_of(hdr, nh, "samples"), c_body = column_of(hdr, nh, "body");
  int c_a = column_of(hdr, nh, conv ? "estimator" : "quantity");
  int c_b = column_of(hdr, nh, conv ? "sampler" : "probability");
  int c_v = column_of(hdr, nh, conv ? "error_m" : "radius_m");
  int c_lo = column_of(hdr, nh, "radius_lo_m"), c_hi = column_of(hdr, nh, "radius_hi_m");
  int c_s = column_of(hdr, nh, "sampler");
  if (c_n < 0 || c_body < 0 || c_a < 0 || c_b < 0 || c_v < 0 || (!conv && (c_lo < 0 || c_hi < 0))) {
    fprintf(stderr, "predictor: %s: not the %s study's columns\n", csv_path, script);
    fclose(in);
    return 1;
  }
  struct {
    char name[48];
    size_t n;
    double x[PS_MAX_POINTS], sum[PS_MAX_POINTS], lo[PS_MAX_POINTS], hi[PS_MAX_POINTS];
    unsigned cnt[PS_MAX_POINTS];
  } *ser = calloc(PS_MAX_SERIES, sizeof *ser);
  size_t ns = 0;
  char first_body[64] = "";
  while (ser && fgets(line, sizeof line, in)) {
    size_t nf = split(line, f, 32);
    if ((int)nf <= c_v || (int)nf <= c_n || (int)nf <= c_body || (int)nf <= c_a ||
        (int)nf <= c_b)
      continue;
    if (!first_body[0])
      fp_strcpy(first_body, sizeof first_body, f[c_body]);
    if (strcmp(f[c_body], first_body) != 0 || !*f[c_v])
      continue;
    char name[48];
    if (conv)
      snprintf(name, sizeof name, "%s %s", f[c_a], f[c_b]);
    else if (c_s >= 0 && (int)nf > c_s && strcmp(f[c_s], "rqmc") != 0)
      continue; /* Halton's, MC's and the design's radii: at the largest N only */
    else if (strcmp(f[c_a], "envelope") == 0)
      snprintf(name, sizeof name, "envelope");
    else if (strcmp(f[c_a], "containment") == 0)
      snprintf(name, sizeof name, "p=%s", f[c_b]);
    else
      continue;
    size_t k = 0;
    while (k < ns && strcmp(ser[k].name, name) != 0)
      k++;
    if (k == ns) {
      if (ns == PS_MAX_SERIES)
        continue;
      fp_strcpy(ser[ns++].name, sizeof ser[0].name, name);
    }
    double x = strtod(f[c_n], NULL), v = strtod(f[c_v], NULL);
    size_t j = 0;
    while (j < ser[k].n && ser[k].x[j] != x)
      j++;
    if (j == ser[k].n) {
      if (j == PS_MAX_POINTS)
        continue;
      ser[k].n++;
      ser[k].x[j] = x;
    }
    /* convergence: the mean square over the seeds; radius: one value */
    ser[k].sum[j] += conv ? v * v : v;
    ser[k].cnt[j]++;
    ser[k].lo[j] = !conv && (int)nf > c_lo && *f[c_lo] ? strtod(f[c_lo], NULL) : v;
    ser[k].hi[j] = !conv && (int)nf > c_hi && *f[c_hi] ? strtod(f[c_hi], NULL) : v;
  }
  fclose(in);
  if (!ser || ns == 0) {
    fprintf(stderr, "predictor: %s: nothing to plot\n", csv_path);
    free(ser);
    return 1;
  }
  char dat[4200], names[PS_MAX_SERIES * 49 + 1] = "";
  snprintf(dat, sizeof dat, "%s.dat.tmp", svg_path);
  FILE *o = fopen(dat, "w");
  if (!o) {
    fprintf(stderr, "predictor: %s: cannot create\n", dat);
    free(ser);
    return 1;
  }
  for (size_t k = 0; k < ns; k++) {
    for (char *c = ser[k].name; *c; c++)
      if (*c == ' ')
        *c = '-'; /* gnuplot's word() splits at spaces */
    size_t used = strlen(names);
    snprintf(names + used, sizeof names - used, "%s%s", k ? " " : "", ser[k].name);
    fprintf(o, "# %s\n", ser[k].name);
    for (size_t j = 0; j < ser[k].n; j++) {
      double y = conv ? sqrt(ser[k].sum[j] / ser[k].cnt[j]) : ser[k].sum[j] / ser[k].cnt[j];
      fprintf(o, "%g %.3f %.3f %.3f\n", ser[k].x[j], y, conv ? y : ser[k].lo[j],
              conv ? y : ser[k].hi[j]);
    }
    fprintf(o, "\n\n");
  }
  free(ser);
  if (fclose(o) != 0) {
    fprintf(stderr, "predictor: %s: cannot write\n", dat);
    remove(dat);
    return 1;
  }
  char ttl[256];
  snprintf(ttl, sizeof ttl, "%s: %s", title, first_body);
  int rc = plot_run(script, dat, svg_path, ttl, names);
  remove(dat);
  return rc;
}
