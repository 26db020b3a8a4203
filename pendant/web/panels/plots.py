"""Plots of the last run: joint positions and velocities over time (like the chapter's
figure 3.7) and the TCP speed, as uPlot charts."""

from __future__ import annotations

import html

import numpy as np
import viser

from ...kinematics import Robot
from ...motion import Trajectory
from ...units import joint_scale, joint_unit

__all__ = ["PlotsPanel", "COLORS"]

COLORS = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)
_MAX_POINTS = 1200


class PlotsPanel:
    """The Plots tab."""

    def __init__(self, gui: viser.GuiApi, robot: Robot):
        self.robot = robot
        self.title = gui.add_html(_title(None))
        units = sorted({joint_unit(bool(r)) for r in robot.revolute})
        unit = " | ".join(units)
        t0 = np.array([0.0, 1.0])
        zeros = tuple(np.zeros(2) for _ in range(robot.dof))
        series = ({"label": "t [s]"},) + tuple(
            {
                "label": f"{name} [{joint_unit(bool(robot.revolute[i]))}]",
                "stroke": COLORS[i % len(COLORS)],
                "width": 1.5,
            }
            for i, name in enumerate(robot.joint_names)
        )
        common = {"scales": {"x": {"time": False}}, "aspect": 1.6, "visible": False}
        self.positions = gui.add_uplot(
            (t0, *zeros),
            series,
            title=f"Joint positions [{unit}]",
            axes=({"label": "t [s]"}, {"label": unit}),
            **common,
        )
        vseries = ({"label": "t [s]"},) + tuple(
            {
                "label": f"{name} [{joint_unit(bool(robot.revolute[i]))}/s]",
                "stroke": COLORS[i % len(COLORS)],
                "width": 1.5,
            }
            for i, name in enumerate(robot.joint_names)
        )
        self.velocities = gui.add_uplot(
            (t0, *zeros),
            vseries,
            title=f"Joint velocities [{unit}/s]",
            axes=({"label": "t [s]"}, {"label": f"{unit}/s"}),
            **common,
        )
        self.speed = gui.add_uplot(
            (t0, np.zeros(2)),
            ({"label": "t [s]"}, {"label": "TCP speed [mm/s]", "stroke": "#111", "width": 1.5}),
            title="TCP speed [mm/s]",
            axes=({"label": "t [s]"}, {"label": "mm/s"}),
            **common,
        )
        self.trajectory: Trajectory | None = None
        """The trajectory last plotted."""

    def show(self, trajectory: Trajectory | None, *, name: str = "", outcome: str = "") -> None:
        """Plot a run (None clears)."""
        self.trajectory = trajectory
        if trajectory is None or len(trajectory) < 2:
            for h in (self.positions, self.velocities, self.speed):
                h.visible = False
            self.title.content = _title(None)
            return
        robot = self.robot
        tr = trajectory
        idx = np.unique(np.linspace(0, len(tr) - 1, min(len(tr), _MAX_POINTS)).astype(int))
        t = tr.t[idx]
        scale = joint_scale(robot.revolute)
        q = tr.q[idx] * scale
        qd = tr.qd[idx] * scale
        speed = tr.tcp_speed[idx] * 1000.0
        self.positions.data = (t, *(q[:, i] for i in range(robot.dof)))
        self.velocities.data = (t, *(qd[:, i] for i in range(robot.dof)))
        self.speed.data = (t, speed)
        for h in (self.positions, self.velocities, self.speed):
            h.visible = True
        self.title.content = _title(
            f"{html.escape(name)}: {tr.duration:.2f} s of motion"
            + (f" · {html.escape(outcome)}" if outcome else "")
            + f" · peak TCP speed {float(np.max(tr.tcp_speed)) * 1000:.0f} mm/s"
        )


def _title(text: str | None) -> str:
    body = text or (
        "No run yet. Run a program: its joint positions, joint velocities and TCP "
        "speed over time appear here."
    )
    return (
        "<div id='pendant-plots-title' style='margin:0 0.5em;font-size:12px;"
        f"font-family:system-ui,sans-serif'>{body}</div>"
    )
