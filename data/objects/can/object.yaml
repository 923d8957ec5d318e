# A soup can. Every field is explained in docs/objects.md. In brief: lengths in metres,
# angles in degrees, vectors in the object frame (z up, resting on z = 0, origin at the
# footprint's centre). A waypoint is a hand pose: `position` is the centre of the palm's
# front face, `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger
# 3). Nominal hand numbers used below (data/hands/bh280.xml, straight fingers at zero
# flexion): the knuckles stand 0.021 in front of the palm face, the flex axes 0.033; the
# padded inner faces of opposed fingers are 0.074 apart; the fingertips reach 0.159.
name: can
description: >-
  A soup can standing upright: a 32-sided cylinder 0.068 m across and 0.10 m tall, 0.35 kg
  (YCB's tomato soup can is 0.066 x 0.101 m, 0.35 kg). Rotationally symmetric, so its goal
  ignores theta.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.35
friction: 0.5
symmetric: true
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5` (docs/objects.md, "How the goal regions were
  # measured"): alone, the grasp lifted 20 of 20 at every error along the approach (y) up to
  # 7 cm, the largest tried, but across it (x) 20 of 20 at 5 mm and none at 6 mm: the opposed
  # fingers' pads are 7.4 cm apart and the can is 6.8 cm wide, so beyond 5 mm to either side a
  # fingertip meets the can at the mouth of the hand, the guarded move stops there and the
  # closing fingers push the can away. The box of both held 200 of 200. theta is ignored
  # (symmetric).
  tolerance: {x: 0.005, y: 0.07}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Side grasp at mid-height from the robot's side. The palm faces the can's -y side with
      the palm centre at z = 0.055 and hand x pointing up, so fingers 1 and 2 (spread 0) lie
      on the can's -x side at z = 0.03 and 0.08 and finger 3 on its +x side at z = 0.055.
      The hand moves along +y and stops with its knuckles 5 mm short of the can (palm face
      0.026 from it, can axis 0.06 in front of the palm, between the medial links); the
      fingers then close around it and pull it against the knuckles. The knuckles carry no
      sensor, so the stop is short of the surface rather than past it. Tolerant along the
      approach (a can further away is met later by the pads, a nearer one is pushed by the
      knuckles onto the pads), intolerant across it (3 mm of play on either side).
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      # Approach: palm 0.216 from the can's side, fingertips 5.7 cm clear of it.
      - {position: [0.0, -0.25, 0.055], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [0.0, -0.06, 0.055], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: poke_top
    kind: info
    description: >-
      Fingertip poke on the top face, which the grasp never touches. The hand comes straight
      down (approach -z) offset 0.035 toward -y, so finger 3's tip lands on the top face
      1.5 cm from the can's axis while fingers 1 and 2 pass 3.8 cm beside the can's -y side;
      the move would end with finger 3's tip 2 cm below the top. Measured: the tip lands on
      the top whenever the can lies within 3 cm of the aim in x and between 2 cm toward -y
      and 3 cm toward +y of it; that says the top covers that point, and fingers 1 and 2
      then close over the top without touching. A can more than ~2 cm nearer the robot
      (-y) than the aim is missed by finger 3's tip; its distal pad meets the can's side
      instead and fingers 1 and 2 close onto it.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.035, 0.32], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.0, -0.035, 0.239], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: sweep
    kind: info
    description: >-
      Sideways sweep for a first contact when the pose is very uncertain; it finds x, which
      the grasp's guarded move along y does not. The hand points down with the fingers
      spread 180 deg, side by side on the hand's +y side, which faces -x, so their padded
      inner faces and fingertips lead as the hand moves along +x. The palm passes 7 cm above
      the can's top while the fingers hang through can height (tips 1.1 cm above the
      table). The sweep runs from x = -0.25 to +0.20: measured, it meets a can whose centre
      lies within about -0.2..+0.15 m in x and +/-0.065 m in y of the expected one.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [-0.25, 0.0, 0.17], approach: [0, 0, -1], finger3: [-1, 0, 0]}
      - {position: [0.20, 0.0, 0.17], approach: [0, 0, -1], finger3: [-1, 0, 0]}
