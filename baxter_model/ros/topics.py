"""Topic names and QoS profiles shared by the nodes, the runner and the recorder."""

from __future__ import annotations

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# The real robot's interface (Rethink baxter_interface / Baxter ROS 2 bridge).
JOINT_STATES = "/robot/joint_states"
JOINT_COMMAND = "/robot/limb/right/joint_command"
SUPPRESS_GRAVITY = "/robot/limb/right/suppress_gravity_compensation"
ENABLE = "/robot/set_super_enable"  # std_msgs/Bool (baxter_interface's RobotEnable)
ROBOT_STATE = "/robot/state"  # baxter_core_msgs/AssemblyState
ROBOT_DESCRIPTION = "/robot_description"  # std_msgs/String, transient local: the whole robot
SIM_DESCRIPTION = "/sim/robot_description"  # std_msgs/String, transient local: the model the sim simulates
TF = "/tf"  # tf2_msgs/TFMessage
TF_STATIC = "/tf_static"  # tf2_msgs/TFMessage, transient local
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray
COMMAND_TIMEOUT = "/robot/limb/right/joint_command_timeout"
SPEED_RATIO = "/robot/limb/right/set_speed_ratio"  # std_msgs/Float64, 0–1: position-mode speed (Rethink SDK)
RESET = "/robot/set_super_reset"  # std_msgs/Empty (baxter_interface robot_enable.py: RobotEnable.reset)
STOP = "/robot/set_super_stop"  # std_msgs/Empty (RobotEnable.stop)
SUPPRESS_CUFF = "/robot/limb/right/suppress_cuff_interaction"  # std_msgs/Empty (baxter_examples joint_torque_springs)
JOINT_STATE_RATE = "/robot/joint_state_publish_rate"  # std_msgs/UInt16 [Hz] (baxter_examples joint_velocity_wobbler)
#: The robot's default joint-state rate [Hz] (what baxter_examples restore on exit: "100Hz default joint state rate").
ROBOT_DEFAULT_STATE_RATE_HZ = 100
#: The robot's default command timeout [s] (baxter_interface limb.py: exit_control_mode(timeout=0.2)).
ROBOT_DEFAULT_COMMAND_TIMEOUT_S = 0.2
# Test hooks of the simulated robot only (the real robot has a physical button and cuff).
SIM_ESTOP = "/sim/estop"  # std_msgs/Bool: true presses the e-stop, false releases it
SIM_CUFF = "/sim/cuff"  # std_msgs/Bool: a hand on the cuff (zero-g unless suppressed)
SIM_ERROR = "/sim/error"  # std_msgs/Bool: the robot reports an error
# This package's own topics.
TRAJECTORY = "/baxter_dac/trajectory"
CONTROL_STEP = "/baxter_dac/control_step"  # baxter_dac_msgs/ControlStep: one per (decimated) control period
REFERENCE = "/baxter_dac/reference"  # sensor_msgs/JointState of the reference at diagnostics.reference_rate_hz
# Recordings made before ControlStep (read by report, replay and the bench, no longer published):
TRACKING_ERROR = "/baxter_dac/tracking_error"  # sensor_msgs/JointState: e, ė, τ_cmd
ADAPTIVE_SIGNALS = "/baxter_dac/adaptive_signals"  # std_msgs/Float64MultiArray 5×7: f, k1, k2, z1, z2
STEP_TIME = "/baxter_dac/step_time_us"  # std_msgs/Float64 [µs]
SUPERVISOR = "/baxter_dac/supervisor"
TRUE_JOINT_STATES = "/sim/true_joint_states"
CLOCK = "/clock"

#: Sensor/command streams: reliable, keep the last few (lockstep must not lose a command).
STREAM_QOS = QoSProfile(depth=50, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
#: Publishers of the recorded streams (states, commands, the controller's signals, /clock): the same, but with a
#: writer history of 5000 samples. A reliable KEEP_LAST writer drops a sample that a slow reader has not yet
#: acknowledged once its history is full; lockstep runs several times faster than real time with nothing waiting
#: for the recorder, and a history of 50 (0.1 s of a lockstep run) lost 10-state blocks of the demo's recording.
#: The writer history only buffers: each reader still keeps only its own depth (the controller's newest state).
STREAM_PUB_QOS = QoSProfile(depth=5000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.VOLATILE)
#: The controller's joint-state subscription (timer mode): each callback takes the queue empty and the newest
#: valid state wins, so a backlog is never answered late; the depth is what a flood of other messages cannot
#: push the robot's states out of between two executor wakes (5 kHz: 5 per ms).
STATE_QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
#: The controller's joint-state subscription with ``trigger: on_state``: each state is a period to answer, but a
#: backlog is bounded to 2 periods (a depth of 50 let an overloaded 1 kHz controller answer every state 50 ms
#: late for the rest of the run); lockstep has one state in flight, so nothing is lost there.
ON_STATE_QOS = QoSProfile(depth=2, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
#: Trajectories are latched: a controller started later still gets the last one.
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: A reader of /clock that only wants the newest time (the controller's, see ``ControllerNode._now``). Reliable:
#: rclpy's own /clock reader is best effort, and a sample dropped under load is never repaired, so its clock
#: stays behind until the next one arrives. A best-effort /clock publisher does not match it (the node then
#: uses rclpy's clock).
CLOCK_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
#: Listeners that must not lose a sample (recorder, runner): deep reliable queue.
RECORD_QOS = QoSProfile(depth=10000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)

#: Event callbacks for internal streams: none. rclpy's defaults (an incompatible-QoS and an incompatible-type
#: warning) put two handlers per publisher and subscription into every wait set the executor builds; with ~15
#: entities per node they were most of an executor iteration at 1 kHz (profile of the controller: 26 handlers
#: re-added per wait). The robot interface (joint states, joint commands, trajectories) keeps the defaults:
#: a QoS mismatch with the robot or the bridge is worth its warning.
QUIET_PUB = PublisherEventCallbacks(use_default_callbacks=False)
QUIET_SUB = SubscriptionEventCallbacks(use_default_callbacks=False)
