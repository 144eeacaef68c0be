"""Render the arm from a recording alone: the robot and its reference ghost from /tf_static and /tf (matplotlib).

    .venv/bin/python scripts/render_arm.py runs/demo/run.mcap arm.png [--at S]

Reads the recording with rosbags (an independent reader), takes the newest /tf of every frame up to
``--at`` seconds after the first message (default: the end), composes each frame's pose from ``base``
and draws every joint's parent → child segment: the measured robot solid, the ghost (``reference/``) dashed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402


def _matrix(t: object) -> np.ndarray:
    q, p = t.transform.rotation, t.transform.translation
    x, y, z, w = q.x, q.y, q.z, q.w
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    m[:3, 3] = [p.x, p.y, p.z]
    return m


def edges(path: Path, at_s: float | None) -> dict[str, tuple[str, np.ndarray]]:
    """Child frame → (parent frame, 4×4 transform): /tf_static, then the newest /tf up to ``at_s``."""
    out: dict[str, tuple[str, np.ndarray]] = {}
    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if c.topic in ("/tf", "/tf_static")]
        if not conns:  # (messages(connections=[]) would read every topic)
            return out
        t0 = None
        for conn, t_ns, raw in reader.messages(connections=conns):
            t0 = t_ns if t0 is None else t0
            if at_s is not None and conn.topic == "/tf" and (t_ns - t0) * 1e-9 > at_s:
                continue
            for t in reader.deserialize(raw, conn.msgtype).transforms:
                out[t.child_frame_id] = (t.header.frame_id, _matrix(t))
    return out


def pose(frame: str, tree: dict[str, tuple[str, np.ndarray]], root: str = "base") -> np.ndarray | None:
    """4×4 pose of ``frame`` in ``root`` (None if the chain does not reach it)."""
    m = np.eye(4)
    seen = 0
    while frame != root:
        if frame not in tree or seen > 200:
            return None
        parent, t = tree[frame]
        m = t @ m
        frame, seen = parent, seen + 1
    return m


def render(path: Path, out: Path, at_s: float | None = None) -> int:
    """Draw the robot and its ghost; returns the number of segments drawn."""
    tree = edges(path, at_s)
    if not tree:
        return 0
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    n = 0
    for child, (parent, _) in tree.items():
        a, b = pose(parent, tree), pose(child, tree)
        if a is None or b is None:
            continue
        ghost = child.startswith("reference/")
        ax.plot(*zip(a[:3, 3], b[:3, 3], strict=True), ls="--" if ghost else "-", lw=1.5 if ghost else 2.5,
                color="tab:orange" if ghost else "tab:blue", alpha=0.7 if ghost else 1.0)
        n += 1
    ax.plot([], [], color="tab:blue", label="measured (/tf)")
    ax.plot([], [], color="tab:orange", ls="--", label="reference (ghost, reference/...)")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", xlim=(-0.4, 1.2), ylim=(-1.0, 0.6), zlim=(-0.6, 1.0))
    ax.set_title(f"Baxter from {path.name}: /tf_static and /tf")
    ax.legend(loc="upper left")
    fig.savefig(out, dpi=110)
    return n


def main(argv: list[str] | None = None) -> int:
    """Command line: RUN.mcap OUT.png [--at S]."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mcap", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--at", type=float, default=None, help="seconds after the first message (default: the end)")
    a = p.parse_args(argv)
    n = render(a.mcap, a.out, a.at)
    if not n:
        print(f"render_arm: {a.mcap}: no /tf or /tf_static in it (recorded with --no-arm?): nothing to draw",
              file=sys.stderr)
        return 1
    print(f"{a.out}: {n} segments")
    return 0


if __name__ == "__main__":
    sys.exit(main())
