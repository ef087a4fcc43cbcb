#!/usr/bin/env bash
# docs/options.md and docs/policies.md are the output of `laxray options` and `laxray policies`
# (the tables every parser reads): a stale page fails here with the command that regenerates it.
#   tests/generated_docs.sh <laxray> <source dir>
set -euo pipefail
laxray=$1 src=$2
status=0
for page in options policies; do
  if ! diff -u "$src/docs/$page.md" <("$laxray" "$page") >&2; then
    echo "generated_docs: docs/$page.md is stale; regenerate: ./build/laxray $page > docs/$page.md" >&2
    status=1
  fi
done
[[ $status == 0 ]] && echo "generated_docs ok"
exit $status
