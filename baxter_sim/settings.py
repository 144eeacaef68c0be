"""The simulated robot's settings from resolved parameters (:data:`baxter_sim.params.SIM_SPECS`).

The offline scenario (``baxter_dac.scenario.Scenario``) and the sim node both build the robot from a
parameter mapping through these functions, so this package needs no scenario object.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from baxter_model.errors import ConfigError
from baxter_model.urdf import ModelOptions
from baxter_sim.simulator import SimSettings


def model_options(params: Mapping[str, object], payload: bool = True) -> ModelOptions:
    """Model options of the simulated robot (with the payload if ``payload``)."""
    p = params
    return ModelOptions(
        urdf_path=str(p["model.urdf_path"]) or None,
        finger_inertia=str(p["model.finger_inertia"]),
        armature=list(p["model.armature"]),
        urdf_damping=bool(p["model.urdf_damping"]),
        payload_mass=float(p["payload.mass_kg"]) if payload else 0.0,
    )


def sim_settings(params: Mapping[str, object]) -> SimSettings:
    """Robot-side settings: friction (eq. 2), gravity compensation, limits, noise, seed, bridge conversion."""
    p = params
    return SimSettings(
        friction_c1=np.asarray(p["friction.c1"]),
        friction_c2=float(p["friction.c2"]),
        gravity_compensation=bool(p["gravity_compensation"]),
        torque_limits=np.asarray(p["controller.torque_limits"]),
        motor_limits=np.asarray(p["motor_limits"]),
        noise_q_std=float(p["noise.q_std_rad"]),
        noise_qd_std=float(p["noise.qd_std_rad_s"]),
        seed=int(p["seed"]),
        bridge_safe_cmd=bool(p["bridge_safe_cmd"]),
    )


def control_dt(params: Mapping[str, object]) -> float:
    """[s] the control period (1 / ``control_rate_hz``)."""
    return 1.0 / float(params["control_rate_hz"])


def substeps(params: Mapping[str, object]) -> int:
    """Physics steps per control period (the period must be a whole number of them).

    Raises:
        ConfigError: the control period is not a whole number of physics steps.

    """
    dt = control_dt(params)
    ratio = dt / float(params["physics_dt_s"])
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-6:
        raise ConfigError(
            f"control_rate_hz: the control period {dt} s is not a whole number of "
            f"physics steps of {params['physics_dt_s']} s"
        )
    return n
