#!/usr/bin/env bash
# ddsperf as a health probe (docs/operations.md): a `ddsperf pong` and a
# `ddsperf ping 100Hz` on a DDS domain of this run's own, loopback only, for
# 2 s.  The ping must find its peer (-Qminmatch:1) and exit 0, and report
# round trips: lines "... mean Xus ... cnt N" with N > 0, every mean below
# 10 ms (about 55 us on an idle loopback, docs/operations.md).
# Usage: test_ddsperf.sh SOURCE_DIR.  Exit 77 (skip) without ddsperf
# (Debian cyclonedds-tools), unless FP_REQUIRE_ALL=1.
set -euo pipefail
src=$1
fail() { echo "FAIL: $*" >&2; exit 1; }
. "$src/tests/integration/itest.sh"
command -v ddsperf >/dev/null || itest_skip "ddsperf not installed (Debian cyclonedds-tools)"
tmp=$(mktemp -d /tmp/fp-ddsperf-test.XXXXXX)
pong=""
cleanup() {
  [ -z "$pong" ] || { kill -TERM "$pong" 2>/dev/null || true; wait "$pong" 2>/dev/null || true; }
  rm -rf "$tmp"
}
trap cleanup EXIT
itest_domain || fail "no free DDS domain in 100..230 (/tmp/fp-test-domain-*.lock)"
itest_loopback
ddsperf -i "$domain" -D 5 pong >"$tmp/pong.out" 2>&1 &
pong=$!
ddsperf -i "$domain" -D 2 -Qminmatch:1 -Qinitwait:3 ping 100Hz >"$tmp/ping.out" 2>&1 ||
  fail "ddsperf ping exits $?: $(cat "$tmp/ping.out")"
cat "$tmp/ping.out"
wait "$pong" || fail "ddsperf pong exits $?: $(cat "$tmp/pong.out")"
pong=""
awk '/ mean [0-9.]+us .* cnt [0-9]+/ {
       for (i = 1; i < NF; i++) { if ($i == "mean") m = $(i + 1); if ($i == "cnt") c = $(i + 1) }
       sub(/us$/, "", m); n++; rt += c
       if (m + 0 >= 10000) { print "FAIL: mean round trip/2 " m " us"; bad = 1 } }
     END { printf "ddsperf: %d reports, %d round trips\n", n, rt
           exit (bad || n == 0 || rt == 0) ? 1 : 0 }' "$tmp/ping.out" ||
  fail "ddsperf ping reported no round trips"
echo "ddsperf test: ok"
