#!/usr/bin/env bash
# fp_reference's containment radii: a small independent run (4096 points,
# another seed than the recorded large run) gives, for every body and p of
# tests/data/reference_containment.txt, a radius inside its own interval and
# an interval that holds the large run's radius (95 % each; the randomised
# QMC points make them conservative, docs/model.md "Containment radii at the
# site").  Its ranks are the binomial ones for n = 4096 (the pmf summed here
# in awk), and bad --probabilities exit 2 naming the option.
# Usage: test_reference.sh FP_REFERENCE DATA_FILE
set -u
usage="usage: test_reference.sh FP_REFERENCE DATA_FILE"
exe=${1:?$usage} data=${2:?$usage}
fail=0
out=$("$exe" --points 1024 --replicates 4 --seed 7 2>/dev/null) ||
  { echo "FAIL: $exe exits $?"; exit 1; }
rows=$(sed -n '/^body,p,radius_m,/,$p' <<<"$out" | tail -n +2)
[ -n "$rows" ] || { echo "FAIL: no containment table in the output"; exit 1; }
# every reference row: the small run's row for that body and p holds it
while read -r body p radius lo hi; do
  case $body in '#'*|'') continue ;; esac
  row=$(awk -F, -v b="$body" -v p="$p" '$1 == b && $2 + 0 == p + 0' <<<"$rows")
  if [ -z "$row" ]; then
    echo "FAIL: no row for $body p = $p"
    fail=1
    continue
  fi
  awk -F, -v ref="$radius" -v rlo="$lo" -v rhi="$hi" '{
    bad = 0; at = $1 " p = " $2 ": "
    if ($4 == "" || $5 == "")
      { print "FAIL: " at "a bound is missing at n = " $9; bad = 1 }
    else if (!($4 <= $3 && $3 <= $5))
      { print "FAIL: " at "radius " $3 " outside its [" $4 ", " $5 "]"; bad = 1 }
    else if (!($4 <= ref && ref <= $5))
      { print "FAIL: " at "[" $4 ", " $5 "] misses the reference " ref; bad = 1 }
    if (!(rlo <= ref && ref <= rhi))
      { print "FAIL: reference " at ref " outside [" rlo ", " rhi "]"; bad = 1 }
    exit bad }' <<<"$row" || fail=1
done <"$data"
[ "$(grep -cv '^#' "$data")" = 15 ] ||
  { echo "FAIL: $data has not 15 rows (3 bodies x 5 p)"; fail=1; }
# ranks for n = 4096: l = the largest with P(B <= l - 1) <= 0.025, u = the
# smallest with P(B >= u) <= 0.025, from the binomial pmf summed in logs
awk -F, '$1 == "capsule" { print $2, $6, $7, $8 }' <<<"$rows" |
while read -r p rank l u; do
  want=$(awk -v n=4096 -v p="$p" 'BEGIN {
    lf[0] = 0; for (k = 1; k <= n; k++) lf[k] = lf[k - 1] + log(k)
    c = 0; L = 0; U = 0
    for (k = 0; k < n; k++) {
      c += exp(lf[n] - lf[k] - lf[n - k] + k * log(p) + (n - k) * log(1 - p))
      if (c <= 0.025) L = k + 1
      if (!U && 1 - c <= 0.025) U = k + 1
    }
    r = n * p; R = int(r); if (R < r) R++
    print R, L, U }')
  if [ "$want" != "$rank $l $u" ]; then
    echo "FAIL: p = $p: ranks $rank $l $u, the binomial's are $want"
    exit 1
  fi
done || fail=1
for bad in "0.5,0.4" "0.5,x" "1" "0" "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9" ""; do
  msg=$("$exe" --probabilities "$bad" 2>&1 >/dev/null)
  rc=$?
  if [ $rc != 2 ] || ! grep -q -- "--probabilities" <<<"$msg"; then
    echo "FAIL: --probabilities '$bad': exit $rc, message '$msg'"
    fail=1
  fi
done
[ $fail = 0 ] && echo "ok: fp_reference containment radii"
exit $fail
