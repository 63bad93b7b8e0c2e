#!/usr/bin/env bash
# No reference to a file that does not exist: every docs/... path named in a
# tracked text file of the repository (git ls-files) must exist, and so
# must every file named as formats or STYLE with the .md suffix (neither is
# in the repository; the style guide lives outside it).  Usage: tests/docs/test_links.sh SOURCE_DIR
set -u
src=${1:?usage: test_links.sh SOURCE_DIR}
cd "$src" || exit 1
command -v git >/dev/null && git rev-parse --git-dir >/dev/null 2>&1 || {
  echo "test_links: $src is not a git checkout"; exit 77; }
bad=0
while IFS= read -r -d '' f; do
  [ -f "$f" ] || continue
  grep -Iq . "$f" 2>/dev/null || continue          # binary or empty
  # docs/ followed by a path; trailing punctuation is not part of it
  while IFS=: read -r line ref; do
    ref=${ref%%[.,;:)\`\'\"]}
    ref=${ref%.}
    [ "$ref" = "docs/" ] && continue
    if [ ! -e "$ref" ]; then
      echo "$f:$line: names $ref, which does not exist"
      bad=1
    fi
  done < <(grep -noE '(^|[^A-Za-z0-9_./-])docs/[A-Za-z0-9_./-]*' "$f" |
           sed -E 's/^([0-9]+):.*(docs\/.*)$/\1:\2/')
  while IFS=: read -r line ref; do
    if [ ! -e "$ref" ]; then
      echo "$f:$line: names $ref, which is not in the repository"
      bad=1
    fi
  done < <(grep -noE '(format''s|STY''LE)\.md' "$f")
done < <(git ls-files -z)
[ $bad = 0 ] && echo "test_links: every docs/ path named exists"
exit $bad
