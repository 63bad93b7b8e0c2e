#!/usr/bin/env bash
# A CLI that tells the truth, for one executable (or predictor command):
#   test_help.sh README KEY EXE [WORD...]
# `EXE WORD... --help` exits 0 and prints a usage line; every long option it
# prints is in the README's synopsis of KEY and every option there is in
# the help (KEY "-": no README synopsis to compare); an unknown option
# exits 2.  The README's synopses are the backquoted spans that begin with
# KEY and a space (or KEY alone), e.g. `predictor run [--config FILE] ...`,
# possibly over several lines; all of them together for a KEY.
set -u
readme=${1:?} key=${2:?} exe=${3:?}
shift 3
words=("$@")
fail=0
help=$("$exe" "${words[@]}" --help 2>/dev/null)
rc=$?
if [ $rc != 0 ]; then
  echo "FAIL: $exe ${words[*]} --help exits $rc, not 0"
  fail=1
fi
grep -qi "usage" <<<"$help" || { echo "FAIL: $exe ${words[*]} --help prints no usage line"; fail=1; }
"$exe" "${words[@]}" --no-such-option </dev/null >/dev/null 2>&1
rc=$?
if [ $rc != 2 ]; then
  echo "FAIL: $exe ${words[*]} --no-such-option exits $rc, not 2"
  fail=1
fi
options() { grep -oE -- '--[a-z][a-z0-9-]*' | grep -vx -- '--help' | grep -vx -- '--no-such-option' | sort -u; }
if [ "$key" != - ]; then
  # the backquoted spans of the README (joined over lines) that start with KEY
  spans=$(tr '\n' ' ' <"$readme" | grep -oE '`[^`]*`' | grep -E "^\`$key( |\`)" || true)
  if [ -z "$spans" ]; then
    echo "FAIL: README has no synopsis \`$key ...\`"
    fail=1
  fi
  from_readme=$(options <<<"$spans")
  from_help=$(options <<<"$help")
  missing=$(comm -23 <(echo "$from_readme") <(echo "$from_help") | tr '\n' ' ')
  extra=$(comm -13 <(echo "$from_readme") <(echo "$from_help") | tr '\n' ' ')
  if [ -n "${missing// }" ]; then
    echo "FAIL: in the README's \`$key\` but not in its --help: $missing"
    fail=1
  fi
  if [ -n "${extra// }" ]; then
    echo "FAIL: in $exe ${words[*]} --help but not in the README's \`$key\`: $extra"
    fail=1
  fi
fi
[ $fail = 0 ] && echo "ok: $key ($exe ${words[*]})"
exit $fail
