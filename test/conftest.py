"""Test fixtures: every rclpy process stays on localhost with a domain id of its own."""

from __future__ import annotations

import os
import sys

# Set before anything imports rclpy (the nodes themselves never override the user's values).
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 100))
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
os.environ.setdefault("MPLBACKEND", "Agg")


import inspect  # noqa: E402

import pytest  # noqa: E402

#: Fixtures and names in a test's source that mean it talks DDS or starts a process (not in the fast tier).
PROCESS_FIXTURES = {"ros", "sim", "system"}
PROCESS_NAMES = ("NodeProcess", "subprocess", "run_demo", "Runner(", "rclpy.init", "check_robot(", "Popen",
                 "multiprocessing", "build_msgs")


def pytest_collection_modifyitems(config, items):  # noqa: ANN001, ANN201, ARG001
    """Mark every test that uses DDS or a subprocess ``process`` (from its fixtures and its source)."""
    for item in items:
        fixtures = set(getattr(item, "fixturenames", ()))
        try:
            src = inspect.getsource(item.obj)
        except (OSError, TypeError):
            src = ""
        module_marks = {m.name for m in item.iter_markers()}
        if fixtures & PROCESS_FIXTURES or any(n in src for n in PROCESS_NAMES) or "ros" in module_marks:
            item.add_marker(pytest.mark.process)


@pytest.fixture
def ros():
    """A private rclpy context with one node and an executor (localhost, private domain: above)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("test_probe", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    yield node, ex
    ex.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)
