# A cordless drill. Every field is explained in docs/objects.md. In brief: lengths in
# metres, angles in degrees, vectors in the object frame (z up, resting on z = 0, origin at
# the footprint's centre). A waypoint is a hand pose: `position` is the centre of the palm's
# front face, `approach` the hand's +z (out of the palm), `finger3` its +y (toward finger
# 3). Nominal hand numbers used below (data/hands/bh280.xml, straight fingers at zero
# flexion): the knuckles stand 0.021 in front of the palm face, the flex axes 0.033; the
# padded inner faces of opposed fingers are 0.074 apart; the fingertips reach 0.159.
#
# Parts (scripts/make_primitive_objects.py): battery pack x [-0.05, 0.05], y [-0.04, 0.04],
# z [0, 0.08]; handle: cylinder r 0.02 about the z axis, z [0.08, 0.20]; barrel: cylinder
# r 0.03 along x at z = 0.22, x [-0.05, 0.13]; chuck: cylinder r 0.022, x [0.13, 0.18];
# trigger: box x [0.015, 0.032], y [-0.007, 0.007], z [0.148, 0.172].
name: power_drill
description: >-
  A cordless drill standing on its battery pack with the barrel toward +x: 0.23 m long,
  0.08 m wide, 0.25 m tall, 1.3 kg. The goal grasps the nearly cylindrical handle with a
  finger on the trigger, which says little about theta.
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 1.3
friction: 0.8
symmetric: false
# No center_of_mass: uniform density, as the paper assumes and as the simulator's scene
# builds the object (mass shared among the convex parts by volume), puts it at the mesh's
# volume centroid, (0.0233, 0, 0.127).
goal:
  wrt: grasp
  # Measured (docs/objects.md, "How the goal regions were measured"): inside 8 mm and
  # 10 deg the handle was lifted every time and finger 2's medial pad pressed the trigger's
  # front face (the force within 30 deg of -x) in 199 of 200; at 1 cm and 14 deg, 56 of 60.
  # Beyond ~1 cm toward fingers 1 and 2 the trigger meets their fingertips at the mouth of
  # the hand; beyond ~15 deg the finger no longer presses the trigger from the front.
  # `tactex calibrate --seed 5`, which judges lifting and not the trigger, found a larger
  # lift region (9.6 mm, 12.8 mm, 30 deg: 199 of 200), so this trigger region stands.
  tolerance: {x: 0.008, y: 0.008, theta_deg: 10}
wrts:
  - name: grasp
    kind: goal
    description: >-
      Grasps the handle from behind with a finger over the trigger. The hand approaches the
      handle horizontally, turned 48 deg from the drill's +x toward its -y side, so that it
      stays in the arm's reach for headings from about -65 to +150 deg (the arm stands on
      the -y side), with the palm centre at z = 0.135: between the battery (top 0.08) and
      the barrel (bottom 0.19) with 1 cm to spare on each. Hand x points down, so fingers 1
      and 2 (spread 0) lie on the handle's front-right (+x, -y) side at z = 0.11 and 0.16
      and finger 3 on its back-left side at z = 0.135. The hand stops with its knuckles
      5 mm behind the handle (handle axis 0.046 in front of the palm, and 3 mm toward
      finger 3 of the palm's centre line, which centres the range of sideways errors that
      lift: the trigger sticks out toward fingers 1 and 2); the fingers close around the
      handle and finger 2's medial pad presses the trigger (z 0.148 to 0.172) from the
      front. The squeeze turns the drill in the hand until the trigger sits under that pad,
      which is why the grasp tolerates 10 deg.
    cost: 1.0
    spread_deg: 0
    preshape_flex_deg: 0
    waypoints:
      # Approach: palm 0.27 from the handle's axis along the approach (0.669, 0.743, 0).
      - {position: [-0.1784, -0.2027, 0.135], approach: [0.6691, 0.7431, 0], finger3: [-0.7431, 0.6691, 0]}
      - {position: [-0.0286, -0.0362, 0.135], approach: [0.6691, 0.7431, 0], finger3: [-0.7431, 0.6691, 0]}
  - name: info1
    kind: info
    description: >-
      Informs all three axes (the paper's information WRT 1), theta least. The hand comes
      from the -y side at barrel height (approach +y, palm centre x = 0.175, z = 0.22)
      with finger 3 toward +x and the fingers spread 90 deg: finger 3 passes in front of
      the chuck's front face (x = 0.18; its pad 3 cm beyond) and fingers 1 and 2 pass
      above and below the chuck (z = 0.295 and 0.145). The move stops with the palm 0.12
      from the chuck's axis, so the chuck lies between the distal links. Closing, finger 3
      meets the chuck's front face (x), fingers 1 and 2 meet the chuck's top and bottom
      where its axis is (y), and the front face's normal gives theta. Stopping there keeps
      the unsensed knuckles 8 cm from the chuck, so y errors of several centimetres toward
      the robot are met by the padded fingers first. Measured: all three fingers touch the
      chuck for x errors of +/-1 cm, y errors of +/-2 cm and theta errors of +/-10 deg;
      aimed 2 cm or more beyond the chuck (+x), fingers 1 and 2 pass in front of its face
      and close on nothing, and only finger 3 meets the face. Aimed 4 cm or more too far
      toward +y, the chuck sits near the knuckles and the closing fingers shove the drill
      by 5 to 20 mm. info2 funnels it.
    cost: 1.0
    spread_deg: 90
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.175, -0.25, 0.22], approach: [0, 1, 0], finger3: [1, 0, 0]}
      - {position: [0.175, -0.12, 0.22], approach: [0, 1, 0], finger3: [1, 0, 0]}
  - name: info2
    kind: info
    description: >-
      Informs y, and theta less, and funnels info1 (the paper's information WRT 2): a
      fingertip poke on the battery pack's -y side face (y = -0.04), the face toward the
      robot. The hand moves along +y with the fingers spread 180 deg, side by side on the
      hand's +y side, and finger 3 pointing down (hand +y = -z, palm centre z = 0.08), so the
      three fingertips come at the face in a row at x = -0.025, 0, +0.025 and z ~0.03. The
      move ends with the tips 1 cm past the face. The first tip to touch stops the arm: its
      place and normal on the flat face pin y; which tip it is and the normal say something
      of theta; the face says nothing about x.
    cost: 1.0
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.0, -0.25, 0.08], approach: [0, 1, 0], finger3: [0, 0, -1]}
      - {position: [0.0, -0.189, 0.08], approach: [0, 1, 0], finger3: [0, 0, -1]}
  - name: sweep
    kind: info
    description: >-
      Sweep away from the robot for a first contact when the pose is very uncertain. The
      hand points down with the fingers spread 180 deg, side by side on the hand's +y side,
      which faces -y, so their padded inner faces and fingertips lead as the hand moves
      along +y over the barrel's middle (x = 0.06). The palm passes 3.5 cm above the drill's
      top while the fingers hang through the barrel and the top of the handle (down to
      z ~0.13). The sweep runs from y = -0.30 to +0.25: wide enough for a drill turned by
      90 deg, whose barrel then reaches 0.18 along y.
    cost: 1.5
    spread_deg: 180
    preshape_flex_deg: 0
    waypoints:
      - {position: [0.06, -0.30, 0.285], approach: [0, 0, -1], finger3: [0, -1, 0]}
      - {position: [0.06, 0.25, 0.285], approach: [0, 0, -1], finger3: [0, -1, 0]}
  - name: reorient
    kind: reorient
    description: >-
      Turns the drill by 180 deg about its centre of mass, for when the handle faces away
      from the arm and the goal is out of reach: one half turn brings any such heading back
      into reach. A top-down grasp of the barrel above the centre of mass (x = 0.023):
      fingers 1 and 2 (spread 12 deg, which keeps the pinch from slipping) on the barrel's
      -y side beside the handle, finger 3 on its +y side. The hand stops with its knuckles
      just above the barrel's top (z = 0.25); the fingers close around the barrel and their
      tips meet the handle below it, which keeps the drill from swinging. Then the hand
      lifts 3 cm, turns 180 deg about the vertical through the centre of mass, lowers and
      lets go. Measured at six handle-away poses: the drill ends within 6 deg of the half
      turn, up to ~8 cm from the nominal place (it rolls in the hand while carried), and the
      goal then lifted it each time.
    cost: 2.0
    spread_deg: 12
    preshape_flex_deg: 0
    reorient_deg: 180
    reorient_lift_m: 0.03
    waypoints:
      - {position: [0.023, 0.0, 0.47], approach: [0, 0, -1], finger3: [0, 1, 0]}
      - {position: [0.023, 0.0, 0.27], approach: [0, 0, -1], finger3: [0, 1, 0]}
