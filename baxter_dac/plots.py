"""Figures in the layout of the paper's Figs. 3-8, from run logs (one or several to compare)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from baxter_dac.metrics import PAPER_ERROR_BOUND_DEG, PAPER_SETTLING_S, RunLog
from baxter_model.joints import JOINT_NAMES, TORQUE_LIMITS

FIGURES = {
    "fig3_tracking.png": "Joint trajectories: measured vs desired (paper Fig. 3)",
    "fig4_error.png": "Tracking error with the ±1.5° band (paper Figs. 4/10)",
    "fig5_torque.png": "Commanded joint torques with limits (paper Fig. 5)",
    "fig6_k1.png": "Adaptive gain k1 (paper Fig. 6)",
    "fig7_z1.png": "Adaptive gain z1 (paper Fig. 7)",
    "fig8_z2.png": "Adaptive gain z2 (paper Fig. 8)",
}


def _grid(title: str):  # noqa: ANN202
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 2, figsize=(11, 10), sharex=True)
    fig.suptitle(title)
    axes = axes.ravel()
    axes[-1].axis("off")
    return plt, fig, axes[:7]


def write_figures(logs: Mapping[str, RunLog], out_dir: str | Path) -> list[Path]:
    """Write the Figs. 3-8 PNGs for ``logs`` (label -> log) into ``out_dir``; return the paths.

    Figures of adaptive gains are written only when a log has that signal (DAC runs).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    colors = ["tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:pink"]

    def finish(plt, fig, axes, name: str, ylabel: str) -> None:  # noqa: ANN001
        for j, ax in enumerate(axes):
            ax.set_title(JOINT_NAMES[j], fontsize=9)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1].set_xlabel("t [s]")
        axes[-2].set_xlabel("t [s]")
        axes[-2].xaxis.set_tick_params(labelbottom=True)  # no panel below it: show its time axis
        axes[0].legend(fontsize=7, loc="best")
        fig.tight_layout()
        path = out / name
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)

    plt, fig, axes = _grid(FIGURES["fig3_tracking.png"])
    first = next(iter(logs.values()))
    for j, ax in enumerate(axes):
        ax.plot(first.t, np.degrees(first.q_r[:, j]), "r--", lw=1.2, label="desired")
        for (label, log), c in zip(logs.items(), colors, strict=False):
            q = log.q if log.q_true is None else log.q_true
            ax.plot(log.t, np.degrees(q[:, j]), color=c, lw=1, label=label)
    finish(plt, fig, axes, "fig3_tracking.png", "q [deg]")

    plt, fig, axes = _grid(FIGURES["fig4_error.png"])
    for j, ax in enumerate(axes):
        for (label, log), c in zip(logs.items(), colors, strict=False):
            q = log.q if log.q_true is None else log.q_true
            ax.plot(log.t, np.degrees(log.q_r[:, j] - q[:, j]), color=c, lw=1, label=label)
        ax.axhspan(-PAPER_ERROR_BOUND_DEG, PAPER_ERROR_BOUND_DEG, color="0.85", zorder=0, label="±1.5°")
        ax.axvline(PAPER_SETTLING_S, color="k", ls=":", lw=0.8)
    finish(plt, fig, axes, "fig4_error.png", "e [deg]")

    plt, fig, axes = _grid(FIGURES["fig5_torque.png"])
    for j, ax in enumerate(axes):
        for (label, log), c in zip(logs.items(), colors, strict=False):
            ax.plot(log.t, log.tau[:, j], color=c, lw=1, label=label)
        for s in (-1, 1):
            ax.axhline(s * TORQUE_LIMITS[j], color="r", ls=":", lw=0.8)
        peak = max(np.abs(log.tau[:, j]).max() for log in logs.values())
        ax.set_ylim(-max(1.2 * peak, 0.5), max(1.2 * peak, 0.5))
        ax.text(0.01, 0.9, f"limit ±{TORQUE_LIMITS[j]:.0f} N·m", transform=ax.transAxes, fontsize=7)
    finish(plt, fig, axes, "fig5_torque.png", "τ [N·m]")

    for name, sig, unit in (("fig6_k1.png", "k1", "k1"), ("fig7_z1.png", "z1", "z1"), ("fig8_z2.png", "z2", "z2")):
        with_sig = {k: v for k, v in logs.items() if sig in v.signals}
        if not with_sig:
            continue
        plt, fig, axes = _grid(FIGURES[name])
        for j, ax in enumerate(axes):
            for (label, log), c in zip(with_sig.items(), colors, strict=False):
                ax.plot(log.t, log.signals[sig][:, j], color=c, lw=1, label=label)
        finish(plt, fig, axes, name, unit)
    return written
