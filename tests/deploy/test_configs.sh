#!/usr/bin/env bash
# The Cyclone configurations shipped in deploy/cyclonedds/ are what
# deploy/dds-config generates (so the documented settings cannot drift), and
# bad invocations of dds-config fail with a message.
set -euo pipefail
src=$1
cd "$src/deploy"
fail() { echo "FAIL: $*" >&2; exit 1; }
diff -u cyclonedds/single-host.xml <(./dds-config single) || fail "single-host.xml drifted"
diff -u cyclonedds/multicast.xml <(./dds-config multicast --interface '${FP_DDS_INTERFACE}') ||
  fail "multicast.xml drifted"
diff -u cyclonedds/unicast.xml <(./dds-config unicast --interface '${FP_DDS_INTERFACE}' \
  --peer range-predictor --peer range-predictor-standby --peer range-safety \
  --peer range-route --peer range-telemetry) || fail "unicast.xml drifted"
for f in cyclonedds/*.xml; do
  grep -q "<SPDPInterval>1s</SPDPInterval>" "$f" || fail "$f: no SPDPInterval"
done
grep -q "<ParticipantIndex>auto</ParticipantIndex>" cyclonedds/unicast.xml ||
  fail "unicast without ParticipantIndex auto discovers nothing"
if ./dds-config unicast --interface eth0 2>/dev/null; then fail "unicast without peers accepted"; fi
if ./dds-config bogus 2>/dev/null; then fail "unknown kind accepted"; fi
if ./dds-config single --security /nonexistent predictor 2>/dev/null; then
  fail "missing PKI accepted"
fi
echo "configs test: ok"
