# Your own mesh: python -m pipeline stage=mesh object=custom object.path=/some/part.stl object.units=mm
# (STL, OBJ, PLY or GLB; any format trimesh reads). Set object.name to keep outputs apart.
name: custom
path: ???
units: mm
density_kg_m3: 1000.0
mu: 0.5
