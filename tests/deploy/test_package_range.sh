#!/usr/bin/env bash
# The simulated range from the installed packages (root): this build's
# Debian packages installed for real by `tools/install --deb` (apt-get), the
# installed units checked (systemd-analyze verify) and their ExecStart run
# as systemd would without a system manager here: the EnvironmentFiles read,
# ${VAR} one word and $VAR split, as the unit's User and Group.  predictor,
# safety_monitor and route_planner so started from /usr/bin on the packaged
# /etc/flight-pipeline (the domain a private one, written by tools/install;
# the site's <role>.env adds the run's simulated clock), the installed
# telemetry_sim flies its helicopters and the installed fp_monitor must
# receive FlightPipeline, SafetyAdvisory and SearchRoute from them.  An
# upgrade to a rebuild (revision 99) and the roll back keep the site's edited
# conffiles.  Then every package is purged and the machine is as before: the same installed
# packages, no /etc/flight-pipeline, no user flightpipe if there was none.
# Skips (77) when not root, or when this machine has the packages, their
# files or /etc/flight-pipeline already (nothing of a site is touched).
# One run at a time on the machine (/tmp/fp-test-packages.lock).
# Usage: test_package_range.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
. "$src/tests/integration/itest.sh"
. "$src/tests/deploy/package-lib.sh"
[ "$(id -u)" -eq 0 ] || itest_skip "installs packages: needs root (CI runs it as root)"
for c in cpack dpkg-deb apt-get systemd-analyze setpriv flock; do
  command -v "$c" >/dev/null || itest_skip "$c not installed (tools/install-deps --test)"
done
exec 8>>/tmp/fp-test-packages.lock
flock -w 900 8 || fail "another run holds /tmp/fp-test-packages.lock"
for p in "${pkg_names[@]}"; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -qv "not-installed"; then
    itest_skip "$p is installed on this machine; not touching it"
  fi
done
[ ! -e /etc/flight-pipeline ] || itest_skip "/etc/flight-pipeline exists: a site's; not touching it"

tmp=$(mktemp -d /tmp/fp-package-range.XXXXXX)
pids=() installed=false
had_user=false
getent passwd flightpipe >/dev/null && had_user=true
dpkg-query -W -f='${binary:Package} ${Status}\n' | awk '/ installed$/ { print $1 }' | sort >"$tmp/before.txt"
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if $installed; then
    dpkg --purge "${pkg_names[@]}" >"$tmp/purge.log" 2>&1 ||
      { echo "FAIL: dpkg --purge: $(cat "$tmp/purge.log")" >&2; rc=1; }
    # whatever apt brought in for them (nothing where the build's libraries are)
    dpkg-query -W -f='${binary:Package} ${Status}\n' | awk '/ installed$/ { print $1 }' | sort >"$tmp/after.txt"
    extra=$(comm -13 "$tmp/before.txt" "$tmp/after.txt" | tr '\n' ' ')
    if [ -n "${extra// }" ]; then
      echo "purging what apt installed for the packages: $extra"
      # shellcheck disable=SC2086
      dpkg --purge $extra >>"$tmp/purge.log" 2>&1 || { echo "FAIL: purging $extra" >&2; rc=1; }
    fi
    if ! $had_user && getent passwd flightpipe >/dev/null; then
      userdel flightpipe 2>/dev/null || true
      getent group flightpipe >/dev/null && { groupdel flightpipe 2>/dev/null || true; }
    fi
    gone=$(comm -23 "$tmp/before.txt" "$tmp/after.txt" | tr '\n' ' ')
    [ -z "${gone// }" ] || { echo "FAIL: no longer installed after the test: $gone" >&2; rc=1; }
    for f in /etc/flight-pipeline /usr/bin/predictor /usr/lib/systemd/system/fp-predictor.service \
             /usr/lib/systemd/system/fp-situation-display.service; do
      [ ! -e "$f" ] || { echo "FAIL: $f is left after the purge" >&2; rc=1; }
    done
    if ! $had_user && getent passwd flightpipe >/dev/null; then
      echo "FAIL: the user flightpipe is left" >&2; rc=1
    fi
  fi
  [ -n "${FP_ITEST_KEEP:-}" ] || rm -rf "$tmp"
  exit $rc
}
trap cleanup EXIT

pkg_build "$build" "$tmp"
# no file of the packages may exist unowned here (dpkg would overwrite it)
for f in "$tmp"/*.deb; do
  while read -r path; do
    path=${path#.}
    [ -f "$path" ] || [ -L "$path" ] || continue
    dpkg -S "$path" >/dev/null 2>&1 || itest_skip "$path exists and no package owns it; not overwriting it"
  done < <(dpkg-deb -c "$f" | awk '$1 !~ /^d/ { print $6 }')
done

itest_domain || fail "no free DDS domain in 100..230 (/tmp/fp-test-domain-*.lock)"
installed=true
"$src/tools/install" --deb "$tmp" --role all --domain "$domain" --no-start >"$tmp/install.log" 2>&1 ||
  fail "tools/install --deb: $(cat "$tmp/install.log")"
cat "$tmp/install.log"
for p in "${pkg_names[@]}"; do
  dpkg-query -W -f='${Status}' "$p" | grep -q "install ok installed" || fail "$p is not installed"
done
etc=/etc/flight-pipeline
grep -qx "FP_DOMAIN=$domain" "$etc/flight-pipeline.env" ||
  fail "tools/install did not write the domain into the packaged flight-pipeline.env"
dpkg-query -W -f='${Conffiles}\n' flight-pipeline-common | grep -q "$etc/mission.cfg" ||
  fail "mission.cfg is not a conffile"

# the installed units, as systemd reads them
units=()
for r in predictor safety_monitor route_planner; do
  u=/usr/lib/systemd/system/fp-${r//_/-}.service
  [ -f "$u" ] || fail "$u is not installed"
  [ "$(dpkg -S "$u" | cut -d: -f1)" = "flight-pipeline-${r//_/-}" ] || fail "$u is not its package's"
  units+=("$u")
done
# the display's unit is its package's too, installed but not enabled
du=/usr/lib/systemd/system/fp-situation-display.service
[ -f "$du" ] || fail "$du is not installed"
[ "$(dpkg -S "$du" | cut -d: -f1)" = flight-pipeline-display ] || fail "$du is not its package's"
dpkg-query -W -f='${Conffiles}\n' flight-pipeline-display | grep -q "$etc/situation_display.env" ||
  fail "situation_display.env is not a conffile"
[ ! -e /etc/systemd/system/multi-user.target.wants/fp-situation-display.service ] ||
  fail "the display's unit was enabled on install"
units+=("$du")
systemd-analyze verify "${units[@]}" || fail "systemd-analyze verify"

# the run's clock (20 times real time) through the site's options files
clk="sim:$(date +%s.%3N):20"
echo "FP_ARGS=\"--strength 0 --node-name predictor --samples 200 --clock $clk\"" >"$etc/predictor.env"
echo "FP_ARGS=\"--strength 0 --node-name safety_monitor --max-age 3600 --clock $clk\"" >"$etc/safety_monitor.env"
echo "FP_ARGS=\"--strength 0 --node-name route_planner --max-age 3600 --clock $clk\"" >"$etc/route_planner.env"
# the display on any free port (its log names it)
echo "FP_ARGS=\"--http 127.0.0.1:0 --node-name situation_display --clock $clk\"" >"$etc/situation_display.env"

# unit_start UNIT LOG: its ExecStart with its EnvironmentFiles, as its User
unit_start() {
  local unit=$1 log=$2 line key val user="" group="" exec="" envs=() words=() w name v
  for v in "${!unitenv_@}"; do unset "$v"; done   # nothing from the previous unit
  while IFS= read -r line; do
    [[ $line == *=* && $line != \#* ]] || continue
    key=${line%%=*} val=${line#*=}
    case $key in
      EnvironmentFile) envs+=("$val") ;;
      ExecStart) exec=$val ;;
      User) user=$val ;;
      Group) group=$val ;;
    esac
  done <"$unit"
  [ -n "$exec" ] && [ -n "$user" ] && [ -n "$group" ] || fail "$unit: no ExecStart, User or Group"
  local -a envv=(PATH=/usr/bin:/bin LANG=C.UTF-8)
  for f in "${envs[@]}"; do
    local optional=false
    [[ $f == -* ]] && { optional=true; f=${f#-}; }
    if [ ! -f "$f" ]; then $optional && continue; fail "$unit: EnvironmentFile $f is missing"; fi
    while IFS= read -r line; do
      [[ $line =~ ^([A-Za-z_][A-Za-z0-9_]*)=(.*)$ ]] || continue
      key=${BASH_REMATCH[1]} val=${BASH_REMATCH[2]}
      [[ $val =~ ^\"(.*)\"$ ]] && val=${BASH_REMATCH[1]}
      envv+=("$key=$val")
      printf -v "unitenv_$key" '%s' "$val"
    done <"$f"
  done
  for w in $exec; do
    if [[ $w =~ ^\$\{([A-Za-z_][A-Za-z0-9_]*)\}$ ]]; then
      name=unitenv_${BASH_REMATCH[1]}; words+=("${!name-}")
    elif [[ $w =~ ^\$([A-Za-z_][A-Za-z0-9_]*)$ ]]; then
      name=unitenv_${BASH_REMATCH[1]}
      # shellcheck disable=SC2206
      words+=(${!name-})
    elif [[ $w == *\$* ]]; then
      fail "$unit: cannot expand '$w'"
    else
      words+=("$w")
    fi
  done
  [[ ${words[0]} == /usr/bin/* ]] || fail "$unit starts ${words[0]}, not a packaged /usr/bin program"
  dpkg -S "${words[0]}" >/dev/null || fail "${words[0]} belongs to no package"
  echo "start: ${words[*]} (as $user:$group)"
  env -i "${envv[@]}" setpriv --reuid="$user" --regid="$group" --init-groups \
    "${words[@]}" >"$log" 2>&1 &
  pids+=($!)
}
for u in "${units[@]}"; do unit_start "$u" "$tmp/$(basename "$u" .service).log"; done

# the installed monitor and simulator on the installed configuration
set -a; . "$etc/flight-pipeline.env"; set +a
/usr/bin/fp_monitor --domain "$FP_DOMAIN" --json --duration 30 \
  --topics FlightPipeline,SafetyAdvisory,SearchRoute >"$tmp/monitor.json" 2>"$tmp/monitor.err" &
monitor_pid=$!
pids+=("$monitor_pid")
sleep 2
/usr/bin/telemetry_sim --domain "$FP_DOMAIN" --clock "$clk" --duration 6 --quiet >"$tmp/sim.log" 2>&1 ||
  fail "telemetry_sim: $(cat "$tmp/sim.log")"
sleep 2
kill -TERM "$monitor_pid"
wait "$monitor_pid" || fail "fp_monitor: $(cat "$tmp/monitor.err")"
for u in "${units[@]}"; do
  log=$tmp/$(basename "$u" .service).log
  echo "--- $(basename "$u"):"; tail -3 "$log"
done
for t in FlightPipeline SafetyAdvisory SearchRoute; do
  n=$(grep "\"topic\": *\"$t\"" "$tmp/monitor.json" | grep -vc '"sample": *null' || true)
  echo "$t: $n samples"
  [ "$n" -gt 0 ] || fail "no $t from the installed processes"
done
# the installed display serves the installed page and its state
port=$(grep -oE 'http://127\.0\.0\.1:[0-9]+/' "$tmp/fp-situation-display.log" | head -1 |
       grep -oE '[0-9]+/$' | tr -d /)
[ -n "$port" ] || fail "the display named no address: $(cat "$tmp/fp-situation-display.log")"
python3 - "$port" <<'EOF' || fail "the installed display does not serve its page and state"
import json, sys, urllib.request
base = "http://127.0.0.1:%s" % sys.argv[1]
page = urllib.request.urlopen(base + "/", timeout=5).read().decode()
assert "<html" in page.lower(), page[:200]
state = json.load(urllib.request.urlopen(base + "/state.json", timeout=5))
assert isinstance(state, dict) and state, state
print("display: page %d bytes, state keys %s" % (len(page), sorted(state)[:6]))
EOF
# every process ran all the while (none exited on its configuration)
alive() { local st; st=$(awk '{ print $3 }' "/proc/$1/stat" 2>/dev/null) && [ -n "$st" ] && [ "$st" != Z ]; }
for p in "${pids[@]}"; do
  [ "$p" = "$monitor_pid" ] && continue
  alive "$p" || fail "an installed process exited early: see the logs above"
done

# tools/install --deb of the packages in $1 (step $2, its log $tmp/<step
# without spaces>.log), then every package at version $3 ("not $4" if not)
install_debs() {
  local log="$tmp/${2// /}.log" p
  "$src/tools/install" --deb "$1" --role all --no-start >"$log" 2>&1 ||
    fail "$2: tools/install --deb: $(cat "$log")"
  for p in "${pkg_names[@]}"; do
    [ "$(dpkg-query -W -f='${Version}' "$p")" = "$3" ] || fail "$p is not $4"
  done
}

# upgrade and roll back (docs/operations.md): a rebuild as revision 99 over
# this one keeps the site's edited conffiles, and so does going back
v1=$(dpkg-query -W -f='${Version}' flight-pipeline-common)
pkg_build "$build" "$tmp/upgrade" 99
v2=$(dpkg-deb -f "$tmp/upgrade"/flight-pipeline-common_*.deb Version)
edited=$(cat "$etc/predictor.env")
install_debs "$tmp/upgrade" upgrade "$v2" "at $v2 after the upgrade"
[ "$(cat "$etc/predictor.env")" = "$edited" ] || fail "the upgrade replaced the site's predictor.env"
grep -qx "FP_DOMAIN=$domain" "$etc/flight-pipeline.env" || fail "the upgrade replaced flight-pipeline.env"
install_debs "$tmp" "roll back" "$v1" "back at $v1"
[ "$(cat "$etc/predictor.env")" = "$edited" ] || fail "the roll back replaced the site's predictor.env"
echo "upgrade $v1 -> $v2 and back: the site's conffiles kept"
echo "package range test: ok"
