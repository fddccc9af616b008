# The robot's collision filter (disabled_pairs.txt), made as MoveIt's setup assistant makes it:
# adjacent links, links always / never in collision over random configurations, the SRDF's
# pairs (robot.srdf). Written to robot.disabled_pairs, else data/raw/robots/<name>/.
name: robot_setup
n_samples: 10000  # random configurations (uniform in the joint limits, seeded by `seed`)
always_fraction: 0.95  # a pair colliding in at least this fraction of them is disabled
