#!/usr/bin/env bash
# Whether two builds simulate identically: runs tactex_simulate_fingerprint of each (every
# shipped object's actions, every double in hexadecimal) and compares the outputs byte for
# byte. A change that should leave MuJoCoWorld bit-identical must pass this.
#
# Usage: tests/world/simulate_identity.sh BEFORE_BINARY AFTER_BINARY [OBJECT...]
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 BEFORE_BINARY AFTER_BINARY [OBJECT...]" >&2
  exit 2
fi
before=$1 after=$2
shift 2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$before" "$@" >"$out/before.txt"
"$after" "$@" >"$out/after.txt"
actions=$(grep -c '^ \(execute\|lift\) ' "$out/before.txt" || true)
if cmp -s "$out/before.txt" "$out/after.txt"; then
  echo "identical: $actions actions, $(wc -c <"$out/before.txt") bytes"
else
  echo "DIFFERENT (first differences below)"
  diff "$out/before.txt" "$out/after.txt" | head -20
  exit 1
fi
