"""Scenarios: one ROS parameter file fixes a whole experiment.

A scenario file is a ROS 2 parameter YAML (``/**: ros__parameters: ...``) so
the ROS nodes load the same file with ``--params-file``. Its ``gains_file``
(default ``dac_table2.yaml``) is layered underneath it, the way ROS layers
several ``--params-file`` arguments. :class:`Scenario` turns the resolved
parameters into the objects of the experiment.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

from baxter_dac import params as P
from baxter_dac.controllers import DacGains
from baxter_dac.controllers.dac import GAIN_NAMES, INITIAL_NAMES, ROBUST_NAMES
from baxter_dac.controllers.pid import PidGains
from baxter_dac.pick_and_place import motion_trajectory
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import ConfigError
from baxter_model.paths import find_config
from baxter_model.urdf import ModelOptions
from baxter_sim import settings
from baxter_sim.simulator import SimSettings

DEFAULT_SCENARIO = "scenario_paper_dac.yaml"


@dataclasses.dataclass
class Scenario:
    """A resolved scenario.

    Attributes:
        params: every parameter of :data:`baxter_dac.params.ALL_PARAMS`, resolved and checked.
        path: the scenario file (None for pure defaults).

    """

    params: dict[str, object]
    path: Path | None = None

    # ----- loading -----
    @classmethod
    def load(cls, path: str | Path | None = None, overrides: Mapping[str, object] | None = None) -> Scenario:
        """Load ``path`` (default: the paper scenario) with its gains file underneath, then ``overrides``.

        Raises:
            ConfigError: unreadable file, unknown parameter, or invalid value (named).

        """
        path = find_config(path or DEFAULT_SCENARIO)
        if not path.is_file():
            raise ConfigError(f"scenario file {path}: not found")
        top = P.read_param_file(path)
        merged: dict[str, object] = {}
        gains_name = top.get("gains_file", P.ALL_PARAMS["gains_file"].default)
        if gains_name:
            if not isinstance(gains_name, str):
                raise ConfigError(f"{path}: gains_file: expected a file name")
            gains_path = find_config(gains_name, relative_to=path.parent)
            if not gains_path.is_file():
                raise ConfigError(f"{path}: gains_file {gains_name!r} not found")
            merged.update(P.read_param_file(gains_path))
        merged.update(top)
        merged.update(overrides or {})
        try:
            resolved = P.resolve(merged)
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from exc
        return cls(resolved, path)

    @classmethod
    def from_params(cls, values: Mapping[str, object]) -> Scenario:
        """Scenario from parameter values over the defaults (no file)."""
        return cls(P.resolve(values), None)

    def __getitem__(self, name: str) -> object:
        """The value of parameter ``name``."""
        return self.params[name]

    @property
    def name(self) -> str:
        """Scenario name."""
        return str(self.params["scenario.name"])

    @property
    def control_dt(self) -> float:
        """[s] control period."""
        return 1.0 / float(self.params["control_rate_hz"])

    @property
    def substeps(self) -> int:
        """Physics steps per control period (the period must be a whole number of them)."""
        return settings.substeps(self.params)

    @property
    def delay_substeps(self) -> int:
        """Physics steps of ``command_delay_s`` (rounded); several control periods queue their commands."""
        return int(round(float(self.params["command_delay_s"]) / float(self.params["physics_dt_s"])))

    @property
    def state_every(self) -> int:
        """Control periods per joint state offered offline (``state_rate_hz``; 0 = every period).

        Raises:
            ConfigError: if ``state_rate_hz`` does not divide ``control_rate_hz`` or exceeds it.

        """
        rate = float(self.params["state_rate_hz"])
        if rate <= 0:
            return 1
        ratio = float(self.params["control_rate_hz"]) / rate
        n = int(round(ratio))
        if n < 1 or abs(ratio - n) > 1e-9 * ratio:
            raise ConfigError(f"state_rate_hz: expected a divisor of control_rate_hz "
                              f"({float(self.params['control_rate_hz']):g} Hz), got {rate:g} Hz")
        return n

    # ----- objects -----
    def dac_gains(self) -> DacGains:
        """DAC gains from the ``dac.*`` parameters (with σ-modification and bounds, off by default)."""
        names = GAIN_NAMES + INITIAL_NAMES + ROBUST_NAMES
        return DacGains.from_mapping({n: self.params[f"dac.{n}"] for n in names})

    def pid_gains(self) -> PidGains:
        """PID gains from the ``pid.*`` parameters."""
        p = self.params
        return PidGains(kp=p["pid.kp"], ki=p["pid.ki"], kd=p["pid.kd"], k_ff=p["pid.k_ff"],
                        i_clamp=p["pid.i_clamp"])

    def trajectory(self) -> JointTrajectory:
        """The reference: the trajectory file, or the named motion (``trajectory.motion``), scaled as configured."""
        name = str(self.params["trajectory.file"])
        if name:
            base = self.path.parent if self.path else None
            traj = JointTrajectory.from_yaml(find_config(name, relative_to=base))
        else:
            traj = motion_trajectory(str(self.params["trajectory.motion"]))
        amp = float(self.params["trajectory.amplitude"])
        if amp != 1.0:
            traj = traj.scaled(amp)
        speed = float(self.params["trajectory.time_scale"])
        if speed != 1.0:
            traj = traj.time_scaled(speed)
        return traj

    def duration(self, traj: JointTrajectory) -> float:
        """[s] episode length: ``duration_s`` or the trajectory's end."""
        d = float(self.params["duration_s"])
        return d if d > 0 else traj.end_time

    def model_options(self, payload: bool = True) -> ModelOptions:
        """Model options for the simulated robot (with the payload if ``payload``)."""
        return settings.model_options(self.params, payload)

    def sim_settings(self) -> SimSettings:
        """Robot-side settings: friction, gravity compensation, noise, seed."""
        return settings.sim_settings(self.params)

    def to_dict(self) -> dict[str, object]:
        """The resolved parameters (JSON-serialisable), with the file it came from."""
        out = {k: (list(v) if isinstance(v, list | tuple) else v) for k, v in self.params.items()}
        out["scenario.file"] = str(self.path) if self.path else ""
        return out
