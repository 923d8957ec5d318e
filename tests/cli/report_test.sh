#!/usr/bin/env bash
# End-to-end checks of `tactex report` on synthetic results folders: report.md has the
# expected table rows, the figures are drawn when gnuplot is installed, and bad results give
# one line on stderr and exit 2. Run by ctest with TACTEX pointing at the binary.
set -u
. "$(dirname "$0")/lib.sh"
skipped=0

# expect_row "what" FILE "row"
expect_row() {
  if grep -qF -- "$3" "$2"; then pass; else fail "$1: $2 lacks the row '$3'"; fi
}

# Synthetic results of every suite, in the format `tactex experiment` writes.
make_results() {  # make_results DIR
  mkdir -p "$1"
  python3 - "$1" <<'EOF'
import json, sys, os
out = sys.argv[1]
def trial(i, tid, obj, strategy, depth, unc, target):
    # As the runner writes it: a depth only for rrg-info, null fields where none applies.
    return {"id": tid, "index": i, "object": obj, "strategy": strategy,
            "depth": depth if strategy == "rrg-info" else None,
            "uncertainty": unc, "target_success": target}
VERSION = {"tactex": "0.1.0", "results_format": 1}
def episode(suite, i, tid, obj, strategy, depth, unc, target, success, actions):
    return {"suite": suite, "version": VERSION, "trial": trial(i, tid, obj, strategy, depth, unc, target),
            "object": obj, "strategy": strategy, "steps": [{"wrt": "grasp", "select_ms": 1.5, "update_ms": 2.0}],
            "outcome": {"in_goal": success, "lifted": success, "success": success, "actions": actions},
            "wall_ms": 10.0}
lines = {"fig4": [], "fig5": [], "fig6": [], "timing": [], "goal-calibration": []}
i = 0
for suite, unc in (("fig4", "low"), ("fig5", "high")):
    for obj in ("can", "power_drill", "box"):
        for s, strategy in enumerate(("open-loop", "rrg-goal", "rrg-info")):
            # successes out of 20: open-loop 10 (fig4) / 4 (fig5), rrg-goal 18, rrg-info 20
            k = {"open-loop": 10 if suite == "fig4" else 4, "rrg-goal": 18, "rrg-info": 20}[strategy]
            for t in range(20):
                i += 1
                lines[suite].append(episode(suite, i, f"{obj}/{strategy}/{t}", obj, strategy, 2, unc, 0.9,
                                            t < k, 1 if strategy == "open-loop" else 2 + s + t % 2))
for strategy, depth in (("rrg-goal", 1), ("rrg-info", 1), ("rrg-info", 2), ("rrg-info-entropy", 1)):
    for target in (0.1, 0.5, 0.9):
        k = int(round(20 * target * (0.8 if strategy == "rrg-goal" else 1.0)))
        for t in range(20):
            i += 1
            lines["fig6"].append(episode("fig6", i, f"{strategy}{depth}/{target}/{t}", "power_drill", strategy,
                                         depth, "high", target, t < k, 1 + int(8 * target) + (depth == 1) + t % 2))
for depth, base in ((1, 40.0), (2, 400.0), (3, 2400.0)):
    for t in range(10):
        i += 1
        lines["timing"].append({"suite": "timing", "version": VERSION,
                                "trial": trial(i, f"select/{depth}/{t}", "power_drill", "rrg-info", depth, "high", 0.9),
                                "measure": "select", "depth": depth, "ms": base + t})
for obj in ("can", "box"):
    for t in range(20):
        i += 1
        inside = t < 15
        lines["goal-calibration"].append({"suite": "goal-calibration", "version": VERSION,
            "trial": trial(i, f"{obj}/{t}", obj, None, None, None, None),
            "inside": inside, "lifted": (t != 0) if inside else (t == 19), "in_goal": inside})
for suite, rows in lines.items():
    with open(os.path.join(out, suite + ".jsonl"), "w") as f:
        for row in rows:
            f.write(json.dumps(row) + "\n")
with open(os.path.join(out, "manifest.json"), "w") as f:
    json.dump({"suites": list(lines)}, f)
EOF
}

# --- a whole report ---
make_results "$work/r1"
if "$TACTEX" report "$work/r1" >"$work/out" 2>"$work/err"; then
  pass
else
  fail "report: exit $?: $(cat "$work/err")"
fi
md="$work/r1/report/report.md"
if [ -s "$md" ]; then pass; else fail "report: no $md"; fi
# 10/20 → Clopper–Pearson 90% [30.2%, 69.8%]; 18/20 → [71.7%, 98.2%]; 20/20 → [86.1%, 100%].
expect_row "fig4 open-loop" "$md" "| can | Open-loop | 10/20 | 50.0% | 30.2% – 69.8% | 10/20 | 1.00 ± 0.00 |"
expect_row "fig4 rrg-goal" "$md" "| box | RRG-Goal | 18/20 | 90.0% | 71.7% – 98.2% | 18/20 | 3.50 ± 0.20 |"
expect_row "fig5 rrg-info" "$md" "| power_drill | RRG-Info D=2 | 20/20 | 100.0% | 86.1% – 100.0% | 20/20 | 4.50 ± 0.20 |"
expect_row "fig5 open-loop" "$md" "| can | Open-loop | 4/20 | 20.0% | 7.1% – 40.1% | 4/20 | 1.00 ± 0.00 |"
expect_row "fig6" "$md" "| RRG-Info D=2 | 50% | 10/20 | 50.0% | 30.2% – 69.8% | 10/20 | 5.50 ± 0.20 |"
expect_row "timing" "$md" "| power_drill | select | 2 | 10 | 404.50 | 408.10 | ×9.1 |"
expect_row "calibration" "$md" "| can | 14/15 | 93.3% | 72.1% – 99.7% | 1/5 | 20.0% | 1.0% – 65.7% | **no** |"
if grep -qF "report: 670 trials from 5 files" "$work/out"; then pass; else fail "report: summary line: $(cat "$work/out")"; fi

if command -v gnuplot >/dev/null 2>&1; then
  for f in fig4 fig5 fig6; do
    if [ -s "$work/r1/report/$f.png" ] && head -c 4 "$work/r1/report/$f.png" | grep -q PNG; then
      pass
    elif [ -s "$work/r1/report/$f.svg" ]; then
      pass
    else
      fail "report: no $f.png or $f.svg although gnuplot is installed"
    fi
    expect_row "$f in report.md" "$md" "![$f]($f."
  done
else
  echo "SKIP: gnuplot is not installed; figures not checked"
  skipped=$((skipped + 1))
fi

# --- merging two folders into --out, a repeated trial dropped, a torn last line skipped ---
mkdir -p "$work/r2"
head -n 3 "$work/r1/fig4.jsonl" >"$work/r2/fig4.jsonl"
line=$(sed -n 4p "$work/r1/fig4.jsonl")
printf '%s' "${line:0:40}" >>"$work/r2/fig4.jsonl"
if "$TACTEX" report "$work/r1" "$work/r2" --out "$work/merged" --no-figures >"$work/out" 2>"$work/err" &&
   grep -qF "(3 repeats dropped)" "$work/out" && grep -qF "torn last line" "$work/err" &&
   [ -s "$work/merged/report.md" ] && [ ! -e "$work/merged/fig4.png" ] && [ -s "$work/merged/fig4.gp" ]; then
  pass
else
  fail "report --out --no-figures: $(cat "$work/out" "$work/err")"
fi
expect_row "--no-figures note" "$work/merged/report.md" "Figures: not drawn (--no-figures)"

# --- without gnuplot: report.md is written, the missing figures are an error ---
make_results "$work/r3"
# A PATH that holds nothing, so no gnuplot.
env -i PATH=/nonexistent "$TACTEX" report "$work/r3" >"$work/out" 2>"$work/err"
code=$?
if [ "$code" -eq 2 ] && [ "$(wc -l <"$work/err")" -eq 1 ] && grep -qF "gnuplot not found" "$work/err" &&
   grep -qF "Figures: skipped: gnuplot was not found" "$work/r3/report/report.md"; then
  pass
else
  fail "no gnuplot on PATH: exit $code: $(cat "$work/err")"
fi
if env -i PATH=/nonexistent "$TACTEX" report "$work/r3" --no-figures >/dev/null 2>"$work/err"; then
  pass
else
  fail "no gnuplot, --no-figures: $(cat "$work/err")"
fi

# --- report.html, and viewer pages of failed episodes re-run from a real results folder ---
# Open-loop in the geometric world: cheap episodes (no planner tables), and at high
# uncertainty its grasps miss. Caches go to the scratch folder.
export TACTEX_CACHE_DIR="$work/cache"
real="$work/real"
if "$TACTEX" experiment --suite fig5 --objects box --strategies open-loop,rrg-goal --trials 3 \
     --world geometric --seed 1 --out "$real" >/dev/null 2>"$work/err"; then
  pass
else
  fail "experiment for the views: $(cat "$work/err")"
fi
untouched=$(cat "$real/results.jsonl" "$real/manifest.json" | sha256sum)

# check_links HTML [differs]: report.html links at least one page, every views/ page it links
# exists, and (unless "differs") each says it reproduces its results line.
check_links() {
  local html=$1 dir links=0 bad=0 target
  dir=$(dirname "$1")
  for target in $(grep -o 'href="views/[^"]*"' "$html" | sed 's/^href="//; s/"$//' | sort -u); do
    links=$((links + 1))
    if [ ! -s "$dir/$target" ]; then
      echo "  $html links $target, which does not exist"
      bad=$((bad + 1))
    elif [ "${2:-}" != differs ] && ! grep -qF 'data-reproduced="true"' "$dir/$target"; then
      echo "  $target does not say it reproduces its results line"
      bad=$((bad + 1))
    fi
  done
  [ "$links" -gt 0 ] && [ "$bad" -eq 0 ]
}

if "$TACTEX" report "$real" --no-figures >"$work/out" 2>"$work/err"; then
  pass
else
  fail "report with views: exit $?: $(cat "$work/err")"
fi
html="$real/report/report.html"
if [ -s "$html" ] && grep -qF "<h1" "$html"; then pass; else fail "report: no $html"; fi
# Self-contained: nothing fetched over the network, no script.
if grep -Eq '(src|href)="(https?:)?//' "$html" || grep -qF '<script' "$html"; then
  fail "report.html fetches from the network: $(grep -Eo '(src|href)="(https?:)?//[^"]*' "$html" | head -3)"
else
  pass
fi
if grep -qF "views: 2 failed episodes (" "$work/out" &&
   grep -qF "2 reproduced, 0 re-run differs, 0 not re-run" "$work/out"; then
  pass
else
  fail "report: views summary: $(cat "$work/out")"
fi
expect_row "views in report.md" "$real/report/report.md" "| box | Open-loop | 3/3 | 0 | 0 | 3 ([#0](views/fig5_box_open-loop_t0.90_0.html), [#1](views/fig5_box_open-loop_t0.90_1.html)) |"
if check_links "$html"; then pass; else fail "report.html: broken or unverified view links"; fi
page="$real/report/views/fig5_box_open-loop_t0.90_0.html"
if grep -qF "reproduces its results line" "$page" && grep -qF 'href="../report.html"' "$page"; then
  pass
else
  fail "view page lacks its banner"
fi
if [ "$(cat "$real/results.jsonl" "$real/manifest.json" | sha256sum)" = "$untouched" ]; then
  pass
else
  fail "report changed the results folder"
fi
# The link check itself fails on a missing page.
cp -r "$real/report" "$work/broken"
rm "$work/broken/views/fig5_box_open-loop_t0.90_1.html"
if check_links "$work/broken/report.html" >/dev/null; then
  fail "check_links passed although a linked page is missing"
else
  pass
fi
# --views 0: no re-runs, no links, and no pages left of an earlier report.
cp -r "$real/report" "$work/noviews"
if "$TACTEX" report "$real" --no-figures --views 0 --out "$work/noviews" >"$work/out" 2>"$work/err" &&
   ! grep -qF "views/" "$work/noviews/report.html" && [ ! -e "$work/noviews/views" ] &&
   ! grep -qF "views:" "$work/out"; then
  pass
else
  fail "--views 0: $(cat "$work/out" "$work/err")"
fi

# A results line that its re-run does not reproduce: linked, and marked.
tampered="$work/tampered"
cp -r "$real" "$tampered" && rm -rf "$tampered/report"
python3 -c '
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
for line in lines:
    if line["trial"]["id"] == "fig5/box/open-loop/t0.90/0":
        line["steps"][-1]["map"]["x"] += 0.01
with open(sys.argv[1], "w") as f:
    f.writelines(json.dumps(l) + "\n" for l in lines)
' "$tampered/results.jsonl"
if "$TACTEX" report "$tampered" --no-figures >"$work/out" 2>"$work/err" &&
   grep -qF "1 reproduced, 1 re-run differs, 0 not re-run" "$work/out"; then
  pass
else
  fail "tampered line: $(cat "$work/out" "$work/err")"
fi
expect_row "re-run differs in report.md" "$tampered/report/report.md" "[#0 re-run differs](views/fig5_box_open-loop_t0.90_0.html)"
expect_row "what differs" "$tampered/report/report.md" "- \`fig5/box/open-loop/t0.90/0\`: re-run differs: final estimate (last step's map)"
page="$tampered/report/views/fig5_box_open-loop_t0.90_0.html"
if grep -qF 'data-reproduced="false"' "$page" && grep -qF "RE-RUN DIFFERS" "$page" &&
   check_links "$tampered/report/report.html" differs; then
  pass
else
  fail "tampered line: the page is not marked"
fi

# A folder without its manifest: the trials cannot be rebuilt, and the report says so.
orphan="$work/orphan"
mkdir -p "$orphan" && cp "$real/results.jsonl" "$orphan/"
if "$TACTEX" report "$orphan" --no-figures >"$work/out" 2>"$work/err" &&
   grep -qF "0 reproduced, 0 re-run differs, 2 not re-run" "$work/out"; then
  pass
else
  fail "no manifest: $(cat "$work/out" "$work/err")"
fi
expect_row "no manifest in report.md" "$orphan/report/report.md" "3 (#0 not re-run, #1 not re-run)"
expect_row "why not" "$orphan/report/report.md" "not re-run: no $orphan/manifest.json, so the trial's settings are unknown"
unset TACTEX_CACHE_DIR

# --- bad results ---
expect_error "missing folder" "no such directory" -- report "$work/nowhere"
mkdir -p "$work/empty"
expect_error "no jsonl" "no *.jsonl results files" -- report "$work/empty"
: >"$work/empty/results.jsonl"
expect_error "no trials" "hold no finished trial" -- report "$work/empty"
# A usage error exits with CLI11's own non-zero status, as for every verb.
"$TACTEX" report >/dev/null 2>"$work/err"
code=$?
if [ "$code" -ne 0 ] && [ "$code" -lt 128 ] && [ "$(wc -l <"$work/err")" -eq 1 ] && grep -qF "DIR is required" "$work/err"; then
  pass
else
  fail "no folder: exit $code: $(cat "$work/err")"
fi
mkdir -p "$work/conflict"
sed -n 1p "$work/r1/fig4.jsonl" | sed 's/"success": true/"success": false/' >"$work/conflict/fig4.jsonl"
expect_error "conflicting duplicate" "conflicting duplicate of trial can/open-loop/0" -- report "$work/r1" "$work/conflict"
mkdir -p "$work/missing"
sed -n 1,2p "$work/r1/fig4.jsonl" >"$work/missing/fig4.jsonl"
sed -n 3p "$work/r1/fig4.jsonl" | sed 's/"actions": [0-9]*//; s/, }/}/' >>"$work/missing/fig4.jsonl"
expect_error "missing field" "fig4.jsonl:3: missing field outcome.actions" -- report "$work/missing"
mkdir -p "$work/garbage"
printf 'not json\n' >"$work/garbage/x.jsonl"
expect_error "garbage line" "x.jsonl:1: not valid JSON" -- report "$work/garbage"
expect_error "negative --views" "--views must be >= 0, got -1" -- report "$work/r1" --views -1

echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
