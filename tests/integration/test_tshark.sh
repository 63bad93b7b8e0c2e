#!/usr/bin/env bash
# Standard monitoring with tshark: the real predictor, safety monitor and
# fp_monitor on a DDS domain of this run's own (loopback only), the
# telemetry simulator flying its helicopters for 4 s, all captured on `lo`
# with a capture filter holding only the domain's RTPS ports (Cyclone's
# default mapping: 7400 + 250*domain + {0,1,10,11} + 2*participant index,
# index 0..9).  tools/rtps-summary (tshark's RTPS dissector) must find the
# topics in the discovery data with their wire type names, a writer of each
# from the process that owns it, samples from every one, and at least as
# many HelicopterState samples as fp_monitor received.
# Usage: test_tshark.sh SOURCE_DIR PREDICTOR SAFETY_MONITOR TELEMETRY_SIM FP_MONITOR
# Exit 77 (skip) without tshark or capture rights, unless FP_REQUIRE_ALL=1.
set -euo pipefail
src=$1 predictor=$2 safety=$3 sim=$4 monitor=$5
fail() { echo "FAIL: $*" >&2; exit 1; }
. "$src/tests/integration/itest.sh"
command -v tshark >/dev/null || itest_skip "tshark not installed (tools/install-deps --test installs it)"
tmp=$(mktemp -d /tmp/fp-tshark-test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  [ -n "${FP_ITEST_KEEP:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
# a DDS domain of this run's own (the C tests' lock files), loopback only
itest_domain || fail "no free DDS domain in 100..230 (/tmp/fp-test-domain-*.lock)"
itest_loopback
base=$((7400 + 250 * domain))
last=$((base + 11 + 2 * 9))
filter="udp portrange $base-$last"

# the capture: loopback, this domain's ports, at most 60 s
tshark -i lo -f "$filter" -a duration:60 -w "$tmp/cap.pcap" >"$tmp/tshark.out" 2>"$tmp/tshark.err" &
tshark_pid=$!
pids+=("$tshark_pid")
for _ in $(seq 100); do
  grep -q "Capturing on" "$tmp/tshark.err" && break
  kill -0 "$tshark_pid" 2>/dev/null || break
  sleep 0.1
done
grep -q "Capturing on" "$tmp/tshark.err" ||
  itest_skip "tshark cannot capture on lo here: $(tr '\n' ' ' <"$tmp/tshark.err")"

# the processes on one simulated clock (20 times real time, as itest_clock_arg)
clk="sim:$(date +%s.%3N):20"
"$predictor" run --domain "$domain" --samples 200 --clock "$clk" >"$tmp/predictor.log" 2>&1 &
pids+=($!)
"$safety" --domain "$domain" --max-age 3600 --clock "$clk" >"$tmp/safety.log" 2>&1 &
pids+=($!)
# a reader of every topic, so that every writer has someone to send to
"$monitor" --domain "$domain" --json --duration 40 >"$tmp/monitor.json" 2>"$tmp/monitor.err" &
monitor_pid=$!
pids+=("$monitor_pid")
sleep 1
"$sim" --domain "$domain" --clock "$clk" --duration 4 --quiet >"$tmp/sim.log" 2>&1 ||
  fail "telemetry_sim: $(cat "$tmp/sim.log")"
sleep 2  # the last pipelines, advisories and status reports
kill -INT "$tshark_pid"
wait "$tshark_pid" || fail "tshark: $(cat "$tmp/tshark.err")"
kill -TERM "$monitor_pid"
wait "$monitor_pid" || fail "fp_monitor: $(cat "$tmp/monitor.err")"

# nothing but loopback, nothing but this domain's ports
ifaces=$(tshark -r "$tmp/cap.pcap" -T fields -e frame.interface_name 2>/dev/null | sort -u | tr '\n' ' ')
[ "$ifaces" = "lo " ] || fail "captured on interfaces '$ifaces', not lo alone"
outside=$(tshark -r "$tmp/cap.pcap" -Y "!(udp.dstport >= $base && udp.dstport <= $last) && !(udp.srcport >= $base && udp.srcport <= $last)" 2>/dev/null | wc -l)
[ "$outside" -eq 0 ] || fail "$outside packets outside the domain's ports $base..$last"

"$src/tools/rtps-summary" "$tmp/cap.pcap" >"$tmp/summary.txt" || fail "rtps-summary failed"
cat "$tmp/summary.txt"
# every topic in the discovery data, with the wire type name (docs/topics.md)
for t in FlightPipeline SafetyAdvisory NodeStatus HelicopterState; do
  grep -qP "^topic\t$t\tfp::$t\t" "$tmp/summary.txt" || fail "topic $t not in the discovery data"
done
# samples from the writer of each, in the process that owns it
samples() {  # PROCESS TOPIC: the samples of that process's writers of TOPIC
  awk -F'\t' -v p="$1" -v t="$2" '$1 == "writer" && $3 == p && $4 == t {
    split($5, a, " "); split($6, b, " "); n += a[2] + b[2] } END { print n + 0 }' "$tmp/summary.txt"
}
for pt in predictor:FlightPipeline predictor:NodeStatus safety_monitor:SafetyAdvisory \
          safety_monitor:NodeStatus telemetry_sim:HelicopterState telemetry_sim:BodyTrack; do
  n=$(samples "${pt%%:*}" "${pt#*:}")
  echo "samples ${pt%%:*} ${pt#*:}: $n"
  [ "$n" -gt 0 ] || fail "no ${pt#*:} sample from ${pt%%:*} on the wire"
done
# the wire against a reader: every HelicopterState sample fp_monitor
# received (not the invalid ones it makes itself when the writer leaves)
# crossed loopback in a DATA submessage of its own
got=$(grep '"topic": *"HelicopterState"' "$tmp/monitor.json" | grep -vc '"sample": *null' || true)
wire=$(samples telemetry_sim HelicopterState)
echo "HelicopterState: fp_monitor received $got, the capture holds $wire"
[ "$got" -gt 0 ] || fail "fp_monitor received no HelicopterState"
[ "$wire" -ge "$got" ] || fail "fewer HelicopterState on the wire ($wire) than received ($got)"
echo "tshark test: ok"
