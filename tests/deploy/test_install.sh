#!/usr/bin/env bash
# The install step into a staging root: every file in place, the units pass
# systemd-analyze verify, the generated Cyclone configuration is one Cyclone
# accepts, the installed binaries run, and a second install keeps the site's
# edits.  Usage: test_install.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
root=$(mktemp -d /tmp/fp-install-test.XXXXXX)
trap 'rm -rf "$root"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# A DDS domain of this run's own: the integration tests' lock files
# (itest_domain() in tests/integration/itest.c), held until this script and
# the predictor it starts have exited.
domain=""
for d in $(seq 100 230); do
  lock=/tmp/fp-test-domain-$d.lock
  [ -e "$lock" ] || : >>"$lock" || continue
  exec 9<"$lock" || continue
  if flock -n 9; then domain=$d; break; fi
  exec 9<&-
done
[ -n "$domain" ] || fail "no free DDS domain in 100..230 (/tmp/fp-test-domain-*.lock)"
"$src/tools/install" --role all --root "$root" --build-dir "$build" --dds single --domain "$domain" \
  >"$root/install.log"
etc=$root/etc/flight-pipeline
for f in mission.cfg siziwang-dec-synthetic.wind cyclonedds.xml flight-pipeline.env \
         predictor.env safety_monitor.env route_planner.env; do
  [ -s "$etc/$f" ] || fail "$etc/$f missing"
done
for b in predictor safety_monitor route_planner telemetry_sim fp_replay fp_monitor fp_route_study; do
  [ -x "$root/usr/local/bin/$b" ] || fail "$b not installed"
done
grep -qx "FP_DOMAIN=$domain" "$etc/flight-pipeline.env" || fail "domain not in the environment file"
# the environment files read the same in a shell as in systemd (quoted values)
for r in predictor safety_monitor route_planner; do
  args=$(set -e; . "$etc/$r.env" 2>&1 && echo "$FP_ARGS") || fail "$r.env is not shell-safe"
  [ "$args" = "--strength 0 --node-name $r" ] || fail "$r.env gives FP_ARGS '$args'"
done
# the situation display (built where libmicrohttpd is): its options and unit
units=(fp-predictor fp-safety-monitor fp-route-planner)
if [ -x "$root/usr/local/bin/situation_display" ]; then
  args=$(set -e; . "$etc/situation_display.env" 2>&1 && echo "$FP_ARGS") ||
    fail "situation_display.env missing or not shell-safe"
  [ "$args" = "--http 127.0.0.1:8080 --node-name situation_display" ] ||
    fail "situation_display.env gives FP_ARGS '$args'"
  grep -q "enable --now fp-situation-display.service" "$root/install.log" ||
    fail "tools/install did not say how to start the display"
  units+=(fp-situation-display)
fi
# the units, with their paths moved into the staging tree
mkdir "$root/units"
for u in "${units[@]}"; do
  f=$root/usr/local/lib/systemd/system/$u.service
  [ -f "$f" ] || fail "$u.service missing"
  grep -q "^Restart=always" "$f" || fail "$u: no restart policy"
  sed "s|/usr/local/|$root/usr/local/|g" "$f" >"$root/units/$u.service"
done
if command -v systemd-analyze >/dev/null; then
  systemd-analyze verify "$root"/units/*.service || fail "systemd-analyze verify"
fi
# the installed predictor on the installed mission and configuration: it
# starts, publishes the plan and stops on SIGTERM
( set -a; . "$etc/flight-pipeline.env"; set +a
  CYCLONEDDS_URI=file://$etc/cyclonedds.xml timeout -s TERM 3 \
    "$root/usr/local/bin/predictor" run --config "$etc/mission.cfg" --domain "$FP_DOMAIN" \
    --samples 20 ) >"$root/run.log" 2>&1 || [ $? -eq 124 ] || fail "installed predictor: $(cat "$root/run.log")"
grep -q "publishing the plan" "$root/run.log" || fail "installed predictor did not start: $(cat "$root/run.log")"
grep -q "predictor: stopping" "$root/run.log" || fail "installed predictor did not stop cleanly"
# a site's edit survives a second install; --force replaces it
echo "FP_ARGS=\"--strength 20 --node-name predictor-a\"" >"$etc/predictor.env"
"$src/tools/install" --role predictor --root "$root" --build-dir "$build" >/dev/null
grep -q "strength 20" "$etc/predictor.env" || fail "the site's predictor.env was overwritten"
"$src/tools/install" --role predictor --root "$root" --build-dir "$build" --force >/dev/null
grep -q "strength 0" "$etc/predictor.env" || fail "--force did not rewrite predictor.env"
echo "install test: ok"
