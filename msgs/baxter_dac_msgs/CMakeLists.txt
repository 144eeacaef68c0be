# baxter_dac_msgs: the interfaces of baxter_dac itself (one diagnostic message per control period).
# Built into the project venv by scripts/build_msgs.sh; on a ROS install, build it with colcon like any
# interface package (docs/installation.md).
cmake_minimum_required(VERSION 3.16)
project(baxter_dac_msgs C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ControlStep.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
