# A wine bottle.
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
# Parts (scripts/make_primitive_objects.py): body cylinder r 0.037, z [0, 0.19]; shoulder a
# truncated cone from r 0.037 at z = 0.19 to r 0.015 at z = 0.23; neck r 0.015, z [0.23,
# 0.32].
name: bottle
description: >-
  A 0.75 l glass wine bottle, two thirds full: 0.074 m across, 0.32 m tall, with a conical
  shoulder and a neck 0.03 m across from 0.23 to 0.32 m; 0.9 kg. Tall and rotationally
  symmetric: the goal grasps the neck, which the open hand has room to spare around (the
  body, 7.4 cm, is as wide as the hand opens).
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.9
friction: 0.6
symmetric: true
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5`: alone, 20 of 20 lifted to 2 cm across the
  # approach (x; none at 2.5 cm: the neck, 3 cm, leaves 2.2 cm either way) and at every error
  # along it (y, to 7 cm, the largest tried). Together they fail sooner: the box held 197 of
  # 200 at 1.02 cm and 4.48 cm. theta is ignored (symmetric).
  tolerance: {x: 0.01024, y: 0.0448}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Side grasp of the neck from the robot's side, the bottle hanging from the shoulder
      below the fingers. The palm faces the neck's -y side at z = 0.276 with hand x up, so
      fingers 1 and 2 (spread 0) lie on the neck's -x side at z = 0.251 and 0.301 and
      finger 3 on its +x side, all three between the shoulder (0.23) and the top (0.32). The
      hand moves along +y and stops with its knuckles 5 mm short of the neck; the fingers
      close around it.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.25, 0.276], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [0.0, -0.041, 0.276], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: poke_top
    kind: info
    description: >-
      Finger 3's tip on the top of the neck (z = 0.32, 3 cm across) from above, which the
      grasp never touches. The hand comes straight down with finger 3 toward +y over the
      neck (palm at y = -0.05), fingers 1 and 2 hanging 6 cm beside the body's -y side and
      above it; the move would end with the tip 2 cm below the top. A tip on the top pins
      x and y to the neck's radius plus the tip's (about +/-2.5 cm); a miss says the neck
      is elsewhere, and finger 3 then comes down past it.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.05, 0.56], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.05, 0.459], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: body_poke
    kind: info
    description: >-
      A row of three fingertips against the body's -y side at z ~0.10, which the grasp
      never touches: the hand moves along +y with the fingers spread 180 deg side by side
      and finger 3 pointing down (palm centre at z = 0.15), the tips at x = -0.025, 0 and
      +0.025; the move would end with them 1 cm past the body. The first tip to touch stops
      the arm: where it touches says y, and the normal of the round body says x.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.30, 0.15], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.0, -0.186, 0.15], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain, leading
      with a row of fingertips: the hand moves along +y from y = -0.35 to +0.25 with the
      fingers spread 180 deg side by side and finger 3 pointing down (palm centre at
      z = 0.15), so the three tips (x = -0.025, 0, +0.025, z ~0.10) meet the body first. A
      sweep pointing down would have to pass the palm, which carries no sensor on its rim,
      over the bottle's top and would touch only the shoulder, shoving the tall bottle by up
      to 10 cm while the other fingers close; this one shoves it by a few millimetres. It
      meets a bottle within about +/-0.07 m of the expected place across the sweep.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.35, 0.15], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.0, 0.25, 0.15], approach: [0, 1, 0], finger3: [0, 0, -1]}
