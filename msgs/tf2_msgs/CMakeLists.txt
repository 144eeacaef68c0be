# Subset of tf2_msgs: the messages of /tf and /tf_static (TFMessage) and TF2Error.
# Source: ros2/geometry2, branch jazzy (tf2_msgs 0.36.4), tf2_msgs/msg/TFMessage.msg and msg/TF2Error.msg,
# field for field (same RIHS01 type hashes, tested in test/test_msgs.py). Built by scripts/build_msgs.sh
# into the project venv only, where tf2_msgs is not on PyPI; COLCON_IGNORE keeps it out of colcon
# workspaces (on a Jazzy install: apt ros-jazzy-tf2-msgs).
cmake_minimum_required(VERSION 3.16)
project(tf2_msgs C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
