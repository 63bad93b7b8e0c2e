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
#include <sys/wait.h>
#include <unistd.h>

#include "cli.h"

/* Zou 2024 Fig. 6: the error of the expected landing against N. */
static const char convergence_gp[] =
    "set title ttl noenhanced\n"
    "set datafile separator ','\n"
    "set datafile columnheaders\n"
    "set table $halton\n"
    "plot csv using (strcol('sampler') eq 'halton' ? column('samples') : NaN):(abs(column('error_m'))) smooth unique\n"
    /* smooth unique averages the squared errors of every seed at each N */
    "set table $mc\n"
    "plot csv using (strcol('sampler') eq 'mc' ? column('samples') : NaN):(column('error_m')**2) smooth unique\n"
    "set table $rqmc\n"
    "plot csv using (strcol('sampler') eq 'rqmc' ? column('samples') : NaN):(column('error_m')**2) smooth unique\n"
    "unset table\n"
    /* the tables break the line at every skipped row: keep the points only */
    "set print $h\n"
    "do for [i=1:|$halton|] { if (strlen($halton[i]) > 1 && $halton[i][1:1] ne '#') { print $halton[i] } }\n"
    "set print $m\n"
    "do for [i=1:|$mc|] { if (strlen($mc[i]) > 1 && $mc[i][1:1] ne '#') { print $mc[i] } }\n"
    "set print $q\n"
    "do for [i=1:|$rqmc|] { if (strlen($rqmc[i]) > 1 && $rqmc[i][1:1] ne '#') { print $rqmc[i] } }\n"
    "unset print\n"
    /* the tables are whitespace-separated, without a header */
    "set datafile separator whitespace\n"
    "unset datafile columnheaders\n"
    "set logscale xy\n"
    "set xlabel 'samples N'\n"
    "set ylabel 'error of the expected landing, east (m)'\n"
    "set key top right\n"
    "set grid\n"
    "plot $h using 1:2 with linespoints lw 2 pt 7 title 'Halton |error|', \\\n"
    "     $m using 1:(sqrt($2)) with linespoints lw 2 pt 5 title 'MC RMSE', \\\n"
    "     $q using 1:(sqrt($2)) with linespoints lw 2 pt 9 title 'RQMC RMSE'\n";

/* Zou 2024 Fig. 5: the ground-level radius per body and method. */
static const char radius_gp[] =
    "set title ttl noenhanced\n"
    "set datafile separator ','\n"
    "set datafile columnheaders\n"
    "set ylabel 'ground-level radius (km)'\n"
    "set yrange [0:*]\n"
    "set offsets 0.5, 0.5, 0, 0\n"
    "set key top left\n"
    "set grid ytics\n"
    "plot csv using 0:(column('mc_radius_m')/1000):xtic(1) with points pt 7 ps 1.5 title 'MC', \\\n"
    "     csv using 0:(column('halton_radius_m')/1000) with points pt 5 ps 1.5 title 'Halton', \\\n"
    "     csv using 0:(column('od_max_run_m')/1000) with points pt 9 ps 1.5 title 'OD largest run', \\\n"
    "     csv using 0:(column('od_scheme_m')/1000) with points pt 11 ps 1.5 title 'OD scheme'\n";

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

static const char *script_text(const char *name)
{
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
  if (rename(tmp, svg_path) != 0) {
    fprintf(stderr, "predictor: %s: cannot rename into place\n", svg_path);
    remove(tmp);
    return 1;
  }
  printf("wrote %s\n", svg_path);
  return 0;
}
