#!/usr/bin/env bash
# Tools that cannot rot: every benchmark and study the README names, run in
# a short form against this build (FP_BUILD_DIR: nothing is built), failing
# when it measures nothing: no sample, a figure that is not a finite number
# above zero, or a verdict of the tool's own.
#   test_tools.sh CASE SOURCE_DIR BUILD_DIR
# CASE: bench_latency, bench_advisory, bench_flood, bench_faults (root:
# network namespaces; skips otherwise, fails under FP_REQUIRE_ALL=1),
# route_study, tail_study.  The DDS cases run on a domain of their own
# (integration/itest.sh) on loopback.
set -u
usage="usage: test_tools.sh CASE SOURCE_DIR BUILD_DIR"
case=${1:?$usage} src=${2:?$usage} build=${3:?$usage}
. "$src/tests/integration/itest.sh"
fail() { echo "FAIL: $*"; exit 1; }
export FP_BUILD_DIR=$build
dds() {
  itest_domain || fail "no free DDS domain"
  export BENCH_DOMAIN=$domain
  itest_loopback
}
# finite FIELD... in LINE: every number captured by the regex is finite and > 0
positive() {
  local v
  for v in "$@"; do
    awk -v x="$v" 'BEGIN { exit !(x + 0 == x && x > 0 && x < 1e9) }' ||
      fail "figure '$v' is not a finite number above 0"
  done
}
run() {
  echo "+ $*"
  out=$("$@" 2>&1)
  rc=$?
  echo "$out"
  [ $rc -eq 0 ] || fail "$1 exits $rc"
}
case $case in
  bench_latency)
    dds
    run "$src/tools/bench-latency" 5
    re='tracking sample -> capsule pipeline: 5 of 5, median ([0-9.]+) ms, p90 ([0-9.]+) ms, max ([0-9.]+) ms'
    [[ $out =~ $re ]] || fail "no line '5 of 5, median ... ms'"
    positive "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}" "${BASH_REMATCH[3]}"
    ;;
  bench_advisory)
    dds
    run "$src/tools/bench-advisory" 5 5 2
    re='([0-9]+) samples, ([0-9]+) answered, 0 missing; latency median ([0-9.]+) ms, p99 ([0-9.]+) ms, max ([0-9.]+) ms'
    [[ $out =~ $re ]] || fail "no line 'N samples, N answered, 0 missing; latency ...'"
    [ "${BASH_REMATCH[1]}" = "${BASH_REMATCH[2]}" ] || fail "not every sample answered"
    positive "${BASH_REMATCH[@]:1}"
    # the five helicopters on a circle about the pipelines: some inside, some out
    re='verdicts: ([0-9]+) at risk, ([0-9]+) safe, 0 no data'
    [[ $out =~ $re ]] || fail "no line 'verdicts: N at risk, N safe, 0 no data'"
    positive "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    ;;
  bench_flood)
    dds
    run "$src/tools/bench-flood" 2000 3
    grep -q '^crashes: 0; barrage verdict: pass$' <<<"$out" || fail "no 'crashes: 0; barrage verdict: pass'"
    n=$(grep -c '^rejects [a-z_]*: counted [1-9][0-9]* of [1-9][0-9]* expected' <<<"$out")
    [ "$n" -eq 3 ] || fail "rejects counted by $n of the 3 processes"
    n=$(grep -c '^newest track used [a-z]*: yes' <<<"$out")
    [ "$n" -eq 3 ] || fail "the newest track used for $n of the 3 bodies"
    ;;
  bench_faults)
    [ "$(id -u)" -eq 0 ] || itest_skip "network namespaces: needs root"
    command -v ip >/dev/null || itest_skip "no ip (iproute2; tools/install-deps --test)"
    run "$src/tools/bench-faults" 1
    n=$(grep -cE '^[a-z_]+_s +[0-9.]+ \[[0-9.]+, [0-9.]+\] \(n = [12]\)$' <<<"$out")
    [ "$n" -eq 11 ] || fail "$n of the 11 fault figures"
    ;;
  route_study)
    run "$build/tools/fp_route_study" --samples 200
    for rule in "the rule" "the paper's reading"; do
      sec=$(sed -n "/^$rule:/,/^\$/p" <<<"$out")
      re='best \(earliest\) +[NS] [0-9.]+ deg [EW] +([0-9.]+) km +([0-9.]+) s +leave +([0-9]+) s'
      [[ $sec =~ $re ]] || fail "$rule: no best route"
      positive "${BASH_REMATCH[@]:1}"
    done
    re='one route plan \([0-9]+ directions, [0-9]+ \+ [0-9]+ crossings\): median ([0-9.]+) ms'
    [[ $out =~ $re ]] || fail "no timing of one route plan"
    positive "${BASH_REMATCH[1]}"
    ;;
  tail_study)
    run "$build/tools/fp_tail_study" "$src/tests/data/reference_containment.txt" 256 0.3 2 2
    rows=$(grep -cE '^(capsule|cover|drogue) +[0-9.]+ +[0-9.]+ +[0-9.]+ +-?[0-9.]+ +[0-9.]+ +[0-2]/2 +[0-2]/2$' <<<"$out")
    want=$(grep -cvE '^#|^$' "$src/tests/data/reference_containment.txt")
    [ "$rows" -eq "$want" ] || fail "$rows rows of finite figures, $want in the reference"
    grep -qi 'nan\|inf' <<<"$out" && fail "a figure is not finite"
    ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
echo "ok: $case"
