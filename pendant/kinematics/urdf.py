"""Reading a URDF safely before Pinocchio sees it.

Pinocchio's URDF parser trusts its input: missing limits become zeros or infinities, a loop or a
second root is an opaque C++ exception. This module checks the file first and reports what is
wrong, naming the file and the joint or link. It also makes every joint one we can teach with:
``continuous`` joints become revolute joints limited to +-360 deg, as on real controllers, and
``floating`` and ``planar`` joints (a free-flying or mobile base) become fixed joints: the base
is held at the joint's origin.

A moving joint whose limits are unusable (no ``<limit>``, no or a zero velocity limit, no or an
inverted position range) is not refused here: it may be a joint off the arm (a caster wheel, a
finger), which loading holds fixed. Its problem is recorded in :attr:`UrdfInfo.limit_problems`
and the loader refuses the robot only if the joint is one it would move.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ..errors import RobotLoadError

__all__ = ["UrdfJoint", "UrdfInfo", "UrdfPlacement", "read_urdf", "MAX_URDF_BYTES"]

MAX_URDF_BYTES = 20 * 1024 * 1024
"""URDF files larger than this are refused (a robot description is kilobytes)."""

CONTINUOUS_LIMIT = 2.0 * math.pi
"""Range given to continuous joints [rad]: -360 deg to +360 deg."""

_MOVING = {"revolute", "continuous", "prismatic"}
_KNOWN = _MOVING | {"fixed", "floating", "planar"}


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    type: str
    """'revolute' or 'prismatic' (continuous joints are reported as revolute)."""
    parent: str
    child: str
    mimic: str | None
    """Name of the joint this one mimics, or None."""


@dataclass(frozen=True)
class UrdfPlacement:
    """One joint of the checked URDF as Pinocchio builds it (continuous joints as revolute,
    floating and planar ones fixed): where it sits on its parent link, and how it moves."""

    name: str
    type: str
    """'revolute', 'prismatic' or 'fixed'."""
    parent: str
    child: str
    xyz: tuple[float, float, float]
    """Origin of the joint frame in the parent link's frame [m]."""
    rpy: tuple[float, float, float]
    """Its orientation there: roll, pitch, yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    axis: tuple[float, float, float]
    """Unit axis in the joint frame (moving joints)."""
    lower: float = 0.0
    """Position limits [rad or m] and velocity limit [rad/s or m/s] as Pinocchio reads them
    (moving joints; the placeholders of :attr:`UrdfInfo.limit_problems` included)."""
    upper: float = 0.0
    velocity: float = 0.0
    mimic: bool = False


@dataclass(frozen=True)
class UrdfInfo:
    """A checked URDF, ready for Pinocchio."""

    path: Path
    xml: str
    """The (possibly rewritten) URDF text."""
    robot_name: str
    root_link: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    """Moving joints, in file order."""
    mesh_uris: tuple[str, ...]
    """Every visual mesh filename, as written."""
    limit_problems: dict[str, tuple[str, str]]
    """Joint name -> (kind, message) for joints whose limits cannot be used as written; kind
    is 'velocity' (a missing or non-positive velocity limit) or 'position'. Such a joint
    is given placeholder limits in :attr:`xml` (so that the model builds) and must be held
    fixed or given limits by a ``robot.toml``."""
    fixed_bases: tuple[str, ...] = ()
    """Names of the floating and planar joints made fixed (the base held at their origin)."""
    placements: tuple[UrdfPlacement, ...] | None = None
    """Every joint (fixed ones too) in file order, for kinematics without Pinocchio; None
    when an origin or a limit is not plain numbers (Pinocchio then decides what it means)."""


def _fail(path: Path, message: str) -> RobotLoadError:
    return RobotLoadError(f"{path}: {message}", spec=str(path))


def read_urdf(path: Path) -> UrdfInfo:
    """Read and check the URDF at `path`.

    Raises:
        RobotLoadError: naming the file and what is wrong with it.
    """
    try:
        size = path.stat().st_size
        if size > MAX_URDF_BYTES:
            raise _fail(path, f"file is {size} bytes, more than the {MAX_URDF_BYTES} allowed")
        raw = path.read_bytes()
    except OSError as exc:
        raise _fail(path, f"cannot read: {exc.strerror or exc}") from exc
    # Document type declarations allow entity expansion ("billion laughs") and external
    # entities; no robot description needs them.
    if b"<!DOCTYPE" in raw or b"<!ENTITY" in raw:
        raise _fail(path, "DOCTYPE/ENTITY declarations are not allowed in a URDF")
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        line, col = exc.position
        raise _fail(path, f"line {line}, column {col + 1}: not well-formed XML ({exc})") from exc
    if root.tag != "robot":
        raise _fail(path, f"the root element is <{root.tag}>, expected <robot>")

    links = [el.get("name") for el in root.findall("link")]
    if not links or any(not n for n in links):
        raise _fail(path, "every <link> needs a name, and there must be at least one")
    if len(set(links)) != len(links):
        dup = sorted({n for n in links if links.count(n) > 1})
        raise _fail(path, f"link names used twice: {', '.join(dup)}")
    link_set = set(links)

    joints: list[UrdfJoint] = []
    problems: dict[str, tuple[str, str]] = {}
    fixed_bases: list[str] = []
    child_of: dict[str, str] = {}
    names: set[str] = set()
    for el in root.findall("joint"):
        name, jtype = el.get("name"), el.get("type")
        where = f"joint {name!r}"
        if not name:
            raise _fail(path, "a <joint> has no name")
        if name in names:
            raise _fail(path, f"{where} is defined twice")
        names.add(name)
        if jtype not in _KNOWN:
            raise _fail(path, f"{where} has type {jtype!r}; expected one of {sorted(_KNOWN)}")
        parent_el, child_el = el.find("parent"), el.find("child")
        parent = parent_el.get("link") if parent_el is not None else None
        child = child_el.get("link") if child_el is not None else None
        if parent not in link_set or child not in link_set:
            raise _fail(path, f"{where} connects unknown links {parent!r} -> {child!r}")
        if child in child_of:
            raise _fail(
                path,
                f"{where}: link {child!r} is already the child of joint {child_of[child]!r} "
                "(a kinematic loop; URDF describes trees only)",
            )
        child_of[child] = name
        if jtype in ("floating", "planar"):
            # a free-flying or mobile base: a teach pendant moves the arm on a fixed base
            el.set("type", "fixed")
            for tag in ("limit", "axis", "mimic"):
                for sub in el.findall(tag):
                    el.remove(sub)
            fixed_bases.append(name)
            continue
        if jtype not in _MOVING:
            continue
        problem = _check_limits(path, el, where, jtype)
        if problem is not None:
            problems[name] = problem
        axis = el.find("axis")
        if axis is not None:
            try:
                xyz = [float(v) for v in axis.get("xyz", "1 0 0").split()]
            except ValueError as exc:
                raise _fail(path, f"{where}: axis xyz is not three numbers") from exc
            if len(xyz) != 3 or not all(map(math.isfinite, xyz)) or math.hypot(*xyz) < 1e-9:
                raise _fail(path, f"{where}: axis xyz must be three finite numbers, not zero")
        lim = el.find("limit")
        if lim.get("effort") is None:
            lim.set("effort", "0")  # urdfdom insists on it; pendant does not use it
        if jtype == "continuous":
            el.set("type", "revolute")
            lim.set("lower", repr(-CONTINUOUS_LIMIT))
            lim.set("upper", repr(CONTINUOUS_LIMIT))
        mimic = el.find("mimic")
        joints.append(
            UrdfJoint(
                name=name,
                type="prismatic" if jtype == "prismatic" else "revolute",
                parent=parent,
                child=child,
                mimic=mimic.get("joint") if mimic is not None else None,
            )
        )

    roots = [n for n in links if n not in child_of]
    if len(roots) != 1:
        raise _fail(path, f"expected one root link, found {len(roots)}: {', '.join(roots[:10])}")
    # a cycle with no root inside it (A->B->A) leaves links unreachable from the root
    children: dict[str, list[str]] = {}
    for el in root.findall("joint"):
        children.setdefault(el.find("parent").get("link"), []).append(el.find("child").get("link"))
    seen, stack = set(), [roots[0]]
    while stack:
        link = stack.pop()
        seen.add(link)
        stack += [c for c in children.get(link, []) if c not in seen]
    if seen != link_set:
        raise _fail(
            path,
            f"links not connected to the root {roots[0]!r}: "
            f"{', '.join(sorted(link_set - seen)[:10])} (a kinematic loop?)",
        )
    if not joints:
        raise _fail(path, "the robot has no moving joints")

    meshes = tuple(m.get("filename", "") for m in root.iterfind("link/visual/geometry/mesh"))
    return UrdfInfo(
        path=path,
        xml=ET.tostring(root, encoding="unicode"),
        robot_name=root.get("name", path.stem),
        root_link=roots[0],
        links=tuple(links),
        joints=tuple(joints),
        mesh_uris=meshes,
        limit_problems=problems,
        fixed_bases=tuple(fixed_bases),
        placements=_placements(root),
    )


def _numbers(text: str | None, default: tuple[float, ...]) -> tuple[float, ...]:
    if text is None:
        return default
    values = tuple(float(v) for v in text.split())
    if len(values) != len(default) or not all(map(math.isfinite, values)):
        raise ValueError(text)
    return values


def _placements(root: ET.Element) -> tuple[UrdfPlacement, ...] | None:
    """The joints of the checked (rewritten) URDF `root` as :class:`UrdfPlacement`, or None
    when one is not written in plain numbers."""
    out = []
    try:
        for el in root.findall("joint"):
            origin = el.find("origin")
            xyz = _numbers(origin.get("xyz") if origin is not None else None, (0.0, 0.0, 0.0))
            rpy = _numbers(origin.get("rpy") if origin is not None else None, (0.0, 0.0, 0.0))
            jtype = el.get("type")
            lower = upper = velocity = 0.0
            axis = (1.0, 0.0, 0.0)
            if jtype != "fixed":
                axis_el = el.find("axis")
                x, y, z = _numbers(axis_el.get("xyz") if axis_el is not None else None, axis)
                norm = math.sqrt(x * x + y * y + z * z)
                axis = (x / norm, y / norm, z / norm)
                lim = el.find("limit")
                lower = float(lim.get("lower", "0"))
                upper = float(lim.get("upper", "0"))
                velocity = float(lim.get("velocity", "0"))
            out.append(
                UrdfPlacement(
                    name=el.get("name"),
                    type=jtype,
                    parent=el.find("parent").get("link"),
                    child=el.find("child").get("link"),
                    xyz=xyz,
                    rpy=rpy,
                    axis=axis,
                    lower=lower,
                    upper=upper,
                    velocity=velocity,
                    mimic=el.find("mimic") is not None,
                )
            )
    except (ValueError, TypeError, AttributeError):
        return None
    return tuple(out)


def _check_limits(path: Path, el: ET.Element, where: str, jtype: str) -> tuple[str, str] | None:
    """Check the <limit> of a moving joint. Numbers that are not numbers (or not finite) are
    refused at once; missing or unusable limits are returned as (kind, message), with
    placeholder limits written into `el` so that the model can be built."""
    lim = el.find("limit")
    if lim is None:
        lim = ET.SubElement(el, "limit", lower="0", upper="0", velocity="0")
        return (
            "position" if jtype != "continuous" else "velocity",
            f"{where} ({jtype}) has no <limit>: position and velocity limits are "
            "needed to move it safely",
        )

    def number(attr: str) -> float | None:
        text = lim.get(attr)
        if text is None:
            return None
        try:
            value = float(text)
        except ValueError as exc:
            raise _fail(path, f"{where}: limit {attr}={text!r} is not a number") from exc
        if not math.isfinite(value):
            raise _fail(path, f"{where}: limit {attr}={text!r} is not finite")
        return value

    problem = None
    velocity = number("velocity")
    lower, upper = number("lower"), number("upper")
    if jtype != "continuous":
        if lower is None or upper is None:
            missing = "lower" if lower is None else "upper"
            problem = ("position", f"{where}: <limit> has no {missing!r}")
            lim.set("lower", "0")
            lim.set("upper", "0")
        elif not lower < upper:
            problem = (
                "position",
                f"{where}: lower limit {lower} is not below upper limit {upper} "
                "(inverted or empty range)",
            )
            lim.set("upper", repr(lower))
    if problem is None and velocity is None:
        problem = ("velocity", f"{where}: <limit> has no 'velocity'")
    elif problem is None and velocity <= 0:
        problem = ("velocity", f"{where} has velocity limit {velocity:g} in the URDF")
    if velocity is None or velocity <= 0:
        lim.set("velocity", "0")
    return problem
