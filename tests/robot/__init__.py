"""Tests of the robot models, IK and collision checks."""
