# A few boxes standing on the table (table frame: x forward, y left, z up from the top's centre).
name: clutter
table: {}
obstacles:
  - {name: box_a, shape: box, size_m: [0.06, 0.06, 0.10], xyz: [0.10, 0.22, 0.05]}
  - {name: box_b, shape: box, size_m: [0.05, 0.08, 0.08], xyz: [-0.10, -0.25, 0.04], rpy: [0, 0, 0.4]}
  - {name: can, shape: cylinder, radius_m: 0.03, length_m: 0.12, xyz: [0.12, -0.08, 0.06]}
