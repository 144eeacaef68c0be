"""Parameters of the simulated robot: physics, model, friction, payload, noise, the node's timing.

Declared once here (:class:`~baxter_model.paramspec.ParamSpec`); ``baxter_dac.params`` adds them to the
scenario's table. ``control_rate_hz`` and ``controller.torque_limits`` are read by the robot and the
controller alike, so they are declared here, at the lower of the two layers.
"""

from __future__ import annotations

from baxter_model.paramspec import ParamSpec, per_joint

#: [s] allowed command timeouts of the sim, as parameter and as ``joint_command_timeout`` message alike.
COMMAND_TIMEOUT_RANGE_S = (1e-3, 60.0)


CONTROL_RATE = ParamSpec("control_rate_hz", "float", 100.0, "Hz", "control (and joint-state) rate", 1.0, 5000.0,
              read_only=True)

TORQUE_LIMITS_PARAM = per_joint("controller.torque_limits", [50, 50, 50, 50, 15, 15, 15], "N·m",
        "output clamp per joint (Baxter: 50 joints 1-4, 15 joints 5-7)", lo=1e-6, hi=50.0)

MODEL_PARAMS = [
    ParamSpec("model.urdf_path", "str", "", "", "Baxter URDF ('' = example-robot-data's baxter.urdf)",
              read_only=True),
    ParamSpec("model.finger_inertia", "str", "urdf", "",
              "gripper finger inertias: 'urdf' (as shipped, unphysical) or 'box' (from mass and geometry)",
              choices=("urdf", "box"), read_only=True),
    per_joint("model.armature", [0.01] * 7, "kg·m²", "rotor inertia added to each joint", hi=10.0),
    ParamSpec("model.urdf_damping", "bool", False, "", "apply the URDF's joint damping (0.7 N·m·s/rad)",
              read_only=True),
]

SIM_PARAMS = [
    ParamSpec("physics_dt_s", "float", 0.001, "s", "physics step", 1e-5, 0.01, read_only=True),
    per_joint("friction.c1", [1.0, 1.0, 0.8, 0.8, 0.3, 0.3, 0.2], "N·m",
        "Coulomb friction magnitude per joint, eq. 2 (our assumption, not from the paper); at most the strongest "
        "motor's 100 N·m (1e9 made the physics diverge)", hi=100.0),
    ParamSpec("friction.c2", "float", 50.0, "s/rad", "tanh smoothing of eq. 2: F = -c1·tanh(c2·q̇)", 0.0, 1e6),
    ParamSpec("gravity_compensation", "bool", True, "",
              "the robot adds g(q) of its own model to torque commands (suppressible)"),
    per_joint("motor_limits", [50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0], "N·m",
        "clamp of the simulated motor's total torque (command + gravity compensation); S1 100 N·m as in "
        "Rethink's baxter_simulator, whose S1 has no gravity spring (baxter_common PR #45)", 0.0, 1000.0),
    ParamSpec("payload.mass_kg", "float", 0.0, "kg", "end-effector payload the controller does not know", 0.0,
              20.0),
    ParamSpec("payload.change_time_s", "float", -1.0, "s",
              "time at which the payload changes to payload.mass_after_kg (< 0: never)", None, None),
    ParamSpec("payload.mass_after_kg", "float", 0.0, "kg", "payload after payload.change_time_s", 0.0, 20.0),
    ParamSpec("noise.q_std_rad", "float", 0.0, "rad", "std of white noise on measured q", 0.0, 1.0),
    ParamSpec("noise.qd_std_rad_s", "float", 0.0, "rad/s", "std of white noise on measured q̇", 0.0, 10.0),
    ParamSpec("seed", "int", 0, "", "random seed (noise)", 0, 2**31 - 1),
    ParamSpec("bridge_safe_cmd", "bool", False, "",
              "execute TORQUE_MODE and RAW_POSITION_MODE commands as VELOCITY_MODE with the same values, as "
              "baxter_bridge built with its default SAFE_CMD does (to reproduce that failure)", read_only=True),
    *MODEL_PARAMS,
]

SIM_NODE_PARAMS = [
    ParamSpec("timing_mode", "str", "realtime", "",
              "'realtime': paced by the wall clock; 'lockstep': one control period per received command",
              choices=("realtime", "lockstep"), read_only=True),
    ParamSpec("joint_state_rate_hz", "float", 100.0, "Hz", "joint state publishing rate (realtime mode)", 1.0, 1000.0,
              read_only=True),
    ParamSpec("command_timeout_s", "float", 0.2, "s",
              "leave torque mode and hold position after this long without a command (realtime mode)",
              *COMMAND_TIMEOUT_RANGE_S),
    per_joint("initial_positions", [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0], "rad", "start posture of the arm", lo=None),
    ParamSpec("publish_ground_truth", "bool", True, "", "also publish noise-free states on /sim/true_joint_states"),
]


#: Every parameter the simulated robot reads, by name.
SIM_SPECS = {p.name: p for p in [CONTROL_RATE, TORQUE_LIMITS_PARAM, *SIM_PARAMS]}
