/*
 * `predictor hindcast` and `predictor mission-from-descent`: recorded
 * descents (docs/configuration.md, "Descent file format") predicted as a
 * range would have, scored against their real splash points (the core is
 * hindcast_core.c), and one recorded descent written as a mission.  Every
 * input is read and every output path checked before anything is computed
 * or written: a bad file exits 1 with file, line and column, writing nothing.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>

#include "cli.h"
#include "exports.h"
#include "fp/fileutil.h"
#include "fp/text.h"
#include "hindcast_core.h"

enum {
  OPT_SOUNDING = 256, OPT_OUT_CSV, OPT_SUMMARY_CSV, OPT_PLOT_DIR, OPT_STEP, OPT_MASS,
  OPT_CDS, OPT_BIN, OPT_OUT, OPT_WIND_OUT, OPT_SAMPLES, OPT_THREADS, OPT_POS_SIGMA,
  OPT_VEL_SIGMA, OPT_QUIET, OPT_WIND_MODEL, OPT_RATE_TREND, OPT_RATE_TREND_3S, OPT_NO_LEARN
};

static const char *hindcast_usage =
    "usage: predictor hindcast DIR|FILE.csv... [--sounding FILE.csv] [--out-csv FILE]\n"
    "                          [--summary-csv FILE] [--plot-dir DIR] [--samples N]\n"
    "                          [--step S] [--threads T] [--mass KG] [--cds M2] [--bin M]\n"
    "                          [--pos-sigma M] [--vel-sigma MPS]\n"
    "                          [--wind-model paper|sounding] [--rate-trend B]\n"
    "                          [--rate-trend-3sigma S] [--no-learn] [--quiet]\n"
    "  every recorded descent (a DIR's *.csv but index.csv) predicted from its first fix\n"
    "  and then every S seconds (10) from its track so far, through the re-prediction of\n"
    "  `predictor run`; its sounding the latest descent of the same platform and day\n"
    "  released 2-60 min before (descents without one are skipped and counted), or\n"
    "  --sounding's; prints per time before the splash (first fix, 600, 300, 120, 60 s)\n"
    "  the median and p90 landing error, the landing-time error, the containment\n"
    "  circles' coverage with 95 % intervals, and the SondeHub and drift peers'\n"
    "  --out-csv FILE      every prediction, one row each\n"
    "  --summary-csv FILE  the printed table's figures\n"
    "  --plot-dir DIR      hindcast_error.svg, hindcast_coverage.svg (gnuplot)\n"
    "  --samples N         samples per prediction (500)\n"
    "  --mass KG, --cds M2, --bin M  the mission of each descent (0.39, 0.064, 50),\n"
    "                      as mission-from-descent\n"
    "  --pos-sigma M, --vel-sigma MPS  a track's 1-sigma (5, 1)\n"
    "  --wind-model paper|sounding  uncertainty.wind_model of each descent's mission\n"
    "                      (sounding: the wind error fitted by fp_wind_fit; paper:\n"
    "                      the fixed wind factors +-20 %, +-18 deg)\n"
    "  --rate-trend B, --rate-trend-3sigma S  the descent-rate factor's trend prior,\n"
    "                      d ln k / d ln rho, and its 3 sigma (uncertainty.rate_trend;\n"
    "                      0 0: none, the default; fp_wind_fit's fit: 0.099 0.205)\n"
    "  --no-learn          no learning from the track (uncertainty.learn = false):\n"
    "                      every re-prediction from the newest smoothed state with\n"
    "                      the prior's spread\n";

static const char *mission_usage =
    "usage: predictor mission-from-descent DESCENT.csv --sounding OTHER.csv --out M.cfg\n"
    "                          [--wind-out FILE.wind] [--mass KG] [--cds M2] [--bin M]\n"
    "                          [--samples N] [--wind-model paper|sounding]\n"
    "                          [--rate-trend B] [--rate-trend-3sigma S] [--no-learn]\n"
    "  writes the mission of a recorded descent: the deployment fitted robustly over\n"
    "  15 s from its first fix that passes, the site at sea level below it, one body of --mass (0.39 kg)\n"
    "  and drag area --cds (0.064 m^2) under its canopy, and as its sounding OTHER's\n"
    "  profile binned every --bin m (50) into --wind-out (default M.cfg with .wind);\n"
    "  --wind-model its uncertainty.wind_model (sounding); --rate-trend,\n"
    "  --rate-trend-3sigma its uncertainty.rate_trend, rate_trend_3sigma (0, 0);\n"
    "  --no-learn writes uncertainty.learn = false (default true)\n";

/* Options both commands share; false on a bad value (printed). */
static bool common_option(int c, const char *arg, hc_opts_t *o, bool *handled)
{
  char *end;
  double v = strtod(arg ? arg : "", &end);
  bool num = arg && end != arg && *end == '\0' && isfinite(v);
  *handled = true;
  const char *name = NULL;
  double lo = 0, hi = 0, *dst = NULL;
  switch (c) {
  case OPT_MASS: name = "--mass"; lo = 0.05; hi = 20000.0; dst = &o->mission.mass_kg; break;
  case OPT_CDS: name = "--cds"; lo = 0.01; hi = 2000.0; dst = &o->mission.cds_m2; break;
  case OPT_BIN: name = "--bin"; lo = 1.0; hi = 2000.0; dst = &o->mission.bin_m; break;
  case OPT_STEP: name = "--step"; lo = 1.0; hi = 3600.0; dst = &o->step_s; break;
  case OPT_POS_SIGMA: name = "--pos-sigma"; lo = 0.01; hi = 10000.0; dst = &o->pos_sigma_m; break;
  case OPT_VEL_SIGMA: name = "--vel-sigma"; lo = 0.001; hi = 100.0; dst = &o->vel_sigma_mps; break;
  case OPT_RATE_TREND: name = "--rate-trend"; lo = -2.0; hi = 2.0; dst = &o->mission.rate_trend; break;
  case OPT_RATE_TREND_3S:
    name = "--rate-trend-3sigma"; lo = 0.0; hi = 3.0; dst = &o->mission.rate_trend_3sigma; break;
  case OPT_SAMPLES: {
    long n;
    if (cli_parse_long("--samples", arg, 12, 200000, &n) != 0)
      return false;
    o->mission.samples = (int)n;
    return true;
  }
  case OPT_NO_LEARN:
    o->mission.learn = false;
    return true;
  case OPT_WIND_MODEL:
    if (arg && strcmp(arg, "paper") == 0)
      o->mission.wind_model = MISSION_WIND_PAPER;
    else if (arg && strcmp(arg, "sounding") == 0)
      o->mission.wind_model = MISSION_WIND_SOUNDING;
    else {
      fprintf(stderr, "predictor: --wind-model '%s': expected paper or sounding\n",
              arg ? arg : "");
      return false;
    }
    return true;
  case OPT_THREADS: {
    long n;
    if (cli_parse_long("--threads", arg, 1, 16, &n) != 0)
      return false;
    o->threads = (int)n;
    return true;
  }
  default:
    *handled = false;
    return true;
  }
  if (!num || v < lo || v > hi) {
    fprintf(stderr, "predictor: %s '%s': expected a number in [%g, %g]\n", name,
            arg ? arg : "", lo, hi);
    return false;
  }
  *dst = v;
  return true;
}

/* The descents named on the command line: files, and a directory's *.csv
 * but index.csv, in name order. */
typedef struct path_list {
  char **p;
  size_t n, cap;
} path_list_t;

static int add_path(path_list_t *l, const char *s)
{
  if (l->n == l->cap) {
    size_t nc = l->cap ? 2 * l->cap : 64;
    char **np = realloc(l->p, nc * sizeof *np);
    if (!np)
      return 1;
    l->p = np;
    l->cap = nc;
  }
  l->p[l->n] = strdup(s);
  return l->p[l->n++] ? 0 : 1;
}

static int cmp_str(const void *a, const void *b)
{
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static int expand(const char *arg, path_list_t *l)
{
  struct stat sb;
  if (stat(arg, &sb) != 0) {
    fprintf(stderr, "predictor: hindcast %s: no such file or directory\n", arg);
    return 1;
  }
  if (!S_ISDIR(sb.st_mode))
    return add_path(l, arg);
  DIR *dir = opendir(arg);
  if (!dir) {
    fprintf(stderr, "predictor: hindcast %s: cannot read the directory\n", arg);
    return 1;
  }
  size_t first = l->n;
  int rc = 0;
  for (struct dirent *e; rc == 0 && (e = readdir(dir));) {
    size_t len = strlen(e->d_name);
    if (len < 5 || strcmp(e->d_name + len - 4, ".csv") != 0 ||
        strcmp(e->d_name, "index.csv") == 0)
      continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", arg, e->d_name);
    rc = add_path(l, path);
  }
  closedir(dir);
  qsort(l->p + first, l->n - first, sizeof *l->p, cmp_str);
  return rc;
}

/* Load every descent; on the first bad one print and return 1. */
static int load_all(const path_list_t *l, fp_descent_t *d)
{
  for (size_t i = 0; i < l->n; i++) {
    fp_error_t err;
    if (fp_descent_load(l->p[i], &d[i], &err) != FP_OK) {
      fprintf(stderr, "predictor: %s\n", err.msg);
      for (size_t j = 0; j < i; j++)
        fp_descent_free(&d[j]);
      return 1;
    }
  }
  return 0;
}

static const char *report_name(int r)
{
  static const char *const n[HC_N_REPORTS] = { "first fix", "600 s", "300 s", "120 s",
                                               "60 s" };
  return n[r];
}

/* The rows' CSV (the table's figures). */
static void write_summary(FILE *f, const hc_row_t *rows)
{
  fprintf(f, "time_to_go,descents,model_median_m,model_p90_m,model_time_median_s,"
             "sondehub_median_m,sondehub_p90_m,sondehub_time_median_s,drift_median_m,"
             "drift_p90_m,drift_time_median_s");
  for (int k = 0; k < rows[0].n_containment; k++)
    fprintf(f, ",coverage_%g,coverage_%g_lo,coverage_%g_hi", rows[0].containment_p[k],
            rows[0].containment_p[k], rows[0].containment_p[k]);
  fprintf(f, ",coverage_envelope,coverage_envelope_lo,coverage_envelope_hi\n");
  for (int r = 0; r < HC_N_REPORTS; r++) {
    const hc_row_t *w = &rows[r];
    fprintf(f, "%s,%d,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f",
            r == 0 ? "first_fix" : report_name(r), w->n, w->model_med_m, w->model_p90_m,
            w->time_med_s, w->sondehub_med_m, w->sondehub_p90_m, w->sondehub_time_med_s,
            w->drift_med_m, w->drift_p90_m, w->drift_time_med_s);
    for (int k = 0; k < w->n_containment; k++)
      fprintf(f, ",%.4f,%.4f,%.4f", w->coverage[k].share, w->coverage[k].lo,
              w->coverage[k].hi);
    fprintf(f, ",%.4f,%.4f,%.4f\n", w->envelope.share, w->envelope.lo, w->envelope.hi);
  }
}

static void print_table(const hc_row_t *rows, size_t evaluated, size_t skipped)
{
  printf("\n%zu descents evaluated, %zu skipped (no sounding 2-60 min older)\n", evaluated,
         skipped);
  printf("landing error (m), median / p90, and median |landing-time error| (s)\n");
  printf("%-10s %5s %17s %8s %17s %8s %17s %8s\n", "before", "n", "model", "time",
         "SondeHub", "time", "drift", "time");
  for (int r = 0; r < HC_N_REPORTS; r++) {
    const hc_row_t *w = &rows[r];
    printf("%-10s %5d %8.0f / %6.0f %8.1f %8.0f / %6.0f %8.1f %8.0f / %6.0f %8.1f\n",
           report_name(r), w->n, w->model_med_m, w->model_p90_m, w->time_med_s,
           w->sondehub_med_m, w->sondehub_p90_m, w->sondehub_time_med_s, w->drift_med_m,
           w->drift_p90_m, w->drift_time_med_s);
  }
  printf("\ncontainment circles holding the real splash point: share [95 %% interval]\n");
  printf("%-10s", "p");
  for (int r = 0; r < HC_N_REPORTS; r++)
    printf(" %22s", report_name(r));
  printf("\n");
  for (int k = 0; k <= rows[0].n_containment; k++) {
    if (k < rows[0].n_containment)
      printf("%-10g", rows[0].containment_p[k]);
    else
      printf("%-10s", "envelope");
    for (int r = 0; r < HC_N_REPORTS; r++) {
      const hc_share_t *s = k < rows[r].n_containment ? &rows[r].coverage[k]
                                                        : &rows[r].envelope;
      printf("    %5.1f%% [%5.1f, %5.1f]", 100.0 * s->share, 100.0 * s->lo, 100.0 * s->hi);
    }
    printf("\n");
  }
}

static int write_text(const char *path, char *buf, size_t len)
{
  fp_error_t err;
  if (fp_write_file_atomic(path, buf, len, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  printf("wrote %s\n", path);
  return 0;
}

static void write_points(FILE *f, const hc_descent_t *h, size_t n)
{
  fprintf(f, "descent,sounding,t_utc_s,time_to_go_s,height_m,report,model_err_m,"
             "model_time_err_s,sondehub_err_m,sondehub_time_err_s,drift_err_m,"
             "drift_time_err_s,envelope_r_m,envelope_held,model_err_east_m,model_err_north_m,"
             "sondehub_err_east_m,sondehub_err_north_m,sh_model_rate_err_m,"
             "sh_model_wind_err_m,sh_model_both_err_m,sh_prior_wind_err_m,sh_true_rate_err_m,"
             "sh_model_wind_true_rate_err_m");
  int nc = n ? h[0].n_containment : 0;
  for (int k = 0; k < nc; k++)
    fprintf(f, ",r_%g_m,held_%g", h[0].containment_p[k], h[0].containment_p[k]);
  fprintf(f, "\n");
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < h[i].n; j++) {
      const hc_point_t *p = &h[i].pt[j];
      fprintf(f, "%s,%s,%.1f,%.1f,%.1f,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%d",
              h[i].name, h[i].sounding, p->t_utc_s, p->time_to_go_s, p->height_m,
              p->report < 0 ? "" : p->report == 0 ? "first_fix" : report_name(p->report),
              p->model_err_m, p->model_time_err_s, p->sondehub_err_m,
              p->sondehub_time_err_s, p->drift_err_m, p->drift_time_err_s, p->envelope_r_m,
              p->envelope_held);
      fprintf(f, ",%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f", p->model_err_east_m,
              p->model_err_north_m, p->sondehub_err_east_m, p->sondehub_err_north_m,
              p->sh_model_rate_err_m, p->sh_model_wind_err_m, p->sh_model_both_err_m,
              p->sh_prior_wind_err_m, p->sh_true_rate_err_m, p->sh_model_wind_true_rate_err_m);
      for (int k = 0; k < nc; k++)
        fprintf(f, ",%.2f,%d", p->contain_r_m[k], p->held[k]);
      fprintf(f, "\n");
    }
}

/* The plots' data: the median error per time to go (the step points,
 * binned to the step) and stated probability against observed coverage
 * per reported time, as gnuplot data blocks. */
static int plot_data(const hc_descent_t *h, size_t n, const hc_row_t *rows, double step_s,
                     char **err_text, size_t *err_len, char **cov_text, size_t *cov_len)
{
  size_t nb = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < h[i].n; j++) {
      size_t b = (size_t)lround(h[i].pt[j].time_to_go_s / step_s);
      if (b + 1 > nb)
        nb = b + 1;
    }
  double *v = malloc(sizeof(double) * 3 * (n + 1));
  FILE *f = open_memstream(err_text, err_len);
  if (!v || !f) {
    free(v);
    if (f)
      fclose(f);
    return 1;
  }
  fprintf(f, "# time_to_go_s descents model_median_m sondehub_median_m drift_median_m\n");
  for (size_t b = nb; b-- > 0;) {
    size_t k[3] = { 0, 0, 0 };
    for (size_t i = 0; i < n; i++)
      for (size_t j = 0; j < h[i].n; j++) {
        const hc_point_t *p = &h[i].pt[j];
        if (p->report > 0 || (size_t)lround(p->time_to_go_s / step_s) != b)
          continue;
        v[k[0]++] = p->model_err_m;
        if (isfinite(p->sondehub_err_m))
          v[n + 1 + k[1]++] = p->sondehub_err_m;
        if (isfinite(p->drift_err_m))
          v[2 * (n + 1) + k[2]++] = p->drift_err_m;
        break;
      }
    if (k[0] < 3)
      continue; /* too few descents for a median worth drawing */
    double med[3];
    for (int c = 0; c < 3; c++) {
      double *x = v + (size_t)c * (n + 1);
      if (k[c] == 0) {
        med[c] = NAN;
        continue;
      }
      gsl_sort(x, 1, k[c]);
      med[c] = gsl_stats_median_from_sorted_data(x, 1, k[c]);
    }
    fprintf(f, "%.0f %zu %.1f %.1f %.1f\n", (double)b * step_s, k[0], med[0], med[1], med[2]);
  }
  fclose(f);
  free(v);
  f = open_memstream(cov_text, cov_len);
  if (!f)
    return 1;
  fprintf(f, "# one block per reported time: stated p, observed share, lo, hi\n");
  for (int r = 0; r < HC_N_REPORTS; r++) {
    fprintf(f, "# %s\n", report_name(r));
    for (int k = 0; k < rows[r].n_containment; k++)
      fprintf(f, "%g %.4f %.4f %.4f\n", rows[r].containment_p[k], rows[r].coverage[k].share,
              rows[r].coverage[k].lo, rows[r].coverage[k].hi);
    fprintf(f, "\n\n");
  }
  fclose(f);
  return 0;
}

static int write_plots(const char *dir, const hc_descent_t *h, size_t n, const hc_row_t *rows,
                       double step_s)
{
  char *et = NULL, *ct = NULL;
  size_t el = 0, cl = 0;
  if (plot_data(h, n, rows, step_s, &et, &el, &ct, &cl) != 0) {
    free(et);
    free(ct);
    fprintf(stderr, "predictor: out of memory\n");
    return 1;
  }
  char p[4][4200];
  snprintf(p[0], sizeof p[0], "%s/hindcast_error.dat", dir);
  snprintf(p[1], sizeof p[1], "%s/hindcast_coverage.dat", dir);
  snprintf(p[2], sizeof p[2], "%s/hindcast_error.svg", dir);
  snprintf(p[3], sizeof p[3], "%s/hindcast_coverage.svg", dir);
  int rc = write_text(p[0], et, el) || write_text(p[1], ct, cl);
  free(et);
  free(ct);
  if (rc == 0)
    rc = plot_run("hindcast_error", p[0], p[2], "landing error against time to go", NULL);
  if (rc == 0) {
    char names[256] = "";
    for (int r = 0; r < HC_N_REPORTS; r++) {
      char one[32];
      snprintf(one, sizeof one, "%s%s", r ? " " : "", r == 0 ? "first-fix" : report_name(r));
      for (char *c = one; *c; c++)
        if (*c == ' ' && c != one)
          *c = '-';
      strncat(names, one, sizeof names - strlen(names) - 1);
    }
    rc = plot_run("hindcast_coverage", p[1], p[3], "stated probability against observed "
                  "coverage", names);
  }
  return rc;
}

/* The mission of a descent, for both commands (common_option()). */
#define MISSION_OPTIONS                                                              \
  { "samples", required_argument, NULL, OPT_SAMPLES },                               \
  { "mass", required_argument, NULL, OPT_MASS },                                     \
  { "cds", required_argument, NULL, OPT_CDS }, { "bin", required_argument, NULL, OPT_BIN }, \
  { "wind-model", required_argument, NULL, OPT_WIND_MODEL },                         \
  { "rate-trend", required_argument, NULL, OPT_RATE_TREND },                         \
  { "rate-trend-3sigma", required_argument, NULL, OPT_RATE_TREND_3S },                \
  { "no-learn", no_argument, NULL, OPT_NO_LEARN }

static const struct option hindcast_opts[] = {
  { "sounding", required_argument, NULL, OPT_SOUNDING },
  { "out-csv", required_argument, NULL, OPT_OUT_CSV },
  { "summary-csv", required_argument, NULL, OPT_SUMMARY_CSV },
  { "plot-dir", required_argument, NULL, OPT_PLOT_DIR },
  MISSION_OPTIONS,
  { "step", required_argument, NULL, OPT_STEP },
  { "threads", required_argument, NULL, OPT_THREADS },
  { "pos-sigma", required_argument, NULL, OPT_POS_SIGMA },
  { "vel-sigma", required_argument, NULL, OPT_VEL_SIGMA },
  { "quiet", no_argument, NULL, OPT_QUIET },
  { "help", no_argument, NULL, 'h' },
  { NULL, 0, NULL, 0 }
};

/* The next option neither command's common_option() takes: its getopt
 * code, -1 after the last, HC_OPT_BAD when a common one was bad (said). */
#define HC_OPT_BAD (-2)
static int next_option(int argc, char **argv, const struct option *opts, hc_opts_t *o)
{
  int c;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    bool handled;
    if (!common_option(c, optarg, o, &handled))
      return HC_OPT_BAD;
    if (!handled)
      break;
  }
  return c;
}

int cmd_hindcast(int argc, char **argv)
{
  hc_opts_t o = hc_defaults();
  const char *sounding = NULL, *out_csv = NULL, *summary_csv = NULL, *plot_dir = NULL;
  bool quiet = false;
  int c;
  optind = 1;
  while ((c = next_option(argc, argv, hindcast_opts, &o)) != -1) {
    if (c == HC_OPT_BAD)
      return 2;
    switch (c) {
    case OPT_SOUNDING: sounding = optarg; break;
    case OPT_OUT_CSV: out_csv = optarg; break;
    case OPT_SUMMARY_CSV: summary_csv = optarg; break;
    case OPT_PLOT_DIR: plot_dir = optarg; break;
    case OPT_QUIET: quiet = true; break;
    case 'h': fputs(hindcast_usage, stdout); return 0;
    default: fputs(hindcast_usage, stderr); return 2;
    }
  }
  if (optind >= argc) {
    fprintf(stderr, "predictor: hindcast: name a directory or descent files\n");
    fputs(hindcast_usage, stderr);
    return 2;
  }
  /* Outputs checked before any work. */
  char svg[2][4200];
  if ((out_csv && cli_check_out("--out-csv", out_csv)) ||
      (summary_csv && cli_check_out("--summary-csv", summary_csv)))
    return 1;
  if (plot_dir) {
    snprintf(svg[0], sizeof svg[0], "%s/hindcast_error.svg", plot_dir);
    snprintf(svg[1], sizeof svg[1], "%s/hindcast_coverage.svg", plot_dir);
    if (plot_check("--plot-dir", svg[0]) || plot_check("--plot-dir", svg[1]))
      return 1;
  }
  path_list_t paths = { 0 };
  int rc = 0;
  for (int i = optind; i < argc && rc == 0; i++)
    rc = expand(argv[i], &paths);
  fp_descent_t *d = rc == 0 && paths.n ? calloc(paths.n, sizeof *d) : NULL;
  fp_descent_t snd;
  memset(&snd, 0, sizeof snd);
  if (rc == 0 && !d) {
    fprintf(stderr, "predictor: hindcast: no descent files in %s\n", argv[optind]);
    rc = 1;
  }
  if (rc == 0)
    rc = load_all(&paths, d);
  if (rc == 0 && sounding) {
    fp_error_t err;
    if (fp_descent_load(sounding, &snd, &err) != FP_OK) {
      fprintf(stderr, "predictor: --sounding %s\n", err.msg);
      for (size_t j = 0; j < paths.n; j++)
        fp_descent_free(&d[j]);
      rc = 1;
    }
  }
  if (rc != 0) {
    for (size_t i = 0; i < paths.n; i++)
      free(paths.p[i]);
    free(paths.p);
    free(d);
    return 1;
  }
  hc_descent_t *h = calloc(paths.n, sizeof *h);
  size_t nh = 0, skipped = 0, failed = 0;
  for (size_t i = 0; h && i < paths.n; i++) {
    const fp_descent_t *s = sounding ? &snd : NULL;
    if (!s) {
      long k = fp_descent_predecessor(&d[i], d, paths.n, HC_SOUNDING_MIN_AGE_S,
                                      HC_SOUNDING_MAX_AGE_S);
      if (k < 0) {
        skipped++;
        if (!quiet)
          printf("%s: skipped, no sounding 2-60 min older\n", d[i].name);
        continue;
      }
      s = &d[k];
    }
    fp_error_t err;
    if (hc_evaluate(&d[i], s, &o, &h[nh], &err) != FP_OK) {
      failed++;
      fprintf(stderr, "predictor: %s: not evaluated: %s\n", d[i].name, err.msg);
      continue;
    }
    if (!quiet) {
      const hc_point_t *p0 = &h[nh].pt[0];
      printf("%s (sounding %s): %zu predictions; first fix %.0f m off, %.0f s\n",
             h[nh].name, h[nh].sounding, h[nh].n, p0->model_err_m, p0->model_time_err_s);
      fflush(stdout);
    }
    nh++;
  }
  hc_row_t rows[HC_N_REPORTS];
  fp_error_t err;
  rc = !h || hc_summarise(h, nh, rows, &err) != FP_OK;
  if (rc)
    fprintf(stderr, "predictor: hindcast: out of memory\n");
  if (rc == 0) {
    print_table(rows, nh, skipped);
    if (failed)
      printf("%zu descents failed (above)\n", failed);
    char *buf = NULL;
    size_t len = 0;
    FILE *f;
    if (out_csv && (f = open_memstream(&buf, &len))) {
      write_points(f, h, nh);
      fclose(f);
      rc = write_text(out_csv, buf, len);
      free(buf);
      buf = NULL;
    }
    if (rc == 0 && summary_csv && (f = open_memstream(&buf, &len))) {
      write_summary(f, rows);
      fclose(f);
      rc = write_text(summary_csv, buf, len);
      free(buf);
    }
    if (rc == 0 && plot_dir)
      rc = write_plots(plot_dir, h, nh, rows, o.step_s);
  }
  for (size_t i = 0; i < nh; i++)
    hc_descent_free(&h[i]);
  free(h);
  for (size_t i = 0; i < paths.n; i++) {
    fp_descent_free(&d[i]);
    free(paths.p[i]);
  }
  fp_descent_free(&snd);
  free(paths.p);
  free(d);
  return rc ? 1 : 0;
}

static const struct option mission_opts[] = {
  { "sounding", required_argument, NULL, OPT_SOUNDING },
  { "out", required_argument, NULL, OPT_OUT },
  { "wind-out", required_argument, NULL, OPT_WIND_OUT },
  MISSION_OPTIONS,
  { "help", no_argument, NULL, 'h' },
  { NULL, 0, NULL, 0 }
};

int cmd_mission_from_descent(int argc, char **argv)
{
  hc_opts_t o = hc_defaults();
  const char *sounding = NULL, *out = NULL, *wind_out = NULL;
  int c;
  optind = 1;
  while ((c = next_option(argc, argv, mission_opts, &o)) != -1) {
    if (c == HC_OPT_BAD)
      return 2;
    switch (c) {
    case OPT_SOUNDING: sounding = optarg; break;
    case OPT_OUT: out = optarg; break;
    case OPT_WIND_OUT: wind_out = optarg; break;
    case 'h': fputs(mission_usage, stdout); return 0;
    default: fputs(mission_usage, stderr); return 2;
    }
  }
  if (optind + 1 != argc || !sounding || !out) {
    fprintf(stderr, "predictor: mission-from-descent: one descent, --sounding and --out "
            "are required\n");
    fputs(mission_usage, stderr);
    return 2;
  }
  char wpath[4200];
  if (wind_out)
    fp_strcpy(wpath, sizeof wpath, wind_out);
  else {
    size_t len = strlen(out);
    if (len > 4 && strcmp(out + len - 4, ".cfg") == 0)
      len -= 4;
    snprintf(wpath, sizeof wpath, "%.*s.wind", (int)len, out);
  }
  if (cli_check_out("--out", out) || cli_check_out("--wind-out", wpath))
    return 1;
  fp_descent_t d, s;
  fp_error_t err;
  if (fp_descent_load(argv[optind], &d, &err) != FP_OK) {
    fprintf(stderr, "predictor: %s\n", err.msg);
    return 1;
  }
  if (fp_descent_load(sounding, &s, &err) != FP_OK) {
    fprintf(stderr, "predictor: --sounding %s\n", err.msg);
    fp_descent_free(&d);
    return 1;
  }
  wind_profile_t *w = malloc(sizeof *w);
  mission_t *m = malloc(sizeof *m);
  char *mtext = NULL, *wtext = NULL;
  fp_descent_place_t place;
  fp_descent_state_t dep;
  int rc = 1;
  /* The wind file is named in the mission relative to the mission's own
   * directory when both are in the same one. */
  char odir[4200], wdir[4200];
  fp_dirname(out, odir, sizeof odir);
  fp_dirname(wpath, wdir, sizeof wdir);
  const char *wref = strcmp(odir, wdir) == 0 ? (strrchr(wpath, '/') ? strrchr(wpath, '/') + 1
                                                                      : wpath)
                                             : wpath;
  if (!w || !m)
    fprintf(stderr, "predictor: out of memory\n");
  else if (fp_descent_sounding(&s, o.mission.bin_m, w, &place, &err) != FP_OK ||
           hc_mission(&d, w, s.name, &o, m, &dep, &err) != FP_OK ||
           fp_descent_mission_text(&d, &dep, s.name, wref, &o.mission, &mtext, &err) != FP_OK ||
           fp_descent_wind_text(w, s.name, &place, &wtext, &err) != FP_OK)
    fprintf(stderr, "predictor: %s\n", err.msg);
  else if (write_text(wpath, wtext, strlen(wtext)) == 0 &&
           write_text(out, mtext, strlen(mtext)) == 0) {
    printf("%s: deployment at %.6f %.6f, %.1f m, velocity east %.2f north %.2f up %.2f m/s "
           "(%d of %d steps rejected; from fix %zu, line %zu)\n", d.name, dep.lat_deg,
           dep.lon_deg, dep.height_m, dep.ve_mps, dep.vn_mps, dep.vu_mps, dep.n_rejected,
           dep.n_steps, dep.i_start, d.fix[dep.i_start].line);
    rc = 0;
  }
  free(mtext);
  free(wtext);
  free(w);
  free(m);
  fp_descent_free(&d);
  fp_descent_free(&s);
  return rc;
}
