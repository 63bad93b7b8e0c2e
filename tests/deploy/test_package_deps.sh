#!/usr/bin/env bash
# The Debian packages of this build (deploy/Packaging.cmake) need runtime
# libraries only: the five packages are made (cpack, as tools/package does);
# no Depends names a -dev package or a compiler; every shared library a
# packaged binary needs (its ELF NEEDED entries, the security plugins Cyclone
# loads) comes from a package its Depends name; apt resolves the .deb files
# on this machine; and on a fresh minimal Debian (tests/deploy/fresh_status.sh)
# the packages apt would install, and the recursive closure of the Depends,
# hold no -dev package and no compiler.  Nothing is installed.
# Usage: test_package_deps.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
. "$src/tests/integration/itest.sh"
. "$src/tests/deploy/package-lib.sh"
for c in cpack dpkg-deb dpkg-shlibdeps apt-get apt-cache readelf; do
  command -v "$c" >/dev/null || itest_skip "$c not installed (tools/install-deps --test)"
done
policy=$(apt-cache policy libddsc0debian 2>/dev/null || true)
[[ $policy == *"Candidate: "[0-9]* ]] ||
  itest_skip "apt has no package lists here (apt-get update)"
tmp=$(mktemp -d /tmp/fp-package-deps.XXXXXX)
trap '[ -n "${FP_KEEP:-}" ] || rm -rf "$tmp"' EXIT
pkg_build "$build" "$tmp"
debs=()
for p in "${pkg_names[@]}"; do
  f=("$tmp/${p}"_*.deb)
  [ -f "${f[0]}" ] || fail "$p was not made"
  debs+=("${f[0]}")
done

# the Depends fields: names only (versions and alternatives split)
dep_names() { dpkg-deb -f "$1" Depends | tr ',|' '\n\n' | sed 's/(.*//; s/:.*//; s/ //g' | grep -v '^$' || true; }
declare -A depends_of owner_of
ldconfig -p >"$tmp/ldconfig.txt"
all_deps=()
for f in "${debs[@]}"; do
  p=$(dpkg-deb -f "$f" Package)
  names=$(dep_names "$f")
  echo "$p: Depends: $(dpkg-deb -f "$f" Depends)"
  for n in $names; do
    pkg_bad "$n" && fail "$p depends on $n (a development package or a compiler)"
    [[ $n == flight-pipeline-* ]] || all_deps+=("$n")
  done
  depends_of[$p]=" $(echo $names) "
  # its binaries: every NEEDED library is shipped by a package of its Depends
  # (or by libc6, which every binary's Depends names too)
  x=$tmp/x-$p
  dpkg-deb -x "$f" "$x"
  for b in "$x"/usr/bin/*; do
    [ -f "$b" ] || continue
    for lib in $(readelf -d "$b" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
      path=$(awk -v l="$lib" '$1 == l && !done { print $NF; done = 1 }' "$tmp/ldconfig.txt")
      [ -n "$path" ] || fail "${b##*/} needs $lib, which this machine lacks"
      owner=${owner_of[$path]:-}
      [ -n "$owner" ] ||
        owner=$( { dpkg -S "$path" || dpkg -S "$(readlink -f "$path")"; } 2>/dev/null |
                 awk -F: 'NR == 1 { print $1 }')
      owner_of[$path]=$owner
      [ -n "$owner" ] || fail "no package owns $path"
      [[ ${depends_of[$p]} == *" $owner "* ]] ||
        fail "${b##*/} needs $lib from $owner, which $p's Depends does not name"
    done
  done
done
# the DDS Security plugins Cyclone loads by name (libdds_security_*.so, not
# in NEEDED) come with the libddsc package the processes depend on
for plugin in auth ac crypto; do
  owner=$(dpkg -S "libdds_security_$plugin.so" 2>/dev/null | cut -d: -f1 | sort -u |
          awk '!/-dev$/ && !done { print; done = 1 }' || true)
  [ -n "$owner" ] || fail "no runtime package holds libdds_security_$plugin.so"
  [[ ${depends_of[flight-pipeline-predictor]} == *" $owner "* ]] ||
    fail "the security plugin $plugin is in $owner, not a Depends of flight-pipeline-predictor"
done
# the roles' packages need the common one of their own version
v=$(dpkg-deb -f "${debs[0]}" Version)
for f in "${debs[@]:1}"; do
  dpkg-deb -f "$f" Depends | grep -q "flight-pipeline-common (= $v)" ||
    fail "$(dpkg-deb -f "$f" Package) does not depend on flight-pipeline-common (= $v)"
done

# apt resolves them on this machine (nothing installed: --simulate)
apt-get -o Debug::NoLocking=1 install --simulate "${debs[@]}" >"$tmp/sim-here.txt" 2>&1 ||
  fail "apt-get cannot install the packages here: $(cat "$tmp/sim-here.txt")"
# and on a fresh minimal system: every package it would install
"$src/tests/deploy/fresh_status.sh" >"$tmp/status"
apt-get -o Dir::State::status="$tmp/status" -o Debug::NoLocking=1 install --simulate \
  --no-install-recommends "${debs[@]}" >"$tmp/sim-fresh.txt" 2>&1 ||
  fail "apt-get cannot install the packages on a fresh system: $(cat "$tmp/sim-fresh.txt")"
mapfile -t inst < <(awk '$1 == "Inst" { print $2 }' "$tmp/sim-fresh.txt")
[ ${#inst[@]} -gt 5 ] || fail "apt would install only ${#inst[@]} packages on a fresh system"
for n in "${inst[@]}"; do
  pkg_bad "$n" && fail "on a fresh system apt would install $n (a development package or a compiler)"
done
echo "fresh system ($(grep -c '^Package:' "$tmp/status") packages): apt installs ${#inst[@]}: ${inst[*]}"
# the whole recursive closure of the Depends (whatever is installed)
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
  --no-replaces --no-enhances "${all_deps[@]}" 2>/dev/null |
  awk '/^[a-z0-9]/ { print $1 }' | sort -u >"$tmp/closure.txt"
[ -s "$tmp/closure.txt" ] || fail "apt-cache gives no dependency closure"
while read -r n; do
  pkg_bad "$n" && fail "the Depends' closure holds $n (a development package or a compiler)"
done <"$tmp/closure.txt"
echo "closure of the Depends: $(wc -l <"$tmp/closure.txt") packages, none -dev, no compiler"
for f in "${debs[@]}"; do echo "$(basename "$f"): $(stat -c %s "$f") bytes"; done
echo "package deps test: ok"
