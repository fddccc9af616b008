# The cell as the robot's config describes it: its table, no obstacles (the offline stages'
# world). Scenes: conf/scene/<name>.yaml, schema pipeline/config.py SceneConfig; obstacle poses
# in the table frame (the table top's centre, z up) unless `frame: world`.
name: empty
table: {}
obstacles: []
