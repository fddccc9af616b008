# Generate the paper's five objects as parametric CSG solids -> data/raw/objects/<name>.stl (mm).
name: make_objects
overwrite: true
