# A small cup with a handle.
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
# Parts (scripts/make_primitive_objects.py): bottom disc r 0.033, z [0, 0.006]; wall r 0.029
# to 0.033, z [0, 0.10], as 16 convex sectors (MuJoCo collides convex hulls, so one solid
# part would fill the inside); handle on the +y side: arms x [-0.006, 0.006], y [0.031,
# 0.063] at z [0.017, 0.029] and [0.073, 0.085], grip y [0.055, 0.063].
name: cup
description: >-
  A small porcelain cup with a handle: 0.066 m across, 0.10 m tall, handle on the +y side
  reaching 3 cm out, 0.25 kg. Small, so its goal region is small: across the grasp the
  open fingers leave it 4 mm to spare.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.25
friction: 0.6
symmetric: false
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5`: alone, 20 of 20 lifted to 6 mm across the approach
  # (x; none at 8 mm), and at every error along it (y, to 7 cm) and in theta (to 30 deg), the
  # largest tried; but errors on two axes at once fail much sooner (turned, the handle swings
  # into a fingertip): the box held 196 of 200 at 4.8 mm, 2.87 cm and 12.3 deg.
  tolerance: {x: 0.0048, y: 0.02867, theta_deg: 12.29}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Side grasp of the body from the robot's side, the handle facing away. As the can's
      grasp: palm centre at z = 0.052 with hand x up, fingers 1 and 2 (spread 0) on the
      cup's -x side at z = 0.027 and 0.077 (the rim is at 0.10), finger 3 on its +x side;
      the hand moves along +y and stops with its knuckles 3 mm into the cup's side (the cup
      is pushed that far onto the medial pads, which makes the grasp firmer than a stop
      short of it). The handle then lies between the distal links, beyond the cup. Theta
      matters only through the handle, which a fingertip meets when the cup is turned by
      more than ~15 deg.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      # Approach: palm 0.217 from the cup's side, fingertips 5.8 cm clear of it.
      - {position: [0.0, -0.25, 0.052], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [0.0, -0.05, 0.052], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: poke_handle
    kind: info
    description: >-
      Finger 3's tip on the handle's upper arm from above, the surface that tells theta.
      The hand comes straight down with finger 3 toward +y, so its tip lands on the arm
      (z = 0.085, 1.2 cm wide) at y = 0.047, and the move would end 2 cm below the arm's
      top; spread 90 deg hangs fingers 1 and 2 3 cm clear of the cup's -x and +x sides,
      which they meet at the rim when they close (x). A tip on the arm pins where the
      handle is (x to +/-1.7 cm, with the cup's position that is theta); a miss says the
      handle is elsewhere, and finger 3 then meets the handle's side or grip. (With spread
      0, fingers 1 and 2 passed 7 mm from the cup's -y side and shoved it by up to 1 cm.)
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.003, 0.32], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.003, 0.224], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: poke_inside
    kind: info
    description: >-
      Finger 3 down into the cup and out against the inside of its -y wall, which the grasp
      cannot touch. The hand comes straight down with finger 3 toward +y over the cup's
      axis (palm at y = -0.05), fingers 1 and 2 outside the cup 4.7 cm from its -y side;
      the move stops with the fingertips 1.1 cm above the table (finger 3's 5 mm above the
      inside of the bottom). Closing, finger 3 swings toward -y onto the inner face of the
      wall (y), fingers 1 and 2 toward +y onto the outer face; a finger 3 that lands on
      the rim instead (measured) says the cup is 2 cm or more off in y.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.05, 0.32], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.05, 0.17], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: sweep
    kind: info
    description: >-
      Sideways sweep for a first contact when the pose is very uncertain, as the can's: the
      hand points down with the fingers spread 180 deg side by side facing +x and moves
      along +x from x = -0.25 to +0.20, the fingertips 1.1 cm above the table. It meets a
      cup within about +/-0.065 m of the expected place across the sweep.
    cost: 1.5
    spread_deg: 180
    # Only the first touch is wanted: the fingers closing after it pushed the object
    # (docs/objects.md, "Pushes by WRT").
    close_fingers: false
    preshape_flex_deg: 0
    waypoints:
      - {position: [-0.25, 0.0, 0.17], approach: [0, 0, -1], finger3: [-1, 0, 0]}
      - {position: [0.20, 0.0, 0.17], approach: [0, 0, -1], finger3: [-1, 0, 0]}
  - name: reorient
    kind: reorient
    description: >-
      Turns the cup by 180 deg about its centre of mass when the handle faces the robot and
      the side grasp is out of reach. A top-down fingertip pinch of the body across x
      (finger 3 toward +x, spread 12 deg as in the box's grasp, palm at z = 0.19, fingertips
      3 cm above the table), clear of the handle on +y; then the hand lifts 1.5 cm, turns
      180 deg, lowers and lets go. Measured at six handle-away poses: turned by 147 to
      177 deg (the light cup lags the hand in the pinch), and the goal then lifted it each
      time.
    cost: 2.0
    spread_deg: 12
    preshape_flex_deg: 0
    reorient_deg: 180
    reorient_lift_m: 0.015
    waypoints:
      - {position: [0.0, 0.0, 0.32], approach: [0, 0, -1], finger3: [1, 0, 0]}
      - {position: [0.0, 0.0, 0.19], approach: [0, 0, -1], finger3: [1, 0, 0]}
