# `dvc repro` rebuilds every stage on the default dataset. Each cmd is the command a user types.
# deps list the stage's own code, the core packages it uses and the conf/ files it composes
# (DVC cannot see Hydra composition). The object/robot lists come from conf/config.yaml.
vars:
  - conf/config.yaml:dataset

stages:
  mesh:
    matrix:
      object: ${dataset.objects}
    cmd: python -m pipeline stage=mesh object=${item.object}
    deps:
      - data/raw/objects/${item.object}.stl
      - pipeline/stages/mesh.py
      - pipeline/stages/common.py
      - pipeline/geometry/mesh.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/mesh.yaml
      - conf/object/${item.object}.yaml
    outs:
      - data/processed/mesh/${item.object}
