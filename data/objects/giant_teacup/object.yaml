# A giant teacup with a thin handle.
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
# Parts (scripts/make_primitive_objects.py): bottom disc r 0.075, z [0, 0.008]; wall r 0.070
# to 0.075, z [0, 0.09], as 24 convex sectors (one solid part would fill the inside); handle
# on the +x side, 1.5 cm wide (y [-0.0075, 0.0075]): arms x [0.072, 0.128] at z [0.020,
# 0.028] and [0.078, 0.086], grip x [0.120, 0.128]; the opening x [0.075, 0.120], z [0.028,
# 0.078] takes one finger.
name: giant_teacup
description: >-
  A giant (novelty) porcelain teacup: 0.15 m across and 0.09 m tall, 0.45 kg, too wide for
  the hand to close around, with a thin handle on its +x side (bars 8 mm thick and 15 mm
  wide, reaching 5.3 cm out). The goal hooks finger 3 through the handle; the handle's thin
  bars are also what the estimator's geometry must get right.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.45
friction: 0.6
symmetric: false
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5`: alone, 20 of 20 lifted to 6 mm across the handle
  # (x; at 8 mm toward -x none: finger 3 has a few mm between the grip and the cup's wall),
  # along the approach (y) to 7 cm, and to 20 deg (at 25 deg toward +theta none). The box held
  # 197 of 200 at 4.8 mm, 4.48 cm and 12.8 deg.
  tolerance: {x: 0.0048, y: 0.0448, theta_deg: 12.8}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Through the handle from the side. The hand moves along +y past the handle with its palm
      facing the handle's -y side, hand x down and finger 3 toward the cup (-x): finger 3
      (at z = 0.053) slides through the handle's opening between the grip and the wall, and
      fingers 1 and 2 (at z = 0.078 and 0.028) pass outside the grip. The hand stops with
      its knuckles 5 mm short of the handle; closing, finger 3 presses the grip's inner face
      outward and fingers 1 and 2 wrap its outer face, so the grip is caged, and the cup,
      lifted, hangs from finger 3 through its handle (it tilts, but comes up).
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      # Approach: fingertips 5.9 cm short of the handle.
      - {position: [0.144, -0.25, 0.053], approach: [0, 1, 0], finger3: [-1, 0, 0]}
      - {position: [0.144, -0.0335, 0.053], approach: [0, 1, 0], finger3: [-1, 0, 0]}
  - name: wall_poke
    kind: info
    description: >-
      A row of three fingertips against the outer wall on the robot's side (y = -0.075),
      which the grasp never touches: the hand moves along +y with the fingers spread
      180 deg side by side and finger 3 pointing down (hand +y = -z, palm centre at
      z = 0.095), so the tips come at the wall at x = -0.025, 0, +0.025 and z ~0.045; the
      move would end with them 1 cm past it. The first tip to touch stops the arm: where it
      touches says y, and the normal of the curved wall, and which tip it is, say x.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.30, 0.095], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.0, -0.224, 0.095], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: handle_poke
    kind: info
    description: >-
      The same row of fingertips against the -y face of the handle's upper arm (z 0.078 to
      0.086, x 0.072 to 0.128), the surface that tells theta: palm centre at x = 0.10 and
      z = 0.132, so the tips meet the arm at x = 0.075, 0.10 and 0.125 and z ~0.082, just
      above the rim (0.09 is the rim's top, which the tip cylinders clear). A tip on the
      arm says where the handle is, and so theta. Measured: aimed 15 to 35 deg off one way
      a tip still meets the arm (at its outer end); 25 deg the other way the row meets the
      wall instead.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.10, -0.25, 0.132], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.10, -0.157, 0.132], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain: the
      hand points down with the fingers spread 180 deg side by side facing +y and moves
      along +y from y = -0.30 to +0.25 over the cup's middle, the fingertips 1.1 cm above
      the table. The cup is wide, so it meets a cup whose centre lies within about
      +/-0.11 m across the sweep.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.30, 0.17], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.0, 0.25, 0.17], approach: [0, 0, -1], finger3: [0, -1, 0]}
  - name: reorient
    kind: reorient
    description: >-
      Turns the cup by 180 deg about its centre of mass when the handle faces the robot and
      the goal is out of reach. The cup is too wide to pinch from above and pinches of its
      thin rim slip, so this goes through the handle too, from the other side: the hand
      moves along -y with finger 3 through the opening, as in the goal, but stops with the
      grip 8 cm from the palm, between the distal links, so that finger 3 slides out of the
      handle as soon as the hand backs away. It lifts 2 cm, turns 180 deg about the vertical
      through the centre of mass, lowers and lets go. Measured at six handle-away poses:
      turned by 148 to 179 deg (the cup, held by its handle, lags the hand), upright, and
      the goal then lifted it each time.
    cost: 2.0
    spread_deg: 0
    preshape_flex_deg: 0
    reorient_deg: 180
    reorient_lift_m: 0.02
    waypoints:
      - {position: [0.144, 0.30, 0.053], approach: [0, -1, 0], finger3: [-1, 0, 0]}
      - {position: [0.144, 0.095, 0.053], approach: [0, -1, 0], finger3: [-1, 0, 0]}
