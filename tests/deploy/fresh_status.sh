#!/usr/bin/env bash
# Writes to stdout a dpkg status file of a fresh minimal Debian system as
# this machine would have it: the installed packages of priority required or
# Essential, apt, and what they depend on (their installed closure; about
# what debootstrap --variant=minbase lays down).  With it apt counts what a
# package would pull onto such a system, here, without one:
#   apt-get -o Dir::State::status=FILE -o Debug::NoLocking=1 install --simulate ...
# (docs/operations.md, "The package route"; tests/deploy/test_package_deps.sh).
set -euo pipefail
case ${1:-} in
  -h|--help) echo "usage: fresh_status.sh >STATUS_FILE"; exit 0 ;;
  "") ;;
  *) echo "usage: fresh_status.sh >STATUS_FILE" >&2; exit 2 ;;
esac
awk '
  BEGIN { RS = ""; FS = "\n" }
  # pass 1: installed packages, their dependencies and what they provide
  NR == FNR {
    pkg = ""; st = 0; seed = 0; deps = ""
    for (i = 1; i <= NF; i++) {
      if ($i ~ /^Package: /) pkg = substr($i, 10)
      else if ($i ~ /^Status: .* installed$/) st = 1
      else if ($i == "Priority: required" || $i == "Essential: yes") seed = 1
      else if ($i ~ /^(Pre-)?Depends: /) deps = deps ", " substr($i, index($i, ":") + 2)
      else if ($i ~ /^Provides: /) {
        n = split(substr($i, 11), pv, /, */)
        for (k = 1; k <= n; k++) { sub(/ .*/, "", pv[k]); prov[pv[k]] = prov[pv[k]] " " pkg }
      }
    }
    if (!st) next
    inst[pkg] = 1; dep[pkg] = deps
    if (seed || pkg == "apt") queue[++nq] = pkg
    next
  }
  # pass 2: the stanzas of the closure
  FNR == 1 {
    for (q = 1; q <= nq; q++) {
      p = queue[q]
      if (p in keep) continue
      if (!(p in inst)) {   # a virtual package: its first installed provider
        split(prov[p], pp, " ")
        for (k in pp) if (pp[k] in inst) { queue[++nq] = pp[k]; break }
        continue
      }
      keep[p] = 1
      n = split(dep[p], alts, /, */)
      for (k = 1; k <= n; k++) {
        if (alts[k] == "") continue
        m = split(alts[k], choice, / *\| */)
        for (c = 1; c <= m; c++) {
          name = choice[c]; sub(/ .*/, "", name); sub(/:.*/, "", name)
          if ((name in inst) || (name in prov)) { queue[++nq] = name; break }
        }
      }
    }
  }
  { pkg = ""; st = 0
    for (i = 1; i <= NF; i++) {
      if ($i ~ /^Package: /) pkg = substr($i, 10)
      else if ($i ~ /^Status: .* installed$/) st = 1
    }
    if (st && (pkg in keep)) printf "%s\n\n", $0
  }
' /var/lib/dpkg/status /var/lib/dpkg/status
