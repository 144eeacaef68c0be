"""Environment for processes the project starts itself (runner, tests): localhost-only DDS.

The nodes never change the user's environment; the runner and the test
fixtures call :func:`localhost_env` to fill in what the user has not set.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping


def localhost_env(base: Mapping[str, str] | None = None, domain_id: int | None = None) -> dict[str, str]:
    """Copy of ``base`` (default ``os.environ``) with DDS kept on loopback and a private domain id.

    Sets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and ``ROS_DOMAIN_ID`` (reserved with
    :func:`reserve_domain_id` when ``domain_id`` is None) only where absent, and ``AMENT_PREFIX_PATH`` to the running
    interpreter's prefix if absent (the PyPI wheels set none).
    """
    env = dict(os.environ if base is None else base)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if "ROS_DOMAIN_ID" not in env:
        env["ROS_DOMAIN_ID"] = str(domain_id if domain_id is not None else reserve_domain_id())
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


_reserved: list = []  # (domain id, its open reservation) of this process


def domain_reservation(seed: int):  # noqa: ANN201 - domain_coordinator's context manager
    """A context manager that holds a ROS domain id (1–100) no other process on this machine holds.

    ``domain_coordinator`` (installed with rclpy) reserves it by binding a local port per id; ids are tried
    from ``seed`` on, so callers with different seeds try fewer taken ports.
    """
    import domain_coordinator

    start = [seed]

    def selector() -> int:
        start[0] += 1
        return start[0] % 100 + 1

    return domain_coordinator.domain_id(selector)


def reserve_domain_id() -> int:
    """A ROS domain id no other process on this machine holds, kept for this process's life.

    So two concurrent test runs or demos never share a domain; the reservation ends when the process exits.
    """
    if not _reserved:
        import atexit

        ctx = domain_reservation(os.getpid())
        _reserved.append((ctx.__enter__(), ctx))
        atexit.register(lambda: ctx.__exit__(None, None, None))
    return _reserved[0][0]


#: Set by the runner in its children's environment: the pid they must not outlive.
PARENT_PID_VAR = "BAXTER_DAC_PARENT_PID"


def die_with_parent() -> None:
    """If started by the runner (``BAXTER_DAC_PARENT_PID`` set): get SIGTERM when the runner dies.

    Linux ``prctl(PR_SET_PDEATHSIG, SIGTERM)``, so a SIGKILL of the runner still ends its nodes;
    exits at once when the runner is already gone. Elsewhere (or without the variable) nothing.
    """
    want = os.environ.get(PARENT_PID_VAR)
    if not want or not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    pr_set_pdeathsig = 1
    try:
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):
        return
    if str(os.getppid()) != want:
        os.kill(os.getpid(), signal.SIGTERM)
