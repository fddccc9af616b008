# A shelf board over the far strip of the table, 25 cm up: an object under it is reached from the
# side, and nothing is lifted into it.
name: shelf
table: {}
obstacles:
  - {name: board, shape: box, size_m: [0.1, 0.9, 0.01], xyz: [0.15, 0.0, 0.25]}
