<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>baxter_dac</name>
  <version>0.1.0</version>
  <description>Model-free decentralized adaptive control (DAC) of the Baxter right arm in joint-torque mode, with a MuJoCo simulator on the Baxter ROS interface, MCAP recording and baselines.</description>
  <maintainer email="dev@baxter-dac.example.com">baxter_dac developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>domain_coordinator</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>baxter_core_msgs</exec_depend>
  <exec_depend>baxter_dac_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosdep keys checked in ros/rosdistro (rosdep/python.yaml, jazzy/distribution.yaml @ 8468e88):
       pinocchio and control_msgs are Jazzy ROS packages; MuJoCo, mcap_ros2 and rosbags are pip keys.
       mcap (pulled in by mcap-ros2-support) and example-robot-data have no rosdep key: pip in the
       venv (see the README, "On a ROS 2 Jazzy install"). The tuner's and the bench cluster's optuna, dask
       (distributed) and tqdm are optional (baxter-dac tune, bench with a scheduler), pip in the venv as well.
       test/test_package_xml.py checks every run-time import against this list. -->
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>python3-mujoco-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
