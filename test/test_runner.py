"""The demo runner's checks before it starts any process (no ROS needed)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from baxter_dac.pick_and_place import Q_START
from baxter_dac.runner import Runner
from baxter_dac.scenario import Scenario
from baxter_model.errors import BaxterDacError
from baxter_model.joints import JOINT_NAMES


def test_trajectory_the_controller_would_refuse_is_an_error_not_a_hang(tmp_path) -> None:  # noqa: ANN001
    """1500 points (> supervisor.max_trajectory_points = 1000): a typed error naming both numbers, nothing started."""
    points = [{"time_from_start": 0.002 * i, "positions": [float(x) for x in Q_START + 1e-4 * np.sin(i)]}
              for i in range(1500)]
    f = tmp_path / "p1500.yaml"
    f.write_text(yaml.safe_dump({"joint_names": list(JOINT_NAMES), "points": points}))
    scen = Scenario.load(None, {"trajectory.file": str(f)})
    with pytest.raises(BaxterDacError, match=r"1500 points, but the controller accepts at most 1000"):
        Runner(scen, "lockstep", tmp_path / "out")
    assert not (tmp_path / "out" / "params.yaml").exists()
