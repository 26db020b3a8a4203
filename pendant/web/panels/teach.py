"""Teaching: store the current joint values as a named point (a new name appends a POINT, an
existing one is touched up after confirmation), go to, rename and delete points."""

from __future__ import annotations

import html
import threading

import numpy as np
import viser

from ...cell import Session, next_name
from ...cell.validate import choice, point_name
from ...errors import Refused
from ...language import Program, format_point_line
from ...units import format_values
from ..callbacks import Ui
from .layout import marker

__all__ = ["TeachPanel"]

_NO_POINTS = "(no points yet)"


class TeachPanel:
    """The Teach tab.

    Args:
        gui: Where the controls go (``server.gui``; a confirmation opens in the browser that
            asked, or here).
        ui: Callback guard and notifications.
        session: The program document, the robot's joint values, Go to.
    """

    def __init__(self, gui: viser.GuiApi, ui: Ui, session: Session):
        self.gui = gui
        self.ui = ui
        self.session = session
        self.document = session.document
        gui.add_html(marker("teach"))  # the first of the tab: its rows are a grid
        self.name = gui.add_text(
            "Point name",
            self.document.suggest_point_name(),
            hint="Letters, digits and _; an existing name is touched up (after confirmation)",
        )
        self.teach = gui.add_button(
            "Teach point",
            color="blue",
            icon=viser.Icon.MAP_PIN,
            hint="Store the current joint values under this name",
        )
        gui.add_divider()
        self.point = gui.add_dropdown("Point", (_NO_POINTS,), hint="A point of the program")
        self.goto = gui.add_button(
            "Go to", icon=viser.Icon.PLAYER_TRACK_NEXT, hint="Move to the point (PTP at jog speed)"
        )
        self.rename_to = gui.add_text("Rename to", "", hint="New name for the selected point")
        self.rename = gui.add_button("Rename", icon=viser.Icon.PENCIL)
        self.delete = gui.add_button(
            "Delete",
            color="red",
            icon=viser.Icon.TRASH,
            hint="Delete the selected point (not while a motion uses it)",
        )
        self.table = gui.add_html("")
        self.pending: dict[int | None, tuple[str, list[float], str]] = {}
        """Touch-ups waiting for confirmation: browser id -> (name, joint values, the point's
        line as the question showed it)."""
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
                self.ui.show(self.point, options[0])
            raise Refused("Point", "select a point first")
        return choice(value, options, "Point")

    def teach_point(self, client=None) -> str | None:
        """Teach the current joint values under the typed name; for an existing name, ask for
        confirmation (returns None then)."""
        session, doc = self.session, self.document
        session.require_editable("Teach point")
        name = point_name(self.name.value)
        values = session.joint_values_deg_mm()
        program = doc.program
        if name in program.points:
            self._ask_touch_up(client, name, values, program)
            return None
        doc.teach(name, values)
        line = doc.program.points[name].line
        self.ui.notify(
            "Point taught",
            f"{name} added to {doc.name} (line {line})",
            level="success",
            client=client,
        )
        self.ui.show(self.name, next_name(name, doc.program.points))
        return name

    def _ask_touch_up(self, client, name: str, values: list[float], program: Program) -> None:
        old = program.lines[program.points[name].line - 1].strip()
        with self._lock:
            self.pending[None if client is None else client.client_id] = (name, values, old)
        gui = client.gui if client is not None else self.gui
        with gui.add_modal(f"Touch up {name}?") as modal:
            code = "font-family:ui-monospace,Menlo,Consolas,monospace;font-size:12px"
            gui.add_html(
                f"<div style='margin:0 0.5em'><b>{html.escape(name)}</b> is defined on line "
                f"{program.points[name].line}:<div style='{code}'>{html.escape(old)}</div>"
                "<p>Replace it with the current position?</p>"
                f"<div style='{code}'>{html.escape(format_point_line(name, values))}</div></div>"
            )
            ok = gui.add_button(f"Touch up {name}", color="orange")
            cancel = gui.add_button("Cancel")
        self.last_modal = (modal, ok, cancel)

        @ok.on_click
        @self.ui.callback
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
        self.session.require_editable("Touch up")
        name, values, asked = pending
        # the point as it was shown in the question: if it changed since, nothing is replaced
        self.document.teach(name, values, touch_up=True, expected_line=asked)
        self.ui.notify(
            "Point touched up",
            f"{name} now J({format_values(values, 3)})",
            level="success",
            client=client,
        )
        return name

    def point_joints(self, name: str) -> np.ndarray:
        """Joint values [rad or m] of point `name` (X points solved by IK from the current
        configuration)."""
        return self.session.point_joints(name)

    def go_to(self) -> None:
        self.session.go_to(self._selected())

    def rename_point(self, client=None) -> None:
        doc = self.document
        self.session.require_editable("Rename")
        old = self._selected()
        new = point_name(self.rename_to.value, "Rename to")
        doc.rename(old, new)
        self.ui.show(self.rename_to, "")
        self.ui.show(self.point, new)
        self.ui.notify(
            "Point renamed",
            f"{old} is now {new} everywhere in {doc.name}",
            level="success",
            client=client,
        )

    def delete_point(self, client=None) -> None:
        self.session.require_editable("Delete")
        name = self._selected()
        self.document.delete(name)
        self.ui.notify(
            "Point deleted",
            f"{name} removed from {self.document.name}",
            level="success",
            client=client,
        )

    # ------------------------------------------------------------ state
    def show_program(self, program: Program) -> None:
        names = tuple(program.points) or (_NO_POINTS,)
        current = self.point.value
        with self.ui.quiet():
            self.point.options = names
            self.point.value = current if current in names else names[0]
        rows = []
        for name, p in program.points.items():
            pos = p.position
            values = format_values(pos.values, 1)
            frame = f" in {html.escape(pos.frame)}" if pos.frame else ""
            rows.append(
                f"<tr><td style='padding:1px 10px 1px 0'><b>{html.escape(name)}</b></td>"
                f"<td style='color:#888;padding:1px 10px 1px 0'>{p.line}</td>"
                f"<td>{pos.kind}({html.escape(values)}){frame}</td></tr>"
            )
        body = "".join(rows) or "<tr><td>No points: jog the robot, name the point, Teach.</td></tr>"
        self.table.content = (
            '<div style="margin:0 0.5em;font-size:11.5px;font-family:ui-monospace,Menlo,'
            'Consolas,monospace;max-height:260px;overflow:auto">'
            '<table id="pendant-points" style="border-collapse:collapse">'
            "<tr style='color:#888'><td style='padding-right:10px'>point</td>"
            "<td style='padding-right:10px'>line</td><td>value (J: deg | mm; X: mm, deg)</td></tr>"
            f"{body}</table></div>"
        )
        if self.name.value.strip() == "":
            self.ui.show(self.name, self.document.suggest_point_name())

    def set_enabled(self, editable: bool, can_move: bool) -> None:
        for h in (self.teach, self.rename, self.delete):
            if h.disabled == editable:
                h.disabled = not editable
        if self.goto.disabled == can_move:
            self.goto.disabled = not can_move
