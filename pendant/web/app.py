"""The web teach pendant: ``pendant serve`` and the :class:`PendantApp` it runs.

Architecture (one process, one robot state shared by every browser):

* viser's event loop receives browser messages; plain callbacks run on viser's thread pool.
  Every callback is guarded (:class:`~pendant.web.callbacks.Ui`) and validates what it
  receives (:mod:`~pendant.cell.validate`); it only sets the latest setpoint on the
  :class:`~pendant.cell.Controller` and returns.
* the controller's loop thread is the only one that moves the robot: it executes the program
  on the wall clock (the interpreter is deterministic on an injected clock), a Go to, a jog;
  after each tick it calls :meth:`PendantApp._render` (on the loop thread), which updates the
  scene (robot, TCP, trace, singularity overlay) and, throttled, the GUI.
* a background worker replans the program preview (path coloured by sigma_min, findings)
  when the program or the start configuration changes, and solves gizmo drags by IK (the
  latest pose wins).
* locks: the controller's (robot state and setpoints), the document's (the program file),
  the interpreter's own; no lock is held while calling into another component's listeners.
* the headless state and its rules are :class:`pendant.cell.Session`'s; this module and the
  panels only present it. Each panel is given what it needs (GUI, callback guard, the
  session or controller, callbacks), never the app.
"""

from __future__ import annotations

import html
import json
import os
import shutil
import signal
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import viser

from ..cell import Notice, ProgramChange, ProgramDocument, ProgramStore, Session, Snapshot
from ..cell.controller import ENABLE_TIMEOUT, ENABLE_TIMEOUT_RANGE, SCENE_PERIOD
from ..errors import PendantError, Refused
from ..execution import Event, ProgramPlan
from ..kinematics import Robot
from ..language import Program
from ..motion import Trajectory
from ..storage import is_package_data, pendant_data
from .address import free_port
from .callbacks import Ui
from .icons import install as install_icons
from .panels.jog import JogPanel
from .panels.layout import KEY_GUARD, STYLE, marker
from .panels.plots import PlotsPanel
from .panels.program import ProgramPanel
from .panels.status import StatusPanel
from .panels.teach import TeachPanel
from .scene import PointMarker, SceneView, path_indices
from .security import TOKEN_PARAMETER, access_token, bind_warning, harden

__all__ = ["PendantApp", "serve_main", "DEFAULT_PROGRAM", "choose_program"]

DEFAULT_PROGRAM = "demo_ur5.pnd"
"""Program opened by ``pendant serve`` without arguments (from ``programs/``:
:func:`choose_program`)."""
_GUI_PERIOD = 0.1  # [s] joint sliders, readout, gizmo: at most 10 updates a second
_PREVIEW_DELAY = 0.6  # [s] after a jog ends, replan the preview from the new configuration
# most samples of a plan the path preview and the plots are drawn from: every sample of a
# program of up to 400 s of motion (the scene and the plots thin them further)
_PREVIEW_SAMPLES = 100_000


class PendantApp:
    """The teach pendant on a viser server.

    Args:
        server: A running viser server (``ViserServer(host="127.0.0.1", port=0)`` in tests).
        robot: The robot.
        store: The programs folder.
        program_name: File name of the program to open (a new one if it does not exist).
        geometry: 'visual' meshes (the product), or 'collision' (light, for browser tests).
        host: The interface the server is bound to (for the origin check).
        token: The access token every browser must present (``?token=`` in the address,
            then a cookie); required when `host` is not a loopback address
            (:func:`~pendant.web.security.harden`).
        run_loop: Start the control-loop thread. Tests may leave it off and call
            ``app.controller.tick(dt)`` to step deterministically.
        period: Control-loop period while something moves [s]: the scene update rate.
    """

    def __init__(
        self,
        server: viser.ViserServer,
        robot: Robot,
        store: ProgramStore,
        program_name: str,
        *,
        geometry: str = "visual",
        host: str = "127.0.0.1",
        token: str | None = None,
        run_loop: bool = True,
        period: float = SCENE_PERIOD,
    ):
        self.server = server
        self.robot = robot
        self.store = store
        self.ui = Ui(server)
        install_icons()  # before the panels: their buttons' icons, read from one open zip
        self.protections = harden(server, host=host, token=token, refuse=self._refused)
        server.gui.configure_theme(
            show_share_button=False, control_width="large", brand_color=(25, 113, 194)
        )
        server.gui.set_panel_label(f"pendant · {robot.name}")
        self.title = server.gui.add_html("")
        """Sets the browser tab's title (:func:`page_title_html`)."""
        self.session = session = Session(robot, store, program_name, period=period)
        self.document = session.document
        self.controller = session.controller
        self.scene = SceneView(server, robot, geometry=geometry)
        gui, ui = server.gui, self.ui
        # the compact layout (a style sheet), the key guard, and the mark of the top rows
        gui.add_html(STYLE + KEY_GUARD + marker("top"))
        self.status = StatusPanel(
            gui,
            ui,
            self.controller,
            robot,
            program_name=lambda: self.document.name,
            on_change=self.refresh,
        )
        tabs = server.gui.add_tab_group()
        with tabs.add_tab("Jog", viser.Icon.ARROWS_MOVE):
            self.jog = JogPanel(gui, ui, self.controller, robot, self.scene.gizmo)
        with tabs.add_tab("Teach", viser.Icon.MAP_PIN):
            self.teach = TeachPanel(gui, ui, session)
        with tabs.add_tab("Program", viser.Icon.FILE_PENCIL):
            self.program = ProgramPanel(
                server, ui, session, on_change=self.refresh, on_run_started=self.run_started
            )
        with tabs.add_tab("Plots", viser.Icon.CHART_LINE):
            self.plots = PlotsPanel(gui, robot)
        self.tabs = tabs
        server.gui.main_panel.dock_right()
        server.gui.main_panel.set_width(430)

        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="pendant-worker")
        self._preview_generation = 0
        self._gizmo_lock = threading.Lock()
        self._select_lock = threading.RLock()
        self._gizmo_pending = None
        self._render_lock = threading.Lock()
        self._shown_severity = None
        self._last_gui = 0.0
        self._last_overlay = 0.0
        self._overlay_stale = False
        self._state_key = None
        self._shown_tcp: np.ndarray | None = None
        self._was_jogging = False
        self._closed = False
        self._shown_name: str | None = None
        self.preview: ProgramPlan | None = None
        """The latest preview plan (from the current configuration)."""
        self.renders = 0
        """Scene updates of the robot so far (the benchmark counts them)."""

        guard = self.controller.cell_guard
        self.scene.set_cell(None if guard is None else guard.cell)
        self.controller.on_cell_change(self._cell_changed)
        self.scene.gizmo.on_update(self._gizmo_event)
        self.scene.on_point_click(self._point_clicked)
        self.scene.on_ghost_click(self._ghost_clicked)
        self.teach.point.on_update(ui.callback(lambda e: self._point_selected()))
        self.teach.ghosts.on_update(ui.callback(lambda e: self._point_selected()))
        self.teach.configuration.on_update(
            ui.callback(lambda e: self.scene.pick_ghost(self.teach.configuration.value))
        )
        # a browser that goes while holding the enabling switch releases it
        server.on_client_disconnect(lambda client: self.controller.holder_gone(client.client_id))
        session.on_program_change(self._program_changed)
        session.on_files_change(lambda names: self.ui.guard(self.program.show_files))
        self.controller.on_snapshot(self._render)
        session.on_event(self._on_event)
        self.controller.on_notice(self._on_notice)
        self._show_program(self.document.program)
        self._render(self.controller.last_snapshot)
        if run_loop:
            self.controller.start()
            session.start_watching()  # edits made on disk by other programs

    def settle(self, timeout: float = 10.0) -> None:
        """Wait until the background worker has done what was asked of it (tests)."""
        self._worker.submit(lambda: None).result(timeout=timeout)

    def close(self) -> None:
        """Stop the control loop and the worker (the server is the caller's)."""
        self._closed = True
        self.session.close()
        self._worker.shutdown(wait=True, cancel_futures=True)

    def _refused(self, client_id: int, field: str, reason: str) -> None:
        """A browser's value or upload was dropped before any callback saw it: tell that
        browser only (never every browser, even when it has gone)."""
        client = self.server.get_clients().get(client_id)
        if client is not None:
            self.ui.notify("Not done", f"{field}: {reason}", level="warning", client=client)

    # ------------------------------------------------------------ permissions
    def require_editable(self, field: str) -> None:
        """Refuse changes to the program while it runs (or a Go to moves the robot)."""
        self.session.require_editable(field)

    def refresh(self, *, force: bool = False) -> None:
        """Enable and disable controls for the current state (the server checks again on
        every click: a disabled control is a hint, not a protection)."""
        c = self.controller
        editable = not c.program_active() and not c.goto_active
        jog_ok = c.jog_refusal() is None
        self.jog.set_enabled(jog_ok)
        self.teach.set_enabled(editable, jog_ok)
        self.program.set_enabled(editable=editable, state=c.program_state, goto=c.goto_active)
        if self.status.mode.disabled == editable:
            self.status.mode.disabled = not editable
        if force:
            self.status.update(c.last_snapshot, force=True)
            self.program.render()

    # ------------------------------------------------------------ rendering
    def _render(self, snap: Snapshot) -> None:
        """After every tick of the control loop (on its thread)."""
        if self._closed:
            return
        with self._render_lock:
            now = time.monotonic()
            first = self.renders == 0
            # the TCP also moves without the joints when the program's tool changes
            tcp_changed = self._shown_tcp is None or not np.array_equal(
                snap.T_base_tcp, self._shown_tcp
            )
            self._shown_tcp = snap.T_base_tcp
            if snap.moved or first or tcp_changed:
                self.scene.set_robot(snap.q, snap.T_base_tcp)
                self.renders += 1
                if snap.activity in ("program", "goto"):
                    self.scene.trace_add(snap.T_base_tcp[:3, 3])
            # the scene changes only what differs from what it shows (of the cell it draws)
            self.scene.set_clearance({} if snap.clearance is None else snap.clearance.levels)
            key = (
                snap.mode,
                snap.activity,
                snap.program_state,
                snap.line,
                self.controller.goto_active,
                self.controller.jog_refusal(),
                snap.waiting,
                snap.enabled,
                snap.stopped,
                None if snap.clearance is None else (snap.clearance.level, snap.clearance.pair),
            )
            changed = snap.severity != self._shown_severity
            if snap.moved and snap.severity != "ok":
                self._overlay_stale = True
            if changed or (
                self._overlay_stale
                and (now - self._last_overlay > 0.1 or not snap.moved or key != self._state_key)
            ):
                self._shown_severity = snap.severity
                self._last_overlay = now
                self._overlay_stale = False
                self.scene.set_singularity(snap.severity, snap.singularity, snap.T_base_tcp)
                self.status.update(snap)
            if key != self._state_key:
                self._state_key = key
                self.refresh()
                self.status.update(snap)
                self.program.render(snap)
                self.program.show_progress(snap)
                running = snap.program_state in ("running", "stepping", "paused")
                self.scene.highlight_line(snap.line if running else None)
                if snap.activity not in ("program", "goto"):
                    self.scene.trace_flush()
            if tcp_changed and not snap.moved:
                self.status.update(snap)
                self.scene.set_gizmo(snap.T_base_tcp)
            if now - self._last_gui >= _GUI_PERIOD and (
                snap.moved or first or snap.activity == "program"
            ):
                self._last_gui = now
                self.status.update(snap)
                self.jog.show_joints(snap)
                self.scene.set_gizmo(snap.T_base_tcp)
                self.program.show_progress(snap)
            jogging = snap.activity == "jog"
            if self._was_jogging and not jogging:
                self.status.update(snap)
                self.jog.show_joints(snap)
                self.scene.set_gizmo(snap.T_base_tcp)
                self.schedule_preview(_PREVIEW_DELAY)
            self._was_jogging = jogging

    # ------------------------------------------------------------ program
    def _program_changed(self, change: ProgramChange) -> None:
        """The document changed (opened, taught, edited...): on the caller's thread."""
        name = self.document.name
        if change.origin == "disk":
            self.ui.notify(
                "Changed on disk",
                f"{name} was changed by another program: version {change.version} is shown "
                "(an edit in progress is merged with it when it is saved)",
                level="warning",
            )
        elif change.origin == "disk-missing":
            self.ui.notify(
                "Deleted on disk",
                f"{name} was deleted by another program; the pendant keeps its text and the "
                "next change writes it again",
                level="warning",
            )
        if not change.applied:
            # another browser started the program meanwhile: the file is saved; the
            # interpreter takes the new text when the run ends
            self.ui.notify(
                "Saved while running",
                f"{self.document.name} changed on disk; the change applies when the program stops",
                level="warning",
            )
        self._show_program(change.program)

    def _show_program(self, program: Program) -> None:
        title = page_title_html(f"pendant · {self.robot.name} · {self.document.name}")
        if self.title.content != title:
            self.title.content = title
        if self.document.name != self._shown_name:
            self._shown_name = self.document.name
            self.select_point(None)
        if program.robot is not None and not _same_robot(program.robot.spec, self.robot):
            self.ui.notify(
                "Another robot's program",
                f"{self.document.name} is written for {program.robot.spec}; this "
                f"pendant runs {self.robot.name} (start it with pendant serve "
                f"{self.document.name})",
                level="warning",
            )
        self.teach.show_program(program)
        self.program.show_program(program)
        self.program.render()
        selected = self.scene.selected
        self.select_point(selected if selected in program.points else None)
        self.schedule_preview(0.0)

    def _cell_changed(self, guard) -> None:
        """The program's cell changed (another program, its CELL line, its file): draw the
        new one; the preview is planned again (its clearance findings and colours)."""
        if self._closed:
            return

        def show():
            self.scene.set_cell(None if guard is None else guard.cell)  # the next render colours it
            self.status.update(self.controller.last_snapshot, force=True)

        self.ui.guard(show)
        self.schedule_preview(0.0)

    def schedule_preview(self, delay: float) -> None:
        """Replan the preview (path, findings, cycle time) on the worker, after `delay` [s];
        a newer request supersedes an older one."""
        self._preview_generation += 1
        generation = self._preview_generation

        def job():
            if delay:
                time.sleep(delay)
            if generation == self._preview_generation and not self._closed:
                self.ui.guard(self.update_preview)

        try:
            self._worker.submit(job)
        except RuntimeError:  # shut down
            pass

    def update_preview(self) -> ProgramPlan | None:
        """Plan the program from the current configuration and show the path and the
        findings (skipped while a program runs: its own plan is shown)."""
        c = self.controller
        if c.program_active():
            return None
        plan = c.plan_preview()
        self.preview = plan
        traj = plan.sampled(_PREVIEW_SAMPLES)
        if traj is not None:
            self.scene.set_path(
                traj.tcp_position,
                traj.sigma_min,
                warning=c.warning_sigma,
                danger=c.danger_sigma,
                lines=traj.line,
                clearance=self._path_clearance(plan, traj),
            )
        else:
            self.scene.set_path(None, None, warning=c.warning_sigma, danger=c.danger_sigma)
        points = plan.program.points
        self.scene.set_points(
            [
                PointMarker(
                    name,
                    T,
                    points[name].position.kind,
                    points[name].line,
                    frame=points[name].position.frame,
                )
                for name, T in self.session.point_poses(plan.program)
            ]
        )
        self.program.show_plan(plan)
        return plan

    def _path_clearance(self, plan: ProgramPlan, traj: Trajectory) -> np.ndarray | None:
        """(N,) the clearance level of each sample of the preview `traj`: computed at the
        samples the scene draws, and at the times of the plan's 'collision' and
        'clearance' findings (which the sweep found between samples); None without a
        cell."""
        idx = path_indices(len(traj.t))
        computed = self.controller.path_clearance(traj.q[idx])
        if computed is None:
            return None
        levels = np.full(len(traj.t), "ok", dtype=object)
        levels[idx] = computed
        starts = {seg.line: seg.start_time for seg in plan.segments}
        for f in plan.findings:
            if f.code not in ("collision", "clearance") or f.time is None:
                continue
            if f.line not in starts:
                continue
            i = int(np.clip(np.searchsorted(traj.t, starts[f.line] + f.time), 0, len(traj.t) - 1))
            level = "danger" if f.code == "collision" else "warning"
            if levels[i] != "danger":
                levels[i] = level
        return levels

    # ------------------------------------------------------------ taught points
    def _point_selected(self) -> None:
        """A browser picked a point in the Teach tab: the scene labels it and shows its
        other configurations."""
        name = self.teach.point.value
        self.select_point(name if name in self.document.program.points else None)

    def select_point(self, name: str | None) -> None:
        """Label point `name` in the scene and show its configurations as ghost arms (and
        in the Teach tab); None: no point, no ghosts."""
        with self._select_lock:
            branches = None
            if name is not None and name in self.document.program.points:
                branches = self.session.point_branches(name)
            self.scene.select_point(name)
            self.scene.show_branches(branches if self.teach.ghosts.value is True else None)
            self.teach.show_branches(branches)
            self.scene.pick_ghost(self.teach.configuration.value)

    def _point_clicked(self, name: str, client) -> None:
        """A browser clicked a point's marker: it becomes the Teach tab's point and is
        labelled; a second click hides the label (and the ghosts)."""

        def select():
            if self.scene.selected == name:
                self.select_point(None)
                return
            if name in self.teach.point.options:
                self.ui.show(self.teach.point, name)
            self.select_point(name)

        self.ui.guard(select, client=client)

    def _ghost_clicked(self, configuration: str, client) -> None:
        """A browser clicked a ghost arm: its configuration becomes the point's."""
        self.ui.guard(lambda: self.teach.choose_configuration(configuration, client), client=client)

    def run_started(self, plan: ProgramPlan) -> None:
        """A run (or a step) started with this plan."""
        self.scene.trace_clear()
        self.program.show_plan(plan, running=True)
        if not plan.ok:
            first = next(f for f in plan.findings if f.severity == "error")
            self.ui.notify(
                "The program has errors",
                f"it will stop at line {first.line}: {first.code}: {first.message}",
                level="warning",
            )

    def _on_event(self, event: Event) -> None:
        """An interpreter event (on the loop thread)."""
        self.program.on_event(event)
        name = self.document.name
        if event.kind == "line-started":
            self.program.render()
        elif event.kind == "paused":
            self.ui.notify("Program paused", f"{name} before line {event.line}")
        elif event.kind in ("stopped", "done", "error"):
            self.scene.trace_flush()
            outcome = {
                "stopped": f"stopped at line {event.line}",
                "done": f"done, cycle time {event.time:.2f} s",
                "error": event.message,
            }[event.kind]
            level = {"stopped": "warning", "done": "success", "error": "error"}[event.kind]
            title = {
                "stopped": "Program stopped",
                "done": "Program done",
                "error": "Program error",
            }[event.kind]
            self.ui.notify(title, f"{name}: {outcome}", level=level)
            self.plot_last_run(outcome)
            self.program.render()

    def plot_last_run(self, outcome: str = "") -> Trajectory | None:
        plan = self.controller.last_plan
        traj = (
            plan.sampled(_PREVIEW_SAMPLES, until=self.controller.program_time)
            if plan is not None
            else None
        )
        if traj is None:
            return None
        self.plots.show(traj, name=self.document.name, outcome=outcome)
        return traj

    def _on_notice(self, notice: Notice) -> None:
        level = {"info": "info", "warning": "warning", "error": "error"}[notice.level]
        self.ui.notify(notice.title, notice.message, level=level)

    # ------------------------------------------------------------ gizmo
    async def _gizmo_event(self, event) -> None:
        # async: runs on viser's event loop, in order; the IK itself runs on the worker
        try:
            if event.phase == "start":
                self.scene.gizmo_dragging = True
                return
            with self._gizmo_lock:
                self._gizmo_pending = (self.scene.gizmo_pose(), event.client, event.phase)
            self._worker.submit(self._gizmo_work)
        except Exception as exc:  # never let it reach the event loop
            print(f"pendant: gizmo event failed: {exc!r}", file=sys.stderr)

    def _gizmo_work(self) -> None:
        with self._gizmo_lock:
            pending, self._gizmo_pending = self._gizmo_pending, None
        if pending is None:
            return
        pose, client, phase = pending
        try:
            self.ui.guard(lambda: self.gizmo_moved(pose), client=client)
        finally:
            if phase == "end":
                self.scene.gizmo_dragging = False
                self.scene.set_gizmo(self.controller.last_snapshot.T_base_tcp)

    def gizmo_moved(self, T_base_tcp: np.ndarray) -> np.ndarray:
        """The gizmo was dragged to a pose: jog there (IK). Returns the joint target."""
        T = np.asarray(T_base_tcp, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise Refused("TCP gizmo", "expected a finite pose")
        return self.controller.move_tcp_to(T)


def page_title_html(title: str) -> str:
    """HTML that sets the browser tab's title to `title` when it is shown, and shows nothing.

    viser has no API for the title (its page says 'Viser'), and a ``<script>`` put into
    the page as HTML does not run; an image that fails to load does run its ``onerror``,
    each time the content changes and in every browser that joins later."""
    script = f"document.title={json.dumps(title)}"
    return f'<img alt="" src="data:," style="display:none" onerror="{html.escape(script)}">'


def _same_robot(spec: str, robot: Robot) -> bool:
    if spec == robot.name:
        return True
    try:
        return Path(spec).resolve() == Path(robot.urdf_path).resolve()
    except (TypeError, OSError):
        return False


# ---------------------------------------------------------------- pendant serve
def choose_program(program: str | None, *, cwd: Path | None = None, say=print) -> tuple[Path, str]:
    """(programs folder, program file name) for ``pendant serve [PROGRAM]``.

    With a PROGRAM, its folder is the programs folder. Without one: ``programs/`` of the
    current folder; else, in a checkout, the checkout's ``programs/``; else (a wheel install,
    whose examples are package data in site-packages and never written) a new ``programs/`` in
    the current folder with the example programs copied into it, which `say` tells. Then
    :data:`DEFAULT_PROGRAM` there, else the first program there, else a new ``untitled.pnd``
    (created at the first change).
    """
    if program is not None:
        p = Path(program).expanduser()
        if not p.name.endswith(".pnd"):
            raise PendantError(f"{program}: a program file ends in .pnd")
        return (p.parent if str(p.parent) else Path(".")).resolve(), p.name
    cwd = cwd or Path.cwd()
    folder = cwd / "programs"
    examples = pendant_data("programs")
    if not folder.is_dir():
        if not is_package_data(examples):
            folder = examples  # the checkout's own examples, edited in place
        elif examples.is_dir():
            copied = _copy_examples(examples, folder)
            say(
                f"pendant: copied {copied} example programs to {folder.resolve()}{os.sep}; "
                "programs are saved there (start pendant serve in this folder to open them again)",
            )
    store = ProgramStore(folder)
    names = store.names()
    if DEFAULT_PROGRAM in names:
        return store.root, DEFAULT_PROGRAM
    if names:
        return store.root, names[0]
    return store.root, "untitled.pnd"


def _copy_examples(examples: Path, folder: Path) -> int:
    """Copy the example programs, and the cell files they name (``cells/``), into the new
    folder `folder`; how many programs."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = sorted(examples.glob("*.pnd"))
    for path in paths:
        shutil.copyfile(path, folder / path.name)
    cells = examples / "cells"
    if cells.is_dir():
        shutil.copytree(cells, folder / "cells", dirs_exist_ok=True)
    return len(paths)


def enable_timeout_from(environ) -> float:
    """The enabling switch's deadman [s]: ``PENDANT_ENABLE_TIMEOUT`` if set, else the default.

    Raises:
        PendantError: the value is not a number of seconds in :data:`ENABLE_TIMEOUT_RANGE`.
    """
    text = environ.get("PENDANT_ENABLE_TIMEOUT", "").strip()
    if not text:
        return ENABLE_TIMEOUT
    lo, hi = ENABLE_TIMEOUT_RANGE
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not lo <= value <= hi:  # NaN fails too
        raise PendantError(
            f"PENDANT_ENABLE_TIMEOUT={text[:40]!r}: the enabling switch's deadman is a number "
            f"of seconds from {lo:g} to {hi:g} (default {ENABLE_TIMEOUT:g})"
        )
    return value


def serve_main(args) -> int:
    """``pendant serve [PROGRAM] [--robot SPEC] [--tcp FRAME] [--host 127.0.0.1] [--port 8080]``.

    The environment variable ``PENDANT_MESHES=collision`` draws the robot with its collision
    meshes (the browser tests use it: software rendering is slow with the visual meshes).
    Beyond loopback every browser needs an access token: ``PENDANT_TOKEN``, else a fresh
    one; it is printed once, in the URL, and never again. ``PENDANT_ENABLE_TIMEOUT`` sets the
    T1 enabling switch's deadman (:func:`enable_timeout_from`).
    """
    t0 = time.perf_counter()
    enable_timeout = enable_timeout_from(os.environ)
    from ..check import DEFAULT_ROBOT, load_robot

    host = args.host or "127.0.0.1"
    token = access_token(host)
    warning = bind_warning(host)
    if warning:
        print(f"pendant: {warning}", file=sys.stderr, flush=True)
    folder, name = choose_program(args.program)
    store = ProgramStore(folder)
    spec = args.robot
    prog = None
    try:
        prog = ProgramDocument(store, name, robot_name=DEFAULT_ROBOT).program
    except Refused:
        pass
    if spec is None:
        spec = DEFAULT_ROBOT if prog is None or prog.robot is None else prog.robot.spec
    robot = load_robot(spec, prog, tcp_frame=getattr(args, "tcp", None))
    for line in robot.notes:  # the chain chosen on a tree-shaped robot
        print(f"pendant: note: {line}", file=sys.stderr, flush=True)
    robot.check_meshes()  # a missing mesh, or /etc/passwd as one: a clear error, no server
    geometry = os.environ.get("PENDANT_MESHES", "visual")
    if geometry not in ("visual", "collision"):
        geometry = "visual"
    port = int(args.port)
    # bindable before viser tries (it would hang on a port it cannot bind)
    server = viser.ViserServer(
        host=host, port=free_port(host, port), label="pendant", verbose=False
    )
    try:
        # the page's first state in one go: a browser that connects meanwhile gets all of it
        # at once, and the event loop is woken once, not once for each of ~350 messages
        with server.atomic():
            app = PendantApp(server, robot, store, name, geometry=geometry, host=host, token=token)
        app.controller.enable_timeout = enable_timeout
    except BaseException:
        server.stop()
        raise
    actual = server.get_port()
    shown_host = "localhost" if host in ("0.0.0.0", "::") else host
    if ":" in shown_host:
        shown_host = f"[{shown_host}]"
    query = f"?{TOKEN_PARAMETER}={token}" if token else ""
    note = f" (port {port} was busy)" if port not in (0, actual) else ""
    print(
        f"pendant: {robot.name} teach pendant ready at http://{shown_host}:{actual}/{query}{note} "
        f"in {time.perf_counter() - t0:.2f} s; program {store.root / name}. Ctrl+C stops.",
        flush=True,
    )

    stop = threading.Event()

    def on_signal(signum, frame):
        stop.set()

    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            signal.signal(sig, on_signal)
        except ValueError:  # not the main thread
            pass
    try:
        while not stop.wait(0.5):
            pass
    finally:
        app.close()
        server.stop()
    return 0
