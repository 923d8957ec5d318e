#!/usr/bin/env bash
# Regenerates the screenshots of docs/viewer.md: three MuJoCo episodes (RRG-Info, depth 1)
# recorded with --record-view, their viewer pages, and a screenshot of each page at one step in
# headless chromium (tests/cli/viewer_test.py --screenshot). The first run of an object compiles
# its planner tables (about a minute each, cached).
#
#   bash scripts/viewer-screenshots.sh [build/apps/tactex/tactex]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tactex="$(realpath "${1:-$root/build/apps/tactex/tactex}")"
out="$root/docs/viewer"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
cd "$work"
# object seed step: what each screenshot shows (docs/viewer.md says why these).
while read -r object seed step; do
  "$tactex" episode --object "$object" --strategy rrg-info --depth 1 --seed "$seed" \
    --record-view --json "$object.json" >/dev/null
  "$tactex" view "$object.json" --out "$object.html" >/dev/null
  python3 "$root/tests/cli/viewer_test.py" --page "$object.html" --step "$step" \
    --screenshot "$out/$object-seed$seed-step$step.png"
  echo "wrote docs/viewer/$object-seed$seed-step$step.png"
done <<'LIST'
power_drill 1 3
cup 3 3
box 3 10
LIST
