#!/usr/bin/env bash
# End-to-end checks of `tactex calibrate` on a user's copy of the can: a small calibration
# writes one result line per grasp, prints the tolerance and --write puts it into
# object.yaml; --resume runs no grasp again and decides the same; a goal that never lifts
# ends with one error line; bad input exits 2 with one line on stderr and creates nothing.
# Run by ctest with TACTEX pointing at the binary.
set -u
. "$(dirname "$0")/lib.sh"
here="$(cd "$(dirname "$0")" && pwd)"
export TACTEX_CACHE_DIR="$work/cache"
cd "$work" || exit 1

# A user object folder holding `mycan`, the shipped can renamed.
mkdir -p "$work/lib/mycan"
cp "$here/../../data/objects/can/"* "$work/lib/mycan/"
sed -i 's/^name: can/name: mycan/' "$work/lib/mycan/object.yaml"
yaml="$work/lib/mycan/object.yaml"

# The smallest calibration the default claim (95% at 90% confidence) allows: two levels of
# two grasps per axis, then 45 grasps in reach per box.
small=(calibrate --object mycan --path "$work/lib" --trials 2 --levels-mm 2,8 --box-trials 45
       --jobs 2 --seed 3)

# --- a small calibration, written into object.yaml ---
out="$work/run"
if "$TACTEX" "${small[@]}" --out "$out" --write --json "$work/first.json" >"$work/stdout" 2>"$work/err"; then
  if python3 - "$work/first.json" "$out/results.jsonl" "$yaml" <<'EOF'; then pass; else fail "first run: $(cat "$work/stdout")"; fi
import json, re, sys
c = json.load(open(sys.argv[1]))
lines = [json.loads(t) for t in open(sys.argv[2]) if t.strip()]
grasps = sum(l["trials"] for l in c["levels"]) + sum(b["trials"] for b in c["checks"])
assert len(lines) == grasps, (len(lines), grasps)
assert all(l["suite"] == "calibrate" and l["inside"] is None for l in lines)
assert [l["error"] for l in c["levels"]] == [0.002, 0.008, 0.002, 0.008], c["levels"]
assert c["region"] is not None and c["checks"][-1]["holds"], c["checks"]
assert c["checks"][-1]["trials"] - c["checks"][-1]["infeasible"] == 45
region = c["region"]
text = open(sys.argv[3]).read()
m = re.search(r"^  tolerance: \{x: ([0-9.e-]+), y: ([0-9.e-]+)\}  # tactex calibrate --seed 3: ", text, re.M)
assert m, "no written tolerance line"
assert abs(float(m.group(1)) - region["x_m"]) < 1e-6 and abs(float(m.group(2)) - region["y_m"]) < 1e-6, (m.groups(), region)
EOF
else
  fail "first run exited $?: $(tail -3 "$work/err")"
fi

# --- resumed: no grasp runs again, and the same region comes out ---
before=$(wc -l <"$out/results.jsonl")
if "$TACTEX" "${small[@]}" --out "$out" --resume --json "$work/again.json" >/dev/null 2>"$work/err" &&
   [ "$(wc -l <"$out/results.jsonl")" -eq "$before" ] &&
   python3 -c 'import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a["region"]==b["region"] and a["checks"]==b["checks"]' \
     "$work/first.json" "$work/again.json"; then
  pass
else
  fail "resume: $(tail -3 "$work/err")"
fi

# --- a goal grasp that lifts nothing: fifty times the can's mass ---
"$TACTEX" calibrate --object mycan --path "$work/lib" --trials 2 --levels-mm 1 \
  --world-option object_mass_scale=50 --out "$work/heavy" >"$work/out" 2>"$work/err"
code=$?
if [ "$code" -eq 2 ] &&
   tail -1 "$work/err" | grep -qF "tactex: error: calibrate: mycan's goal grasp does not lift reliably even ±1 mm off along x (0 of 2 in reach lifted)"; then
  pass
else
  fail "heavy can: exit $code: $(tail -2 "$work/err")"
fi

# --- refused before anything is created ---
fresh="$work/fresh"
expect_error "too few box grasps" "--box-trials 10 cannot show 95% lifted at 90% confidence" -- \
  calibrate --object mycan --path "$work/lib" --box-trials 10 --out "$fresh"
expect_error "unknown object" "valid: bottle, box" -- calibrate --object teapot --out "$fresh"
expect_error "decreasing levels" "levels must be positive and increasing" -- \
  calibrate --object mycan --path "$work/lib" --levels-mm 4,2 --out "$fresh"
expect_error "results without --resume" "pass --resume" -- "${small[@]}" --out "$out"
sed -i 's/^  tolerance: \(.*\)  # .*$/  tolerance:\n    \1/' "$yaml"
expect_error "--write into a tolerance of two lines" "--write replaces one one-line 'tolerance: {...}'" -- \
  "${small[@]}" --write --out "$fresh"
[ -e "$fresh" ] && fail "a refused run created $fresh"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
