name: box
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.4
goal: {wrt: grasp, tolerance: {x: 0.05, y: 0.003, theta_deg: 3}}
wrts:
  - name: grasp
    kind: goal
    waypoints:
      - {position: [0, 0, 0.3], approach: [0, 0, -1], finger3: [0, 1, 0]}
  - name: turn
    kind: reorient
    reorient_deg: 90
    reorient_lift_m: 0.05
    waypoints:
      - {position: [0, 0, 0.3], approach: [0, 0, -1], finger3: [1, 0, 0]}
