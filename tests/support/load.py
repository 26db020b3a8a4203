"""A load generator: ten raw clients working a pendant at once (see :data:`LOAD_ROLES`), each
with its role, measuring the jog latency and keeping what each saw small so that a long run
keeps its memory bounded. Used by ``tests/test_web_load.py`` and ``benchmarks/web_load.py``.

A load is a fixed amount of work (:class:`Workload`), not what fits in some seconds: the probe
measures a given number of slider reversals, each to its answer; the runner, the teacher and
the garbage client do a given number of runs, teaches and garbage frames; the other clients
keep dragging and holding until all of that is done. A slow machine makes the load last
longer; it never changes what is counted.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import threading
import time
from collections.abc import Iterator

import msgspec
import numpy as np
from viser import _messages
from websockets.exceptions import ConnectionClosed

from pendant.web.security import MAX_TEXT_BYTES, MAX_VALUE_BYTES, value_problem

from .wire import RawClient

__all__ = [
    "LOAD_ROLES",
    "GARBAGE_FRAMES",
    "INVALID_POINT_NAMES",
    "Load",
    "LoadReport",
    "Workload",
    "MAX_WAIT",
    "ClientView",
    "Reversal",
    "revolute_delta",
]


def revolute_delta(wxyz_from, wxyz_to, axis=(0.0, 0.0, 1.0)) -> float:
    """The signed angle [rad] about `axis` (in the frame's parent joint frame) between two
    orientations of a frame that one revolute joint turns: the joint's motion between them,
    whatever the joint's origin rotation."""
    aw, ax, ay, az = (float(v) for v in wxyz_from)
    bw, bx, by, bz = (float(v) for v in wxyz_to)
    # conj(a) * b
    w = aw * bw + ax * bx + ay * by + az * bz
    x = aw * bx - ax * bw - ay * bz + az * by
    y = aw * by + ax * bz - ay * bw - az * bx
    z = aw * bz - ax * by + ay * bx - az * bw
    s = x * axis[0] + y * axis[1] + z * axis[2]
    return math.remainder(2.0 * math.atan2(s, w), 2.0 * math.pi)


LOAD_ROLES = (
    "probe",
    "joints",
    "joints",
    "joints",
    "cartesian",
    "cartesian",
    "teacher",
    "runner",
    "garbage",
    "observer",
)
"""The ten browsers of a :class:`Load`:

* ``probe``: well-behaved; drags the first joint's slider back and forth at the GUI rate and
  measures the jog latency (:class:`Reversal`);
* ``joints``: drag the other joints' sliders at the GUI rate to random values, some beyond
  the limits, some NaN or infinite, some of the wrong type;
* ``cartesian``: hold the Z jog buttons (base frame) and release them;
* ``teacher``: teaches points with valid names and invalid ones (``../x``, empty, unicode,
  too long, a keyword), touches up existing ones (confirming or cancelling the dialog);
* ``runner``: runs the program and stops it;
* ``garbage``: values of the wrong type, too large, for ids that do not exist, clicks on
  disabled buttons, lying uploads, and now and then a frame that is not a message at all
  (then reconnects when the server drops it);
* ``observer``: a browser that only watches.
"""
GARBAGE_FRAMES = (
    b"\xc1\xc1 not msgpack",
    msgspec.msgpack.encode({"type": "NoSuchMessage"}),
    "a text frame",
    msgspec.msgpack.encode([1, 2, 3]),
)
"""Frames that are not viser messages (the server drops the connection that sends one)."""
INVALID_POINT_NAMES = (
    "../x",
    "",
    "   ",
    "ñame",
    "名前",
    "p" * 40,
    "x" * 3000,
    "PTP",
    "1abc",
    "a-b",
    "../../etc/passwd",
)
"""Point names the teacher tries; each must be refused."""
MAX_WAIT = 2.0
"""How long the probe waits for the answer to a reversal before it gives up on it [s] (an
operator would have let go of the slider long before)."""
_HOLD_HZ = 20.0  # the jog buttons' hold-callback rate (pendant.web.panels.jog)
_RUN_MARGIN = (0.1, 0.5)  # [s] around a run, before and after: jogging is refused then
_NODE_CREATED = ("FrameMessage", "MeshMessage", "GlbMessage")  # the robot's scene nodes
_MINUS = "\u2212"
_COUNTED = ("probe", "runner", "teacher", "garbage")  # roles with a count to do


@dataclasses.dataclass(frozen=True)
class Workload:
    """What the counted roles of a :class:`Load` do before it ends."""

    reversals: int = 40
    """Slider reversals the probe measures outside program runs."""
    runs: int = 3
    """Program runs (Run, then STOP after 0.5 to 1 s) of the runner."""
    teaches: int = 16
    """Teach attempts of the teacher (valid names, invalid ones, touch-ups)."""
    garbage_frames: int = 3
    """Frames that are not messages sent by the garbage client (each drops it)."""
    timeout: float = 120.0
    """The load fails when not done after this long [s]."""


@dataclasses.dataclass(frozen=True)
class Reversal:
    """The probe reversed the direction of its slider drag."""

    t: float
    """When the reversing slider message was sent [s, perf_counter]."""
    direction: int
    """+1 or -1: the way the joint must now move."""
    latency: float | None
    """From the message to the first robot pose received that moved the joint that way
    [s]; None when none came within :data:`MAX_WAIT`."""
    end: float
    """When the probe stopped waiting for it: the answer, else when it gave up [s]."""


def overlaps_run(t: float, end: float, runs) -> bool:
    """Whether [t, end] overlaps a program run (jogging is refused then), with margins;
    `runs` holds (Run clicked, STOP clicked) times, STOP inf while the run goes on."""
    before, after = _RUN_MARGIN
    return any(a - before < end and t < b + after for a, b in runs)


@dataclasses.dataclass
class LoadReport:
    """What a :meth:`Load.run` did and saw."""

    duration: float
    """Length of the load [s]."""
    roles: tuple[str, ...]
    workload: Workload
    sent: list[int]
    """Messages each client sent."""
    frames: list[int]
    """Websocket frames each client received."""
    reversals: list[Reversal]
    """The probe's reversals outside program runs, the first :attr:`Workload.reversals`."""
    skipped: int
    """Reversals left out: a program run overlapped them."""
    runs: list[tuple[float, float]]
    """(Run clicked, STOP clicked) [s, perf_counter] of each program run."""
    reconnects: int
    """Times the garbage client was dropped by the server and connected again."""
    teaches: int
    """Teach attempts the teacher made."""
    taught: list[str]
    """Point names the teacher was told were taught."""
    errors: list[str]
    """Failures inside the clients' loops (a well-behaved client must have none)."""
    max_gap: float
    """Longest time the observer received nothing, during the load [s]."""

    def latencies(self) -> list[float]:
        """Jog latencies of the measured reversals [s]; an unanswered one counts as
        :data:`MAX_WAIT` (never inf: a percentile stays a number)."""
        return [MAX_WAIT if r.latency is None else r.latency for r in self.reversals]

    def unanswered(self) -> int:
        return sum(r.latency is None for r in self.reversals)

    def messages_per_second(self) -> float:
        return sum(self.sent) / self.duration

    def frames_per_second(self) -> float:
        return sum(self.frames) / self.duration

    def latency_stats(self) -> tuple[float, float, float, int]:
        """(median, p95, max) jog latency [s] (nearest rank) and the number of samples."""
        lat = sorted(self.latencies())
        if not lat:
            return math.nan, math.nan, math.nan, 0

        def pct(p):
            return lat[min(len(lat) - 1, math.ceil(p * len(lat)) - 1)]

        return pct(0.5), pct(0.95), lat[-1], len(lat)


class ClientView:
    """What one client saw, kept small (the latest robot poses and GUI values, the probe's
    joint motion, the observer's gaps) so that a long load keeps its memory bounded."""

    def __init__(self, root: str, probe_frame: str, probe_axis):
        self.root = root
        self.probe_frame = probe_frame
        self.probe_axis = probe_axis
        self.poses: dict[str, list] = {}
        """Robot frame name -> [wxyz, position] last received."""
        self.values: dict[str, object] = {}
        """GUI element uuid -> value last received."""
        self.disabled: dict[str, bool] = {}
        self.bad_values: list[tuple] = []
        """(label, value, why) of values received that no browser should be shown."""
        self._inputs: dict[str, dict] = {}
        self.moves: list[tuple[float, float]] = []
        """(time, joint motion [rad]) of the probe frame, one per orientation received."""
        self.window = (math.inf, -math.inf)
        self.max_gap = 0.0
        self._last_t = None
        self._lock = threading.Lock()

    def feed(self, m: dict) -> None:
        t = m["_t"]
        if t != self._last_t:
            if self._last_t is not None and self.window[0] <= t <= self.window[1]:
                self.max_gap = max(self.max_gap, t - max(self._last_t, self.window[0]))
            self._last_t = t
        kind = m.get("type")
        with self._lock:
            if kind in _NODE_CREATED and m["name"].startswith(self.root):
                self.poses[m["name"]] = [(1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)]  # viser's default
            elif kind == "SetOrientationMessage" and m["name"].startswith(self.root):
                pose = self.poses.setdefault(m["name"], [None, None])
                if m["name"] == self.probe_frame and pose[0] is not None:
                    self.moves.append((t, revolute_delta(pose[0], m["wxyz"], self.probe_axis)))
                pose[0] = tuple(m["wxyz"])
            elif kind == "SetPositionMessage" and m["name"].startswith(self.root):
                self.poses.setdefault(m["name"], [None, None])[1] = tuple(m["position"])
            elif kind == "GuiUpdateMessage":
                updates, uuid = m["updates"], m["uuid"]
                if uuid in self._inputs:  # limits and options: any seen so far (viser may
                    spec = self._inputs[uuid]  # reorder a value and its new options)
                    if updates.get("options") is not None:
                        spec["options"] = set(spec.get("options") or ()) | set(updates["options"])
                    for key, pick in (("min", min), ("max", max)):
                        if updates.get(key) is not None and spec.get(key) is not None:
                            spec[key] = pick(spec[key], updates[key])
                if "value" in updates:
                    self._check(uuid, updates["value"])
                    self.values[uuid] = updates["value"]
                if "disabled" in updates:
                    self.disabled[uuid] = updates["disabled"]
            elif kind and kind.startswith("Gui") and "value" in m and "uuid" in m:
                props = m.get("props") if isinstance(m.get("props"), dict) else {}
                self._inputs[m["uuid"]] = dict(props, _value=m["value"])
                self.values[m["uuid"]] = m["value"]
                if "disabled" in props:
                    self.disabled[m["uuid"]] = props["disabled"]

    def _check(self, uuid: str, value) -> None:
        """Record a value no browser should be shown for this input (of another type, not
        finite, outside its limits or options, too large)."""
        spec = self._inputs.get(uuid)
        if spec is None:
            return
        problem = value_problem(spec["_value"], value)
        if problem is None and isinstance(value, int | float) and not isinstance(value, bool):
            lo, hi = spec.get("min"), spec.get("max")
            if (lo is not None and value < lo) or (hi is not None and value > hi):
                problem = f"outside [{lo}, {hi}]"
        if problem is None and spec.get("options") is not None and value not in spec["options"]:
            problem = "not an option"
        if problem is None and isinstance(value, str):
            limit = MAX_TEXT_BYTES if spec.get("multiline") else MAX_VALUE_BYTES
            if len(value.encode("utf-8", "replace")) > limit:
                problem = f"{len(value)} characters"
        if problem is not None and len(self.bad_values) < 20:
            self.bad_values.append((spec.get("label"), _brief_value(value), problem))

    def robot_poses(self) -> dict[str, tuple]:
        with self._lock:
            return {name: tuple(p) for name, p in self.poses.items()}


def _brief_value(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _keep(m: dict) -> bool:
    """Messages a load client keeps: GUI elements (to find them by label), dialogs,
    notifications; not the stream of poses and values (the views keep the latest)."""
    kind = m.get("type", "")
    if kind == "GuiUpdateMessage":
        return not ({"value", "content"} & set(m["updates"]))
    return kind.startswith("Gui") or kind in (
        "NotificationShowMessage",
        "FileTransferPartAck",
        "ReplayDoneMessage",
    )


class Load:
    """Several raw clients working a pendant at once, as in ``LOAD_ROLES``.

    Args:
        port: The pendant's port on 127.0.0.1.
        joint_labels: Labels of the joint sliders, in joint order (the probe drags the first).
        probe_frame: Scene name of the frame the first joint turns.
        probe_axis: That joint's axis in its frame.
        roles: One role per client (see :data:`LOAD_ROLES`).
        seed: Seed of the clients' random choices.
        rate: Messages per second of each dragging client (a browser sends about 20).
        root: Scene name prefix of the robot's frames.
    """

    def __init__(
        self,
        port: int,
        joint_labels,
        *,
        probe_frame: str,
        probe_axis=(0.0, 0.0, 1.0),
        roles=LOAD_ROLES,
        seed: int = 0,
        rate: float = 20.0,
        root: str = "/robot/",
    ):
        self.port = port
        self.origin = f"http://127.0.0.1:{port}"
        self.joint_labels = list(joint_labels)
        self.roles = tuple(roles)
        self.rate = rate
        self.probe_frame, self.probe_axis, self.root = probe_frame, probe_axis, root
        self.seeds = np.random.SeedSequence(seed).spawn(len(self.roles))
        self.views = [ClientView(root, probe_frame, probe_axis) for _ in self.roles]
        self.clients: list[RawClient | None] = [None] * len(self.roles)
        self.sent = [0] * len(self.roles)
        self.errors: list[str] = []
        self.workload = Workload()
        self._lock = threading.Lock()
        self._reversals: list[Reversal] = []
        self._runs: list[list[float]] = []  # [Run clicked, STOP clicked (inf until then)]
        self._taught: list[str] = []
        self._teaches = 0
        self._reconnects = 0
        self._counted: set[int] = set()  # clients whose counted work is not done yet
        self._first_teach = threading.Event()  # the runner starts once a point was taught
        self._stop = threading.Event()

    # ------------------------------------------------------------ clients
    def _connect(self, k: int) -> RawClient:
        c = self._client(self.views[k])
        self.clients[k] = c
        return c

    def _client(self, view: ClientView) -> RawClient:
        c = RawClient(self.port, origin=self.origin, keep=_keep, on_message=view.feed)
        c.wait_for(lambda m: m.get("type") == "ReplayDoneMessage")  # has the whole state
        return c

    def watch(self) -> tuple[RawClient, ClientView]:
        """One more client, that only watches (one joining late, say), once it has been sent
        the whole state; the caller closes it."""
        view = ClientView(self.root, self.probe_frame, self.probe_axis)
        return self._client(view), view

    def connect(self) -> None:
        """Connect every client (and wait until each has the GUI)."""
        for k in range(len(self.roles)):
            self._connect(k)

    def close(self) -> None:
        self._stop.set()
        for c in self.clients:
            if c is not None:
                c.close()

    def _send(self, k: int, fn, *args, **kwargs):
        c = self.clients[k]
        out = fn(c, *args, **kwargs)
        self.sent[k] += 1
        return out

    def _done(self, k: int) -> None:
        """Client `k` did its counted work; the load ends when every such client has."""
        with self._lock:
            self._counted.discard(k)
            if not self._counted:
                self._stop.set()

    # ------------------------------------------------------------ running
    def run(self, workload: Workload | None = None) -> LoadReport:
        """Every client does its role until the counted roles (probe, runner, teacher,
        garbage) have done `workload`; then the runner presses STOP. Returns what happened."""
        self.workload = workload = workload or Workload()
        if self.clients[0] is None:
            self.connect()
        t0 = time.perf_counter()
        for v in self.views:
            v.window = (t0, math.inf)
        self._stop.clear()
        self._counted = {k for k, r in enumerate(self.roles) if r in _COUNTED}
        if "teacher" not in self.roles or workload.teaches == 0:
            self._first_teach.set()
        threads = [
            threading.Thread(target=self._role, args=(k,), daemon=True, name=f"load-{k}-{role}")
            for k, role in enumerate(self.roles)
        ]
        for t in threads:
            t.start()
        if not self._stop.wait(workload.timeout):
            with self._lock:
                left = sorted(self.roles[k] for k in self._counted)
            self.errors.append(
                f"the load was not done after {workload.timeout:.0f} s: {', '.join(left)} "
                f"still working ({self._progress()})"
            )
            self._stop.set()
        t_end = time.perf_counter()
        for v in self.views:
            v.window = (t0, t_end)
        for t in threads:
            t.join(timeout=15.0)
        if any(t.is_alive() for t in threads):
            self.errors.append("a client loop did not end")
        if "runner" in self.roles:  # then STOP: the last jog targets can be far away
            k = self.roles.index("runner")
            self._send(k, RawClient.set_value, self.clients[k].gui("STOP")["uuid"], True)
        runs = [(a, b) for a, b in self._runs]
        measured = [r for r in self._reversals if not overlaps_run(r.t, r.end, runs)]
        observer = [v for r, v in zip(self.roles, self.views, strict=True) if r == "observer"]
        return LoadReport(
            duration=t_end - t0,
            roles=self.roles,
            workload=workload,
            sent=list(self.sent),
            frames=[0 if c is None else c.frames_received for c in self.clients],
            reversals=measured[: workload.reversals],
            skipped=len(self._reversals) - len(measured),
            runs=runs,
            reconnects=self._reconnects,
            teaches=self._teaches,
            taught=list(self._taught),
            errors=list(self.errors),
            max_gap=max((v.max_gap for v in observer), default=math.nan),
        )

    def _progress(self) -> str:
        w = self.workload
        return (
            f"{self._measured(math.inf)}/{w.reversals} reversals, {len(self._runs)}/{w.runs} "
            f"runs, {self._teaches}/{w.teaches} teaches, {self._reconnects}/"
            f"{w.garbage_frames} garbage frames"
        )

    def _measured(self, before: float) -> int:
        """Reversals that ended before `before` and that no run overlapped: a run clicked
        later cannot overlap them (its Run time is recorded before the click)."""
        with self._lock:
            runs = [tuple(r) for r in self._runs]
        return sum(
            r.end < before and not overlaps_run(r.t, r.end, runs) for r in list(self._reversals)
        )

    def _role(self, k: int) -> None:
        role = self.roles[k]
        rng = np.random.default_rng(self.seeds[k])
        try:
            getattr(self, f"_{role}")(k, rng)
        except Exception as exc:  # recorded: the test says which client failed
            if not (role == "garbage" and self._stop.is_set()):
                self.errors.append(f"client {k} ({role}): {type(exc).__name__}: {exc}")
            self._stop.set()  # a failed client cannot finish its work: end the load now

    def _ticks(self, rate: float) -> Iterator[int]:
        """0, 1, 2... at `rate` per second until the load stops (bounded in count too)."""
        period = 1.0 / rate
        next_t = time.perf_counter()
        for n in range(int(self.workload.timeout * rate) + 2):
            if self._stop.is_set():
                return
            yield n
            next_t += period
            self._stop.wait(max(0.0, next_t - time.perf_counter()))

    def _sleep(self, seconds: float) -> None:
        self._stop.wait(max(0.0, seconds))

    # ------------------------------------------------------------ roles
    def _probe(self, k, rng) -> None:
        c, view = self.clients[k], self.views[k]
        slider = c.gui(self.joint_labels[0])["uuid"]
        with view._lock:
            if self.probe_frame not in view.poses:
                raise RuntimeError(f"no pose received for {self.probe_frame}")
            ref_wxyz = view.poses[self.probe_frame][0]
        ref = math.radians(float(view.values[slider]))
        per_direction = max(2, round(0.2 * self.rate))  # ticks: at least 0.2 s each way
        direction, target = 1, 0.0
        t_rev, seen, ticks, answer = None, 0, 0, None
        for _ in self._ticks(self.rate):
            now = time.perf_counter()
            if t_rev is not None and answer is None:  # the first pose moving the new way
                with view._lock:
                    moves = view.moves[seen:]
                answer = next(
                    (tm for tm, dq in moves if tm > t_rev and dq * direction > 1e-7), None
                )
                seen += len(moves)
            ticks += 1
            waited = t_rev is not None and now - t_rev >= MAX_WAIT
            if t_rev is None or (answer is not None and ticks >= per_direction) or waited:
                if t_rev is not None:
                    latency = None if answer is None else answer - t_rev
                    end = now if answer is None else answer
                    with self._lock:
                        self._reversals.append(Reversal(t_rev, direction, latency, end))
                    if self._measured(time.perf_counter() - 2 * _RUN_MARGIN[0]) >= (
                        self.workload.reversals
                    ):
                        self._done(k)
                        return
                with view._lock:
                    wxyz = view.poses[self.probe_frame][0]
                    seen = len(view.moves)
                angle = math.degrees(ref + revolute_delta(ref_wxyz, wxyz, self.probe_axis))
                direction = -direction if abs(angle) < 45.0 else (-1 if angle > 0 else 1)
                target = round(angle + 3.0 * direction, 1)
                t_rev = self._send(k, RawClient.set_value, slider, target)
                ticks, answer = 0, None
            else:
                target = round(target + 0.5 * direction, 1)
                self._send(k, RawClient.set_value, slider, target)

    def _joints(self, k, rng) -> None:
        c = self.clients[k]
        sliders = [c.gui(label) for label in self.joint_labels[1:]]
        wrong = ("abc", "12", None, [1.0], True, {"x": 1})
        for _ in self._ticks(self.rate):
            s = sliders[int(rng.integers(len(sliders)))]
            lo, hi = float(s["props"]["min"]), float(s["props"]["max"])
            r = rng.random()
            if r < 0.8:
                value = round(float(rng.uniform(max(lo, -170.0), min(hi, 170.0))), 1)
            elif r < 0.9:  # beyond the limits: clamped
                value = float(rng.choice([-1.0, 1.0]) * (hi + rng.uniform(1.0, 400.0)))
            elif r < 0.95:  # refused
                value = float(rng.choice([math.nan, math.inf, -math.inf]))
            else:  # the wrong type: refused
                value = wrong[int(rng.integers(len(wrong)))]
            self._send(k, RawClient.set_value, s["uuid"], value)

    def _cartesian(self, k, rng) -> None:
        c = self.clients[k]
        buttons = [c.gui(f"Z {_MINUS}")["uuid"], c.gui("Z +")["uuid"]]
        while not self._stop.is_set():
            b = buttons[int(rng.integers(2))]
            held = round(float(rng.uniform(0.2, 0.6)) * _HOLD_HZ)  # ticks: 0.2 to 0.6 s
            for n in self._ticks(_HOLD_HZ):
                if n >= held:
                    break
                self._send(k, RawClient.hold, b, _HOLD_HZ)
            self._send(k, RawClient.set_value, b, True)  # released: the click
            self._sleep(float(rng.uniform(0.05, 0.3)))

    def _teacher(self, k, rng) -> None:
        c = self.clients[k]
        name, teach = c.gui("Point name")["uuid"], c.gui("Teach point")["uuid"]
        fresh = 0
        for attempt in range(self.workload.teaches):
            if self._stop.is_set():
                return
            r = 0.0 if attempt == 0 else rng.random()  # the first: a new point, taught
            if r < 0.45:
                fresh += 1
                value = f"t{k}_{fresh}"
            elif r < 0.85:
                value = INVALID_POINT_NAMES[int(rng.integers(len(INVALID_POINT_NAMES)))]
            else:
                value = str(rng.choice(["home", "a"]))
            start = len(c.messages)
            self._send(k, RawClient.set_value, name, value)
            self._send(k, RawClient.set_value, teach, True)
            self._teaches += 1
            if attempt == 0:  # before any run (the runner waits for it): it must be taught
                c.wait_for(
                    lambda m: (
                        m.get("type") == "NotificationShowMessage"
                        and m["props"]["title"] == "Point taught"
                    ),
                    start=start,
                )
                self._first_teach.set()
            if value in ("home", "a"):  # an existing point: this browser is asked to confirm
                try:
                    c.wait_for(
                        lambda m: (
                            m.get("type") == "GuiButtonMessage"
                            and m["props"].get("label") == "Cancel"
                        ),
                        start=start,
                        timeout=1.0,
                    )
                except TimeoutError:
                    pass  # refused (a program runs)
                else:
                    label = f"Touch up {value}" if rng.random() < 0.5 else "Cancel"
                    button = c.wait_for(
                        lambda m, lb=label: (
                            m.get("type") == "GuiButtonMessage" and m["props"].get("label") == lb
                        ),
                        start=start,
                    )
                    self._send(k, RawClient.set_value, button["uuid"], True)
            self._sleep(float(rng.uniform(0.2, 0.4)))
        time.sleep(0.5)  # the last answers
        for p in c.notifications():
            if p["title"] == "Point taught":
                self._taught.append(p["body"].split(" ", 1)[0])
        self._done(k)

    def _runner(self, k, rng) -> None:
        c = self.clients[k]
        run, stop = c.gui("Run")["uuid"], c.gui("STOP")["uuid"]
        try:
            if not self._first_teach.wait(30.0):
                raise RuntimeError("the teacher's first point was not taught")
            self._sleep(0.5)
            for _ in range(self.workload.runs):
                if self._stop.is_set():
                    return
                window = [time.perf_counter(), math.inf]
                with self._lock:
                    self._runs.append(window)  # before the click: see Load._measured
                self._send(k, RawClient.set_value, run, True)
                self._sleep(float(rng.uniform(0.5, 1.0)))
                window[1] = self._send(k, RawClient.set_value, stop, True)
                self._sleep(float(rng.uniform(1.5, 2.5)))
            self._done(k)
        finally:
            self._send(k, RawClient.set_value, stop, True)

    def _garbage(self, k, rng) -> None:
        c = self.clients[k]
        next_frame = time.perf_counter() + 1.0
        frames = 0
        if self.workload.garbage_frames == 0:
            self._done(k)
        while not self._stop.is_set():
            try:
                if frames < self.workload.garbage_frames and time.perf_counter() >= next_frame:
                    self._send(
                        k,
                        RawClient.send_bytes,
                        GARBAGE_FRAMES[int(rng.integers(len(GARBAGE_FRAMES)))],
                    )
                    frames += 1
                    next_frame = time.perf_counter() + float(rng.uniform(1.0, 2.0))
                    if not c.closed.wait(5.0):
                        raise RuntimeError("the server kept a connection that sent garbage")
                else:
                    self._garbage_message(k, c, rng)
                    self._sleep(float(rng.uniform(0.01, 0.05)))
                    continue
            except ConnectionClosed:
                pass
            c.close()
            c = self._connect(k)
            self._reconnects += 1
            if frames == self.workload.garbage_frames:
                self._done(k)  # then garbage messages (not frames) until the load ends

    def _garbage_message(self, k, c: RawClient, rng) -> None:
        view = self.views[k]
        r = int(rng.integers(9))
        send = functools.partial(self._send, k)
        if r == 0:  # the wrong type for an input of every kind
            label, value = [
                ("Jog speed [%]", "fast"),
                ("Mode", 7),
                ("Increment", None),
                ("Program speed [%]", [1]),
                ("Start at line", "x"),
                ("TCP gizmo", "yes"),
                ("Point name", 42),
                ("Frame", 1.5),
                ("Run", "yes"),
                ("Upload .pnd", "file"),
            ][int(rng.integers(10))]
            send(RawClient.set_value, c.gui(label)["uuid"], value)
        elif r == 1:  # too large
            label = ["Rename to", "File name", "Point name"][int(rng.integers(3))]
            send(RawClient.set_value, c.gui(label)["uuid"], "r" * int(rng.integers(5000, 20000)))
        elif r == 2:  # ids that do not exist, attributes that are not values
            send(RawClient.set_value, f"no-such-{int(rng.integers(1000))}", 1.0)
            send(RawClient.hold, "no-such", _HOLD_HZ)
            send(RawClient.hold, c.gui("Z +")["uuid"], 13.0)
            send(
                RawClient.send, _messages.GuiUpdateMessage(c.gui("Run")["uuid"], {"removed": True})
            )
        elif r == 3:  # clicks on disabled buttons
            for label in ("Save text", "Create", "Delete", "Rename"):
                uuid = c.gui(label)["uuid"]
                if view.disabled.get(uuid):
                    send(RawClient.set_value, uuid, True)
        elif r == 4:  # uploads that lie or name files outside
            up = c.gui("Upload .pnd")["uuid"]
            name = ["../evil.pnd", "/tmp/evil.pnd", "demo.pnd.bak", "sub/evil.pnd", ".evil.pnd"][
                int(rng.integers(5))
            ]
            send(RawClient.upload, up, name, b"ROBOT ur5\n# evil\n")
            send(RawClient.upload, up, "empty.pnd", b"")
            send(RawClient.upload, up, "liar.pnd", b"#" * 4096, size_bytes=10)
            send(RawClient.upload, up, "parts.pnd", b"ROBOT ur5\n", part_count=10**6)
        elif r == 5:  # out of range: clamped
            label = ["Jog speed [%]", "Program speed [%]", "Start at line"][int(rng.integers(3))]
            send(RawClient.set_value, c.gui(label)["uuid"], float(rng.choice([-1e9, 1e9])))
        elif r == 6:
            send(RawClient.send, _messages.ShareUrlRequest())
        elif r == 7:  # a forged option
            label = ["Mode", "Frame", "Jog", "Increment"][int(rng.integers(4))]
            send(RawClient.set_value, c.gui(label)["uuid"], "../forged")
        else:  # a step group hidden while a program runs, with a forged value
            send(RawClient.set_value, c.gui(f"J2 {_MINUS}/+")["uuid"], "++")

    def _observer(self, k, rng) -> None:
        self._stop.wait(self.workload.timeout)
