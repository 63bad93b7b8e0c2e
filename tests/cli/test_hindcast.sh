#!/usr/bin/env bash
# predictor hindcast on the six shared descents of tests/data/dropsondes (five
# with a sounding): its per-prediction CSV, its summary CSV and its printed
# table tell the same figures; the error shrinks toward the splash; and every
# kind of bad descent file exits 1 naming file, line and column, writing
# nothing.   test_hindcast.sh PREDICTOR SOURCE_DIR
set -u
exe=${1:?} src=${2:?}
data=$src/tests/data/dropsondes
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
plot=()
command -v gnuplot >/dev/null && plot=(--plot-dir "$tmp")
"$exe" hindcast "$data" --samples 40 --step 60 --out-csv "$tmp/points.csv" \
  --summary-csv "$tmp/summary.csv" "${plot[@]}" >"$tmp/out.txt" 2>"$tmp/err.txt"
rc=$?
if [ $rc != 0 ]; then
  echo "FAIL: hindcast exits $rc"; cat "$tmp/err.txt"; exit 1
fi
grep -q "^5 descents evaluated, 1 skipped" "$tmp/out.txt" ||
  { echo "FAIL: expected 5 evaluated, 1 skipped"; cat "$tmp/out.txt"; fail=1; }
python3 - "$tmp/points.csv" "$tmp/summary.csv" "$tmp/out.txt" <<'PY' || fail=1
import csv, math, statistics, sys
pts = list(csv.DictReader(open(sys.argv[1])))
summ = {r["time_to_go"]: r for r in csv.DictReader(open(sys.argv[2]))}
table = open(sys.argv[3]).read().splitlines()
bad = 0
def fail(msg):
    global bad
    print("FAIL:", msg); bad = 1
names = {"first_fix": "first fix", "600 s": "600 s", "300 s": "300 s", "120 s": "120 s", "60 s": "60 s"}
for key, label in names.items():
    rows = [p for p in pts if p["report"] == key]
    s = summ[key]
    if len(rows) != int(s["descents"]) or len(rows) != 5:
        fail(f"{key}: {len(rows)} points, summary {s['descents']}")
        continue
    for col, scol in (("model_err_m", "model_median_m"), ("sondehub_err_m", "sondehub_median_m"),
                      ("drift_err_m", "drift_median_m")):
        v = [float(p[col]) for p in rows if not math.isnan(float(p[col]))]
        if not v:
            continue
        med = statistics.median(v)
        if abs(med - float(s[scol])) > 0.06:
            fail(f"{key} {col}: median of the points {med:.2f}, summary {s[scol]}")
    for c in [c for c in pts[0] if c.startswith("held_")]:
        share = sum(int(p[c]) for p in rows) / len(rows)
        sc = "coverage_" + c[5:]
        if abs(share - float(s[sc])) > 1e-4:
            fail(f"{key} {c}: share of the points {share}, summary {s[sc]}")
        lo, hi = float(s[sc + "_lo"]), float(s[sc + "_hi"])
        if not (lo <= share <= hi):
            fail(f"{key} {c}: {share} outside its interval [{lo}, {hi}]")
    line = [l for l in table if l.startswith(label + " ")][0].split("/")[0].split()
    if abs(float(line[-1]) - float(s["model_median_m"])) > 0.51:
        fail(f"{key}: table median {line[-1]}, summary {s['model_median_m']}")
# the track narrows the error: 60 s before the splash far below the first fix
if not float(summ["60 s"]["model_median_m"]) < 0.5 * float(summ["first_fix"]["model_median_m"]):
    fail("the median error at 60 s is not below half of the first fix's")
sys.exit(bad)
PY
# tools/hindcast-paired on the same points: its medians are the summary's,
# each pair's median difference the difference of its medians, and its
# "first nearer" count the points' own (an independent recount here).
"$src/tools/hindcast-paired" "$tmp/points.csv" >"$tmp/paired.txt" 2>"$tmp/paired.err" ||
  { echo "FAIL: hindcast-paired exits $?"; cat "$tmp/paired.err"; fail=1; }
python3 - "$tmp/points.csv" "$tmp/summary.csv" "$tmp/paired.txt" <<'PY' || fail=1
import csv, math, statistics, sys
pts = list(csv.DictReader(open(sys.argv[1])))
summ = {r["time_to_go"]: r for r in csv.DictReader(open(sys.argv[2]))}
out = open(sys.argv[3]).read().split("\n")
bad = 0
blocks = [i for i, l in enumerate(out) if l.endswith("with a SondeHub figure")]
if len(blocks) != 4:
    print("FAIL: hindcast-paired printed", len(blocks), "reported times, not 4"); sys.exit(1)
for i in blocks:
    rep = out[i].split(" before")[0]
    rows = [p for p in pts if p["report"] == rep and not math.isnan(float(p["sondehub_err_m"]))]
    med = dict(x.rsplit(" ", 1) for x in out[i + 1].split(": ", 1)[1].split(", "))
    for name, col, scol in (("model", "model_err_m", "model_median_m"),
                            ("SondeHub", "sondehub_err_m", "sondehub_median_m")):
        got = float(med[name])
        if len(rows) == int(summ[rep]["descents"]) and abs(got - float(summ[rep][scol])) > 0.11:  # both printed to 0.1
            print(f"FAIL: {rep} {name}: {got}, summary {summ[rep][scol]}"); bad = 1
    line = [l for l in out[i + 3:i + 12] if "rest: the model against both" in l][0]
    f = line.split()
    diff, nearer = float(f[6]), int(f[-3])
    a = [float(p["model_err_m"]) for p in rows]
    b = [float(p["sh_model_both_err_m"]) for p in rows]
    if abs(diff - (statistics.median(a) - statistics.median(b))) > 0.051:
        print(f"FAIL: {rep} rest: {diff}, the points say {statistics.median(a) - statistics.median(b):.2f}"); bad = 1
    if nearer != sum(x < y for x, y in zip(a, b)):
        print(f"FAIL: {rep} rest: {nearer} nearer, the points say {sum(x < y for x, y in zip(a, b))}"); bad = 1
sys.exit(bad)
PY
"$src/tools/hindcast-paired" "$tmp/summary.csv" >/dev/null 2>"$tmp/paired.err"
rc=$?
[ $rc = 1 ] && grep -q "no column" "$tmp/paired.err" ||
  { echo "FAIL: hindcast-paired on a summary exits $rc: $(cat "$tmp/paired.err")"; fail=1; }

if [ ${#plot[@]} -gt 0 ]; then
  for f in hindcast_error.svg hindcast_coverage.svg; do
    grep -q "<svg" "$tmp/$f" 2>/dev/null || { echo "FAIL: no $f"; fail=1; }
  done
fi

# --no-learn (uncertainty.learn = false), the same descents: the first fix,
# where nothing is learned yet, the same to the bit; later, where the
# learning from the track acts, some prediction moves.
"$exe" hindcast "$data" --samples 40 --step 60 --no-learn --out-csv "$tmp/points_nolearn.csv" \
  >/dev/null 2>"$tmp/err_nolearn.txt" ||
  { echo "FAIL: hindcast --no-learn exits $?"; cat "$tmp/err_nolearn.txt"; fail=1; }
python3 - "$tmp/points.csv" "$tmp/points_nolearn.csv" <<'PY' || fail=1
import csv, sys
on = list(csv.DictReader(open(sys.argv[1])))
off = list(csv.DictReader(open(sys.argv[2])))
key = lambda p: (p["descent"], p["t_utc_s"])
if sorted(map(key, on)) != sorted(map(key, off)):
    print("FAIL: --no-learn predicted other times"); sys.exit(1)
off_by = {key(p): p for p in off}
first = [p for p in on if p["report"] == "first_fix"]
same = all(p == off_by[key(p)] for p in first)
moved = [p for p in on if p["report"] != "first_fix"
         and abs(float(p["model_err_m"]) - float(off_by[key(p)]["model_err_m"])) > 1.0]
print(f"--no-learn: {len(first)} first fixes the same: {same}; {len(moved)} of "
      f"{len(on) - len(first)} later predictions moved by more than 1 m")
if not (len(first) == 5 and same and moved):
    print("FAIL: --no-learn should leave the first fix and change what is learned after it")
    sys.exit(1)
PY

# Bad input: one broken file among good ones; exit 1, the place named, nothing written.
bad_case() { # name expected-message-regex awk-program
  local name=$1 want=$2 prog=$3 d=$tmp/bad-$1
  mkdir -p "$d/out"
  cp "$data"/HALO_20200202_13*.csv "$d/"
  awk -F, -v OFS=, "$prog" "$data/HALO_20200202_140706.csv" >"$d/HALO_20200202_140706.csv"
  "$exe" hindcast "$d" --samples 12 --out-csv "$d/out/p.csv" --summary-csv "$d/out/s.csv" \
    >"$d/stdout" 2>"$d/stderr"
  local rc=$?
  [ $rc = 1 ] || { echo "FAIL: $name: exit $rc, not 1"; fail=1; }
  grep -Eq "$want" "$d/stderr" || { echo "FAIL: $name: stderr '$(cat "$d/stderr")' lacks /$want/"; fail=1; }
  [ -z "$(ls -A "$d/out")" ] || { echo "FAIL: $name: wrote $(ls "$d/out")"; fail=1; }
}
f=HALO_20200202_140706.csv
bad_case extra "$f:40: column 10: more than 9 columns" 'NR == 40 { $0 = $0 ",1" } { print }'
bad_case missing "$f:41: column 9: only 8 columns" 'NR == 41 { NF = 8 } { print }'
bad_case number "$f:42: column 4 \\(height_m\\): '12x' is not a number" 'NR == 42 { $4 = "12x" } { print }'
bad_case time "$f:43: column 1 \\(t_utc_s\\): .* does not increase" 'NR == 43 { $1 = 1580000000 } { print }'
bad_case surface "$f:[0-9]+: column 4 \\(height_m\\): the lowest fix is at" \
  '/^[0-9]/ && $4 < 250 { next } { print }'
exit $fail
