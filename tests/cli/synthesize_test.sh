#!/usr/bin/env bash
# End-to-end checks of `tactex synthesize`: the can's mesh becomes a folder that loads, whose
# parts pass the loader's convexity and coverage checks, whose goal is a screened candidate
# with a calibrated tolerance, and that `tactex objects --check` reads; bad input (no mesh, a
# mass <= 0, a mesh with a hole, a folder in use) exits 2 with one line on stderr.
# Run by ctest with TACTEX pointing at the binary.
set -u
. "$(dirname "$0")/lib.sh"
here="$(cd "$(dirname "$0")" && pwd)"
export TACTEX_CACHE_DIR="$work/cache"
cd "$work" || exit 1
can="$here/../../data/objects/can/mesh.obj"

# --- bad input ---
expect_error "missing mesh" "--mesh: file '$work/nothing.obj' not found" -- \
  synthesize --mesh "$work/nothing.obj" --mass 0.3 --out "$work/a/x"
expect_error "zero mass" "--mass must be > 0 kg, got 0" -- \
  synthesize --mesh "$can" --mass 0 --out "$work/a/x"
expect_error "negative mass" "--mass must be > 0 kg, got -1" -- \
  synthesize --mesh "$can" --mass -1 --out "$work/a/x"
expect_error "friction" "--friction must be in [0.01, 2]" -- \
  synthesize --mesh "$can" --mass 0.3 --friction 5 --out "$work/a/x"
# A 10 cm cube without its top.
cat >"$work/open.obj" <<'OBJ'
v 0 0 0
v 0.1 0 0
v 0.1 0.1 0
v 0 0.1 0
v 0 0 0.1
v 0.1 0 0.1
v 0.1 0.1 0.1
v 0 0.1 0.1
f 1 4 3 2
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
OBJ
expect_error "open mesh" "the mesh is not closed: 4 of about" -- \
  synthesize --mesh "$work/open.obj" --mass 0.3 --out "$work/a/x"
mkdir -p "$work/used" && touch "$work/used/file"
expect_error "folder in use" "already exists and is not an empty folder" -- \
  synthesize --mesh "$can" --mass 0.3 --out "$work/used"
[ ! -e "$work/a/x" ] && pass || fail "a refused run created its folder"

# --- the can's mesh, with the smallest screening and calibration the claim allows ---
out="$work/lib/mycan"
if "$TACTEX" synthesize --mesh "$can" --mass 0.35 --friction 0.5 --out "$out" --jobs 2 \
     --screen-trials 4 --trials 2 --levels-mm 2,4 --levels-deg 3 --box-trials 45 \
     >"$work/stdout" 2>"$work/err"; then
  pass
else
  fail "synthesize exited $?: $(tail -3 "$work/err")"
fi
[ -f "$out/mesh.obj" ] && [ -f "$out/convex_parts.obj" ] && [ ! -e "$out/.candidates" ] && pass ||
  fail "folder: $(ls -a "$out")"
grep -q "^convex parts: 1 (HACD" "$work/stdout" && pass || fail "parts: $(cat "$work/stdout")"
grep -q "^information WRTs: the goal alone " "$work/stdout" && pass || fail "info: $(cat "$work/stdout")"
if python3 - "$out/object.yaml" <<'PY'; then pass; else fail "object.yaml: $(cat "$out/object.yaml")"; fi
import re, sys
text = open(sys.argv[1]).read()
assert re.search(r"^name: mycan$", text, re.M)
assert re.search(r"^mass_kg: 0.35$", text, re.M) and re.search(r"^symmetric: false$", text, re.M)
goal = re.search(r"^  wrt: (\S+)$", text, re.M).group(1)
assert re.search(r"^  - name: " + re.escape(goal) + "$", text, re.M), goal
m = re.search(r"^  tolerance: \{x: ([0-9.e-]+), y: ([0-9.e-]+), theta_deg: ([0-9.e-]+)\}  # tactex synthesize --seed 1: (\d+) of (\d+) lifted inside", text, re.M)
assert m, "no calibrated tolerance"
assert all(float(v) > 0 for v in m.groups()[:3])
assert int(m.group(5)) >= 45
PY
# It loads with --path, and `tactex objects --check` reads it.
if "$TACTEX" objects --path "$work/lib" --object mycan --check >"$work/check" 2>"$work/err" &&
   grep -q "^mycan: " "$work/check"; then
  pass
else
  fail "objects --check: $(cat "$work/check" "$work/err")"
fi

echo "synthesize: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
