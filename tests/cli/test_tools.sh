#!/usr/bin/env bash
# Tools that cannot rot: every benchmark and study the README names, run in
# a short form against this build (FP_BUILD_DIR: nothing is built), failing
# when it measures nothing: no sample, a figure that is not a finite number
# above zero, or a verdict of the tool's own.
#   test_tools.sh CASE SOURCE_DIR BUILD_DIR
# CASE: bench_latency, bench_advisory, bench_flood, bench_faults (root:
# network namespaces; skips otherwise, fails under FP_REQUIRE_ALL=1),
# route_study, tail_study, jitter_study, wind_fit, wind_fit_hindcast (its --hindcast-pairs
# report), pipeline_moves (tools/pipeline-moves on committed demo logs), demo (tools/demo's live part in 12 s
# at 50x, its summary and tools/pipeline-moves on its logs).  The DDS cases run on a domain of their own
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
# tools/pipeline-moves on DIR's pipelines.log and telemetry_sim.log: every
# body, its pipelines counted as the log's distinct sequence numbers, finite
# moves in order; at the working altitude NEED bodies (3: all, each with its
# jitter) with a measured row.
check_moves() {
  local dir=$1 need=$2 b n med p90 max want row re jit none one zero g ks k measured
  run "$src/tools/pipeline-moves" --truth "$dir/telemetry_sim.log" "$dir/pipelines.log"
  measured=0
  for b in capsule cover drogue; do
    re="^$b +([0-9]+) +([0-9.]+)m +([0-9.]+)m +([0-9.]+)m   east -?[0-9]+ m, north -?[0-9]+ m; the truth [0-9]+ m from it"
    # NEED 0 (a live run's own logs): a body with one pipeline only (ASan,
    # three test runs at once: the plan, nothing from tracking in 12 s)
    # reads "1 - - -"; its row must still name the truth
    one_re="^$b +1 +- +- +-   east -?[0-9]+ m, north -?[0-9]+ m; the truth [0-9]+ m from it"
    if [ "$need" -eq 0 ] && [[ $(grep "^$b " <<<"$out") =~ $one_re ]]; then
      continue
    fi
    [[ $(grep "^$b " <<<"$out") =~ $re ]] || fail "$b: no row of finite moves with the truth"
    n=${BASH_REMATCH[1]} med=${BASH_REMATCH[2]} p90=${BASH_REMATCH[3]} max=${BASH_REMATCH[4]}
    want=$(grep -E "^== $b \(seq [0-9]+, ok; " "$dir/pipelines.log" | awk '{print $4}' | sort -u | wc -l)
    [ "$n" -eq "$want" ] || fail "$b: $n pipelines, the log has $want distinct ok ones"
    [ "$want" -ge 2 ] || fail "$b: $want pipelines: nothing moved"
    awk -v a="$med" -v b="$p90" -v c="$max" \
      'BEGIN { exit !(a <= b && b <= c) }' || fail "$b: median, p90, max not in order"
    # at the working altitude: radius, centre, edge and jitter, each in
    # order.  A short run under the sanitizers on a loaded machine may
    # bring a body fewer pipelines from tracking above 2 km: the jitter
    # needs two pairs ("-" with one), a body without a pair reads "0 -"
    # (accepted only when NEED is below 3)
    row=$(sed -n '/^at 2 km: /,$p' <<<"$out" | grep "^$b ")
    re="^$b +([0-9]+)"; for k in 1 2 3; do re="$re +([0-9]+)m +([0-9]+)m +([0-9]+)m"; done
    jit=" +([0-9]+)m +([0-9]+)m +([0-9]+)m$" none=" +- +- +-$" one="^$b +1 " zero="^$b +0 +-$"
    if [[ $row =~ $zero ]] && [ "$need" -lt 3 ]; then
      continue
    fi
    [[ $row =~ $re$jit ]] || { [ "$need" -lt 3 ] && [[ $row =~ $re$none ]] && [[ $row =~ $one ]]; } ||
      fail "$b: no row of radius, centre, edge and jitter at 2 km (jitter '-' only with one pair)"
    [[ $row =~ $re ]]
    g=("${BASH_REMATCH[@]:1}")
    ks="1 4 7"; [[ $row =~ $re$jit ]] && { g=("${BASH_REMATCH[@]:1}"); ks="1 4 7 10"; }
    for k in $ks; do
      awk -v a="${g[k]}" -v b="${g[k+1]}" -v c="${g[k+2]}" 'BEGIN { exit !(a <= b && b <= c) }' ||
        fail "$b at 2 km: median, p90, max not in order"
    done
    measured=$((measured + 1))
  done
  [ "$measured" -ge "$need" ] || fail "$measured bodies with a measured row at 2 km, $need wanted"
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
  jitter_study)
    # six re-predictions of the capsule; the five variants' rows finite;
    # common random numbers: 1 m east moves the centre by 1 m, no radius by
    # more than 0.5 m (test_pipeline's bound)
    run "$build/tools/fp_jitter_study" capsule 150 160 2
    num='([0-9]+\.[0-9])'
    for v in "as live" "learning off" "wind ratio held" "seed per update"; do
      re="$v +6( +$num){15}"
      [[ $out =~ $re ]] || fail "$v: no row of 6 re-predictions with 15 figures"
    done
    re="1 m east +6 +$num +$num +$num +- +- +- +$num +$num +$num +- +- +- +$num +$num +$num"
    [[ $out =~ $re ]] || fail "no row '1 m east' of 6 re-predictions"
    f=("${BASH_REMATCH[@]:1}")
    awk -v a="${f[2]}" -v b="${f[5]}" -v c="${f[6]}" -v d="${f[8]}" \
      'BEGIN { exit !(a <= 0.5 && b <= 0.5 && c >= 0.9 && d <= 1.1) }' ||
      fail "1 m east: radius max ${f[2]}, ${f[5]} m, centre ${f[6]}..${f[8]} m: not common random numbers"
    grep -qi 'nan\|inf' <<<"$out" && fail "a figure is not finite"
    ;;
  wind_fit)
    # the six real descents of tests/data/dropsondes (15 pairs of one flight)
    run "$build/tools/fp_wind_fit" "$src/tests/data/dropsondes"
    re='6 descents, 1 flights, ([0-9]+) pairs, ([0-9]+) height bins'
    [[ $out =~ $re ]] || fail "no line '6 descents, 1 flights, N pairs, N height bins'"
    positive "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    for c in s0 a b; do
      re="  $c += ([0-9.]+) \+- ([0-9.]+) m/s"
      [[ $out =~ $re ]] || fail "no fitted $c"
      positive "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    done
    # the maximum-likelihood scale: the standardised errors' rms over all is 1
    re='  all +[0-9]+ +[0-9]+ +([0-9.]+) '
    [[ $out =~ $re ]] || fail "no row 'all' of standardised errors"
    awk -v z="${BASH_REMATCH[1]}" 'BEGIN { exit !(z > 0.9 && z < 1.1) }' ||
      fail "rms z over all pairs ${BASH_REMATCH[1]}, not within 10 % of 1"
    ;;
  wind_fit_hindcast)
    # the six test descents, five with the hindcast's sounding: k_eff, the
    # error's correlation in height, the wind part of the landing error
    run "$build/tools/fp_wind_fit" "$src/tests/data/dropsondes" --hindcast-pairs
    re='6 descents, 5 with the hindcast.s sounding .*, ([0-9]+) height bins of 50 m'
    [[ $out =~ $re ]] || fail "no line '6 descents, 5 with the hindcast's sounding, N height bins of 50 m'"
    positive "${BASH_REMATCH[1]}"
    # a shorter fall keeps a larger share of the correlated error, at most all
    k10=$(sed -n 's/^  k_eff 0-10 km \([0-9.]*\)$/\1/p' <<<"$out")
    k3=$(sed -n 's/^  k_eff 0-3 km \([0-9.]*\)$/\1/p' <<<"$out")
    positive "$k10" "$k3"
    awk -v a="$k10" -v b="$k3" 'BEGIN { exit !(a < b && b <= 1) }' ||
      fail "k_eff 0-10 km $k10, 0-3 km $k3: not 0 < k10 < k3 <= 1"
    # 20 lags of 50 m; neighbouring bins correlated, less so 1 km apart
    n=$(grep -cE '^  lag +[0-9]+ +(-?[0-9.]+ +){3}[0-9]+ +(-?[0-9.]+ +){3}[0-9]+$' <<<"$out")
    [ "$n" -eq 20 ] || fail "$n of the 20 lag rows with finite figures"
    re='lag   50 +[-0-9.]+ +[-0-9.]+ +([-0-9.]+) +([0-9]+) +[-0-9.]+ +[-0-9.]+ +([-0-9.]+) +([0-9]+)'
    [[ $out =~ $re ]] || fail "no row at lag 50 m"
    positive "${BASH_REMATCH[@]:1}"
    r50=${BASH_REMATCH[1]}
    re='lag 1000 +[-0-9.]+ +[-0-9.]+ +([-0-9.]+) '
    [[ $out =~ $re ]] || fail "no row at lag 1000 m"
    awk -v a="$r50" -v b="${BASH_REMATCH[1]}" 'BEGIN { exit !(a > b) }' ||
      fail "correlation at 50 m $r50 not above that at 1 km ${BASH_REMATCH[1]}"
    # the wind part at the four times: beta 1 and shear scale 1 are one
    # prediction by two sums; a best beta no worse than beta 0
    for t in 600 300 120 60; do
      re=" $t s +([0-9]+) +([0-9.]+) +([0-9.]+) +([0-9.]+) \( *([0-9.]+)\) +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+) \( *([0-9.]+)\)"
      [[ $out =~ $re ]] || fail "no wind part at $t s"
      positive "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}" "${BASH_REMATCH[3]}" "${BASH_REMATCH[5]}"
      [ "${BASH_REMATCH[3]}" = "${BASH_REMATCH[6]}" ] ||
        fail "$t s: beta 1 ${BASH_REMATCH[3]} m, shear scale 1 ${BASH_REMATCH[6]} m"
      awk -v a="${BASH_REMATCH[5]}" -v b="${BASH_REMATCH[2]}" 'BEGIN { exit !(a <= b) }' ||
        fail "$t s: best beta ${BASH_REMATCH[5]} m above beta 0 ${BASH_REMATCH[2]} m"
    done
    ;;
  demo)
    dds
    out_dir=$(mktemp -d)
    trap 'rm -rf "$out_dir"' EXIT
    echo "+ tools/demo (FP_BUILD_DIR=$build DEMO_OUT=$out_dir DEMO_SECONDS=12 DEMO_TIME_SCALE=50)"
    FP_BUILD_DIR=$build DEMO_OUT=$out_dir DEMO_DOMAIN=$domain DEMO_HTTP_PORT=0 DEMO_SECONDS=12 \
      DEMO_TIME_SCALE=50 "$src/tools/demo" >"$out_dir/console.txt" 2>&1 ||
      { cat "$out_dir/console.txt"; fail "tools/demo exits $?"; }
    sed -n '/=== Summary/,$p' "$out_dir/console.txt"
    sum=$(sed '1,/^--- summary/d' "$out_dir/timeline.log")
    lost=$(grep -c "liveliness was lost" "$out_dir/route_planner.log")
    for h in heli-1 heli-2 sar-1; do
      # the timeline's verdict changes, never more than the safety monitor's
      # own count of what it published (a reader can only miss advisories)
      re="^$h +([0-9]+) +[0-9]+ +[0-9]+ +[0-9]+ +[0-9]+ +[0-9]+ +[0-9]+  (safe|AT|NO)"
      [[ $(grep "^$h " <<<"$sum" | sed -n 1p) =~ $re ]] ||
        fail "$h: no verdict in the timeline's summary"
      seen=${BASH_REMATCH[1]}
      re="safety_monitor:   $h +([0-9]+) -> ([0-9]+)  \(([0-9]+) advisories\)"
      [[ $(cat "$out_dir/safety_monitor.log") =~ $re ]] ||
        fail "$h: no 'plain -> calm' line from the safety monitor"
      positive "${BASH_REMATCH[3]}"
      [ "$seen" -le "${BASH_REMATCH[2]}" ] ||
        fail "$h: the timeline saw $seen verdict changes, the monitor published ${BASH_REMATCH[2]}"
      # every sample answered by one route, ROUTE and NO ROUTE never both;
      # a sample answered again only on the predictor's loss (NO DATA)
      re="^$h +([0-9]+) +([0-9]+) +([0-9]+)$"
      [[ $(grep "^$h " <<<"$sum" | sed -n 2p) =~ $re ]] ||
        fail "$h: no route answers in the timeline's summary"
      positive "${BASH_REMATCH[1]}"
      [ "${BASH_REMATCH[3]}" -eq 0 ] || fail "$h: ${BASH_REMATCH[3]} samples got ROUTE and NO ROUTE"
      [ "${BASH_REMATCH[2]}" -le "$lost" ] ||
        fail "$h: ${BASH_REMATCH[2]} samples answered more than once, $lost losses of the predictor"
      # the route planner's reroutes and re-timings by the plain rule and
      # the calm one
      re="route_planner:   $h +reroutes ([0-9]+) -> ([0-9]+), re-timings ([0-9]+) -> ([0-9]+)  \(([0-9]+) answers; ([0-9]+) re-timings at the rule's departures\)"
      [[ $(cat "$out_dir/route_planner.log") =~ $re ]] ||
        fail "$h: no 'plain -> calm' line from the route planner"
      positive "${BASH_REMATCH[5]}"
    done
    # a short run on a loaded machine may bring a body no pair of tracked
    # pipelines at 2 km (ASan, five test runs at once: two pipelines per
    # body, none at 2 km): the rows must be well formed, none need be
    # measured; the committed logs (case pipeline_moves) measure them all
    check_moves "$out_dir" 0
    ;;
  pipeline_moves)
    # a demo run's logs (tests/data/demo/README.md): every body measured
    check_moves "$src/tests/data/demo" 3
    ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
echo "ok: $case"
