# A long box. Every field is explained in docs/objects.md. In brief: lengths in metres,
# angles in degrees, vectors in the object frame (z up, resting on z = 0, origin at the
# footprint's centre). A waypoint is a hand pose: `position` is the centre of the palm's
# front face, `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger
# 3). Nominal hand numbers used below (data/hands/bh280.xml, straight fingers at zero
# flexion): the knuckles stand 0.021 in front of the palm face, the flex axes 0.033; the
# padded inner faces of opposed fingers are 0.074 apart; the fingertips reach 0.159.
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
  # Measured by `tactex calibrate --seed 5` (docs/objects.md, "How the goal regions were
  # measured"): alone, along the length (x) the pinch lifted 20 of 20 at every error up to 7 cm,
  # the largest tried; across the narrow side (y) 20 of 20 at 6 mm and none at 8 mm, where the
  # open fingers meet the 6 cm box's top; turned, 20 of 20 at 8 deg and none at 10. Errors on y
  # and theta together fail sooner: the box held 196 of 200 once y and theta were shrunk to
  # 3.84 mm and 5.12 deg.
  tolerance: {x: 0.07, y: 0.00384, theta_deg: 5.12}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Top-down fingertip pinch of the middle across the narrow side. The hand comes
      straight down (approach -z) with fingers 1 and 2 on the box's -y side and finger 3
      on its +y side, and stops with the palm at z = 0.19, the fingertips 3 cm above the
      table and the distal links along the box's lower half; the fingers then close across
      y and the fingertips pinch the side faces. The box (0.10 tall) is lower than the
      fingers are long, so the medial links cannot reach it. The spread of 12 deg turns
      fingers 1 and 2 slightly, so that their fingertips meet the face at a corner first;
      with spread 0 the flat pinch held less often (25 of 30 against 18 of 30 across the
      same small errors). The palm is 1 mm toward -y of the middle, which centres the
      range of y errors that lift (fingers 1 and 2 turned by the spread reach 2 mm further
      in than finger 3).
    cost: 1.0
    spread_deg: 12
    preshape_flex_deg: 0
    waypoints:
      # Approach: fingertips 6 cm above the box's top.
      - {position: [0.0, -0.001, 0.32], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.001, 0.19], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: end_touch
    kind: info
    description: >-
      Touches the +x end face: the only WRT that informs the length axis x. A top-down
      grasp of the box's end: the hand comes straight down over the end (palm centre
      x = 0.145) with finger 3 toward +x and the fingers spread 90 deg, so fingers 1 and 2
      straddle the box's sides (y = -/+0.075, inner faces at -/+0.062) and finger 3 hangs
      just past the end face (its pad 1.2 cm beyond it). The move stops with the fingertips
      1.1 cm above the table. Closing, finger 3's tip swings back into the end face (x) and
      the tips of fingers 1 and 2 meet the side faces near the end (y, and theta from the
      two). Measured: aimed 3 cm short of the end (toward -x), finger 3 meets the end face
      almost at once and fingers 1 and 2 the sides; aimed 3 cm beyond it, fingers 1 and 2
      close past the end and finger 3 swings 30 deg before it meets the face.
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.145, 0.0, 0.32], approach: [0, 0, -1], finger3: [1, 0, 0]}
      - {position: [0.145, 0.0, 0.17], approach: [0, 0, -1], finger3: [1, 0, 0]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain. The
      hand points down with the fingers spread 180 deg, side by side on the hand's +y side,
      which faces -y, so their padded inner faces and fingertips lead as the hand moves
      along +y across the box's middle. The palm passes 7 cm above the box's top while the
      fingers hang through it (tips 1.1 cm above the table). The sweep runs from y = -0.25
      to +0.20; the box is long, so it meets the box for any x error up to about +/-0.15 m.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.25, 0.17], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.0, 0.20, 0.17], approach: [0, 0, -1], finger3: [0, -1, 0]}
