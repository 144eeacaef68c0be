"""Assemble the simulated robot of a scenario: MuJoCo backend, the robot's own gravity model, settings.

Takes the resolved parameters (any mapping with the names of :data:`baxter_sim.params.SIM_SPECS`),
so this package imports no scenario, controller or application module.
"""

from __future__ import annotations

from collections.abc import Mapping

from baxter_model.pinocchio_model import ArmModel
from baxter_sim.mujoco_backend import MujocoBackend
from baxter_sim.settings import model_options, sim_settings
from baxter_sim.simulator import ArmSimulator


def build_simulator(params: Mapping[str, object]) -> ArmSimulator:
    """The simulated robot of ``params`` (payload included in the physics, not in the robot's model)."""
    params = getattr(params, "params", params)  # a Scenario carries its parameters
    backend = MujocoBackend(model_options(params, payload=True), dt=float(params["physics_dt_s"]))
    nominal = ArmModel(model_options(params, payload=False))
    # the engine's state is a finite (7,) float64 array: the unchecked gravity (the raw Pinocchio call)
    return ArmSimulator(backend, nominal.gravity_unchecked, sim_settings(params))


def schedule_payload(sim: ArmSimulator, params: Mapping[str, object]) -> None:
    """Schedule the mid-run payload change of ``params`` (if any) on the simulator."""
    params = getattr(params, "params", params)
    change_t = float(params["payload.change_time_s"])
    if change_t >= 0:
        sim.schedule_payload_change(change_t, float(params["payload.mass_after_kg"]))
