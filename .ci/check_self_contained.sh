#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Fails when the build, the tests, the bench scenes or the examples could read anything
# outside the repository: a path into the team's folder beside the checkout (its name is
# assembled below so that this file names no such path itself), or a symlink that leaves
# the checkout (or dangles). Documentation may mention that folder's docs; code and data
# may not.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd -P)
status=0

team='sha''red'
pattern="\\.\\./$team|$team/scenes|${team^^}_DIR"
hits=$(git grep -n -I -E "$pattern" -- \
  '*CMakeLists.txt' '*.cmake' 'tests' 'examples' 'deploy' 'common' 'client' 'server' 'proto' \
  ':!tests/data/README.md' || true)
if [ -n "$hits" ]; then
  echo "check_self_contained: these lines point outside the repository:" >&2
  echo "$hits" >&2
  status=1
fi

while IFS= read -r link; do
  target=$(readlink -f -- "$link" || true)
  case "$target" in
    "$root"/*) [ -e "$target" ] || { echo "check_self_contained: $link dangles" >&2; status=1; } ;;
    *) echo "check_self_contained: $link leaves the repository ($target)" >&2; status=1 ;;
  esac
done < <(git ls-files -s | awk '$1 == "120000" {print $4}')

[ "$status" = 0 ] && echo "check_self_contained: ok (no path or link leaves the repository)"
exit "$status"
