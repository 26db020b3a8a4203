"""The web pendant under load and under forged input, over its real websocket
(:class:`tests.support.wire.RawClient` speaks viser's protocol; the server runs in-process
so that its state can be sampled).

* Ten clients at once doing a fixed amount of work (:data:`WORKLOAD`: jogging joints with
  good and bad values, holding Cartesian jog buttons, teaching, running the program, sending
  garbage): the server stays responsive, the shared state stays consistent and inside the
  limits, a client's bad input never reaches another, memory and threads stay bounded. What
  is counted is fixed (40 measured slider reversals, 3 runs, 16 teaches, 3 garbage frames);
  a slow or busy machine makes the load last longer, never count less.
* Forged messages that ``test_web_wire.py`` does not cover: wrong types and huge values (never
  stored nor passed on to other browsers), invalid frames (only that connection is dropped),
  file names with folders or of backups, clicks on disabled or hidden controls and on another
  browser's dialog, upload floods and uploads that lie about their size.

``benchmarks/web_load.py`` runs the same load for longer and prints the numbers.
"""

from __future__ import annotations

import math
import threading
import time

import msgspec
import numpy as np
import pytest
from viser import _messages

from pendant.cell.store import MAX_PROGRAM_BYTES
from pendant.cell.validate import point_name
from pendant.language import parse_program
from tests.support.app import connect_clients, running_app, wait_until
from tests.support.load import INVALID_POINT_NAMES, MAX_WAIT, Load, Workload
from tests.support.procfs import rss_bytes, thread_count

PROGRAM = """\
ROBOT ur5
POINT home = J(0, -90, 90, -90, -90, 0)
POINT a = J(0, -75, 75, -90, -90, 0)
PTP a v=30%
PTP home v=30%
"""
REFUSAL_TITLES = ("Not done", "Error", "Internal error", "Motion stopped")
WORKLOAD = Workload(reversals=40, runs=3, teaches=16, garbage_frames=3, timeout=120.0)
"""About 12 s on an idle 2-core machine (the whole file stays under a minute)."""
WARM_UP = 2.5  # [s] memory and threads are compared from here to the end
JOG_LATENCY_P95 = 0.5  # [s] an operator notices a slider that lags by half a second
MAX_SILENCE = 1.5  # [s] a view that stops for longer than this looks frozen


@pytest.fixture
def pair(app):
    """Two browsers: `a` forges messages, `b` watches what reaches it."""
    a, b = connect_clients(app, 2)
    yield a, b
    a.close()
    b.close()


def refusals(client) -> list[str]:
    return [
        f"{p['title']}: {p['body']}" for p in client.notifications() if p["title"] in REFUSAL_TITLES
    ]


def values_seen(client, uuid: str) -> list:
    return [m["updates"]["value"] for m in client.updates(uuid) if "value" in m["updates"]]


def file_text(app) -> str:
    return (app.store.root / "demo.pnd").read_text(encoding="utf-8")


# ---------------------------------------------------------------- forged values
def test_values_of_the_wrong_type_are_refused_before_another_browser_sees_them(app, pair):
    a, b = pair
    elbow = a.gui("J3 [deg]")["uuid"]
    speed = a.gui("Jog speed [%]")["uuid"]
    mode = a.gui("Mode")["uuid"]
    name = a.gui("Point name")["uuid"]
    run = a.gui("Run")["uuid"]
    q0, override = app.controller.q, app.controller.jog_override
    bad = {
        elbow: ["12", "abc", [1, 2], None, True, {"v": 1}, float("nan"), float("inf")],
        speed: ["50", float("-inf"), [50]],
        mode: [3, ["T2"], None],
        name: [12, ["p1"], None],
        run: ["yes", 1],
    }
    for uuid, values in bad.items():
        for v in values:
            a.set_value(uuid, v)
    wait_until(lambda: len(refusals(a)) >= 5)
    time.sleep(0.5)
    for uuid in bad:  # none was stored, so none was sent on
        assert values_seen(b, uuid) == [], values_seen(b, uuid)
    assert app.jog.sliders[2].value == pytest.approx(math.degrees(q0[2]), abs=0.05)
    assert app.controller.joint_target is None and np.all(app.controller.q == q0)
    assert app.controller.jog_override == override and app.controller.mode == "T1"
    assert app.teach.name.value == "p1" and app.controller.program_state == "idle"
    assert refusals(b) == [] and not a.closed.is_set()
    text = " ".join(refusals(a))
    assert "J3 [deg]" in text and "Mode" in text and "Point name" in text


def test_huge_values_are_dropped_before_they_are_stored_or_sent_to_others(app, pair):
    a, b = pair
    name = a.gui("Point name")["uuid"]
    editor = a.gui("Text")["uuid"]
    a.set_value(name, "x" * (4 * 1024 * 1024))
    a.set_value(editor, "# " + "y" * (2 * MAX_PROGRAM_BYTES))
    wait_until(lambda: len(refusals(a)) >= 2)
    time.sleep(0.5)
    assert b.largest_frame < 1024 * 1024 and values_seen(b, name) == []
    assert app.teach.name.value == "p1" and app.program.text.value == PROGRAM
    assert not a.closed.is_set() and refusals(b) == []
    # a program as large as allowed still goes through the editor
    text = PROGRAM + "# " + "z" * (MAX_PROGRAM_BYTES - len(PROGRAM) - 100) + "\n"
    a.set_value(editor, text)
    wait_until(lambda: app.program.text.value == text)
    a.set_value(a.gui("Save text")["uuid"], True)
    wait_until(lambda: file_text(app) == text)


def test_invalid_frames_drop_only_that_connection(app, pair):
    a, b = pair
    garbage = [
        b"\xc1\xc1 not msgpack",
        msgspec.msgpack.encode({"type": "NoSuchMessage"}),
        msgspec.msgpack.encode({"no": "type"}),
        msgspec.msgpack.encode([1, 2, 3]),
        msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": 5}),
        "a text frame",
        b"",
    ]
    for payload in garbage:
        (c,) = connect_clients(app, 1)
        c.send_bytes(payload)
        assert c.closed.wait(5), payload
        c.close()
    # messages that decode but name nothing that exists are ignored, the connection kept
    (c,) = connect_clients(app, 1)
    c.set_value("no-such-uuid", 1.0)
    c.hold("no-such-uuid", 20.0)
    c.hold(a.gui("Z +")["uuid"], float("nan"))
    c.send(_messages.GuiUpdateMessage(a.gui("Run")["uuid"], {"removed": True}))
    c.send(
        _messages.FileTransferPart(
            source_component_uuid=None, transfer_uuid="none", part_index=0, content=b"x"
        )
    )
    time.sleep(0.5)
    assert not c.closed.is_set() and app.controller.program_state == "idle"
    assert not app.program.run._impl.removed
    c.close()
    # the others never noticed, and the server still takes new browsers
    assert not a.closed.is_set() and not b.closed.is_set() and refusals(b) == []
    n = len(b.messages)
    a.set_value(a.gui("J1 [deg]")["uuid"], 5.0)
    b.wait_for(lambda m: m.get("type") == "SetOrientationMessage", start=n)
    (late,) = connect_clients(app, 1)
    late.gui("Teach point")
    late.close()
    wait_until(lambda: len(app.server.get_clients()) == 2)


# ---------------------------------------------------------------- files
BAD_NAMES = [
    "../evil.pnd",
    "../../evil.pnd",
    "/tmp/evil.pnd",
    "sub/evil.pnd",
    "demo.pnd.bak",
    "evil.bak",
    ".hidden.pnd",
    "..",
    "evil.pnd\x00.txt",
    "C:\\evil.pnd",
    "é.pnd",
    "",
]


def test_file_names_with_folders_or_of_backups_are_refused_for_open_save_and_upload(app, pair):
    a, b = pair
    root = app.store.root
    a.set_value(a.gui("Teach point")["uuid"], True)  # makes demo.pnd.bak
    # the save done: the backup made and the temporary file renamed over the program
    wait_until(lambda: (root / "demo.pnd.bak").exists() and not list(root.glob(".*.tmp")))
    before = sorted(p.name for p in root.parent.rglob("*"))
    upload = a.gui("Upload .pnd")["uuid"]
    new_name = a.gui("File name")["uuid"]
    create = a.gui("Create")["uuid"]
    program_file = a.gui("Program file")["uuid"]
    for k, name in enumerate(BAD_NAMES):
        a.upload(upload, name, f"ROBOT ur5\n# upload {k}\n".encode())
        a.set_value(new_name, name or " ")
        a.set_value(create, True)
        a.set_value(program_file, name)
        time.sleep(0.05)
    wait_until(lambda: sum("Upload" in r for r in refusals(a)) >= len(BAD_NAMES) - 2)
    time.sleep(0.5)
    assert sorted(p.name for p in root.parent.rglob("*")) == before
    assert app.document.name == "demo.pnd" and app.program.file.value == "demo.pnd"
    assert "demo.pnd.bak" not in app.program.file.options
    assert refusals(b) == []


# ---------------------------------------------------------------- controls
def test_clicks_on_disabled_or_hidden_controls_are_refused(app, pair):
    a, b = pair
    c = app.controller
    before = file_text(app)
    press = {
        label: a.gui(label)["uuid"]
        for label in ("Run", "Step", "Pause", "Save text", "Create", "Delete", "Rename", "Go to")
    }
    a.set_value(press["Pause"], True)  # nothing runs: Pause is disabled
    wait_until(lambda: any("no program is running" in r for r in refusals(a)))
    a.set_value(a.gui("Program speed [%]")["uuid"], 5.0)  # a long run
    a.set_value(press["Run"], True)
    wait_until(lambda: c.program_state == "running")
    wait_until(lambda: any(m["updates"].get("disabled") for m in a.updates(press["Delete"])))
    a.set_value(a.gui("Text")["uuid"], "ROBOT ur5\n# replaced\n")
    a.set_value(a.gui("File name")["uuid"], "fresh")
    a.set_value(a.gui("Rename to")["uuid"], "renamed")
    a.set_value(a.gui("Mode")["uuid"], "T2")
    a.set_value(a.gui("J4 [deg]")["uuid"], -60.0)
    for label in ("Save text", "Create", "Delete", "Rename", "Go to", "Step", "Run"):
        a.set_value(press[label], True)
    a.set_value(a.gui("J1 −/+")["uuid"], "+")  # hidden while the program runs
    a.hold(a.gui("Z +")["uuid"], 20.0)
    a.upload(a.gui("Upload .pnd")["uuid"], "sneaky.pnd", b"ROBOT ur5\n")
    wait_until(lambda: len(refusals(a)) >= 10)
    time.sleep(0.3)
    assert c.program_state == "running" and c.mode == "T1" and c.joint_target is None
    assert file_text(app) == before and app.document.name == "demo.pnd"
    assert sorted(p.name for p in app.store.root.iterdir()) == ["demo.pnd"]
    assert refusals(b) == []
    a.set_value(a.gui("STOP")["uuid"], True)
    wait_until(lambda: c.program_state == "stopped")


def test_another_browsers_dialog_cannot_be_confirmed(app, pair):
    a, b = pair
    before = file_text(app)
    b.set_value(b.gui("Point name")["uuid"], "home")
    b.set_value(b.gui("J6 [deg]")["uuid"], 30.0)
    wait_until(lambda: app.controller.joint_target is None and app.controller.q[5] > 0.5)
    b.set_value(b.gui("Teach point")["uuid"], True)  # an existing name: asks b to confirm
    confirm = b.gui("Touch up home")["uuid"]
    assert not any(m.get("uuid") == confirm for m in a.messages)  # only b's browser has it
    a.set_value(confirm, True)
    a.send(_messages.GuiModalMessage(order=0.0, uuid="x", title="forged"))  # server-to-browser
    time.sleep(0.5)
    assert file_text(app) == before and len(app.teach.pending) == 1  # still b's to confirm
    b.set_value(confirm, True)
    wait_until(lambda: file_text(app) != before)
    assert "J(0, -90, 90, -90, -90, 30)" in file_text(app)


# ---------------------------------------------------------------- uploads
def test_upload_floods_and_lying_uploads_keep_memory_bounded(app, pair):
    a, b = pair
    buffer = app.server._websock_server._broadcast_buffer
    states = app.server.gui._current_file_upload_states
    upload = a.gui("Upload .pnd")["uuid"]
    n_before = len(buffer.message_from_id)
    for k in range(300):  # empty files: viser completes them at once
        a.upload(upload, f"empty{k}.pnd", b"")
    for k in range(50):  # announcing a million parts
        a.upload(upload, f"parts{k}.pnd", b"ROBOT ur5\n", part_count=10**6)
    for k in range(5):  # parts far larger than announced
        a.upload(upload, f"liar{k}.pnd", b"#" * (2 * 1024 * 1024), size_bytes=10)
    time.sleep(1.0)
    assert len(buffer.message_from_id) - n_before < 20
    assert len(states) == 0
    assert not any(m.get("type") == "FileTransferPartAck" for m in b.messages)
    assert sorted(p.name for p in app.store.root.iterdir()) == ["demo.pnd"]
    assert not a.closed.is_set() and refusals(b) == []


N_UPLOADS = 30


def test_uploads_in_quick_succession_are_each_saved_once(app, pair):
    a, b = pair
    upload = a.gui("Upload .pnd")["uuid"]
    transfers = [
        a.upload(upload, f"cell{k}.pnd", f"ROBOT ur5\n# cell {k}\n".encode())
        for k in range(N_UPLOADS)
    ]
    root = app.store.root
    wait_until(lambda: len(list(root.glob("cell*.pnd"))) >= N_UPLOADS)
    time.sleep(0.5)
    saved = {p.name: p.read_text() for p in root.glob("cell*.pnd")}
    assert saved == {f"cell{k}.pnd": f"ROBOT ur5\n# cell {k}\n" for k in range(N_UPLOADS)}
    # the acknowledgements go to the uploading browser only, and are not kept for late joiners
    acks = {m["transfer_uuid"] for m in a.messages if m.get("type") == "FileTransferPartAck"}
    assert acks == set(transfers)
    assert not any(m.get("type") == "FileTransferPartAck" for m in b.messages)
    buffer = app.server._websock_server._broadcast_buffer.message_from_id
    assert not any(isinstance(m, _messages.FileTransferPartAck) for m in list(buffer.values()))
    assert refusals(b) == []


# ---------------------------------------------------------------- ten browsers at once
class Sampler:
    """Samples the app's state every 10 ms on its own thread during the load: the robot's
    joint values, and memory, threads and buffered messages after the warm-up."""

    def __init__(self, app, warm_up: float):
        self.app, self.warm_up = app, warm_up
        self.q: list[np.ndarray] = []
        self.at_warm_up: dict | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def measure(self) -> dict:
        server = self.app.server
        return {
            "rss": rss_bytes(),
            "threads": thread_count(),
            "buffered": len(server._websock_server._broadcast_buffer.message_from_id),
        }

    def _run(self) -> None:
        t0 = time.monotonic()
        for _ in range(100_000):  # bounded: 1000 s at 10 ms
            if self._stop.wait(0.01):
                return
            self.q.append(np.array(self.app.controller.last_snapshot.q))
            if self.at_warm_up is None and time.monotonic() - t0 >= self.warm_up:
                self.at_warm_up = self.measure()

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join(timeout=5)


def allowed_refusals(role: str, ur5) -> set[str] | None:
    """The fields whose refusals a browser of this role may be told about: those of its own
    input (None: any, for the garbage client)."""
    return {
        "probe": {"shoulder_pan_joint"},
        "joints": set(ur5.joint_names[1:]) | {f"J{i} [deg]" for i in range(2, 7)},
        "cartesian": {"Jog Z"},
        "teacher": {"Point name", "Teach point", "Touch up"},
        "runner": {"Run", "Step", "Pause"},
        "observer": set(),
        "garbage": None,
    }[role]


def test_ten_browsers_jogging_teaching_running_and_sending_garbage_at_once(programs, tmp_path, ur5):
    with running_app(programs, ur5, "demo.pnd") as app:
        meshes = app.scene.meshes
        k = next(i for i, j in enumerate(meshes._joints) if j.source == 0)
        frame, axis = meshes._frames[0][k].name, tuple(meshes._joints[k].axis)
        load = Load(
            app.server.get_port(),
            [s.label for s in app.jog.sliders],
            probe_frame=frame,
            probe_axis=axis,
            seed=6,
        )
        try:
            load.connect()
            with Sampler(app, WARM_UP) as sampler:
                report = load.run(WORKLOAD)
                at_end = sampler.measure()
            c = app.controller
            # (a jog message still in flight after the STOP may start one more motion)
            wait_until(
                lambda: c.last_snapshot.activity == "idle" and not c.program_active(), timeout=60
            )
            time.sleep(1.0)  # the last GUI updates, the preview replanned after the jog
            late, late_view = load.watch()  # a browser joining now
            check_load(app, ur5, load, report, sampler, at_end, late_view, programs, tmp_path)
            late.close()
        finally:
            load.close()
        wait_until(lambda: len(app.server.get_clients()) == 0)
        # every client's threads are gone (a reader and the websocket's own, each)
        wait_until(lambda: thread_count() <= at_end["threads"] - 2 * len(report.roles))


def check_load(app, ur5, load, report, sampler, at_end, late_view, store, tmp_path):
    roles = report.roles
    assert report.errors == []
    # responsive: the probe's slider reversals reach the robot quickly, whatever the others do
    median, p95, worst, n = report.latency_stats()
    print(
        f"\njog latency under load: median {median * 1e3:.0f} ms, p95 {p95 * 1e3:.0f} ms, "
        f"max {worst * 1e3:.0f} ms ({n} reversals, {report.unanswered()} unanswered within "
        f"{MAX_WAIT:.0f} s, {report.skipped} left out for program runs); load of "
        f"{report.duration:.1f} s, {report.messages_per_second():.0f} "
        f"messages/s from the clients, {report.frames_per_second():.0f} frames/s to them; "
        f"observer's longest silence {report.max_gap * 1e3:.0f} ms; garbage client dropped "
        f"{report.reconnects} times; RSS {sampler.at_warm_up['rss'] / 2**20:.0f} -> "
        f"{at_end['rss'] / 2**20:.0f} MiB; threads {sampler.at_warm_up['threads']} -> "
        f"{at_end['threads']}; messages buffered for late joiners "
        f"{sampler.at_warm_up['buffered']} -> {at_end['buffered']}"
    )
    assert n == WORKLOAD.reversals and p95 < JOG_LATENCY_P95
    assert report.max_gap < MAX_SILENCE
    # the counted work was done, all of it (the others worked throughout)
    assert len(report.runs) == WORKLOAD.runs and report.teaches == WORKLOAD.teaches
    assert report.reconnects == WORKLOAD.garbage_frames
    assert all(sent > 0 for r, sent in zip(roles, report.sent, strict=True) if r != "observer")
    # the robot never left its limits
    q = np.array(sampler.q)
    assert len(q) > 300 and np.all(np.isfinite(q))
    assert np.all(q >= ur5.lower_limits - 1e-9) and np.all(q <= ur5.upper_limits + 1e-9)
    # one shared state: every browser (and one joining now) shows the robot where it is
    server_poses = {f.name: (tuple(f.wxyz), tuple(f.position)) for f in app.scene.meshes._frames[0]}
    views = [v for r, v in zip(roles, load.views, strict=True) if r != "garbage"] + [late_view]
    for v in views:
        poses = v.robot_poses()
        for name, (wxyz, position) in server_poses.items():
            seen_wxyz, seen_position = poses[name]
            if seen_wxyz is not None:
                assert np.allclose(seen_wxyz, wxyz, atol=1e-9), name
            if seen_position is not None:
                assert np.allclose(seen_position, position, atol=1e-9), name
    shared = [
        *app.jog.sliders,
        app.status.mode,
        app.status.jog_speed,
        app.program.speed,
        app.program.file,
        app.jog.frame,
        app.jog.cart_mode,
        app.jog.increment,
    ]
    watchers = [
        v
        for r, v in zip(roles, load.views, strict=True)
        if r in ("observer", "cartesian", "runner")
    ] + [late_view]
    for v in watchers:
        for h in shared:
            assert v.values[h._impl.uuid] == pytest.approx(h.value, abs=1e-9), h.label
    # no browser was ever shown a value that another browser forged
    for role, v in zip(roles, load.views, strict=True):
        assert role == "garbage" or v.bad_values == [], (role, v.bad_values)
    assert late_view.bad_values == []
    # a browser is only ever told about refusals of its own input; nobody saw an internal error
    for role, c in zip(roles, load.clients, strict=True):
        allowed = allowed_refusals(role, ur5)
        for p in c.notifications():
            assert p["title"] not in ("Internal error", "Error", "Motion stopped"), p
            if p["title"] == "Not done" and allowed is not None:
                assert p["body"].split(": ", 1)[0] in allowed, (role, p["body"])
    assert not any(isinstance(n.title, str) and n.title.startswith("Internal") for n in app.ui.log)
    # only the garbage client was dropped (each time it sent a frame that is not a message)
    assert all(
        not c.closed.is_set() for r, c in zip(roles, load.clients, strict=True) if r != "garbage"
    )
    # the program file: parseable, only valid point names, the taught ones there
    program = parse_program(file_text(app))
    assert not program.errors
    assert all(point_name(name) == name for name in program.points)
    assert not set(INVALID_POINT_NAMES) & set(program.points)
    assert report.taught and set(report.taught) <= set(program.points)
    assert sorted(p.name for p in store.iterdir()) == ["demo.pnd", "demo.pnd.bak"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["programs"]
    # memory, threads and the server's buffers stay bounded
    start = sampler.at_warm_up
    assert at_end["rss"] - start["rss"] < 50 * 2**20
    assert at_end["threads"] <= start["threads"] + 6
    assert at_end["buffered"] - start["buffered"] < 400
    assert not app.server.gui._current_file_upload_states
    assert len(app.teach.pending) <= 1
