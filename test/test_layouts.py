"""The shipped viewer layouts refer to what the recordings and the live nodes carry."""

from __future__ import annotations

import json
import re
from pathlib import Path

import yaml

from baxter_dac.recording.recorder_node import DEFAULT_TOPICS
from baxter_model.description import KinematicTree, robot_description

ROOT = Path(__file__).resolve().parents[1]
FOXGLOVE = ROOT / "layouts" / "baxter_dac.foxglove.json"
RVIZ = ROOT / "layouts" / "baxter_dac.rviz"


def _leaves(node: object) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _leaves(node["first"]) + _leaves(node["second"])


def test_the_foxglove_layout_shows_recorded_topics_only() -> None:
    """Every panel of the tree is configured; every topic a panel reads is recorded (or the layout's own script)."""
    layout = json.loads(FOXGLOVE.read_text())
    assert set(_leaves(layout["layout"])) == set(layout["configById"])
    scripts = {re.search(r'output = "([^"]+)"', n["sourceCode"]).group(1) for n in layout["userNodes"].values()}
    read = []
    for cfg in layout["configById"].values():
        read += [p["value"].split(".")[0] for p in cfg.get("paths", [])]
        read += [layer["topic"] for layer in cfg.get("layers", {}).values() if "topic" in layer]
        if "topicPath" in cfg:
            read.append(cfg["topicPath"])
    assert read and set(read) <= set(DEFAULT_TOPICS) | scripts, set(read) - set(DEFAULT_TOPICS) - scripts


def test_every_plotted_field_is_a_field_of_the_recorded_type() -> None:
    """Each plot path's first field (``/topic.field[i]``) is a field of the message type recorded on that topic."""
    from baxter_dac.recording.recorder_node import message_class

    layout = json.loads(FOXGLOVE.read_text())
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    fields = [re.match(r"(/[^.]+)\.([a-z_0-9]+)", p).groups() for p in paths if "." in p]
    fields = [(t, f) for t, f in fields if t in DEFAULT_TOPICS]  # not the layout's own scripts' outputs
    assert len(fields) >= 21  # error, torque and k1 of 7 joints
    for topic, field in fields:
        assert field in message_class(DEFAULT_TOPICS[topic]).get_fields_and_field_types(), (topic, field)


def test_the_foxglove_3d_panel_draws_the_robot_and_its_ghost() -> None:
    """Two URDF layers on /robot_description: the measured robot and the reference under 'reference/'."""
    three = next(c for k, c in json.loads(FOXGLOVE.read_text())["configById"].items() if k.startswith("3D!"))
    urdfs = [layer for layer in three["layers"].values() if layer["layerId"] == "foxglove.Urdf"]
    assert sorted(u["framePrefix"] for u in urdfs) == ["", "reference/"]
    assert {u["topic"] for u in urdfs} == {"/robot_description"}
    assert three["followTf"] in {p for p, _, _, _ in KinematicTree(robot_description()).static_transforms()}


def test_the_rviz_config_shows_the_robot_and_its_ghost_in_the_robots_frame() -> None:
    """Two RobotModel displays on the latched /robot_description (one with TF prefix 'reference'), fixed frame base."""
    cfg = yaml.safe_load(RVIZ.read_text())["Visualization Manager"]
    models = [d for d in cfg["Displays"] if d["Class"] == "rviz_default_plugins/RobotModel"]
    assert sorted(d["TF Prefix"] for d in models) == ["", "reference"]
    assert all(d["Description Topic"]["Value"] == "/robot_description"
               and d["Description Topic"]["Durability Policy"] == "Transient Local" for d in models)
    links = {c for _, c, _, _ in KinematicTree(robot_description()).static_transforms()} | {"base"}
    assert cfg["Global Options"]["Fixed Frame"] in links
