# A soup can. Every field is explained in docs/objects.md. In brief: lengths in metres,
# angles in degrees, vectors in the object frame (z up, resting on z = 0, origin at the
# footprint's centre). A waypoint is a hand pose: `position` is the centre of the palm's
# front face, `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger
# 3). Nominal hand numbers used below (data/hands/bh280.xml at zero flexion): the knuckles
# stand 0.021 in front of the palm face; the fingertips reach 0.1485 along the approach.
name: can
description: >-
  A soup can standing upright: a 32-sided cylinder 0.068 m across and 0.10 m tall, 0.35 kg.
  Rotationally symmetric, so its goal ignores theta.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.35
friction: 0.5
symmetric: true
goal:
  wrt: grasp
  # The hand only has to envelop the can: 2 cm either way. theta is ignored (symmetric).
  tolerance: {x: 0.02, y: 0.02}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Side grasp at mid-height from the robot's side. The palm faces the can's -y side with
      the palm centre at z = 0.055 and hand x pointing up, so fingers 1 and 2 (spread 0) lie
      on the can's -x side at z = 0.03 and 0.08 and finger 3 on its +x side at z = 0.055.
      The hand moves along +y and stops with its knuckles 5 mm short of the can (palm face
      0.026 from it, can axis 0.06 in front of the palm, between the medial links); the
      fingers then close around it. The knuckles carry no sensor, so the stop is short of
      the surface rather than past it.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      # Approach: palm 0.216 from the can's side, fingertips 6.8 cm clear of it.
      - {position: [0.0, -0.25, 0.055], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [0.0, -0.06, 0.055], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: poke_top
    kind: info
    description: >-
      Fingertip poke on the top face, which the grasp never touches. The hand comes straight
      down (approach -z) offset 0.035 toward -y, so finger 3's tip lands on the top face
      about 1.4 cm from the can's axis while fingers 1 and 2 pass 1 cm beside the can's -y
      side; the move ends with finger 3's tip 9 mm below the top. A tip on the top says the
      can covers that point; when the can is off by more than ~2 cm the tip misses the top,
      and fingers 1 and 2, closing toward +y, meet the can's side near its rim instead.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.035, 0.30], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.035, 0.24], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: sweep
    kind: info
    description: >-
      Sideways sweep across the robot's view for a first contact when the pose is very
      uncertain; it finds x, which the grasp's guarded move along y does not. The hand
      points down with the fingers spread 180 deg, side by side on the hand's +y side,
      which faces -x, so their padded inner faces and fingertips lead as the hand moves
      along +x. The palm passes 6.5 cm above the can's top while the fingers hang through
      can height (tips 1.65 cm above the table). The sweep runs from x = -0.25 to +0.20: it
      meets a can whose centre lies within about +/-0.2 m in x and +/-0.07 m in y of the
      expected one.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [-0.25, 0.0, 0.165], approach: [0, 0, -1], finger3: [-1, 0, 0]}
      - {position: [0.20, 0.0, 0.165], approach: [0, 0, -1], finger3: [-1, 0, 0]}
