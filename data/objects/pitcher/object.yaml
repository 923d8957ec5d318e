# A slim water pitcher with a handle.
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
# Parts (scripts/make_primitive_objects.py): body x [-0.08, 0.08], y [-0.033, 0.033],
# z [0, 0.25] (lidded, so solid); handle on the -x end, 2.6 cm wide (y [-0.013, 0.013]):
# arms x [-0.16, -0.075] at z [0.07, 0.09] and [0.20, 0.22], grip x [-0.16, -0.14]; the
# opening x [-0.14, -0.08], z [0.09, 0.20] takes a finger.
name: pitcher
description: >-
  A slim lidded fridge-door water pitcher, 2.6 l: the body 0.16 m long (x), 0.066 m wide and
  0.25 m tall, with a handle loop on its -x end; 0.6 kg empty. The goal grasps the handle,
  which faces away from the robot when the pitcher is turned round; then a re-orientation
  from above makes it reachable.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.6
friction: 0.6
symmetric: false
goal:
  wrt: grasp
  # Measured by `tactex calibrate --seed 5` with the grasp re-centred (its description):
  # alone, 20 of 20 lifted to 8 mm across the handle (x; at 10 mm toward +x none, where a
  # finger meets the grip badly), along the approach (y) to 7 cm, the largest tried, and to
  # 15 deg (at 20 deg toward -theta none, where the grip meets the palm before the fingers
  # close). The box held 195 of 200 at 8 mm, 5.6 cm and 12 deg.
  tolerance: {x: 0.008, y: 0.056, theta_deg: 12}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Through the handle from the side, as for the giant teacup. The hand moves along +y
      past the handle with its palm facing the grip's -y side, hand x up and finger 3
      toward the body (+x): finger 3 (at z = 0.145) slides through the opening between the
      grip and the body, fingers 1 and 2 (at z = 0.17 and 0.12) pass outside the grip. The
      hand stops with its knuckles 5 mm short of the grip; closing, finger 3 presses the
      grip's inner face, fingers 1 and 2 wrap its outer face, and the pitcher, lifted, hangs
      from the caged grip. The palm is 4 mm toward -x of the opening's middle, which centres
      the range of x errors that lift: measured after issue 13's friction change (tactex
      simulate --lift at six true poses), the grasp 2 mm toward +x of the middle lifted from
      16 mm toward -x to 3 mm toward +x, then failed in a band at 4 mm.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      # Approach: fingertips 6 cm short of the handle.
      - {position: [-0.164, -0.27, 0.145], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [-0.164, -0.039, 0.145], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: body_poke
    kind: info
    description: >-
      A row of three fingertips against the body's -y face (y = -0.033), the face toward the
      robot, which the grasp never touches: the hand moves along +y with the fingers spread
      180 deg side by side and finger 3 pointing down (palm centre at z = 0.20), so the tips
      come at the face at x = -0.005, 0.02 and 0.045 and z ~0.15; the move would end with
      them 1 cm past it. The first tip to touch stops the arm: the flat face pins y, and
      which tip it is and its normal say something of theta.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.02, -0.30, 0.20], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.02, -0.182, 0.20], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: end_touch
    kind: info
    description: >-
      Touches the +x end face (x = 0.08): the WRT that informs x. A top-down straddle of the
      end, as for the long box: palm centre over x = 0.075 at z = 0.30, finger 3 toward +x
      and the fingers spread 90 deg, so fingers 1 and 2 hang beside the side faces (inner
      faces at y = -/+0.062) and finger 3 just past the end (its pad 3.2 cm beyond it), the
      fingertips down to z = 0.14. Closing, finger 3's tip swings back into the end face and
      the tips of fingers 1 and 2 meet the side faces near the end.
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.075, 0.0, 0.47], approach: [0, 0, -1], finger3: [1, 0, 0]}
      - {position: [0.075, 0.0, 0.30], approach: [0, 0, -1], finger3: [1, 0, 0]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain: the
      hand points down with the fingers spread 180 deg side by side facing +y and moves
      along +y from y = -0.30 to +0.25 over the body's middle (x = 0), the fingers hanging
      through the top 4 cm of the pitcher (down to z = 0.21). It meets a pitcher whose
      middle lies within about +/-0.12 m of the expected one along x.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.30, 0.37], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.0, 0.25, 0.37], approach: [0, 0, -1], finger3: [0, -1, 0]}
  - name: reorient
    kind: reorient
    description: >-
      Turns the pitcher by 180 deg about its centre of mass, for when the handle faces away
      and the goal is out of reach: a grasp from above at the centre of mass (x = -0.008).
      The hand comes straight down with finger 3 toward +y and the fingers spread 12 deg (as
      in the box's grasp), straddling the 6.6 cm body, and stops with its knuckles just above
      the lid; the fingertips pinch the side faces at z ~0.12, level with the centre of
      mass. Then it lifts 3 cm, turns 180 deg, lowers and lets go. Measured at three
      handle-away poses: turned by 176 to 180 deg, within 1.5 cm of the nominal place, and
      the goal then lifted the pitcher each time.
    cost: 2.0
    spread_deg: 12
    preshape_flex_deg: 0
    reorient_deg: 180
    reorient_lift_m: 0.03
    waypoints:
      - {position: [-0.008, -0.001, 0.47], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [-0.008, -0.001, 0.276], approach: [0, 0, -1], finger3: [0, 1, 0]}
