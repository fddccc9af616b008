# A PNG of the robot at home with its table, drawn from the collision model.
name: show_robot
