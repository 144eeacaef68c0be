"""Helpers for the tests that start real ROS 2 processes (localhost DDS, private domain id)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from baxter_dac.runner import write_param_file
from baxter_model.ros.env import localhost_env


class NodeProcess:
    """One node in its own process group, output in a log file."""

    def __init__(self, module: str, params: dict, tmp: Path, name: str, sim_time: bool = False) -> None:
        self.log_path = tmp / f"{name}.log"
        pfile = write_param_file(tmp / f"{name}_params.yaml", params)
        cmd = [sys.executable, "-m", module, "--ros-args", "--params-file", str(pfile)]
        if sim_time:
            cmd += ["-p", "use_sim_time:=true"]
        self._log = open(self.log_path, "w")  # noqa: SIM115
        self.proc = subprocess.Popen(cmd, env=localhost_env(), stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    def log(self) -> str:
        return self.log_path.read_text()

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self) -> int | None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(5)
        self._log.close()
        return self.proc.returncode


def spin_until(executor, cond: Callable[[], bool], timeout: float) -> bool:  # noqa: ANN001
    """Spin ``executor`` until ``cond()`` or ``timeout`` [s]; return whether cond became true."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
        if cond():
            return True
    return cond()


def spin_for(executor, seconds: float) -> None:  # noqa: ANN001
    """Spin ``executor`` for ``seconds``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)


def processes_with(text: str) -> list[str]:
    """Pids of live processes whose command line contains ``text``."""
    out = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if text in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace"):
                out.append(pid)
        except OSError:
            pass
    return out


def stream_states(node, ex, pub, q, seconds: float) -> None:  # noqa: ANN001
    """Publish the right-arm state ``q`` at rest, stamped now, about every 10 ms for ``seconds``."""
    from sensor_msgs.msg import JointState

    from baxter_model.joints import JOINT_NAMES

    end = node.get_clock().now().nanoseconds + seconds * 1e9
    while node.get_clock().now().nanoseconds < end:
        msg = JointState(name=list(JOINT_NAMES), position=list(q), velocity=[0.0] * 7, effort=[0.0] * 7)
        msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        spin_for(ex, 0.01)


STALL_REASONS = ("no control step for", "no valid joint state for", "new states per second")  # a loaded host


def holds_not_from_stalls(log: str) -> list[str]:
    """The controller's HOLD lines whose reason is not a stall of a process (those a loaded CI host can cause)."""
    lines = [ln for ln in log.splitlines() if "HOLD: " in ln]
    return [ln for ln in lines if not any(r in ln for r in STALL_REASONS)]
