# A flat liquid-soap bottle.
# Every field is explained in docs/objects.md. In brief: lengths in metres, angles in
# degrees, vectors in the object frame (z up, resting on z = 0, origin at the footprint's
# centre). A waypoint is a hand pose: `position` is the centre of the palm's front face,
# `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger 3). Nominal hand
# numbers used below (data/hands/bh280.xml, straight fingers at zero flexion): the knuckles
# stand 0.021 in front of the palm face, the flex axes 0.033; the padded inner faces of
# opposed fingers are 0.074 apart (0.124 for fingers 1 and 2 at spread 90); the fingertips
# reach 0.159. Tolerances and "measured" numbers come from the simulator (docs/objects.md,
# "How the goal regions were measured").
#
# Parts (scripts/make_primitive_objects.py): body a 32-sided prism inscribed in the ellipse
# with semi-axes 0.0225 (x) and 0.045 (y), z [0, 0.19]; pump r 0.012, z [0.185, 0.225];
# nozzle x [-0.005, 0.005], y [0, 0.035], z [0.213, 0.225], pointing +y.
name: soap_bottle
description: >-
  A flat oval liquid-soap bottle with a pump: 0.045 m across its narrow side (x), 0.09 m
  along its broad side (y), 0.225 m tall with the pump, whose nozzle points +y; 0.4 kg. The
  goal grasps it across the narrow side, so theta matters: turned, the bottle is wider
  across the fingers.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.4
friction: 0.6
symmetric: false
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5`: alone, 20 of 20 lifted to 1.5 cm across the
  # approach (x; none at 2 cm: turned or shifted, the bottle no longer fits between the
  # fingers), and at every error along it (y, to 7 cm) and in theta (to 30 deg), the largest
  # tried. Errors on several axes at once fail sooner: the box held 200 of 200 at 1.2 cm,
  # 2.87 cm and 12.3 deg.
  tolerance: {x: 0.012, y: 0.02867, theta_deg: 12.29}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Side grasp across the narrow side from the robot's side. The palm faces the bottle's
      -y end (the narrow end) at z = 0.06 with hand x up, so fingers 1 and 2 (spread 0) lie
      along its -x broad face at z = 0.035 and 0.085 and finger 3 along its +x face. The
      hand moves along +y and stops with its knuckles 0 mm from the end (the medial links
      then span the bottle's length); the fingers close on the broad faces. Across, the
      4.5 cm bottle has 1.4 cm to either side at theta = 0, less when turned.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.27, 0.06], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [0.0, -0.066, 0.06], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: end_poke
    kind: info
    description: >-
      A row of three fingertips against the -y end (the narrow end toward the robot), which
      the grasp's pads never touch: the hand moves along +y with the fingers spread 180 deg
      side by side and finger 3 pointing down (palm centre at z = 0.17), the tips at
      x = -0.025, 0, +0.025 and z ~0.12; the move would end with them 1 cm past the end. The
      middle tip meets the rounded end first: where it touches says y, its normal says x.
      (A poke on the pump from above was tried and rejected: while the other fingers close
      the touching tip shoves the light bottle over.)
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.30, 0.17], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.0, -0.194, 0.17], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: end_touch
    kind: info
    description: >-
      Touches the +y end (the far narrow end): the WRT that informs y. A top-down straddle
      of the end: palm centre over y = 0.04 at z = 0.26 (knuckles 1.4 cm above the nozzle),
      finger 3 toward +y and the fingers spread 90 deg, so fingers 1 and 2 hang beside the
      broad faces (inner faces at x = -/+0.062) and finger 3 just past the end (its pad 3.2
      cm beyond it), the fingertips down to z = 0.10. Closing, finger 3's tip swings back
      into the end (y) and the tips of fingers 1 and 2 meet the broad faces near it (x, and
      theta from the two).
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, 0.04, 0.45], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, 0.04, 0.26], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain, leading
      with a row of fingertips, as the bottle's: the hand moves along +y from y = -0.35 to
      +0.25 with the fingers spread 180 deg side by side and finger 3 pointing down (palm
      centre at z = 0.15), the three tips at z ~0.10. A sweep pointing down would have to
      pass the palm over the pump and would shove the light, tall bottle over. It meets a
      bottle within about +/-0.06 m of the expected place across the sweep.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.35, 0.15], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.0, 0.25, 0.15], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: reorient
    kind: reorient
    description: >-
      Turns the bottle by 180 deg about its centre of mass when it faces away and the side
      grasp is out of reach. A top-down fingertip pinch across the narrow side (finger 3
      toward +x, spread 12 deg as in the box's grasp), the knuckles just above the pump,
      the fingertips at z ~0.09, level with the centre of mass; then it lifts 2 cm, turns
      180 deg, lowers and lets go. Measured at six poses facing away: five turned by 152 to
      176 deg with the goal then back in reach and lifting; one (turned exactly 180 deg)
      toppled the tall, narrow bottle.
    cost: 2.0
    spread_deg: 12
    preshape_flex_deg: 0
    reorient_deg: 180
    reorient_lift_m: 0.02
    waypoints:
      - {position: [0.0, 0.0, 0.45], approach: [0, 0, -1], finger3: [1, 0, 0]}
      - {position: [0.0, 0.0, 0.252], approach: [0, 0, -1], finger3: [1, 0, 0]}
