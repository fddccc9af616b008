# The validated trajectories of `queries` timed for a robot to execute (TOPP-RA, within the
# URDF's joint velocity limits and motion.acceleration_rad_s2; grasps and releases at
# motion.gripper_speed_m_s), checked by the validator every motion.timing_dt_s, and stored as
# data/processed/execution/<robot>/<object>/{execution,timed}.parquet.
name: execution
table_dt_s: 0.1  # the stored samples' step (s), besides every line's and event's end
