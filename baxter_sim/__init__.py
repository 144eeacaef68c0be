"""baxter_sim: the simulated Baxter right arm (MuJoCo physics, the robot's behaviours, its ROS node)."""
