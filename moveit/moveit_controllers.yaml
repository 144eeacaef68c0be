# MoveIt 2's simple controller manager for the baxter_dac controller's action server
# (/baxter_dac_controller/follow_joint_trajectory, control_msgs/action/FollowJointTrajectory).
# Layout as in moveit/moveit_resources (ros2 branch), panda_moveit_config/config/moveit_controllers.yaml.
# Use it as the moveit_controllers.yaml of a Baxter MoveIt config (e.g. MoveItConfigsBuilder(...)
# .trajectory_execution(file_path=".../share/baxter_dac/moveit/moveit_controllers.yaml")).
moveit_controller_manager: moveit_simple_controller_manager/MoveItSimpleControllerManager

moveit_simple_controller_manager:
  controller_names:
    - baxter_dac_controller
  baxter_dac_controller:
    type: FollowJointTrajectory
    action_ns: follow_joint_trajectory
    default: true
    joints:
      - right_s0
      - right_s1
      - right_e0
      - right_e1
      - right_w0
      - right_w1
      - right_w2

trajectory_execution:
  allowed_execution_duration_scaling: 1.2
  allowed_goal_duration_margin: 0.5
  allowed_start_tolerance: 0.01
  execution_duration_monitoring: true
