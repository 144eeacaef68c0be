"""Launch the DAC controller against the simulated or the real Baxter (ROS 2 Jazzy install; launch is not on PyPI).

    ros2 launch baxter_dac baxter_dac.launch.py                       # sim, real time, 100 Hz, paper scenario
    ros2 launch baxter_dac baxter_dac.launch.py robot:=real record:=true
    ros2 launch baxter_dac baxter_dac.launch.py mode:=lockstep rate:=1000 params_file:=/path/scenario.yaml

Arguments (``ros2 launch baxter_dac baxter_dac.launch.py --show-args``):
  robot            sim | real: with ``real`` only the controller (and recorder, ghost) start; the robot,
                   its bridge (with robot_state_publisher: /tf) and /robot_description come from baxter_bridge
  mode             realtime | lockstep (sim only; lockstep: the sim advances one period per command)
  rate             control rate [Hz] (control_rate_hz)
  params_file      scenario or parameter file (name in the package's config/ or a path)
  record           true | false: record to MCAP (output)
  output           the MCAP file of the recorder
  state_publisher  python | ros: the reference ghost's publisher, this package's or robot_state_publisher
  trajectory       true | false: publish the scenario's motion (off: send your own trajectory or goal)
  live_view        true | false: serve the topics to Foxglove on ws://127.0.0.1:8765 (the live_view node)
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from baxter_model.description import robot_description
from launch import LaunchDescription

ARGUMENTS = {
    "robot": ("sim", "sim | real"),
    "mode": ("realtime", "realtime | lockstep (sim only)"),
    "rate": ("100.0", "control rate [Hz]"),
    "params_file": ("scenario_paper_dac.yaml", "scenario or parameter file (config/ name or path)"),
    "record": ("false", "record the run to MCAP"),
    "output": ("run.mcap", "MCAP file of the recorder"),
    "state_publisher": ("python", "python | ros: publisher of the reference ghost's /tf"),
    "trajectory": ("true", "publish the scenario's motion"),
    "live_view": ("false", "serve the topics to Foxglove on ws://127.0.0.1:8765 (foxglove-sdk; no foxglove_bridge)"),
}


def _nodes(context: object) -> list:
    """The nodes for the resolved arguments."""
    arg = {k: LaunchConfiguration(k).perform(context) for k in ARGUMENTS}
    for key, allowed in (("robot", ("sim", "real")), ("mode", ("realtime", "lockstep")),
                         ("state_publisher", ("python", "ros")), ("record", ("true", "false")),
                         ("trajectory", ("true", "false")), ("live_view", ("true", "false"))):
        if arg[key] not in allowed:
            raise RuntimeError(f"{key}:={arg[key]}: expected one of {list(allowed)}")
    cfg = os.path.join(get_package_share_directory("baxter_dac"), "config")
    scenario = arg["params_file"] if os.path.isabs(arg["params_file"]) else os.path.join(cfg, arg["params_file"])
    sim = arg["robot"] == "sim"
    lockstep = sim and arg["mode"] == "lockstep"
    common = {"control_rate_hz": float(arg["rate"]), "use_sim_time": sim}
    nodes = []
    if sim:
        nodes.append(Node(package="baxter_dac", executable="sim", name="baxter_sim", output="screen",
                          parameters=[scenario, {"control_rate_hz": float(arg["rate"]),
                                                 "timing_mode": arg["mode"]}]))
        # the robot's /robot_description and /tf, as baxter_bridge's robot_state_publisher gives them
        nodes.append(Node(package="baxter_dac", executable="state_publisher", name="baxter_state_publisher"))
    nodes.append(Node(package="baxter_dac", executable="controller", name="baxter_dac_controller", output="screen",
                      parameters=[scenario, common, {"trigger": "on_state" if lockstep else "timer",
                                                     "robot.enable_on_start": True}]))
    if arg["trajectory"] == "true":
        nodes.append(Node(package="baxter_dac", executable="trajectory", name="baxter_dac_trajectory",
                          parameters=[scenario, {"use_sim_time": sim}]))
    if arg["record"] == "true":
        nodes.append(Node(package="baxter_dac", executable="recorder", name="baxter_dac_recorder",
                          parameters=[{"output": arg["output"], "use_sim_time": sim}]))
    if arg["live_view"] == "true":
        nodes.append(Node(package="baxter_dac", executable="live_view", name="baxter_dac_live_view"))
    if arg["state_publisher"] == "python":
        nodes.append(Node(package="baxter_dac", executable="state_publisher",
                          name="baxter_dac_reference_state_publisher",
                          parameters=[{"frame_prefix": "reference/", "joint_states_topic": "/baxter_dac/reference",
                                       "publish_description": False, "attach_to": "base",
                                       "fill_missing_joints": True}]))
    else:  # the real robot_state_publisher (and tf2_ros's static publisher to attach the ghost)
        nodes.append(Node(package="robot_state_publisher", executable="robot_state_publisher",
                          name="reference_state_publisher", namespace="reference",
                          parameters=[{"robot_description": robot_description("package"),
                                       "frame_prefix": "reference/"}],
                          remappings=[("joint_states", "/baxter_dac/reference")]))
        nodes.append(Node(package="tf2_ros", executable="static_transform_publisher", name="reference_attach",
                          arguments=["--frame-id", "base", "--child-frame-id", "reference/base"]))
    return nodes


def generate_launch_description() -> LaunchDescription:
    """The arguments, then the nodes they select."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, (default, text) in ARGUMENTS.items()),
        OpaqueFunction(function=_nodes),
    ])
