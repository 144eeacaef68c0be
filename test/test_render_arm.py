"""Tests of scripts/render_arm.py: a recording without /tf is refused in one line, nothing drawn."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from mcap_ros2.writer import Writer

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "render_arm.py"


def _script() -> object:
    spec = importlib.util.spec_from_file_location("render_arm", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_a_recording_without_tf_ends_with_rc_1_and_the_reason(tmp_path, capsys) -> None:  # noqa: ANN001
    """Only /rosout-like messages: rc 1, 'no /tf or /tf_static', no figure written, no traceback."""
    run = tmp_path / "run.mcap"
    with run.open("wb") as f:
        w = Writer(f)
        schema = w.register_msgdef("std_msgs/msg/String", "string data")
        for k in range(3):
            w.write_message("/rosout_like", schema, {"data": f"line {k}"}, log_time=k * 1000, publish_time=k * 1000)
        w.finish()
    out = tmp_path / "arm.png"
    assert _script().main([str(run), str(out)]) == 1
    assert "no /tf or /tf_static in it" in capsys.readouterr().err
    assert not out.exists()
