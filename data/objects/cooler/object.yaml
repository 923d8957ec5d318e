# A picnic cooler with its handle raised.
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
# Parts (scripts/make_primitive_objects.py): body x [-0.16, 0.16], y [-0.11, 0.11],
# z [0, 0.26]; posts x [+/-0.1125, +/-0.1275], y [-0.0125, 0.0125], z [0.255, 0.40]; grip
# a cylinder r 0.011 along x, x [-0.1275, 0.1275], at y = 0, z = 0.39.
name: cooler
description: >-
  A small picnic cooler: the body 0.32 m long (x), 0.22 m wide and 0.26 m tall, its swing
  handle raised so that the grip bar is 0.13 m above the lid; 1.6 kg. Large: most ways of
  reaching it bring an unsensed part of the hand (a knuckle, the palm's rim, a link's back)
  to it first, so its WRTs lead with fingertips and pads.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 1.6
friction: 0.6
symmetric: false
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5`: alone, 18 to 20 of 20 lifted at every error
  # along the grip (x) to 3 cm (17 of 20 at 4 cm, where a finger meets a post), across it (y)
  # to 2.5 cm (none at 3 cm: a fingertip lands on the grip), and to 30 deg, the largest tried.
  # Errors on y and theta together fail sooner: the box held 195 of 200 at 3 cm, 1.6 cm and
  # 19.2 deg.
  tolerance: {x: 0.03, y: 0.016, theta_deg: 19.2}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Top-down cage around the raised handle's grip. The hand comes straight down over the
      grip's middle with fingers 1 and 2 (spread 0) on its -y side and finger 3 on its +y
      side, and stops with its knuckles 5 mm above the grip (palm at z = 0.427), the flex
      axes level with the grip and the fingertips 8 mm above the lid; the fingers close and
      curl under the grip, which the cooler then hangs from. Along the grip the fingers have
      6 cm either way before a post; across it the grip (2.2 cm) sits in the 7.4 cm opening.
      The approach pose is high (z = 0.70) so that the transit from the start, 0.45 m up,
      passes over the handle.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, 0.0, 0.70], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, 0.0, 0.427], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: face_poke
    kind: info
    description: >-
      A row of three fingertips against the body's -y face (y = -0.11), the face toward the
      robot: the hand moves along +y with the fingers spread 180 deg side by side and finger
      3 pointing down (palm centre at z = 0.20), so the tips come at the face at x = 0.025,
      0.05 and 0.075 and z ~0.15; the move would end with them 1 cm past it. The first tip
      to touch stops the arm before the palm gets near: the flat face pins y, which tip it
      is and its normal say something of theta.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.05, -0.35, 0.20], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.05, -0.259, 0.20], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: post_poke
    kind: info
    description: >-
      The same row of fingertips against the +x post of the handle (its -y face, 1.5 cm
      wide, at x = 0.12): the fingers pass 5.5 cm over the lid at z ~0.33 (palm centre
      z = 0.38, under the grip's 0.379) with the middle tip in line with the post. A tip on
      the post says where it is along x (to about +/-2.5 cm); the face pokes tell y, so
      this is the WRT that informs x. A cooler 3 cm or more off along x is missed, and the
      tips run on past the post.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.12, -0.35, 0.38], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.12, -0.1615, 0.38], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain: the
      hand points down with the fingers spread 180 deg side by side facing +y and moves
      along +y from y = -0.30 to +0.22 at x = 0, the palm 1 cm above the grip, the fingers
      hanging down to z = 0.25, 1 cm into the body, and between the posts. The cooler is
      long, so it meets one whose middle lies within about +/-0.19 m of the expected one
      along x.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.30, 0.41], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.0, 0.22, 0.41], approach: [0, 0, -1], finger3: [0, -1, 0]}
