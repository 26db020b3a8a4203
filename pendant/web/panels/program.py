"""The program: pick one from the programs folder or upload one, run / step / pause / stop it
(from a line, at a speed override), see the line being executed and the check's findings at
their lines, edit the text."""

from __future__ import annotations

import html
import math
from collections.abc import Callable

import viser

from ...cell import Session, Snapshot
from ...cell.validate import clamp, finite
from ...errors import Refused
from ...execution import Event, ProgramPlan
from ...findings import Finding
from ...language import Program
from ..callbacks import Ui
from ..listing import render_findings_summary, render_listing
from ..security import take_upload

__all__ = ["ProgramPanel"]


class ProgramPanel:
    """The Program tab.

    Args:
        server: The viser server (its GUI, and the upload each browser sent).
        ui: Callback guard and notifications.
        session: The program document, the programs folder and the controller that runs it.
        on_change: Called after a control changed the state (the app re-enables controls).
        on_run_started: Called with the plan of a run (or step) that started.
    """

    def __init__(
        self,
        server: viser.ViserServer,
        ui: Ui,
        session: Session,
        *,
        on_change: Callable[..., None],
        on_run_started: Callable[[ProgramPlan], None],
    ):
        self.server = server
        self.ui = ui
        self.session = session
        self.document = doc = session.document
        self.store = session.store
        self.controller = c = session.controller
        self._on_change = on_change
        self._on_run_started = on_run_started
        gui = server.gui
        self.file = gui.add_dropdown(
            "Program file",
            self._file_options(),
            initial_value=doc.name,
            hint=f"Programs in {self.store.root}",
        )
        self.upload = gui.add_upload_button(
            "Upload .pnd",
            icon=viser.Icon.UPLOAD,
            mime_type=".pnd,text/plain",
            hint="Copy a program into the programs folder and open it",
        )
        self.summary = gui.add_html("")
        self.run = gui.add_button(
            "Run",
            color="green",
            icon=viser.Icon.PLAYER_PLAY,
            hint="Run the program (continue when paused)",
        )
        self.step = gui.add_button(
            "Step", icon=viser.Icon.PLAYER_SKIP_FORWARD, hint="Execute one instruction, then pause"
        )
        self.pause = gui.add_button("Pause", color="yellow", icon=viser.Icon.PLAYER_PAUSE)
        self.stop = gui.add_button("Stop", color="red", icon=viser.Icon.PLAYER_STOP)
        self.start_line = gui.add_number(
            "Start at line",
            1,
            min=1,
            max=max(1, len(doc.program.lines)),
            step=1,
            hint="Run or Step from this line",
        )
        self.speed = gui.add_slider(
            "Program speed [%]",
            1,
            100,
            1,
            round(c.program_override * 100),
            hint="Program speed override (changes a running program)",
        )
        self.progress = gui.add_progress_bar(0.0)
        self.listing = gui.add_html("")
        with gui.add_folder("Edit program text", expand_by_default=False):
            self.text = gui.add_text("Text", doc.program.text, multiline=True)
            self.save = gui.add_button(
                "Save text",
                icon=viser.Icon.DEVICE_FLOPPY,
                hint="Save (atomically, keeping a .bak) and check",
            )
            self.revert = gui.add_button("Revert", icon=viser.Icon.ARROW_BACK_UP)
        with gui.add_folder("New program", expand_by_default=False):
            self.new_name = gui.add_text("File name", "", hint="e.g. cell_2.pnd")
            self.create = gui.add_button("Create", icon=viser.Icon.FILE_PLUS)
        self._editor_base = doc.program.text
        self.findings: tuple[Finding, ...] = ()
        """Findings shown in the listing: the preview's, or the running plan's."""
        self.cycle_time: float | None = None
        self._plan_for_progress: ProgramPlan | None = None
        self._line: int | None = None
        self._listing_key = None

        self.file.on_update(ui.callback(lambda e: self.open_selected()))
        self.upload.on_upload(ui.callback(lambda e: self.uploaded(e.client)))
        self.run.on_click(ui.callback(lambda e: self.run_program(e.client)))
        self.step.on_click(ui.callback(lambda e: self.step_program(e.client)))
        self.pause.on_click(ui.callback(lambda e: (c.pause(), on_change())))
        self.stop.on_click(ui.callback(lambda e: (c.stop(), on_change())))
        self.save.on_click(ui.callback(lambda e: self.save_text(e.client)))
        self.revert.on_click(ui.callback(lambda e: self.revert_text()))
        self.create.on_click(ui.callback(lambda e: self.create_program(e.client)))
        self.speed.on_update(ui.callback(lambda e: self._speed()))
        self.start_line.on_update(ui.callback(lambda e: self.start_at()))

    # ------------------------------------------------------------ files
    def _file_options(self) -> tuple[str, ...]:
        names = self.store.names()
        if self.document.name not in names:
            names.append(self.document.name)
        return tuple(names)

    def open_selected(self) -> None:
        doc = self.document
        name = self.file.value
        if name == doc.name:
            return
        try:
            self.session.require_editable("Program file")
            if name not in self._file_options():
                raise Refused("Program file", f"{name!r} is not a program of {self.store.root}")
            doc.open(name)
        except Refused:
            self.ui.show(self.file, doc.name)
            raise

    def uploaded(self, client=None) -> str:
        # this upload's own file: the button's value is shared, and a second upload may have
        # completed since (taken before any refusal, so that it is not left for another)
        f = take_upload(self.server, self.upload, None if client is None else client.client_id)
        f = f if f is not None else self.upload.value
        self.session.require_editable("Upload")
        name = self.document.upload(f.name, f.content)
        note = "" if name == f.name else f" (as {name}: {f.name} exists)"
        self.ui.notify(
            "Program uploaded",
            f"{f.name} saved in the programs folder{note}",
            level="success",
            client=client,
        )
        return name

    def create_program(self, client=None) -> None:
        self.session.require_editable("New program")
        name = self.new_name.value.strip()
        if name and not name.endswith(".pnd"):
            name += ".pnd"
        self.document.create(name)
        self.ui.show(self.new_name, "")
        self.ui.notify(
            "Program created",
            f"{self.document.name}: jog and Teach to add points",
            level="success",
            client=client,
        )

    # ------------------------------------------------------------ text
    def save_text(self, client=None) -> None:
        self.session.require_editable("Save text")
        text = self.text.value
        if not isinstance(text, str):
            raise Refused("Save text", "expected text")
        # a browser's text area has "\n" line endings: keep the file's own
        text = text.replace("\r\n", "\n")
        if text and not text.endswith("\n"):
            text += "\n"
        old = self.document.program.text
        if old.count("\r\n") > old.count("\n") / 2:
            text = text.replace("\n", "\r\n")
        program = self.document.set_text(text)
        n_err = sum(f.severity == "error" for f in program.errors)
        self.ui.notify(
            "Program saved",
            f"{self.document.name}"
            + (f": {n_err} syntax error(s), see the listing" if n_err else ""),
            level="warning" if n_err else "success",
            client=client,
        )

    def revert_text(self) -> None:
        self._editor_base = self.document.program.text
        self.ui.show(self.text, self._editor_base)

    # ------------------------------------------------------------ running
    def start_at(self) -> int | None:
        """The validated start line, None for the beginning."""
        n = max(1, len(self.document.program.lines))
        raw = finite(self.start_line.value, "Start at line")
        line = int(clamp(round(raw), 1, n))
        if line != raw:
            self.ui.show(self.start_line, line)
        return None if line <= 1 else line

    def run_program(self, client=None) -> None:
        plan = self.controller.run(self.start_at())
        if plan is not None:
            self._on_run_started(plan)
        self._on_change()

    def step_program(self, client=None) -> None:
        plan = self.controller.step(self.start_at())
        if plan is not None:
            self._on_run_started(plan)
        self._on_change()

    def _speed(self) -> None:
        v = clamp(round(finite(self.speed.value, "Program speed [%]")), 1, 100)
        self.controller.set_program_override(v / 100.0)
        if v != self.speed.value:
            self.ui.show(self.speed, v)

    # ------------------------------------------------------------ state
    def show_program(self, program: Program) -> None:
        """A new or changed program: file list, editor, start-line range."""
        with self.ui.quiet():
            self.file.options = self._file_options()
            self.file.value = self.document.name
        if self.text.value == self._editor_base or self.text.value == program.text:
            self.ui.show(self.text, program.text)
            self._editor_base = program.text
        # until the preview is planned: the parse errors (stale findings would mislead)
        self.findings, self.cycle_time = tuple(program.errors), None
        n = max(1, len(program.lines))
        self.start_line.max = n
        if self.start_line.value > n:
            self.ui.show(self.start_line, 1)
        self._line = None

    def show_plan(self, plan: ProgramPlan | None, *, running: bool = False) -> None:
        """Findings and cycle time of a plan (the preview, or the plan of a run)."""
        self.findings = plan.findings if plan is not None else ()
        self.cycle_time = plan.cycle_time if plan is not None else None
        if running:
            self._plan_for_progress = plan
        self.render()

    def render(self, snap: Snapshot | None = None) -> None:
        program = self.document.program
        state = snap.program_state if snap is not None else self.controller.program_state
        line = snap.line if snap is not None else self._line
        active = state in ("running", "stepping", "paused", "error", "stopped")
        current = line if active else None
        key = (id(program), program.text, self.findings, current, state)
        if key == self._listing_key:
            return
        self._listing_key = key
        self.listing.content = render_listing(program, self.findings, current, state=state)
        errors, warnings = render_findings_summary(self.findings)
        ct = "–" if self.cycle_time is None else f"{self.cycle_time:.2f} s"
        saved = "" if self.document.saved else " · <i>not saved yet</i>"
        verdict = (
            "<b style='color:#c92a2a'>✖ {} error(s)</b>".format(errors)
            if errors
            else "<b style='color:#2b8a3e'>✔ check passed</b>"
        )
        warn = f", <b style='color:#b35c00'>⚠ {warnings} warning(s)</b>" if warnings else ""
        mode = self.controller.mode
        robot_name = self.session.robot.name
        other = program.robot.spec if program.robot and program.robot.spec != robot_name else None
        if other:
            saved += (
                f" · <b style='color:#b35c00'>⚠ written for {html.escape(other)}, this "
                f"pendant runs {html.escape(robot_name)}</b>"
            )
        self.summary.content = (
            "<div id='pendant-program-summary' style='margin:0 0.5em;font-size:12px;"
            "font-family:system-ui,sans-serif'>"
            f"<b>{html.escape(self.document.name)}</b> · {len(program.lines)} lines{saved}<br>"
            f"{verdict}{warn} · cycle time <b id='pendant-cycle-time'>{ct}</b> ({mode})<br>"
            f"<span id='pendant-program-state'>state: <b>{html.escape(state)}</b>"
            + (f" · line {line}" if current else "")
            + "</span></div>"
        )

    def show_progress(self, snap: Snapshot) -> None:
        plan = self._plan_for_progress
        if plan is None or not plan.cycle_time:
            return
        done = snap.program_state == "done"
        value = 100.0 if done else clamp(100.0 * snap.program_time / plan.cycle_time, 0.0, 100.0)
        value = float(math.floor(value))
        if value != self.progress.value:
            self.progress.value = value

    def on_event(self, event: Event) -> None:
        if event.line is not None:
            self._line = event.line

    def set_enabled(self, *, editable: bool, state: str, goto: bool) -> None:
        running = state in ("running", "stepping")
        paused = state == "paused"
        wants = (
            (self.run, not running and not goto),
            (self.step, not running and not goto),
            (self.pause, running),
            (self.stop, True),
            (self.file, editable),
            (self.upload, editable),
            (self.save, editable),
            (self.create, editable),
            (self.start_line, not (running or paused)),
        )
        for h, enabled in wants:
            if h.disabled == enabled:
                h.disabled = not enabled
        label = "Continue" if paused else "Run"
        if self.run.label != label:
            self.run.label = label
