# A long box. Every field is explained in docs/objects.md. In brief: lengths in metres,
# angles in degrees, vectors in the object frame (z up, resting on z = 0, origin at the
# footprint's centre). A waypoint is a hand pose: `position` is the centre of the palm's
# front face, `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger
# 3). Nominal hand numbers used below (data/hands/bh280.xml at zero flexion): the knuckles
# stand 0.021 in front of the palm face; the fingertips reach 0.1485 along the approach.
name: box
description: >-
  A long box lying on a long face: 0.30 m along x, 0.06 m across y, 0.10 m tall, 0.4 kg.
  Grasping its middle across the narrow side pins y and theta but says nothing about x,
  the position along its length.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.4
friction: 0.6
symmetric: false
goal:
  wrt: grasp
  # Across the narrow side the fingers have ~1 cm to spare; along the length, 4 cm of
  # error still leaves the grasp well inside the box's 0.30 m.
  tolerance: {x: 0.04, y: 0.01, theta_deg: 5}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Top-down grasp of the middle across the narrow side. The hand comes straight down
      (approach -z) with fingers 1 and 2 (spread 0) on the box's -y side at x = +/-0.025 and
      finger 3 on its +y side at x = 0, then closes across y. The box (0.10 tall) is lower
      than the fingers are long, so the move stops where the fingertips are 1.65 cm above
      the table (palm 6.5 cm above the box's top) and the fingers close on the sides.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, 0.0, 0.30], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, 0.0, 0.165], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: end_touch
    kind: info
    description: >-
      Touches the +x end face: the only WRT that informs the length axis x. A top-down
      grasp of the box's end: the hand comes straight down over the end (palm centre
      x = 0.145) with finger 3 toward +x and the fingers spread 90 deg, so fingers 1 and 2
      straddle the box's sides (y = -/+0.075, tips at -/+0.046) and finger 3 hangs just past
      the end face. The move stops where the fingertips are 1.65 cm above the table.
      Closing, finger 3 swings back into the end face (x) and fingers 1 and 2 meet the side
      faces near the end (y).
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.145, 0.0, 0.30], approach: [0, 0, -1], finger3: [1, 0, 0]}
      - {position: [0.145, 0.0, 0.165], approach: [0, 0, -1], finger3: [1, 0, 0]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain. The
      hand points down with the fingers spread 180 deg, side by side on the hand's +y side,
      which faces -y, so their padded inner faces and fingertips lead as the hand moves
      along +y across the box's middle. The palm passes 6.5 cm above the box's top while
      the fingers hang through its upper half. The sweep runs from y = -0.25 to +0.20; the
      box is long, so it meets the box for any x error up to about +/-0.15 m.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.25, 0.165], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.0, 0.20, 0.165], approach: [0, 0, -1], finger3: [0, -1, 0]}
