"""One declaration per parameter: name, type, default, unit, range, description.

The same :class:`ParamSpec` tables serve the ROS nodes (declared with a
``ParameterDescriptor`` by :func:`baxter_model.ros.params.declare`) and the
offline simulator (resolved from the same ``config/*.yaml`` ROS parameter
files by :func:`resolve`). Per-joint arrays are checked for length 7.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from baxter_dac.controllers import defaults as D
from baxter_dac.controllers.dac import BOUND_OFF, GAIN_NAMES, INITIAL_NAMES, TABLE2
from baxter_model.joints import N_JOINTS
from baxter_model.paramspec import ParamSpec, flatten, per_joint, read_param_file
from baxter_model.paramspec import defaults as _defaults
from baxter_model.paramspec import resolve as _resolve
from baxter_sim.params import (
    COMMAND_TIMEOUT_RANGE_S,
    CONTROL_RATE,
    SIM_NODE_PARAMS,
    SIM_PARAMS,
    TORQUE_LIMITS_PARAM,
)

#: Names of :data:`baxter_dac.pick_and_place.MOTIONS` (kept here: imports nothing heavy; tested to agree).
MOTION_NAMES = ("pick_place_wide", "pick_place_compact", "sweep_train", "heldout_reach", "heldout_weave")

#: Control laws of :func:`baxter_dac.assembly.make_controller` (kept here: imports nothing heavy).
#: ``ctc``: exact model with payload (oracle); ``ctc_model_error``: +20 % links, no payload;
#: ``ctc_nominal``: nominal model, no payload (with ``ctc.ki``: CTC with integral action).
CONTROLLER_TYPES = ("dac", "pid", "ctc", "ctc_model_error", "ctc_nominal", "tde", "acp")


# Units with r = p2·e + p3·ė in [rad/s] (e [rad], p2 [1/s], p3 [1]) and eq. 22/5: f [N·m];
# k1·e, k2·ė, z1·q̇_r, z2·q̈_r in [N·m].
_DAC_UNITS = {
    "p2": ("1/s", "weight of e in r = p2·e + p3·ė"),
    "p3": ("1", "weight of ė in r = p2·e + p3·ė"),
    "delta": ("N·m/rad", "δ: integral rate of the auxiliary signal f (eq. 22)"),
    "rho": ("N·m·s/rad", "ρ: proportional weight of f (eq. 22)"),
    "alpha1": ("N·m/rad³", "α1: integral rate of k1 (eq. 22)"),
    "beta1": ("N·m·s/rad³", "β1: proportional weight of k1 (eq. 22)"),
    "alpha2": ("N·m·s²/rad³", "α2: integral rate of k2 (eq. 22)"),
    "beta2": ("N·m·s³/rad³", "β2: proportional weight of k2 (eq. 22)"),
    "gamma1": ("N·m·s²/rad³", "γ1: integral rate of z1 (eq. 22)"),
    "lambda1": ("N·m·s³/rad³", "λ1: proportional weight of z1 (eq. 22)"),
    "gamma2": ("N·m·s⁴/rad³", "γ2: integral rate of z2 (eq. 22)"),
    "lambda2": ("N·m·s⁵/rad³", "λ2: proportional weight of z2 (eq. 22)"),
    "f0": ("N·m", "f(0): initial auxiliary signal"),
    "k1_0": ("N·m/rad", "k1(0): initial adaptive P gain"),
    "k2_0": ("N·m·s/rad", "k2(0): initial adaptive D gain"),
    "z1_0": ("N·m·s/rad", "z1(0): initial velocity feed-forward gain"),
    "z2_0": ("N·m·s²/rad", "z2(0): initial acceleration feed-forward gain"),
}

# Robustness of the adaptation (issue 11; not in the paper): off by default, so the default is the paper's law.
_OFF = f"{BOUND_OFF:g} or more = off"
_DAC_ROBUST = [
    *[per_joint(f"dac.sigma_{x}", [0.0] * N_JOINTS, "1/s",
          f"σ-modification of {x}: leakage rate of its integral, {x} relaxes to {x}(0) in 1/σ (0 = off)", hi=1e4)
      for x in ("f", "k1", "k2", "z1", "z2")],
    per_joint("dac.f_max", [BOUND_OFF] * N_JOINTS, "N·m", f"projection bound on |f| ({_OFF})", lo=1e-9),
    per_joint("dac.k1_max", [BOUND_OFF] * N_JOINTS, "N·m/rad", f"projection bound on |k1| ({_OFF})", lo=1e-9),
    per_joint("dac.k2_max", [BOUND_OFF] * N_JOINTS, "N·m·s/rad", f"projection bound on |k2| ({_OFF})", lo=1e-9),
    per_joint("dac.z1_max", [BOUND_OFF] * N_JOINTS, "N·m·s/rad", f"projection bound on |z1| ({_OFF})", lo=1e-9),
    per_joint("dac.z2_max", [BOUND_OFF] * N_JOINTS, "N·m·s²/rad", f"projection bound on |z2| ({_OFF})", lo=1e-9),
]

DAC_PARAMS = [
    per_joint(f"dac.{g}", getattr(TABLE2, g), *_DAC_UNITS[g], lo=0.0 if g in GAIN_NAMES else None)
    for g in GAIN_NAMES
] + [
    # Initial values act from the first period (signal = initial value + rate·integral): bounded to what a
    # joint can use, f(0) to the largest torque limit, the gains to 1e4 (k1 = 1e4 N·m/rad gives 50 N·m at 0.3°).
    per_joint(f"dac.{g}", getattr(TABLE2, g), *_DAC_UNITS[g], lo=-(50.0 if g == "f0" else 1e4),
        hi=50.0 if g == "f0" else 1e4)
    for g in INITIAL_NAMES
] + _DAC_ROBUST

_KP, _KI, _KD = TABLE2.equivalent_pid()
PID_PARAMS = [
    per_joint("pid.kp", _KP, "N·m/rad", "proportional gain (default: eq. 23 from Table 2)"),
    per_joint("pid.ki", _KI, "N·m/(rad·s)", "integral gain (default: eq. 23 from Table 2)"),
    per_joint("pid.kd", _KD, "N·m·s/rad", "derivative gain on ė (default: eq. 23 from Table 2)"),
    per_joint("pid.k_ff", [0.0] * 7, "N·m·s/rad", "velocity feed-forward gain on q̇_r"),
    per_joint("pid.i_clamp", [1e9] * 7, "N·m", "bound on |ki·∫e|", lo=1e-9),
    ParamSpec("pid.anti_windup", "str", "conditional_integration", "", "integral anti-windup",
              choices=("none", "conditional_integration"), read_only=True),
]

#: The supervisor of :class:`baxter_dac.loop.TrackingLoop` (the offline simulation and the node share them).
SUPERVISOR_PARAMS = [
    ParamSpec("supervisor.gap_s", "float", 0.1, "s",
              "no control step for this long (a stalled loop): HOLD, adaptation reset, re-entry", 1e-3, 10.0),
    ParamSpec("supervisor.future_tolerance_s", "float", 0.02, "s",
              "a joint state stamped further ahead of the clock is rejected (keep it below state_timeout_s: "
              "a source stamped ahead can shadow the real states at most this long)", 1e-4, 10.0),
    per_joint("supervisor.path_tolerance", [0.2] * 7, "rad", "HOLD when |q_r - q| exceeds it", lo=1e-4, hi=6.3),
    ParamSpec("supervisor.velocity_limit_factor", "float", 1.0, "",
              "HOLD when |q̇| exceeds this factor times the URDF velocity limit", 0.1, 10.0),
    ParamSpec("supervisor.min_step_rate_hz", "float", 60.0, "Hz",
              "HOLD when the law ran on fewer new states per second than this (at most 0.6 × the control rate) "
              "over supervisor.rate_window_s, and re-enter only when it does again; 0 turns it off", 0.0, 1e5),
    ParamSpec("supervisor.rate_window_s", "float", 0.5, "s", "window of supervisor.min_step_rate_hz", 0.05, 10.0),
    ParamSpec("supervisor.saturation_timeout_s", "float", 0.5, "s", "HOLD when a joint stays saturated this long",
              1e-3, 60.0),
    ParamSpec("supervisor.oscillation_swings", "int", 4, "",
              "HOLD when a joint's torque command reverses by supervisor.oscillation_swing_fraction of its limit "
              "this many times within supervisor.oscillation_window_s (a limit cycle); 0 turns it off, 1 is "
              "refused", 0, 1000),
    ParamSpec("supervisor.oscillation_window_s", "float", 0.1, "s", "window of supervisor.oscillation_swings",
              1e-3, 10.0),
    ParamSpec("supervisor.oscillation_swing_fraction", "float", 1.5, "",
              "a reversal of the torque command by this fraction of the joint's torque limit is one swing "
              "(1.5: from the limit to half of it on the other side)", 0.05, 2.0),
    per_joint("supervisor.torque_rate_limit", [100, 100, 100, 100, 30, 30, 30], "N·m/s",
        "bound on dτ/dt while RECOVERING (re-entry after HOLD)", lo=1e-3, hi=1e6),
    ParamSpec("supervisor.settle_time_s", "float", 1.0, "s", "shortest blend from the measured state onto the "
              "trajectory at re-entry", 1e-3, 60.0),
    ParamSpec("supervisor.blend_speed_fraction", "float", 0.25, "",
              "longer blends for longer distances: peak blend speed below this fraction of the velocity limit",
              1e-3, 1.0),
    ParamSpec("supervisor.blend_threshold_rad", "float", 0.01, "rad",
              "a new trajectory farther than this from the measured state is blended in", 0.0, 1.0),
    ParamSpec("supervisor.hold_time_s", "float", 0.5, "s", "shortest HOLD before a re-entry", 1e-3, 60.0),
    ParamSpec("supervisor.max_reentries", "int", 3, "",
              "re-entries after tracking faults per trajectory; then HOLD until a new trajectory", 0, 1000),
    ParamSpec("supervisor.max_start_delay_s", "float", 60.0, "s",
              "trajectories starting later than this are rejected", 1e-3, 86400.0),
    ParamSpec("supervisor.jump_tolerance_rad", "float", 0.05, "rad",
              "a state farther from the last accepted one than 2 × velocity limit × Δstamp plus this is a jump",
              1e-4, 6.3),
    ParamSpec("supervisor.jump_confirm_states", "int", 3, "",
              "consecutive agreeing states that turn a jump into a robot restart (HOLD where the arm now is); "
              "a lone jumped state is rejected", 1, 1000),
    ParamSpec("supervisor.check_torque_execution", "bool", True, "",
              "HOLD when the arm responds to the torque commands as a velocity-mode robot would (baxter_bridge "
              "built with SAFE_CMD) or not at all; held until a new trajectory", read_only=True),
    ParamSpec("supervisor.max_trajectory_points", "int", 1000, "", "trajectories with more points are rejected "
              "(counted in the serialized message, before it is decoded)", 1, 1_000_000),
    ParamSpec("supervisor.max_gain_change", "float", 2.0, "",
              "a run-time gain change by more than this factor (or 1/factor) per set is refused", 1.0, 1000.0),
    ParamSpec("supervisor.gain_change_interval_s", "float", 1.0, "s",
              "a run-time gain change sooner than this after the last one is refused (no ramp of sets)", 0.0, 3600.0),
]

# Defaults of the model-based baselines: baxter_dac.controllers.defaults (shared with the laws).
TDE_PARAMS = [
    per_joint("tde.kp", [D.TDE_KP] * 7, "1/s²", f"TDE error-dynamics K_P (ωn² with ωn = {D.TDE_OMEGA_N:g} rad/s)"),
    per_joint("tde.kd", [D.TDE_KD] * 7, "1/s", "TDE error-dynamics K_D (2ωn)"),
    ParamSpec("tde.mbar_scale", "float", D.MBAR_SCALE, "", "TDE M̄ = scale·diag(M(q0))", 1e-3, 10.0),
]
CTC_PARAMS = [
    per_joint("ctc.kp", [D.CTC_KP] * 7, "1/s²", f"CTC acceleration-level K_P (ωn² with ωn = {D.CTC_OMEGA_N:g} rad/s)"),
    per_joint("ctc.kd", [D.CTC_KD] * 7, "1/s", "CTC acceleration-level K_D (2ωn)"),
    per_joint("ctc.ki", [0.0] * 7, "1/s³", "CTC acceleration-level K_I (0: no integral action)"),
]

CONTROLLER_PARAMS = [
    ParamSpec("controller.type", "str", "dac", "", "control law", choices=CONTROLLER_TYPES),
    CONTROL_RATE,
    ParamSpec("controller.anti_windup", "bool", True, "", "freeze DAC integrals of a saturated joint"),
    TORQUE_LIMITS_PARAM,
    *DAC_PARAMS,
    *PID_PARAMS,
    *SUPERVISOR_PARAMS,
    *TDE_PARAMS,
    *CTC_PARAMS,
]

SCENARIO_PARAMS = [
    ParamSpec("scenario.name", "str", "paper_dac", "", "scenario name"),
    ParamSpec("scenario.description", "str", "", "", "what the scenario tests"),
    ParamSpec("trajectory.file", "str", "", "",
              "JointTrajectory-shaped YAML ('' = the named trajectory.motion; relative to the scenario file)"),
    ParamSpec("trajectory.motion", "str", "pick_place_wide", "",
              "named reference motion (baxter_dac.pick_and_place.MOTIONS) when trajectory.file is ''",
              choices=MOTION_NAMES),
    ParamSpec("trajectory.amplitude", "float", 1.0, "", "scale of the motion about its start", 0.0, 5.0),
    ParamSpec("trajectory.time_scale", "float", 1.0, "", "speed-up factor of the trajectory", 0.05, 20.0),
    ParamSpec("duration_s", "float", 0.0, "s", "episode length (0 = trajectory end)", 0.0, 3600.0),
    ParamSpec("command_delay_s", "float", 0.0, "s",
              "offline: each command takes effect this long after its sample (whole physics steps; longer than a "
              "period, the commands queue), as the transport delay of a real-time loop (1–2 ms measured here); "
              "0 = lockstep", 0.0, 1.0),
    ParamSpec("state_rate_hz", "float", 0.0, "Hz",
              "offline: rate at which joint states reach the loop (a divisor of control_rate_hz; 0 = every "
              "control period), e.g. 100 at 1 kHz, the real robot's default state rate", 0.0, 5000.0),
    ParamSpec("gains_file", "str", "dac_table2.yaml", "",
              "parameter file layered under this one (relative to the scenario file or config/)"),
]

#: Parameters of the ROS nodes only (topics, timing); not part of a scenario's physics.
CONTROLLER_NODE_PARAMS = [
    ParamSpec("trigger", "str", "timer", "",
              "'timer': command at control_rate_hz; 'on_state': one command per new joint state (lockstep)",
              choices=("timer", "on_state"), read_only=True),
    ParamSpec("state_timeout_s", "float", 0.05, "s",
              "no new valid joint state for this long: HOLD (position hold of the measured position)", 1e-4, 10.0),
    ParamSpec("suppress_gravity_compensation", "bool", False, "",
              "publish std_msgs/Empty on the suppress topic each period (robot adds no g(q)); at run time "
              "turned on only in IDLE, off in IDLE or HOLD"),
    ParamSpec("reset_on_new_trajectory", "bool", False, "", "reset adaptive states when a new trajectory starts"),
    ParamSpec("diagnostics.decimation", "int", 1, "",
              "publish /baxter_dac/control_step (baxter_dac_msgs/ControlStep) every N-th stepped period", 1, 100000,
              read_only=True),
    ParamSpec("diagnostics.reference_rate_hz", "float", 50.0, "Hz",
              "rate of /baxter_dac/reference (sensor_msgs/JointState of the reference, for a viewer's ghost "
              "robot), counted in stepped periods of control_rate_hz; 0: off", 0.0, 10000.0, read_only=True),
]

#: The controller node's ROS interfaces: bring-up of the real robot, action server, state topics.
CONTROLLER_ROS_PARAMS = [
    ParamSpec("robot.enable_on_start", "bool", False, "",
              "publish true on /robot/set_super_enable at start (baxter_interface's RobotEnable().enable())",
              read_only=True),
    ParamSpec("robot.command_timeout_s", "float", 0.0, "s",
              "if > 0: set the robot's joint_command_timeout at start (the robot's default is 0.2 s)", 0.0, 10.0,
              read_only=True),
    ParamSpec("robot.hold_on_exit", "bool", True, "",
              "on stop, leave torque mode with a POSITION_MODE hold of the measured position"),
    ParamSpec("robot.hold_on_other_commander", "bool", True, "",
              "while another node publishes on the command topic, HOLD (POSITION_MODE at the measured position) "
              "instead of tracking against its commands; tracking resumes (rate-limited re-entry) when this "
              "controller is the only publisher again; false: a warning only", read_only=True),
    ParamSpec("robot.suppress_cuff_interaction", "bool", True, "",
              "publish suppress_cuff_interaction with every torque command (a hand on the cuff would switch the "
              "arm to zero-g; baxter_examples joint_torque_springs.py)", read_only=True),
    ParamSpec("robot.joint_state_publish_rate_hz", "int", -1, "Hz",
              "set /robot/joint_state_publish_rate at start and back to 100 Hz on exit (-1: the control rate "
              "when above the robot's 100 Hz, else leave it; 0: leave it)", -1, 1000, read_only=True),
    ParamSpec("robot.restore_on_exit", "bool", True, "",
              "on stop, set back the command timeout (0.2 s) and the joint-state rate (100 Hz) this controller "
              "set, and disable the robot if this controller enabled it", read_only=True),
    ParamSpec("state_publish_rate_hz", "float", 25.0, "Hz",
              "rate of ~/controller_state and of the action feedback", 0.1, 1000.0, read_only=True),
    per_joint("action.path_tolerance", [0.0] * 7, "rad",
        "default path tolerance of follow_joint_trajectory goals (0: not checked)", lo=0.0),
    per_joint("action.goal_tolerance", [0.01] * 7, "rad",
        "default goal position tolerance of follow_joint_trajectory goals (0: not checked)", lo=0.0),
    ParamSpec("action.goal_time_s", "float", 0.0, "s",
              "default goal_time_tolerance: how long after the end a goal may take (0: no limit)", 0.0, 3600.0),
    ParamSpec("action.stopped_velocity_tolerance", "float", 0.01, "rad/s",
              "default goal velocity tolerance: at the end every joint slower than this (joint_trajectory_controller's "
              "constraints.stopped_velocity_tolerance; 0: not checked)", 0.0, 10.0, read_only=True),
    ParamSpec("action.allow_partial_joints_goal", "bool", False, "",
              "a goal may name a subset of the 7 joints; the others hold their measured position at acceptance "
              "(joint_trajectory_controller's parameter; it holds the last commanded position)", read_only=True),
    ParamSpec("action.own_process", "bool", True, "",
              "serve follow_joint_trajectory and the parameter services from a child process (rclpy decodes a "
              "goal or request of any size there, never in the control loop's process)", read_only=True),
]

ALL_PARAMS = {p.name: p for p in CONTROLLER_PARAMS + SIM_PARAMS + SCENARIO_PARAMS}
NODE_PARAMS = {p.name: p for p in CONTROLLER_NODE_PARAMS + CONTROLLER_ROS_PARAMS + SIM_NODE_PARAMS}




def defaults(specs: Iterable[ParamSpec] | None = None) -> dict[str, object]:
    """Defaults of ``specs`` (all parameters if None) as ``name -> value``."""
    return _defaults(ALL_PARAMS.values() if specs is None else specs)


def resolve(values: Mapping[str, object], specs: Mapping[str, ParamSpec] = ALL_PARAMS,
            strict: bool = True) -> dict[str, object]:
    """Defaults of ``specs`` (all parameters) overlaid with ``values``, each checked (see paramspec.resolve)."""
    return _resolve(values, specs, strict)


__all__ = ["ALL_PARAMS", "COMMAND_TIMEOUT_RANGE_S", "NODE_PARAMS", "ParamSpec", "defaults", "flatten",
           "read_param_file", "resolve"]
