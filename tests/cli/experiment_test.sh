#!/usr/bin/env bash
# End-to-end checks of `tactex experiment`: a tiny run writes a manifest and one parseable
# line per trial; --resume adds nothing twice, tolerates a torn last line without rewriting
# the file, and survives SIGKILL; bad input exits 2 with one line on stderr and creates or
# changes no file. Run by ctest with TACTEX pointing at the binary; cheap strategies only.
set -u
. "$(dirname "$0")/lib.sh"

# The tiny suite every good run here uses: 2 open-loop episodes of the can.
tiny=(experiment --suite fig5 --objects can --strategies open-loop --trials 2)

# check_lines FILE COUNT: COUNT complete result lines with distinct ids (torn fragments aside).
check_lines() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
path, want = sys.argv[1], int(sys.argv[2])
lines, fragments = [], 0
for text in open(path).read().split("\n"):
    if not text:
        continue
    try:
        lines.append(json.loads(text))
    except ValueError:
        fragments += 1
ids = [l["trial"]["id"] for l in lines]
assert len(ids) == len(set(ids)), "duplicate trials: %s" % ids
assert len(lines) == want, "%d lines, want %d" % (len(lines), want)
for l in lines:
    assert set(l) >= {"suite", "trial", "version", "outcome", "steps", "true_pose", "seed"}, sorted(l)
    t = l["trial"]
    assert set(t) >= {"id", "object", "strategy", "depth", "uncertainty", "target_success"}, t
    assert isinstance(l["outcome"]["success"], bool) and l["outcome"]["actions"] >= 1
    assert l["version"]["tactex"] and l["version"]["results_format"] == 1
EOF
}

# A digest of what DIR holds: each entry's name, type, size and mode, and the files' bytes.
# Not the folder's own times: the refusal's write probe (ResultsFolder::Check) creates and
# removes a file, which updates the folder's mtime and nothing else.
folder_state() {
  ( find "$1" -mindepth 1 -printf '%P %y %s %m\n' | sort && cat "$1"/* ) 2>&1 | md5sum
}

# expect_refused "what" "stderr substring" DIR -- args...: exit 2, one line on stderr, and
# DIR (absent, or holding files) exactly as it was.
expect_refused() {
  local what=$1 needle=$2 dir=$3
  shift 4
  local before
  before=$(folder_state "$dir")
  "$TACTEX" "$@" >"$work/out" 2>"$work/err"
  local code=$?
  local after
  after=$(folder_state "$dir")
  if [ "$code" -ne 2 ]; then fail "$what: exit $code, want 2: $(cat "$work/err")"; return; fi
  if [ "$(wc -l <"$work/err")" -ne 1 ]; then fail "$what: stderr: $(cat "$work/err")"; return; fi
  if ! grep -qF -- "$needle" "$work/err"; then fail "$what: stderr lacks '$needle': $(cat "$work/err")"; return; fi
  if [ "$before" != "$after" ]; then fail "$what: $dir changed"; return; fi
  pass
}

# --- a tiny run, then resumes ---
out="$work/run"
if "$TACTEX" "${tiny[@]}" --jobs 2 --out "$out" >"$work/stdout" 2>"$work/err" &&
   check_lines "$out/results.jsonl" 2 &&
   python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); assert m["suite"]=="fig5" and m["seed"]==1 and m["objects"]==["can"] and m["shard"]=={"index":0,"count":1} and m["shard_trials"]==2 and m["nominal_noise_ratio"]==0 and m["pad_contact"]=="face" and m["version"]["tactex"], m' "$out/manifest.json" &&
   grep -q "fig5/can/open-loop/t0.90  *success [0-2]/2" "$work/stdout"; then
  pass
else
  fail "tiny run: $(cat "$work/err" "$work/stdout")"
fi

before=$(md5sum <"$out/results.jsonl")
if "$TACTEX" "${tiny[@]}" --out "$out" --resume >"$work/stdout" 2>"$work/err" &&
   [ "$(md5sum <"$out/results.jsonl")" = "$before" ] && grep -q "0 run now, 2 already done" "$work/stdout"; then
  pass
else
  fail "resume of a finished run: $(cat "$work/err" "$work/stdout")"
fi

# A torn last line: the second line cut in half, as a crash mid-write would leave it.
head -n 1 "$out/results.jsonl" >"$work/first"
sed -n 2p "$out/results.jsonl" | head -c 100 >"$work/fragment"
cat "$work/first" "$work/fragment" >"$out/results.jsonl"
cp "$out/results.jsonl" "$work/torn"
if "$TACTEX" "${tiny[@]}" --out "$out" --resume >"$work/stdout" 2>"$work/err" &&
   grep -q "ignored 1 incomplete line" "$work/err" &&
   cmp -s -n "$(stat -c %s "$work/torn")" "$work/torn" "$out/results.jsonl" &&
   check_lines "$out/results.jsonl" 2 && grep -q "1 run now, 1 already done" "$work/stdout"; then
  pass
else
  fail "resume past a torn line: $(cat "$work/err" "$work/stdout")"
fi

# SIGKILL at a random moment of a run (0.5 to 3 s in: loading, between trials or while a
# line is written), then resume: every trial exactly once, every line parses.
killed="$work/killed"
delay="$((RANDOM % 3)).$((RANDOM % 10))"
"$TACTEX" experiment --suite fig5 --objects can --strategies open-loop --trials 6 --out "$killed" \
  >/dev/null 2>&1 &
pid=$!
sleep 0.5
sleep "$delay"
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
if "$TACTEX" experiment --suite fig5 --objects can --strategies open-loop --trials 6 --out "$killed" \
     --resume >"$work/stdout" 2>"$work/err" && check_lines "$killed/results.jsonl" 6; then
  pass
else
  fail "resume after SIGKILL $delay s after the first 0.5: $(cat "$work/err" "$work/stdout")"
fi

# --pad-contact reaches every trial's filter config and the manifest.
if "$TACTEX" "${tiny[@]}" --pad-contact centre --out "$work/pads" >/dev/null 2>"$work/err" &&
   python3 -c '
import json, sys
assert json.load(open(sys.argv[1]))["pad_contact"] == "centre"
lines = [json.loads(l) for l in open(sys.argv[2])]
assert len(lines) == 2 and all(l["config"]["filter"]["observation"]["pad_contact_on_face"] is False for l in lines)' \
     "$work/pads/manifest.json" "$work/pads/results.jsonl"; then
  pass
else
  fail "--pad-contact centre: $(cat "$work/err")"
fi

# --nominal-noise reaches every trial's search config and the manifest.
if "$TACTEX" "${tiny[@]}" --nominal-noise 0.5 --out "$work/noise" >/dev/null 2>"$work/err" &&
   python3 -c '
import json, sys
assert json.load(open(sys.argv[1]))["nominal_noise_ratio"] == 0.5
lines = [json.loads(l) for l in open(sys.argv[2])]
assert len(lines) == 2 and all(l["config"]["lookahead"]["nominal_noise_ratio"] == 0.5 for l in lines)' \
     "$work/noise/manifest.json" "$work/noise/results.jsonl"; then
  pass
else
  fail "--nominal-noise 0.5: $(cat "$work/err")"
fi

# Calibration lines carry inside, in_goal and lifted.
if "$TACTEX" experiment --suite goal-calibration --objects box --trials 1 --out "$work/cal" \
     >/dev/null 2>"$work/err" &&
   python3 -c '
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
assert sorted(l["trial"]["id"] for l in lines) == ["goal-calibration/box/inside/0", "goal-calibration/box/outside/0"]
for l in lines:
    assert l["suite"] == "goal-calibration" and l["trial"]["kind"] == "calibration"
    assert l["inside"] == l["trial"]["inside"] == l["in_goal"], l
    assert isinstance(l["lifted"], bool)' "$work/cal/results.jsonl"; then
  pass
else
  fail "calibration run: $(cat "$work/err")"
fi

# One trial rerun alone gives the line it gave in the whole run (timings aside).
id=$(python3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).readline())["trial"]["id"])' "$work/cal/results.jsonl")
if "$TACTEX" experiment --suite goal-calibration --objects box --trials 1 --trial "$id" \
     --out "$work/one" >/dev/null 2>"$work/err" &&
   python3 -c '
import json, sys
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if not (k == "ms" or k.endswith("_ms"))}
    return [strip(v) for v in x] if isinstance(x, list) else x
whole = {json.loads(l)["trial"]["id"]: strip(json.loads(l)) for l in open(sys.argv[1])}
one = [strip(json.loads(l)) for l in open(sys.argv[2])]
assert len(one) == 1 and one[0] == whole[one[0]["trial"]["id"]], one' "$work/cal/results.jsonl" "$work/one/results.jsonl"; then
  pass
else
  fail "--trial rerun: $(cat "$work/err")"
fi

# --- refused: nothing created or changed ---
fresh="$work/fresh"
expect_refused "unknown suite" "valid: fig4, fig5, fig6" "$fresh" -- experiment --suite fig7 --out "$fresh"
expect_refused "unknown object" "valid: bottle, box" "$fresh" -- experiment --suite fig5 --objects teapot --out "$fresh"
expect_refused "unknown strategy" "valid: open-loop" "$fresh" -- experiment --suite fig5 --strategies greedy --out "$fresh"
expect_refused "strategy not in suite" "has no strategy" "$fresh" -- experiment --suite fig5 --strategies rrg-info-d3 --out "$fresh"
expect_refused "object not in suite" "does not use object" "$fresh" -- experiment --suite fig6 --objects can --out "$fresh"
expect_refused "shard 3/2" "--shard" "$fresh" -- experiment --suite fig5 --shard 3/2 --out "$fresh"
expect_refused "shard 0/0" "--shard" "$fresh" -- experiment --suite fig5 --shard 0/0 --out "$fresh"
expect_refused "shard garbage" "--shard" "$fresh" -- experiment --suite fig5 --shard two --out "$fresh"
expect_refused "zero trials" "--trials" "$fresh" -- experiment --suite fig5 --trials 0 --out "$fresh"
expect_refused "zero jobs" "--jobs" "$fresh" -- experiment --suite fig5 --jobs 0 --out "$fresh"
expect_refused "missing suite" "--suite" "$fresh" -- experiment --out "$fresh"
expect_refused "unknown trial" "has no trial" "$fresh" -- experiment --suite fig5 --trial fig5/can/greedy/t0.90/0 --out "$fresh"
[ -e "$fresh" ] && fail "a refused run created $fresh"

expect_refused "existing folder without --resume" "pass --resume" "$out" -- "${tiny[@]}" --out "$out"
expect_refused "another seed" "seed 2" "$out" -- "${tiny[@]}" --out "$out" --resume --seed 2
expect_refused "another suite" "suite fig4" "$out" -- experiment --suite fig4 --objects can --strategies open-loop --trials 2 --out "$out" --resume
expect_refused "another shard" "shard 1/2" "$out" -- "${tiny[@]}" --out "$out" --resume --shard 1/2
expect_refused "more trials" "trials 3" "$out" -- experiment --suite fig5 --objects can --strategies open-loop --trials 3 --out "$out" --resume
expect_refused "another nominal noise" "nominal noise 1," "$out" -- "${tiny[@]}" --out "$out" --resume --nominal-noise 1
expect_refused "another pad contact" "pad contact centre" "$out" -- "${tiny[@]}" --out "$out" --resume --pad-contact centre
sed -i 's/"tactex": "[^"]*"/"tactex": "0.0.1"/' "$out/manifest.json"
expect_refused "another version" "tactex 0.0.1" "$out" -- "${tiny[@]}" --out "$out" --resume

mkdir -p "$work/notes" && echo mine >"$work/notes/notes.txt"
expect_refused "a folder that is not a results folder" "not a tactex results folder" "$work/notes" -- "${tiny[@]}" --out "$work/notes" --resume

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
