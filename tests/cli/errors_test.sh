#!/usr/bin/env bash
# Runs every case of the bad-input table in docs/errors.md and checks its exit code and
# message. The table is the specification: this script reads each row's id, expected
# message and exit code from it, and runs the case_<id> function below for the command.
# A row without a case, or a case without a row, fails the test.
#
#   TACTEX=build/apps/tactex/tactex bash tests/cli/errors_test.sh [ID...]
#
# Error rows (exit != 0): exactly one line on stderr, matching the message. Rows that exit 0
# (the input is valid but cannot be carried out, or the filter recovered): stdout matches
# and stderr is empty. In a message, … stands for any text. ERRORS_TEST_PRINT=1 prints what
# each case gives instead of checking it (for writing a new row).
set -u
TACTEX=${TACTEX:?set TACTEX to the tactex binary}
here="$(cd "$(dirname "$0")" && pwd)"
DATA="$(cd "$here/../../data" && pwd)"
DOC=${ERRORS_DOC:-"$here/../../docs/errors.md"}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Caches (SDF, planner tables) go to a scratch folder, never the user's.
export TACTEX_CACHE_DIR="$work/cache"
# MuJoCo writes MUJOCO_LOG.TXT into the working folder on a warning: keep it in the scratch.
cd "$work" || exit 1

passed=0
failed=0
fail() { failed=$((failed + 1)); echo "FAIL: $*"; }

# A user object folder `$work/<id>/mybox`: the box, renamed.
object() {  # object ID → prints the folder holding mybox/
  local dir="$work/lib-$1"
  mkdir -p "$dir/mybox"
  cp "$DATA/objects/box/"* "$dir/mybox/"
  sed -i 's/^name: box/name: mybox/' "$dir/mybox/object.yaml"
  echo "$dir"
}
yaml() { echo "$1/mybox/object.yaml"; }
# Loads mybox from the folder (only it: `objects` would load every shipped object too).
load() { run simulate --object mybox --wrt grasp --true-pose 0,0,0 --path "$1"; }

# run ARGS...: runs tactex and checks it against the current row ($id, $want, $code). WRAP,
# when set, is a command (split into words) that runs tactex.
run() {
  # shellcheck disable=SC2086
  ${WRAP:-} "$TACTEX" "$@" >"$work/out" 2>"$work/err"
  local got=$?
  local regex
  regex=$(printf '%s' "$want" | sed -e 's/[][\.*^$(){}+?|]/\\&/g' -e 's/…/.*/g')
  if [ -n "${ERRORS_TEST_PRINT:-}" ]; then
    echo "$id [$got] err: $(head -c 300 "$work/err") out: $(grep -E 'infeasible|unexplained|built|SUCCESS|FAILURE' "$work/out" | head -2)"
    passed=$((passed + 1)); return
  fi
  if [ "$got" -ge 128 ]; then fail "$id: crashed with signal $((got - 128)): $*"; return; fi
  if [ "$got" -ne "$code" ]; then
    fail "$id: exit $got, expected $code: $* :: $(head -c 400 "$work/err")"
    return
  fi
  if [ "$code" -ne 0 ]; then
    local lines
    lines=$(wc -l <"$work/err")
    if [ "$lines" -ne 1 ]; then fail "$id: $lines lines on stderr: $(head -c 400 "$work/err")"; return; fi
    if ! grep -qE -- "$regex" "$work/err"; then
      fail "$id: stderr '$(cat "$work/err")' does not match '$want'"
      return
    fi
  else
    if [ -s "$work/err" ]; then fail "$id: stderr not empty: $(head -c 400 "$work/err")"; return; fi
    if ! grep -qE -- "$regex" "$work/out"; then
      fail "$id: stdout does not match '$want': $(head -c 600 "$work/out")"
      return
    fi
  fi
  passed=$((passed + 1))
}

# --- object files (object.yaml and meshes) ---
case_yaml_malformed() {
  local d; d=$(object "$id"); printf 'mass_kg: 0.3\n\tbroken: [\n' >>"$(yaml "$d")"; load "$d"
}
case_yaml_empty() { local d; d=$(object "$id"); : >"$(yaml "$d")"; load "$d"; }
case_yaml_not_mapping() { local d; d=$(object "$id"); printf -- '- box\n- can\n' >"$(yaml "$d")"; load "$d"; }
case_yaml_unknown_field() { local d; d=$(object "$id"); echo 'colour: red' >>"$(yaml "$d")"; load "$d"; }
case_yaml_duplicate_field() { local d; d=$(object "$id"); echo 'mass_kg: 0.5' >>"$(yaml "$d")"; load "$d"; }
case_yaml_missing_field() { local d; d=$(object "$id"); sed -i '/^mass_kg:/d' "$(yaml "$d")"; load "$d"; }
case_yaml_wrong_type() { local d; d=$(object "$id"); sed -i 's/^mass_kg: .*/mass_kg: heavy/' "$(yaml "$d")"; load "$d"; }
case_yaml_not_finite() { local d; d=$(object "$id"); sed -i 's/^mass_kg: .*/mass_kg: .nan/' "$(yaml "$d")"; load "$d"; }
case_yaml_out_of_range() {
  local d; d=$(object "$id"); sed -i 's/tolerance: {x: 0.07,/tolerance: {x: -0.01,/' "$(yaml "$d")"; load "$d"
  d=$(object "$id-2"); sed -i 's/spread_deg: 12/spread_deg: 200/' "$(yaml "$d")"; load "$d"
}
case_yaml_name_mismatch() { local d; d=$(object "$id"); mv "$d/mybox" "$d/otherbox"; run simulate --object otherbox --wrt grasp --true-pose 0,0,0 --path "$d"; }
case_goal_no_wrt() { local d; d=$(object "$id"); sed -i 's/^  wrt: grasp/  wrt: lift/' "$(yaml "$d")"; load "$d"; }
case_goal_wrong_kind() { local d; d=$(object "$id"); sed -i 's/^  wrt: grasp/  wrt: end_touch/' "$(yaml "$d")"; load "$d"; }
case_wrt_unknown_kind() { local d; d=$(object "$id"); sed -i '0,/kind: info/s//kind: poke/' "$(yaml "$d")"; load "$d"; }
case_wrt_duplicate_name() { local d; d=$(object "$id"); sed -i 's/name: sweep/name: grasp/' "$(yaml "$d")"; load "$d"; }
case_waypoint_below_table() { local d; d=$(object "$id"); sed -i 's/0.0, -0.001, 0.19\]/0.0, -0.001, -0.01]/' "$(yaml "$d")"; load "$d"; }
case_waypoint_degenerate() { local d; d=$(object "$id"); sed -i '0,/approach: \[0, 0, -1\]/s//approach: [0, 0, 0]/' "$(yaml "$d")"; load "$d"; }
case_mesh_missing() { local d; d=$(object "$id"); rm "$d/mybox/mesh.obj"; load "$d"; }
case_mesh_empty() { local d; d=$(object "$id"); : >"$d/mybox/mesh.obj"; load "$d"; }
case_mesh_unreadable() { local d; d=$(object "$id"); printf 'v 0 0\nf 1 2 x\n\x00\x01' >"$d/mybox/mesh.obj"; load "$d"; }
case_mesh_ply_no_end_header() {
  local d; d=$(object "$id")
  printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_hea\n0\n1\n2\n' >"$d/mybox/mesh.ply"
  sed -i 's/^mesh: mesh.obj/mesh: mesh.ply/' "$(yaml "$d")"; load "$d"
}
# A PLY mesh for mybox: the header's lines, then the body's (printf's escapes).
ply_mesh() {  # ply_mesh DIR HEADER BODY
  printf "ply\nformat ascii 1.0\n$2end_header\n$3" >"$1/mybox/mesh.ply"
  sed -i 's/^mesh: mesh.obj/mesh: mesh.ply/' "$(yaml "$1")"
}
ply_xyz='property float x\nproperty float y\nproperty float z\n'
ply_faces='property list uchar int vertex_indices\n'
case_mesh_ply_header_at_end() {
  local d; d=$(object "$id"); ply_mesh "$d" 'elem15 -0.03 0\n' ''
  truncate -s -1 "$d/mybox/mesh.ply"  # the newline after end_header
  load "$d"
}
case_mesh_ply_element_twice() {
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 1\n${ply_xyz}element vertex 3\n${ply_xyz}element face 1\n$ply_faces" \
    '0 0 0\n0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2\n'
  load "$d"
}
case_mesh_ply_count_beyond_file() {
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 3\n${ply_xyz}element face 4000000000\n$ply_faces" \
    '0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2\n'
  load "$d"
}
case_mesh_ply_list_beyond_line() {
  # The fuzzer's input, reduced: assimp asked for 34 GB for this face's list.
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 3\n${ply_xyz}element face 1\n$ply_faces" \
    '0 0 0\n0.1 0 0\n0 0.1 0\n42949672955 7 6\n'
  load "$d"
}
case_mesh_ply_line_short() {
  # The second vertex lacks its z, which assimp would take from the line before.
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 3\n${ply_xyz}element face 1\n$ply_faces" \
    '0 0 0\n0.1 0\n0 0.1 0\n3 0 1 2\n'
  load "$d"
}
case_mesh_ply_body_short() {
  # Two faces declared, one line for them (padded so that the counts fit the bytes).
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 3\n${ply_xyz}element face 2\n$ply_faces" \
    '0 0 0          \n0.1 0 0\n0 0.1 0\n3 0 1 2\n'
  load "$d"
}
case_mesh_ply_property_astray() {
  # assimp stops taking the vertex's properties at obj_info and skips z.
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 3\nproperty float x\nproperty float y\nobj_info by hand\nproperty float z\nelement face 1\n$ply_faces" \
    '0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2\n'
  load "$d"
}
case_mesh_ply_last_line_runs_on() {
  # No line end at the end: assimp would read the last list length 0 as 02345678.
  local d; d=$(object "$id")
  ply_mesh "$d" "element vertex 3\n${ply_xyz}property list uint int extra\n" \
    '0 0 0 0\n0 0 0.12345678 0\n0 0 0 0'
  load "$d"
}
# An STL mesh for mybox: the file's bytes (printf's escapes).
stl_mesh() {  # stl_mesh DIR CONTENT
  printf "$2" >"$1/mybox/mesh.stl"
  sed -i 's/^mesh: mesh.obj/mesh: mesh.stl/' "$(yaml "$1")"
}
stl_facet='facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 0.1 0 0\n  vertex 0 0.1 0\n endloop\nendfacet\n'
case_mesh_stl_not_stl() {
  # A binary STL of 2 triangles whose header counts 3.
  local d; d=$(object "$id"); stl_mesh "$d" "$(printf '%80s' '')\003\000\000\000"
  head -c 100 /dev/zero >>"$d/mybox/mesh.stl"
  load "$d"
}
case_mesh_stl_no_endsolid() { local d; d=$(object "$id"); stl_mesh "$d" "solid box\n$stl_facet"; load "$d"; }
case_mesh_stl_facet_incomplete() {
  # The third vertex is missing: assimp threw and leaked the mesh it was building.
  local d; d=$(object "$id")
  stl_mesh "$d" "solid box\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nendloop\nendfacet\nendsolid box\n"
  load "$d"
}
case_mesh_stl_bad_number() {
  local d; d=$(object "$id")
  stl_mesh "$d" "solid box\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1.5 0\nvertex 0 0.1 0\nendloop\nendfacet\nendsolid box\n"
  load "$d"
}
case_mesh_not_finite() { local d; d=$(object "$id"); sed -i '0,/^v /s/^v .*/v nan 0 0/' "$d/mybox/mesh.obj"; load "$d"; }
case_mesh_wrong_unit() {
  local d; d=$(object "$id")
  awk '/^v /{printf "v %g %g %g\n", $2*1000, $3*1000, $4*1000; next} {print}' \
    "$DATA/objects/box/mesh.obj" >"$d/mybox/mesh.obj"
  load "$d"
}
case_mesh_degenerate() {
  local d; d=$(object "$id")
  printf 'v 0 0 0\nv 0.1 0 0\nv 0.2 0 0\nv 0.3 0 0\nf 1 2 3\nf 2 3 4\n' >"$d/mybox/mesh.obj"
  load "$d"
}
case_mesh_unknown_format() {
  local d; d=$(object "$id"); mv "$d/mybox/mesh.obj" "$d/mybox/mesh.3ds"
  sed -i 's/^mesh: mesh.obj/mesh: mesh.3ds/' "$(yaml "$d")"; load "$d"
}
case_mesh_below_table() { local d; d=$(object "$id"); echo 'mesh_offset_m: [0, 0, -0.05]' >>"$(yaml "$d")"; load "$d"; }
case_parts_other_object() { local d; d=$(object "$id"); cp "$DATA/objects/can/convex_parts.obj" "$d/mybox/"; load "$d"; }
# The box's two ends, x in [-0.15, -0.05] and [0.05, 0.15], as the convex parts of FILE: one
# `o` group per name given (two: two parts; one: both ends in one part).
box_ends() {  # box_ends FILE NAME...
  python3 - "$@" <<'PY'
import sys
path, names = sys.argv[1], sys.argv[2:]
out = []
base = 1
for k, (x0, x1) in enumerate(((-0.15, -0.05), (0.05, 0.15))):
    if k < len(names):
        out.append("o " + names[k])
    for z in (0.0, 0.1):
        for y in (-0.03, 0.03):
            for x in (x0, x1):
                out.append("v %g %g %g" % (x, y, z))
    for f in ((0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4),
              (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5)):
        out.append("f %d %d %d" % tuple(base + i for i in f))
    base += 8
open(path, "w").write("\n".join(out) + "\n")
PY
}
case_parts_not_covering() {
  # Two parts, one at each end of the box: the same bounds as the mesh, but the middle
  # 10 cm of the box is missing from the simulator's object.
  local d; d=$(object "$id")
  box_ends "$d/mybox/convex_parts.obj" a b
  load "$d"
}
case_parts_not_convex() {
  # The same two ends as one group with a 10 cm gap between them: not one convex solid.
  local d; d=$(object "$id")
  box_ends "$d/mybox/convex_parts.obj" both
  load "$d"
}
case_com_outside() { local d; d=$(object "$id"); echo 'center_of_mass: [1, 0, 0.05]' >>"$(yaml "$d")"; load "$d"; }
case_yaml_implausible_density() {
  # 400 for 0.4 kg (grams), and 10 mg: the box's mesh encloses 0.0018 m^3.
  local d; d=$(object "$id"); sed -i 's/^mass_kg: .*/mass_kg: 400/' "$(yaml "$d")"; load "$d"
  d=$(object "$id-2"); sed -i 's/^mass_kg: .*/mass_kg: 0.00001/' "$(yaml "$d")"; load "$d"
}
case_yaml_implausible_friction() {
  local d; d=$(object "$id"); sed -i 's/^friction: .*/friction: 5/' "$(yaml "$d")"; load "$d"
  d=$(object "$id-2"); sed -i 's/^friction: .*/friction: 0/' "$(yaml "$d")"; load "$d"
}
case_library_not_folder() { run objects --path "$work/no-such-folder"; }
case_data_dir_missing() { TACTEX_DATA_DIR="$work/no-data" run objects; }
case_hand_missing() {
  mkdir -p "$work/data-$id" && cp -r "$DATA/objects" "$work/data-$id/"
  TACTEX_DATA_DIR="$work/data-$id" run simulate --object box --wrt grasp --true-pose 0,0,0
}
case_cache_corrupt() {
  # A cache file cut short (a full disk, a killed run) is rebuilt, never trusted.
  TACTEX_CACHE_DIR="$work/cache-$id" "$TACTEX" episode --object box --strategy open-loop >/dev/null 2>&1
  local file
  for file in "$work/cache-$id"/sdf-*.bin; do truncate -s 100 "$file"; done
  TACTEX_CACHE_DIR="$work/cache-$id" run episode --object box --strategy open-loop
}
case_cache_unwritable() {
  : >"$work/a-file"
  TACTEX_CACHE_DIR="$work/a-file/cache" run episode --object box --strategy open-loop
}

# --- simulations that diverge ---
# A data folder whose hand MJCF is edited by the sed expression $2: `hand_data ID EXPR`
# prints the folder.
hand_data() {
  local dir="$work/data-$1"
  mkdir -p "$dir/hands" && cp -r "$DATA/objects" "$dir/"
  sed "$2" "$DATA/hands/bh280.xml" >"$dir/hands/bh280.xml"
  echo "$dir"
}
case_simulation_diverged() {
  # Gravity pointing up lifts the object off the table and out of the scene.
  local up; up=$(hand_data "$id-up" 's#<compiler angle="radian"/>#&<option gravity="0 0 30"/>#')
  TACTEX_DATA_DIR="$up" run simulate --object box --wrt grasp --true-pose 0,0,0
  # Position gains of 10^12, unlimited, on the fingers: their accelerations explode once
  # they move.
  local stiff; stiff=$(hand_data "$id-stiff" 's/kp="20" forcelimited="true"/kp="1e12" forcelimited="false"/g')
  TACTEX_DATA_DIR="$stiff" run simulate --object box --wrt grasp --true-pose 0,0,0
  TACTEX_DATA_DIR="$stiff" run episode --object box --strategy open-loop
}

# --- command-line options ---
case_verb_unknown() { run frobnicate; }
case_option_unknown() { run simulate --object can --wrt grasp --true-pose 0,0,0 --colour red; }
case_option_missing() { run simulate --wrt grasp --true-pose 0,0,0; }
case_option_no_value() { run simulate --object can --wrt grasp --true-pose; }
case_objects_pushes_without_check() { run objects --object can --pushes 5; }
case_object_unknown() {
  run simulate --object teapot --wrt grasp --true-pose 0,0,0
  run objects --check --object teapot
  run calibrate --object teapot --out "$work/$id"
  run episode --object teapot
}
case_wrt_unknown() { run simulate --object can --wrt wiggle --true-pose 0,0,0; }
case_strategy_unknown() { run episode --object can --strategy greedy; }
case_uncertainty_unknown() { run episode --object can --uncertainty medium; }
case_uncertainty_malformed() {
  run episode --object can --uncertainty 1,2
  run episode --object can --uncertainty 1,nan,3
}
case_uncertainty_not_positive() { run episode --object can --uncertainty 0,1,3; }
case_uncertainty_out_of_range() {
  run episode --object can --uncertainty 1e-300,1,1
  run episode --object can --uncertainty 1e300,1,1
  run episode --object can --uncertainty 1,1,1e-8
}
case_depth_out_of_range() {
  run episode --object can --strategy rrg-info --depth 0
  run episode --object can --strategy rrg-info --depth 4
  run episode --object can --strategy rrg-info --depth two
}
case_target_success_out_of_range() {
  run episode --object can --target-success 1.5
  run episode --object can --target-success 0
  run episode --object can --target-success nan
  run episode --object can --strategy rrg-info --target-success high
}
case_nominal_noise_out_of_range() {
  run episode --object can --strategy rrg-info --nominal-noise -1
  run episode --object can --nominal-noise nan
  run "${tiny[@]}" --nominal-noise inf --out "$work/$id"
  run "${tiny[@]}" --nominal-noise much --out "$work/$id"
}
case_world_unknown() {
  run episode --object can --world moon
  run simulate --object can --wrt grasp --true-pose 0,0,0 --world ""
  run "${tiny[@]}" --world MuJoCo --out "$work/$id"
}
case_belief_unknown() {
  run episode --object can --belief fine
  run "${tiny[@]}" --belief "" --out "$work/$id"
}
case_pad_contact_unknown() {
  run episode --object can --pad-contact center
  run "${tiny[@]}" --pad-contact "" --out "$work/$id"
}
case_wrist_unknown() {
  run episode --object can --wrist yes
  run simulate --object can --wrt grasp --true-pose 0,0,0 --wrist ""
  run pushes --object can --aims 1 --wrist ON
  run "${tiny[@]}" --wrist none --out "$work/$id"
}
case_world_option_invalid() {
  run episode --object can --world-option wrist.force_threshold_n
  run simulate --object can --wrt grasp --true-pose 0,0,0 --world-option wrist.force_treshold_n=5
  run pushes --object can --aims 1 --world-option wrist.force_threshold_n=-1
  run "${tiny[@]}" --world-option wrist.enabled=maybe --out "$work/$id"
}
case_estimator_option_invalid() {
  run episode --object can --estimator-option observation.sigma_pad_location_m
  run episode --object can --estimator-option observation.sigma_pad_m=0.003
  run episode --object can --estimator-option observation.sigma_pad_location_m=-1
  run "${tiny[@]}" --estimator-option transition.contact_motion=shove --out "$work/$id"
}
case_planner_option_invalid() {
  run episode --object can --planner-option reduction.max_branches=0
  run "${tiny[@]}" --planner-option root_branch_mass=many --out "$work/$id"
}
case_aim_unknown() {
  run episode --object can --aim mean
  run "${tiny[@]}" --aim MAP --out "$work/$id"
}
case_seed_invalid() {
  run episode --object can --seed -1
  run simulate --object can --wrt grasp --true-pose 0,0,0 --seed 99999999999999999999999
  run simulate --object can --wrt grasp --true-pose 0,0,0 --seed 1.5
}
case_pose_not_finite() {
  run simulate --object can --wrt grasp --true-pose nan,0,0
  run simulate --object can --wrt grasp --true-pose 0,0,0 --at 0,inf,0
}
case_pose_wrong_count() {
  run simulate --object can --wrt grasp --true-pose 0,0
  run simulate --object can --wrt grasp --true-pose 0,0,0,0
}
case_pose_not_number() {
  run simulate --object can --wrt grasp --true-pose 0.1m,0,0
  run simulate --object can --wrt grasp --true-pose 0,0,0 --at 1,,2
}
case_pose_off_table() {
  run simulate --object can --wrt grasp --true-pose 1e300,0,0
  run simulate --object can --wrt grasp --true-pose 0,0,0 --at 0,0,1e308
}
case_pose_out_of_reach() { run simulate --object can --wrt grasp --true-pose 0,0,0 --at 2,0,0; }
case_json_unwritable() { run objects --json "$work/no-such-folder/out.json"; }

# --- experiments and results folders ---
tiny=(experiment --suite fig4 --objects can --strategies open-loop --trials 2)
# A finished results folder of the tiny suite: `results ID` prints its path.
results() {
  local dir="$work/results-$1"
  "$TACTEX" "${tiny[@]}" --out "$dir" >/dev/null 2>&1 || echo "FAIL: $1: the tiny suite did not run" >&2
  echo "$dir"
}
case_calibrate_box_trials_few() { run calibrate --object box --box-trials 10 --out "$work/$id"; }
case_calibrate_write_no_line() {
  local lib; lib=$(object "$id")
  sed -i 's/^  tolerance: \(.*\)$/  tolerance:\n    \1/' "$(yaml "$lib")"
  run calibrate --object mybox --path "$lib" --write --out "$work/$id"
}
case_synthesize_no_mesh() { run synthesize --mesh "$work/no-such.obj" --mass 0.3 --out "$work/$id/x"; }
case_synthesize_mass() { run synthesize --mesh "$DATA/objects/can/mesh.obj" --mass 0 --out "$work/$id/x"; }
case_synthesize_open_mesh() {
  # A 10 cm cube without its top.
  printf 'v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nv 0 0 0.1\nv 0.1 0 0.1\nv 0.1 0.1 0.1\nv 0 0.1 0.1\nf 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n' >"$work/open.obj"
  run synthesize --mesh "$work/open.obj" --mass 0.3 --out "$work/$id/x"
}
case_suite_unknown() { run experiment --suite fig7 --out "$work/$id"; }
case_shard_invalid() { run experiment --suite fig5 --shard 3/2 --out "$work/$id"; }
case_results_exist() { local r; r=$(results "$id"); run "${tiny[@]}" --out "$r"; }
case_results_other_run() { local r; r=$(results "$id"); run "${tiny[@]}" --out "$r" --resume --seed 2; }
case_results_not_results_folder() {
  mkdir -p "$work/$id"; echo notes >"$work/$id/notes.txt"; run "${tiny[@]}" --out "$work/$id" --resume
}
case_results_out_is_file() { echo notes >"$work/$id"; run "${tiny[@]}" --out "$work/$id"; }
case_results_out_uncreatable() {
  # RRG-Info compiles planner tables for minutes: the folder is checked before that.
  echo notes >"$work/$id"
  run experiment --suite fig5 --objects can --strategies rrg-info-d2 --trials 1 --out "$work/$id/sub"
}
case_results_busy() {
  # flock(1) holds the lock that a running experiment holds on its results file.
  local r; r=$(results "$id")
  WRAP="flock -x $r/results.jsonl" run "${tiny[@]}" --out "$r" --resume
}
case_results_bad_line() {
  local r; r=$(results "$id"); sed -i '1s/"success":[a-z]*/"success":"yes"/' "$r/results.jsonl"
  run "${tiny[@]}" --out "$r" --resume
}
case_report_folder_missing() { run report "$work/no-such-results"; }
case_report_no_results() { mkdir -p "$work/$id"; run report "$work/$id"; }
case_report_bad_line() {
  local r; r=$(results "$id"); sed -i '1s/"success":[a-z]*/"success":"yes"/' "$r/results.jsonl"
  run report "$r" --out "$work/$id-report"
}
# Checked before the folder is read.
case_report_views_negative() { run report "$work/$id" --views -1; }
case_report_view_not_rerun() {
  # A failed open-loop episode of mybox, from --path, reported without --path.
  local d; d=$(object "$id")
  "$TACTEX" experiment --suite fig5 --objects mybox --strategies open-loop --trials 1 \
    --world geometric --out "$work/$id" --path "$d" >/dev/null 2>&1 || echo "FAIL: $id: no results" >&2
  run report "$work/$id" --no-figures
}
case_report_conflicting_duplicate() {
  local r; r=$(results "$id"); head -1 "$r/results.jsonl" | sed 's/"actions":1/"actions":2/' >>"$r/results.jsonl"
  run report "$r" --out "$work/$id-report"
}

# --- observations ---
case_observation_unexplained() {
  # The goal WRT of this box comes down 15 cm beside it: the fingertips touch the table,
  # where no pose the belief allows has a face.
  local d; d=$(object "$id")
  sed -i 's/position: \[0.0, -0.001, 0.32\]/position: [0.0, 0.15, 0.32]/; s/position: \[0.0, -0.001, 0.19\]/position: [0.0, 0.15, 0.10]/' "$(yaml "$d")"
  run episode --object mybox --path "$d" --uncertainty low --seed 1
}

# --- episode viewer pages ---
# A box episode of the geometric world (milliseconds per action), with the view: its path.
viewed_episode() {
  local file="$work/$1.json"
  "$TACTEX" episode --object box --world geometric --seed 2 --record-view --json "$file" \
    >/dev/null 2>&1 || echo "FAIL: $1: the episode did not run" >&2
  echo "$file"
}
case_view_missing() { run view "$work/no-such-episode.json"; }
case_view_not_json() { printf '{"object": "box", "steps": [' >"$work/$id.json"; run view "$work/$id.json"; }
case_view_no_view() {
  "$TACTEX" episode --object box --world geometric --seed 2 --json "$work/$id.json" >/dev/null 2>&1
  run view "$work/$id.json"
}
case_view_malformed() {
  local file; file=$(viewed_episode "$id")
  python3 - "$file" <<'PY'
import json, sys
episode = json.load(open(sys.argv[1]))
episode['view']['steps'][0]['belief']['xy'].pop()
json.dump(episode, open(sys.argv[1], 'w'))
PY
  run view "$file"
}
case_view_unwritable() {
  local file; file=$(viewed_episode "$id")
  run view "$file" --out "$work/no-such-folder/page.html"
}
case_record_view_without_json() { run episode --object box --world geometric --record-view; }

# --- the table ---
# Rows: | `id` | input | what happens | `message` | exit |
rows=$(grep -E '^\| `[a-z_-]+` \|' "$DOC")
if [ -z "$rows" ]; then echo "FAIL: no rows in $DOC"; exit 1; fi
declare -A in_doc
selected=("$@")
while IFS= read -r row; do
  id=$(printf '%s' "$row" | awk -F'|' '{print $2}' | tr -d ' `')
  want=$(printf '%s' "$row" | awk -F'|' '{print $5}' | sed -e 's/^ *`//' -e 's/` *$//')
  code=$(printf '%s' "$row" | awk -F'|' '{print $6}' | tr -d ' ')
  in_doc[$id]=1
  if [ ${#selected[@]} -gt 0 ] && [[ ! " ${selected[*]} " == *" $id "* ]]; then continue; fi
  fn="case_${id//-/_}"
  if ! declare -F "$fn" >/dev/null; then fail "$id: a row of docs/errors.md without a case"; continue; fi
  if ! [[ "$code" =~ ^[0-9]+$ ]] || [ -z "$want" ]; then fail "$id: row lacks a message or exit code"; continue; fi
  before=$((passed + failed))
  "$fn"
  [ $((passed + failed)) -eq "$before" ] && fail "$id: the case ran no command"
done <<<"$rows"
for fn in $(declare -F | awk '{print $3}' | grep '^case_'); do
  id=${fn#case_}
  id=${id//_/-}
  [ -n "${in_doc[$id]:-}" ] || fail "$id: a case without a row in docs/errors.md"
done

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
