#!/usr/bin/env bash
# End-to-end checks of the tactex command line: good runs produce the documented JSON, and
# every kind of bad input gives exactly one line on stderr and exit 2.
# Run by ctest with TACTEX pointing at the binary.
set -u
. "$(dirname "$0")/lib.sh"
DATA="$(cd "$(dirname "$0")/../../data" && pwd)"

# A user object folder, broken in one way per case.
make_object() {  # make_object DIR
  mkdir -p "$1/mycan"
  cp "$DATA/objects/can/"* "$1/mycan/"
  sed -i 's/^name: can/name: mycan/' "$1/mycan/object.yaml"
}

# --- good runs ---
if "$TACTEX" objects --json - >"$work/objects.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); n={o["name"] for o in d}; assert {"can","box","power_drill"} <= n, n; o=d[0]; assert set(o) >= {"name","symmetric","goal","wrts"}; assert set(o["goal"]["tolerance"]) >= {"x","y","theta_deg"}; assert all(w["kind"] in ("goal","info","reorient") for o in d for w in o["wrts"])' "$work/objects.json"; then
  pass
else
  fail "objects --json: $(cat "$work/err")"
fi

if "$TACTEX" simulate --object can --wrt grasp --true-pose 0,0,0 --at 0.15,0,0 --json - >"$work/sim.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert set(d) >= {"object","wrt","true_pose","at","feasible","motions","object_moved"}; assert [m["motion"] for m in d["motions"]] == ["arm","finger1","finger2","finger3"]; assert sum(len(m["contacts"]) for m in d["motions"]) == 0; assert abs(d["at"]["x"] - 0.15) < 1e-12' "$work/sim.json"; then
  pass
else
  fail "simulate --json: $(cat "$work/err")"
fi

if "$TACTEX" simulate --object can --wrt grasp --true-pose 0,0,0 --lift --json "$work/lift.json" >/dev/null 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["outcome"]["in_goal"] is True and d["outcome"]["lifted"] is True, d["outcome"]; assert d["object_toppled"] is False, "a lifted can is not toppled"; c=[c for m in d["motions"] for c in m["contacts"]]; assert c; assert all(c["kind"] in ("fingertip","pad") and len(c["location"]) == 3 for c in c); assert all((c["normal"] is None) == (c["kind"] == "pad") for c in c)' "$work/lift.json"; then
  pass
else
  fail "simulate --lift: $(cat "$work/err")"
fi

if "$TACTEX" episode --object can --strategy rrg-goal --uncertainty high --seed 3 --json - >"$work/ep.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert set(d) >= {"object","strategy","depth","seed","target_success","true_pose","prior","steps","outcome"}; assert set(d["outcome"]) >= {"in_goal","lifted","success","actions"}; s=d["steps"][0]; assert set(s) >= {"wrt","at","num_contacts","map","risk","entropy","select_ms","update_ms"}; assert d["seed"] == 3' "$work/ep.json"; then
  pass
else
  fail "episode --json: $(cat "$work/err")"
fi

# The geometric world: the same episode loop, an object that never moves when touched.
if "$TACTEX" episode --object box --strategy rrg-goal --seed 3 --world geometric --json - >"$work/geo.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["world"] == "geometric", d["world"]; t=d["true_pose"]; assert d["steps"] and all(s["object_after"] == t for s in d["steps"]), "the object moved"; assert any(s["num_contacts"] > 0 for s in d["steps"])' "$work/geo.json" &&
   "$TACTEX" simulate --object can --wrt grasp --true-pose 0,0,0 --lift --world geometric --json - >"$work/geosim.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["world"] == "geometric"; assert d["outcome"]["in_goal"] is True, d["outcome"]; assert d["object_moved"] == {"x": 0.0, "y": 0.0, "theta_deg": 0.0}; r=d["contact_residuals"]; assert len(r) == sum(len(m["contacts"]) for m in d["motions"]) > 0; assert all(x["distance_m"] < 0.008 for x in r), r' "$work/geosim.json"; then
  pass
else
  fail "--world geometric: $(cat "$work/err")"
fi

# --record-view adds "view" and changes no other key or value (timings aside); without it there
# is none.
if "$TACTEX" episode --object box --strategy rrg-goal --seed 3 --world geometric --record-view --json - >"$work/geoview.json" 2>"$work/err" &&
   python3 -c 'import json,sys; v=json.load(open(sys.argv[1])); d=json.load(open(sys.argv[2])); assert "view" not in d; view=v.pop("view"); t=lambda e: {k: x for k, x in e.items() if not k.endswith("_ms")}; assert set(v) == set(d); assert t(v) | {"steps": None} == t(d) | {"steps": None}; assert [t(s) for s in v["steps"]] == [t(s) for s in d["steps"]]; assert set(view) >= {"object","object_mesh","hand","prior","steps"}; assert len(view["steps"]) == len(d["steps"])' "$work/geoview.json" "$work/geo.json"; then
  pass
else
  fail "episode --record-view: $(cat "$work/err")"
fi

# The adaptive belief and the goal-mass aim: the final decision on the fine lattice.
if "$TACTEX" episode --object can --seed 3 --world geometric --belief adaptive --aim goal-mass --json - >"$work/adaptive.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); c=d["config"]; assert c["aim"] == "goal-mass" and c["filter"]["adaptive_grid"]["enabled"] is True, c; g=d["steps"][-1]["grid"]; assert g["cells"][0] < 0.005 and 0 <= g["excluded_mass"] <= 0.02, g' "$work/adaptive.json"; then
  pass
else
  fail "--belief adaptive --aim goal-mass: $(cat "$work/err")"
fi

# The wrist sensor: the knuckle that pushes the can 4.7 cm on the paper's hand is felt, and
# the arm stops there (docs/estimation.md, "Wrist sensing").
if "$TACTEX" simulate --object can --wrt grasp --true-pose -0.0002,-0.0638,22.56 --at 0,0,0 --json - >"$work/felt.json" 2>"$work/err" &&
   "$TACTEX" simulate --object can --wrt grasp --true-pose -0.0002,-0.0638,22.56 --at 0,0,0 --wrist off --json - >"$work/unfelt.json" 2>"$work/err" &&
   python3 -c 'import json,sys; on=json.load(open(sys.argv[1])); off=json.load(open(sys.argv[2])); assert on["wrist"] == "on" and off["wrist"] == "off"; assert on["motions"][0]["felt"] is True and on["motions"][0]["contacts"] == [], on["motions"][0]; assert off["motions"][0]["felt"] is False; d=lambda r: (r["object_moved"]["x"]**2 + r["object_moved"]["y"]**2) ** 0.5; assert d(on) < 0.002 < 0.03 < d(off), (d(on), d(off))' "$work/felt.json" "$work/unfelt.json"; then
  pass
else
  fail "--wrist on|off: $(cat "$work/err")"
fi

# The push survey: every aim's record and the counts, which agree with each other.
if "$TACTEX" pushes --object tea_box --wrt sweep --aims 3 --seed 2 --json - >"$work/pushes.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["object"] == "tea_box" and d["world"] == "mujoco"; [w] = d["wrts"]; assert w["wrt"] == "sweep" and w["aims"] == 3 and len(w["samples"]) == 3; p=[s for s in w["samples"] if s["pushed"]]; assert w["pushed"] == len(p); assert sum(w["pushed_by_phase"].values()) == len(p); assert all(s["phase"] in ("approach","stop","fingers","after") for s in p)' "$work/pushes.json" &&
   "$TACTEX" pushes --object box --aims 2 --world geometric >"$work/pushes.txt" 2>"$work/err" &&
   grep -q "^  sweep " "$work/pushes.txt" && grep -q "^  grasp " "$work/pushes.txt"; then
  pass
else
  fail "pushes: $(cat "$work/err")"
fi

# The planner: RRG-Info's values per step, and the box's diagnosis (the paper, III-D).
if "$TACTEX" episode --object power_drill --strategy rrg-info --depth 1 --seed 3 --json - >"$work/info.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["strategy"] == "rrg-info" and d["depth"] == 1 and d["compile_ms"] >= 0; s=d["steps"][0]; assert s["nodes_expanded"] >= 1; c=s["candidates"]; assert [x["wrt"] for x in c] == ["grasp","info1","info2","sweep","reorient"], c; assert s["wrt"] == min((x for x in c if x["feasible"] and not x["pruned"]), key=lambda x: x["value"])["wrt"]; assert 0 <= s["predicted_risk"] <= 1 and [x["predicted_risk"] for x in c if x["wrt"] == s["wrt"]] == [s["predicted_risk"]], s; assert d["steps"][-1]["predicted_risk"] is None' "$work/info.json"; then
  pass
else
  fail "episode --strategy rrg-info: $(cat "$work/err")"
fi
if "$TACTEX" diagnose --object box >"$work/diag.txt" 2>"$work/err" &&
   grep -q "Goal WRT 'grasp' alone: NOT sufficient" "$work/diag.txt" &&
   grep -q "x: uninformative" "$work/diag.txt" &&
   grep -q "The whole set {grasp, end_touch, sweep}: sufficient" "$work/diag.txt"; then
  pass
else
  fail "diagnose --object box: $(cat "$work/diag.txt" "$work/err")"
fi
if "$TACTEX" diagnose --object box --json - >"$work/diag.json" 2>"$work/err" &&
   python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert not d["goal"]["sufficient"]; assert d["set"]["sufficient"]; x=d["goal"]["axes"][0]; assert x["axis"] == "x" and not x["informative"]; assert {w["name"] for w in d["wrts"]} == {"grasp","end_touch","sweep"}' "$work/diag.json"; then
  pass
else
  fail "diagnose --json: $(cat "$work/err")"
fi

# --- bad input ---
expect_error "unknown object" "valid: bottle, box, can" -- simulate --object teapot --wrt grasp --true-pose 0,0,0
expect_error "unknown WRT" "valid:" -- simulate --object can --wrt wiggle --true-pose 0,0,0
expect_error "NaN pose" "--true-pose" -- simulate --object can --wrt grasp --true-pose nan,0,0
expect_error "infinite pose" "--at" -- simulate --object can --wrt grasp --true-pose 0,0,0 --at 0,inf,0
expect_error "two numbers" "--true-pose" -- simulate --object can --wrt grasp --true-pose 0,0
expect_error "missing option" "--object" -- simulate --wrt grasp --true-pose 0,0,0
expect_error "unknown verb" "unknown verb 'frobnicate'" -- frobnicate
expect_error "unknown strategy" "valid: open-loop" -- episode --object can --strategy greedy
expect_error "bad uncertainty" "--uncertainty" -- episode --object can --uncertainty medium
expect_error "target success out of range" "target success" -- episode --object can --target-success 1.5
expect_error "unknown episode object" "valid:" -- episode --object teapot
expect_error "lookahead too deep" "depth must be 1 to 3" -- episode --object can --strategy rrg-info --depth 4
expect_error "lookahead depth zero" "depth must be 1 to 3" -- episode --object can --strategy rrg-info --depth 0
expect_error "unknown diagnose object" "valid:" -- diagnose --object teapot

make_object "$work/tab"
printf 'mass_kg: 0.3\n\tbroken: [\n' >>"$work/tab/mycan/object.yaml"
expect_error "malformed YAML" "object.yaml:" -- objects --path "$work/tab"

make_object "$work/nomesh"
rm "$work/nomesh/mycan/mesh.obj"
expect_error "missing mesh" "mesh.obj" -- objects --path "$work/nomesh"

make_object "$work/empty"
: >"$work/empty/mycan/mesh.obj"
expect_error "empty mesh" "mesh.obj" -- objects --path "$work/empty"

make_object "$work/nan"
sed -i '0,/^v /s/^v .*/v nan 0 0/' "$work/nan/mycan/mesh.obj"
expect_error "non-finite mesh" "mesh.obj" -- objects --path "$work/nan"

expect_error "unwritable JSON" "/nonexistent-dir/out.json" -- objects --json /nonexistent-dir/out.json

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
