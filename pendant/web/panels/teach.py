"""Teaching: store the current joint values as a named point (a new name appends a POINT, an
existing one is touched up after confirmation), go to, rename and delete points."""

from __future__ import annotations

import html
import threading
from typing import TYPE_CHECKING

import numpy as np
import viser

from ...errors import UnreachableError
from ...errors import ResolveError
from ...execution import resolve_position
from ...language import Program, format_point_line
from ..document import next_name
from ..units import format_values, to_deg_mm
from ..validate import Refused, choice, point_name

if TYPE_CHECKING:
    from ..app import PendantApp

__all__ = ["TeachPanel"]

_NO_POINTS = "(no points yet)"


class TeachPanel:
    """The Teach tab."""

    def __init__(self, app: PendantApp):
        self.app = app
        gui, ui = app.server.gui, app.ui
        self.name = gui.add_text("Point name", app.document.suggest_point_name(),
                                 hint="Letters, digits and _; an existing name is touched up "
                                 "(after confirmation)")
        self.teach = gui.add_button("Teach point", color="blue", icon=viser.Icon.MAP_PIN,
                                    hint="Store the current joint values under this name")
        gui.add_divider()
        self.point = gui.add_dropdown("Point", (_NO_POINTS,), hint="A point of the program")
        self.goto = gui.add_button("Go to", icon=viser.Icon.PLAYER_TRACK_NEXT,
                                   hint="Move to the point (PTP at jog speed)")
        self.rename_to = gui.add_text("Rename to", "", hint="New name for the selected point")
        self.rename = gui.add_button("Rename", icon=viser.Icon.PENCIL)
        self.delete = gui.add_button("Delete", color="red", icon=viser.Icon.TRASH,
                                     hint="Delete the selected point (not while a motion uses it)")
        self.table = gui.add_html("")
        self.pending: dict[int | None, tuple[str, list[float]]] = {}
        """Touch-ups waiting for confirmation: browser id -> (name, joint values)."""
        self.last_modal = None
        """(modal, confirm button, cancel button) of the latest confirmation (tests)."""
        self._lock = threading.Lock()

        self.teach.on_click(ui.callback(lambda e: self.teach_point(e.client)))
        self.goto.on_click(ui.callback(lambda e: self.go_to()))
        self.rename.on_click(ui.callback(lambda e: self.rename_point(e.client)))
        self.delete.on_click(ui.callback(lambda e: self.delete_point(e.client)))
        self.point.on_update(ui.callback(lambda e: self._selected()))

    # ------------------------------------------------------------ actions
    def _selected(self) -> str:
        options = tuple(self.point.options)
        value = self.point.value
        if value not in options or value == _NO_POINTS:
            if value not in options:
                self.app.ui.show(self.point, options[0])
            raise Refused("Point", "select a point first")
        return choice(value, options, "Point")

    def teach_point(self, client=None) -> str | None:
        """Teach the current joint values under the typed name; for an existing name, ask for
        confirmation (returns None then)."""
        app = self.app
        app.require_editable("Teach point")
        name = point_name(self.name.value)
        values = [round(float(v), 3) for v in to_deg_mm(app.robot, app.controller.q)]
        program = app.document.program
        if name in program.points:
            self._ask_touch_up(client, name, values, program)
            return None
        app.document.teach(name, values)
        line = app.document.program.points[name].line
        app.ui.notify("Point taught", f"{name} added to {app.document.name} (line {line})",
                      level="success", client=client)
        app.ui.show(self.name, next_name(name, app.document.program.points))
        return name

    def _ask_touch_up(self, client, name: str, values: list[float], program: Program) -> None:
        with self._lock:
            self.pending[None if client is None else client.client_id] = (name, values)
        gui = client.gui if client is not None else self.app.server.gui
        old = program.lines[program.points[name].line - 1].strip()
        with gui.add_modal(f"Touch up {name}?") as modal:
            code = "font-family:ui-monospace,Menlo,Consolas,monospace;font-size:12px"
            gui.add_html(
                f"<div style='margin:0 0.5em'><b>{html.escape(name)}</b> is defined on line "
                f"{program.points[name].line}:<div style='{code}'>{html.escape(old)}</div>"
                "<p>Replace it with the current position?</p>"
                f"<div style='{code}'>{html.escape(format_point_line(name, values))}</div></div>")
            ok = gui.add_button(f"Touch up {name}", color="orange")
            cancel = gui.add_button("Cancel")
        self.last_modal = (modal, ok, cancel)

        @ok.on_click
        @self.app.ui.callback
        def _(event):
            modal.close()
            self.confirm_touch_up(client)

        @cancel.on_click
        def _(event):
            with self._lock:
                self.pending.pop(None if client is None else client.client_id, None)
            modal.close()

    def confirm_touch_up(self, client=None) -> str:
        """Carry out the touch-up this browser asked for."""
        with self._lock:
            pending = self.pending.pop(None if client is None else client.client_id, None)
        if pending is None:
            raise Refused("Touch up", "nothing to confirm")
        self.app.require_editable("Touch up")
        name, values = pending
        self.app.document.teach(name, values, touch_up=True)
        self.app.ui.notify("Point touched up", f"{name} now J({format_values(values, 3)})",
                           level="success", client=client)
        return name

    def point_joints(self, name: str) -> np.ndarray:
        """Joint values [rad or m] of point `name` (X points solved by IK from the current
        configuration)."""
        app = self.app
        program = app.document.program
        if name not in program.points:
            raise Refused("Point", f"{name} is not a point of {app.document.name}")
        q_now = app.controller.q
        try:
            kind, value = resolve_position(app.robot, program, program.points[name].position,
                                           q_now)
        except ResolveError as exc:
            raise Refused("Go to", f"{name}: {exc.finding.message}") from None
        if kind == "J":
            return value
        try:
            return app.robot.ik(value, q_now)
        except UnreachableError:
            raise Refused("Go to", f"{name} is out of reach") from None

    def go_to(self) -> None:
        name = self._selected()
        self.app.controller.goto(self.point_joints(name), name)

    def rename_point(self, client=None) -> None:
        app = self.app
        app.require_editable("Rename")
        old = self._selected()
        new = point_name(self.rename_to.value, "Rename to")
        app.document.rename(old, new)
        app.ui.show(self.rename_to, "")
        app.ui.show(self.point, new)
        app.ui.notify("Point renamed", f"{old} is now {new} everywhere in {app.document.name}",
                      level="success", client=client)

    def delete_point(self, client=None) -> None:
        app = self.app
        app.require_editable("Delete")
        name = self._selected()
        app.document.delete(name)
        app.ui.notify("Point deleted", f"{name} removed from {app.document.name}",
                      level="success", client=client)

    # ------------------------------------------------------------ state
    def show_program(self, program: Program) -> None:
        names = tuple(program.points) or (_NO_POINTS,)
        current = self.point.value
        with self.app.ui.quiet():
            self.point.options = names
            self.point.value = current if current in names else names[0]
        rows = []
        for name, p in program.points.items():
            pos = p.position
            values = format_values(pos.values, 1)
            frame = f" in {html.escape(pos.frame)}" if pos.frame else ""
            rows.append(f"<tr><td style='padding:1px 10px 1px 0'><b>{html.escape(name)}</b></td>"
                        f"<td style='color:#888;padding:1px 10px 1px 0'>{p.line}</td>"
                        f"<td>{pos.kind}({html.escape(values)}){frame}</td></tr>")
        body = "".join(rows) or "<tr><td>No points: jog the robot, name the point, Teach.</td></tr>"
        self.table.content = (
            '<div style="margin:0 0.5em;font-size:11.5px;font-family:ui-monospace,Menlo,'
            'Consolas,monospace;max-height:260px;overflow:auto">'
            '<table id="pendant-points" style="border-collapse:collapse">'
            "<tr style='color:#888'><td style='padding-right:10px'>point</td>"
            "<td style='padding-right:10px'>line</td><td>value (J: deg | mm; X: mm, deg)</td></tr>"
            f"{body}</table></div>")
        if self.name.value.strip() == "":
            self.app.ui.show(self.name, self.app.document.suggest_point_name())

    def set_enabled(self, editable: bool, can_move: bool) -> None:
        for h in (self.teach, self.rename, self.delete):
            if h.disabled == editable:
                h.disabled = not editable
        if self.goto.disabled == can_move:
            self.goto.disabled = not can_move
