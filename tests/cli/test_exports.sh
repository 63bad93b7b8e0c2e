#!/usr/bin/env bash
# The exports and plots of the default mission, read by independent readers:
#   test_exports.sh PREDICTOR CASE
#   geojson   predictor offline --geojson; RFC 7946 rules (check_exports.py),
#             GDAL's GeoJSON driver (ogrinfo), and the checker catching a
#             clockwise ring and a latitude-first position
#   kml       predictor offline --kml --deployment-utc; KML namespace, every
#             Placemark a geometry, TimeSpans (check_exports.py), GDAL's KML driver
#   airspace  predictor offline --airspace: one NOTAM-style line per block
#   plots     offline and study radius --plot: well-formed SVG with the series titles
#   convergence  study convergence --plot: the same, on the default mission
#             deployed at 4000 m instead of 11000 m (a third of the descent,
#             about 2.5 times less work; the plot's series do not depend on it)
#   errors    an export into a missing directory and gnuplot missing: exit 1
#             before any computation, nothing written
# ogrinfo (gdal-bin) or gnuplot missing: exit 77 (skip) unless FP_REQUIRE_ALL=1.
set -euo pipefail
exe=$1 case=$2
here=$(cd "$(dirname "$0")" && pwd)
check="/usr/bin/python3 $here/check_exports.py"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
need() {
  command -v "$1" >/dev/null && return 0
  if [ "${FP_REQUIRE_ALL:-0}" = 1 ]; then echo "FAIL: $1 not installed ($2)"; exit 1; fi
  echo "SKIP: $1 not installed ($2; tools/install-deps --test)"; exit 77
}
ogr() { # GDAL reads it, every one of the $2 features
  local out n
  out=$(ogrinfo -ro -al -so "$1" 2>&1) || { echo "FAIL: ogrinfo $1: $out"; exit 1; }
  echo "$out" | grep -E "^(Layer name|Feature Count)" | sed "s|^|  ogrinfo: |"
  n=$(echo "$out" | awk '/^Feature Count: / { s += $3 } END { print s + 0 }')
  [ "$n" -eq "$2" ] || { echo "FAIL: ogrinfo reads $n features of $2"; exit 1; }
}
case $case in
geojson)
  need ogrinfo "gdal-bin"
  start=$(date +%s%N)
  "$exe" offline --geojson "$tmp/d.geojson" > "$tmp/out.txt"
  echo "offline --geojson: $(( ($(date +%s%N) - start) / 1000000 )) ms, $(stat -c %s "$tmp/d.geojson") bytes"
  grep "exports written" "$tmp/out.txt"
  $check geojson "$tmp/d.geojson"
  ogr "$tmp/d.geojson" "$(/usr/bin/python3 -c 'import json, sys
print(len(json.load(open(sys.argv[1]))["features"]))' "$tmp/d.geojson")"
  # the checker is not a rubber stamp
  /usr/bin/python3 - "$tmp/d.geojson" "$tmp/cw.geojson" "$tmp/latlon.geojson" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
poly = next(f for f in d["features"] if f["geometry"] and f["geometry"]["type"] == "Polygon")
poly["geometry"]["coordinates"][0].reverse()
json.dump(d, open(sys.argv[2], "w"))
poly["geometry"]["coordinates"][0].reverse()
pt = next(f for f in d["features"] if f["geometry"] and f["geometry"]["type"] == "Point")
pt["geometry"]["coordinates"] = [42.0, 111.6]  # [lat, lon]: a latitude of 111.6 is caught
json.dump(d, open(sys.argv[3], "w"))
EOF
  if $check geojson "$tmp/cw.geojson" > "$tmp/cw.txt"; then echo "FAIL: a clockwise ring passed"; exit 1; fi
  grep -q "wound the wrong way" "$tmp/cw.txt"
  if $check geojson "$tmp/latlon.geojson" > "$tmp/ll.txt"; then echo "FAIL: [lat, lon] passed"; exit 1; fi
  grep -q "out of range (longitude first)" "$tmp/ll.txt"
  ;;
kml)
  need ogrinfo "gdal-bin"
  "$exe" offline --kml "$tmp/d.kml" --deployment-utc 2026-12-15T03:05:00Z > "$tmp/out.txt"
  echo "offline --kml: $(stat -c %s "$tmp/d.kml") bytes"
  $check kml "$tmp/d.kml"
  grep -q "<TimeSpan><begin>2026-12-15T03:" "$tmp/d.kml"
  if command -v xmllint >/dev/null; then xmllint --noout "$tmp/d.kml" && echo "  xmllint: well-formed"; fi
  ogr "$tmp/d.kml" "$(grep -o "<Placemark>" "$tmp/d.kml" | wc -l)"
  ;;
airspace)
  "$exe" offline --airspace "$tmp/a.txt" --deployment-utc 2026-12-15T03:05:00Z > /dev/null
  cat "$tmp/a.txt"
  n=$(grep -c "^  WITHIN AN AREA DEFINED AS A CIRCLE RADIUS [0-9.]*NM ([0-9.]*KM) CENTRED ON [0-9]\{6\}[NS][0-9]\{7\}[EW], FROM [0-9]*M MSL TO [0-9]*M MSL, [0-9]\{4\}-[0-9]\{4\} UTC$" "$tmp/a.txt")
  [ "$n" -ge 20 ] || { echo "FAIL: $n block lines"; exit 1; }
  "$exe" offline --airspace "$tmp/p.txt" --airspace-block 2000 > /dev/null
  grep -q "FROM 2000M MSL TO 4000M MSL, DEPLOYMENT +[0-9]*S TO +[0-9]*S$" "$tmp/p.txt"
  ;;
plots)
  need gnuplot "gnuplot-nox"
  "$exe" offline --plot "$tmp/alt.svg" > /dev/null
  $check svg "$tmp/alt.svg" capsule "capsule safe" cover drogue "drogue safe"
  "$exe" study radius --samples 500 --plot "$tmp/r.svg" > /dev/null 2>&1
  $check svg "$tmp/r.svg" envelope p=0.5000 p=0.9700 p=0.9973
  if ls "$tmp"/*.tmp 2>/dev/null; then echo "FAIL: temporary files left"; exit 1; fi
  ;;
convergence)
  need gnuplot "gnuplot-nox"
  missions=$here/../../deploy/missions
  sed -e 's/^  altitude_m = 11000.0;/  altitude_m = 4000.0;/' \
      -e "s|file = \"siziwang-dec-synthetic.wind\"|file = \"$missions/siziwang-dec-synthetic.wind\"|" \
      "$missions/change5-default.cfg" > "$tmp/low.cfg"
  grep -q '^  altitude_m = 4000.0;' "$tmp/low.cfg" && grep -q "file = \"$missions/" "$tmp/low.cfg" ||
    { echo "FAIL: the default mission's deployment altitude or wind file moved"; exit 1; }
  "$exe" study convergence --config "$tmp/low.cfg" --reference 1000 --seeds 2 \
    --plot "$tmp/c.svg" --out "$tmp/c.csv" > /dev/null 2>&1
  $check svg "$tmp/c.svg" f0-halton f0-mc f0-rqmc paper-halton paper-mc paper-rqmc
  # every estimator, sampler and N of the study in the CSV
  n=$(cut -d, -f1,2,4 "$tmp/c.csv" | tail -n +2 | sort -u | wc -l)
  [ "$n" -eq 42 ] || { echo "FAIL: $n estimator/sampler/N rows in the CSV, not 2 x 3 x 7"; exit 1; }
  if ls "$tmp"/*.tmp 2>/dev/null; then echo "FAIL: temporary files left"; exit 1; fi
  ;;
errors)
  for opt in --geojson --kml --airspace --plot; do
    rc=0
    "$exe" offline $opt "$tmp/none/x" > "$tmp/o.txt" 2> "$tmp/e.txt" || rc=$?
    [ $rc -eq 1 ] && [ ! -s "$tmp/o.txt" ] && grep -q "^predictor: $opt .*none" "$tmp/e.txt" ||
      { echo "FAIL: $opt into a missing directory: exit $rc"; cat "$tmp/e.txt"; exit 1; }
  done
  rc=0
  PATH=/nonexistent "$exe" offline --plot "$tmp/x.svg" > "$tmp/o.txt" 2> "$tmp/e.txt" || rc=$?
  [ $rc -eq 1 ] && [ ! -s "$tmp/o.txt" ] && grep -q "gnuplot is not installed" "$tmp/e.txt" ||
    { echo "FAIL: gnuplot missing: exit $rc"; cat "$tmp/e.txt"; exit 1; }
  rc=0
  PATH=/nonexistent "$exe" study radius --plot "$tmp/x.svg" > "$tmp/o.txt" 2> "$tmp/e.txt" || rc=$?
  [ $rc -eq 1 ] && grep -q "gnuplot is not installed" "$tmp/e.txt" ||
    { echo "FAIL: study without gnuplot: exit $rc"; exit 1; }
  rc=0
  "$exe" offline --deployment-utc 2026-13-01T00:00:00Z --kml "$tmp/x.kml" 2> "$tmp/e.txt" || rc=$?
  [ $rc -eq 2 ] || { echo "FAIL: a bad --deployment-utc: exit $rc"; exit 1; }
  [ -z "$(ls "$tmp")" ] || [ "$(ls "$tmp")" = "$(printf 'e.txt\no.txt')" ] ||
    { echo "FAIL: files written: $(ls "$tmp")"; exit 1; }
  echo "errors: exit 1 before any computation, nothing written"
  ;;
*) echo "unknown case $case"; exit 2 ;;
esac
echo "PASS $case"
