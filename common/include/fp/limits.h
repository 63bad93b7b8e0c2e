/*
 * The input limits of the system, each rule in one place: every validator
 * (mission file, command line, each process's topic conversions, the
 * safety decision, the situation display) and every fuzz target uses these
 * names, never the numbers; docs/configuration.md and docs/topics.md quote
 * them.  A limit says what may be taken in, not what is likely: each one is
 * wide enough for any real recovery and tight enough that the arithmetic
 * downstream (the local frame, the integrator, the look-ups) stays valid.
 * Pipeline contents have their own limits in fp/pipeview.h (PV_MAX_*).
 */
#ifndef FP_LIMITS_H
#define FP_LIMITS_H

/* Latitude of any position taken in: |lat| <= 89 deg.  The local frame's
 * east axis and the east radius of curvature degenerate at a pole; one
 * degree (111 km) keeps every frame well conditioned, and no recovery
 * range lies that close to one. */
#define FP_LAT_MAX_DEG 89.0
/* Longitude: |lon| <= 180 deg (one representation per meridian but the
 * antimeridian). */
#define FP_LON_MAX_DEG 180.0

/* The site's altitude above the ellipsoid, [-400, 5000] m: from the shore
 * of the Dead Sea (-430 m MSL, the lowest land) to above the highest
 * plateau where a range could stand.  A pipeline's frame origin is the
 * site's ground point, so its altitude obeys the same rule. */
#define FP_SITE_ALT_MIN_M -400.0
#define FP_SITE_ALT_MAX_M 5000.0

/* A helicopter's altitude MSL, [-500, 20000] m: below the lowest land
 * (a low-flying sample over the Dead Sea with GNSS error) and above the
 * highest a rotorcraft has flown (12,442 m, 1972) with a wide margin. */
#define FP_HELI_ALT_MIN_M -500.0
#define FP_HELI_ALT_MAX_M 20000.0

/* The deployment command's altitude, at most 30 km: above any parachute
 * deployment (Chang'e-5's was about 10 km) and below the top of the wind
 * sounding's range (WIND_ALT_MAX_M, 40 km), so the model has winds all the
 * way down. */
#define FP_DEPLOY_ALT_MAX_M 30000.0

/* A body's tracked altitude MSL: from FP_TRACK_BELOW_SITE_M under the site
 * (the sensor's error near the ground) up to FP_TRACK_ALT_MAX_M, 40 km:
 * a body above it is not yet under its parachutes, and the sounding's
 * winds end there (WIND_ALT_MAX_M).  The predictor and the display take the
 * same tracks. */
#define FP_TRACK_BELOW_SITE_M 200.0
#define FP_TRACK_ALT_MAX_M 40000.0
/* A tracked velocity component and the deployment speed, at most 400 m/s:
 * above a capsule's speed when its parachute is commanded (about Mach 1
 * at 10 km is 300 m/s), below hypersonic entry, where the model does not
 * apply. */
#define FP_SPEED_MAX_MPS 400.0
/* A track's 1-sigma position error, [0.01, 10000] m: zero would claim a
 * perfect measurement (a degenerate uncertainty model), and 10 km is
 * wider than any pipeline a track could narrow. */
#define FP_TRACK_POS_SIGMA_MIN_M 0.01
#define FP_TRACK_POS_SIGMA_MAX_M 10000.0

/* Samples of a pipeline computation (N: the mission's pipeline.samples and
 * max_samples, --samples and --max-samples of every command and tool),
 * [3, 200000]: the orthogonal design's two schemes plus at least one
 * sampled trajectory; the top bounds the per-sample stores pipe_create()
 * reserves, which grow linearly with N, and lies far past the N at which
 * the pipelines converge (docs/model.md, Fig. 6). */
#define FP_SAMPLES_MIN 3
#define FP_SAMPLES_MAX 200000

#endif
