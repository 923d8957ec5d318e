# A box of tea bags.
# Every field is explained in docs/objects.md. In brief: lengths in metres, angles in
# degrees, vectors in the object frame (z up, resting on z = 0, origin at the footprint's
# centre). A waypoint is a hand pose: `position` is the centre of the palm's front face,
# `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger 3). Nominal hand
# numbers used below (data/hands/bh280.xml, straight fingers at zero flexion): the knuckles
# stand 0.021 in front of the palm face, the flex axes 0.033; the padded inner faces of
# opposed fingers are 0.074 apart (0.124 for fingers 1 and 2 at spread 90); the fingertips
# reach 0.159. Tolerances and "measured" numbers come from the simulator (docs/objects.md,
# "How the goal regions were measured").
name: tea_box
description: >-
  A box of 25 tea bags lying on a long face: 0.135 m along x, 0.063 m across y, 0.072 m tall,
  0.11 kg. Small and light; like the long box its goal pins y and theta, but the fingers
  have only 5 mm to spare on either side of it and 2 cm along it.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.11
friction: 0.5
symmetric: false
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5`: alone, 20 of 20 lifted to 4 cm along x (none
  # at 5 cm, where the fingers reach the end of the box), to 5 mm across (at 6 mm toward +y
  # none, toward -y all: the grasp sits about 1 mm off-centre) and to 6 deg (none at 8). The
  # box held 197 of 200 once y and theta were shrunk to 3.2 mm and 3.84 deg.
  tolerance: {x: 0.04, y: 0.0032, theta_deg: 3.84}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Top-down fingertip pinch of the middle across the narrow side, as for the long box:
      the hand comes straight down with fingers 1 and 2 (spread 12 deg) on the box's -y side
      and finger 3 on its +y side, and stops with the palm at z = 0.17, the fingertips 1.1 cm
      above the table; the fingers close across y and the fingertips pinch the side faces
      low down. The palm is 1 mm toward -y of the middle, which centres the range of y
      errors that lift.
    cost: 1.0
    spread_deg: 12
    preshape_flex_deg: 0
    waypoints:
      # Approach: fingertips 6 cm above the box's top.
      - {position: [0.0, -0.001, 0.30], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.001, 0.17], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: end_touch
    kind: info
    description: >-
      Touches the +x end face, which the grasp never does: the WRT that informs x. A
      top-down straddle of the end: palm centre over x = 0.0625 with finger 3 toward +x and
      the fingers spread 90 deg, so fingers 1 and 2 hang beside the side faces (inner faces
      at y = -/+0.062) and finger 3 just past the end (its pad 3.2 cm beyond it). The move
      stops with the fingertips 1.1 cm above the table; closing, finger 3's tip swings back
      into the end face (x) and the tips of fingers 1 and 2 meet the side faces near the end
      (y, and theta from the two).
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0625, 0.0, 0.30], approach: [0, 0, -1], finger3: [1, 0, 0]}
      - {position: [0.0625, 0.0, 0.17], approach: [0, 0, -1], finger3: [1, 0, 0]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain. The
      hand points down with the fingers spread 180 deg, side by side on the hand's +y side,
      which faces -y, so their padded inner faces and fingertips lead as the hand moves
      along +y across the box's middle, the fingertips 1.1 cm above the table. The sweep runs
      from y = -0.25 to +0.20 and meets a box whose middle lies within about +/-0.1 m of the
      expected one along x.
    cost: 1.5
    spread_deg: 180
    # Only the first touch is wanted: the fingers closing after it pushed the object
    # (docs/objects.md, "Pushes by WRT").
    close_fingers: false
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.25, 0.17], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.0, 0.20, 0.17], approach: [0, 0, -1], finger3: [0, -1, 0]}
