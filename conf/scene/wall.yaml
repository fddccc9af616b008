# A wall across the table's right end: the right arm cannot reach past it to the far right.
name: wall
table: {}
obstacles:
  - {name: wall, shape: box, size_m: [0.4, 0.01, 0.35], xyz: [0.0, -0.2, 0.175]}
