name: box
mesh: mesh.obj
convex_parts: convex_parts.obj
mass_kg: 0.4
center_of_mass: [0, 0, 0.05]
symmetric: false
goal: {wrt: grasp, tolerance: {x: 0.05, y: 0.003, theta_deg: 3}}
wrts:
  - &w {name: grasp, kind: goal, cost: 1, spread_deg: 0, preshape_flex_deg: 10,
        waypoints: [{position: [0, 0, 0.3], approach: [0, 0, -1], finger3: [0, 1, 0]}]}
  - {<<: *w, name: other}
