# Author the project's robot URDFs (nextage, hrp2kai, hrp5p) -> robot.urdf (data/raw/robots/<name>/).
name: make_robots
