"""Plots of trajectories as PNG files (matplotlib's Agg backend: no display needed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .units import joint_scale, joint_unit

__all__ = ["plot_trajectory"]


def plot_trajectory(
    robot,
    traj,
    path,
    *,
    title: str | None = None,
    mark_singular: bool = True,
    velocity_limits: bool = True,
) -> Path:
    """Joint velocities over time (like the chapter's figure 3.7), joint positions and TCP
    speed, in one PNG. Revolute joints in deg and deg/s, prismatic in mm and mm/s. Stretches
    near a singularity (sigma_min under the findings' threshold) are shaded.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    path = Path(path)
    scale = joint_scale(robot.revolute)
    units = [joint_unit(bool(r)) for r in robot.revolute]
    fig, axes = plt.subplots(
        3, 1, figsize=(9, 8.5), sharex=True, gridspec_kw={"height_ratios": [3, 2, 1.2]}
    )
    ax_v, ax_q, ax_s = axes
    for i, name in enumerate(robot.joint_names):
        (ln,) = ax_v.plot(traj.t, traj.qd[:, i] * scale[i], lw=1.6, label=f"{name} [{units[i]}/s]")
        if velocity_limits:
            for sign in (1, -1):
                ax_v.axhline(
                    sign * robot.velocity_limits[i] * scale[i], color=ln.get_color(), lw=0.8, ls=":"
                )
        ax_q.plot(traj.t, traj.q[:, i] * scale[i], lw=1.4, label=f"{name} [{units[i]}]")
    ax_s.plot(traj.t, traj.tcp_speed * 1000.0, color="k", lw=1.2)
    if mark_singular:
        for f in traj.findings:
            if f.code == "singularity" and f.data.get("start") is not None:
                for ax in axes:
                    ax.axvspan(f.data["start"], f.data["end"], color="tab:red", alpha=0.12, lw=0)
    for start in traj.segment_starts[1:]:
        for ax in axes:
            ax.axvline(traj.t[start], color="0.6", lw=0.6, ls="--")
    vmax = np.max(np.abs(traj.qd) * scale) if len(traj) else 1.0
    lim = np.max(robot.velocity_limits * scale)
    ax_v.set_ylim(-1.15 * min(vmax, 3 * lim), 1.15 * min(vmax, 3 * lim))
    ax_v.set_ylabel("joint velocity")
    ax_q.set_ylabel("joint position")
    ax_s.set_ylabel("TCP speed [mm/s]")
    ax_s.set_xlabel("t [s]")
    ax_v.legend(loc="upper right", fontsize=8, ncol=2)
    ax_q.legend(loc="upper right", fontsize=8, ncol=2)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    ax_v.set_title(
        title or f"{robot.name}: joint velocities (dotted: limits; shaded: near a singularity)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
