"""What the 3D scene draws of a robot's URDF, read once and kept in a cache on disk.

A :class:`RobotDrawing` is the URDF's joints, the scene name of every joint's child frame and
every mesh placed in its link's frame, as viser is sent it: the GLB of the mesh with its
materials (the robot's own colours) and its vertices and faces (the tinted and translucent
copies). It is what yourdfpy and trimesh (with pycollada for COLLADA meshes) make of the
URDF, but their imports alone take 0.6 s (scipy, networkx) and the UR5's meshes 0.25 s more.
So a URDF whose meshes are binary STL, plain COLLADA or boxes is read by pendant itself
(:func:`_build_own`, :mod:`pendant.web.mesh_files`: 0.13 s for the UR5, the same drawing),
anything else by yourdfpy and trimesh; and a drawing is written to a cache file the first
time and read back from it afterwards (15 ms), with neither library imported.

The cache file is named by a hash of the URDF's path and content, the geometry drawn and the
versions of pendant, viser and the libraries that build a drawing, and records every mesh
file the URDF names with a hash of its content: a changed URDF is another file; an edited,
added or removed mesh file is noticed at the next read and the drawing built again. Files
are kept in the cache folder of :mod:`pendant.web.cache` (``PENDANT_CACHE_DIR``); a file
that cannot be read is built again and overwritten.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import RobotLoadError
from ..kinematics.catalog import MESH_RULE, mesh_file_problem, resolve_package_uri
from ..transforms import transform_from_urdf_origin
from .cache import SUFFIX, cache_dir, touch, write_atomically

__all__ = [
    "DrawnMesh",
    "RobotDrawing",
    "UrdfJoint",
    "load_drawing",
    "scene_name",
]

_FORMAT = 1  # of the cache files; raise it when their content changes
_SUFFIX = ".drawing" + SUFFIX  # numpy's .npz inside


@dataclass(frozen=True)
class UrdfJoint:
    """A joint of the URDF, as written there."""

    name: str
    kind: str
    """The URDF's type: 'revolute', 'continuous', 'prismatic', 'fixed', ..."""
    child: str
    """The child link."""
    origin: np.ndarray
    """(4, 4) child frame in the parent link's frame at q = 0 [m]."""
    axis: np.ndarray | None
    """(3,) axis in the joint frame, None when the URDF gives none."""
    mimic: tuple[str, float, float] | None
    """(joint, multiplier, offset) of a mimic joint, None otherwise."""


@dataclass(frozen=True)
class DrawnMesh:
    """One mesh of a link, in that link's frame."""

    name: str
    """Its scene name below the robot's root, e.g. ``base_link/shoulder_link/shoulder.dae``."""
    link: str
    """The link it belongs to."""
    glb: bytes
    """The mesh with its materials as binary glTF (what ``add_mesh_trimesh`` sends)."""
    vertices: np.ndarray
    """(N, 3) float32 vertices [m]."""
    faces: np.ndarray
    """(M, 3) uint32 vertex indices of the triangles."""


@dataclass(frozen=True)
class RobotDrawing:
    """The joints and meshes of a URDF the scene draws (:func:`load_drawing`)."""

    joints: tuple[UrdfJoint, ...]
    frames: tuple[str, ...]
    """Per joint, the scene name of its child frame below the robot's root."""
    meshes: tuple[DrawnMesh, ...]
    collision: bool
    """Whether the meshes are the URDF's collision geometry (else its visual geometry)."""


def scene_name(root: str, name: str) -> str:
    """The scene name of `name` (a path below the robot's root, empty for the root link)
    under the root node `root` (as :class:`viser.extras.ViserUrdf` names them)."""
    if not name:
        return root
    return name if root == "/" else f"{root}/{name}"


def load_drawing(urdf_path: Path, spec: str, geometry: str) -> RobotDrawing:
    """The drawing of the URDF at `urdf_path` with its 'visual' or 'collision' meshes, from
    the cache when it holds a current one, else built (and cached).

    A URDF without meshes of that geometry gives a drawing without meshes.

    Raises:
        RobotLoadError: a mesh of the URDF is not a mesh file pendant reads (see
            :func:`~pendant.kinematics.catalog.mesh_file_problem`) or cannot be parsed; the
            message names the URDF and the mesh. (A missing mesh is left out.)
    """
    if geometry not in ("visual", "collision"):
        raise ValueError(f"geometry must be 'visual' or 'collision', got {geometry!r}")
    urdf_path = Path(os.path.abspath(urdf_path))
    folder = cache_dir()
    file = None
    if folder is not None:
        try:
            text = urdf_path.read_bytes()
        except OSError:
            text = None  # yourdfpy says why below
        if text is not None:
            versions = _versions()
            key = hashlib.sha256(
                f"{_FORMAT}\0{versions}\0{geometry}\0{urdf_path}\0".encode() + text
            ).hexdigest()
            file = folder / f"{key[:40]}{_SUFFIX}"
            cached = _read(file, urdf_path, spec)
            if cached is not None:
                return cached
    drawing, files = _build(urdf_path, spec, geometry)
    if file is not None:
        _write(file, drawing, files)
    return drawing


# ------------------------------------------------------------------ the cache
_BUILDERS = ("trimesh", "yourdfpy", "pycollada")
"""The distributions of the libraries a drawing is built with."""


def _versions() -> str:
    """pendant's and viser's versions and the installed builders' (read from their
    metadata: importing them is what the cache saves; ``importlib.metadata`` itself is
    imported by viser's dependencies already)."""
    import importlib.metadata

    import viser

    out = [__version__, viser.__version__]
    for dist in _BUILDERS:
        try:
            out.append(f"{dist}-{importlib.metadata.version(dist)}")
        except importlib.metadata.PackageNotFoundError:
            out.append(f"{dist}: none")
    return ";".join(out)


def _file_hash(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _checked(uri: str, urdf_path: Path, spec: str) -> str:
    """The file mesh URI `uri` names, once it is known to be a mesh file pendant reads (a
    missing one is returned as it is: it is left out of the drawing)."""
    p = resolve_package_uri(uri, urdf_path)
    why = mesh_file_problem(p)
    if why not in (None, "not found"):
        raise RobotLoadError(
            f"{urdf_path}: mesh {uri} resolves to {os.path.realpath(p)}, which {why} ({MESH_RULE})",
            spec=spec,
        )
    return str(p)


def _read(file: Path, urdf_path: Path, spec: str) -> RobotDrawing | None:
    """The drawing in cache file `file` if it is readable and its mesh files are those it
    was built from, else None."""
    try:
        with np.load(file, allow_pickle=False) as data:
            meta = json.loads(bytes(data["meta"]).decode())
            if meta.get("format") != _FORMAT:
                return None
            for uri, path, digest in meta["files"]:
                if _checked(uri, urdf_path, spec) != path:
                    return None
                exists = os.path.isfile(path)
                if exists != (digest is not None) or (exists and _file_hash(path) != digest):
                    return None
            joints = tuple(
                UrdfJoint(
                    j["name"],
                    j["kind"],
                    j["child"],
                    np.array(j["origin"], dtype=float).reshape(4, 4),
                    None if j["axis"] is None else np.array(j["axis"], dtype=float),
                    None if j["mimic"] is None else (j["mimic"][0], *map(float, j["mimic"][1:])),
                )
                for j in meta["joints"]
            )
            meshes = []
            for i, (name, link) in enumerate(meta["meshes"]):
                vertices, faces = data[f"v{i}"], data[f"f{i}"]
                if vertices.dtype != np.float32 or faces.dtype != np.uint32:
                    return None
                if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.shape[1:] != (3,):
                    return None
                if faces.size and int(faces.max()) >= len(vertices):
                    return None
                meshes.append(DrawnMesh(name, link, data[f"g{i}"].tobytes(), vertices, faces))
            drawing = RobotDrawing(
                joints, tuple(meta["frames"]), tuple(meshes), bool(meta["collision"])
            )
            if len(drawing.frames) != len(joints):
                return None
    except RobotLoadError:
        raise
    except Exception:  # noqa: BLE001  (missing, truncated, corrupt, another format: rebuild)
        return None
    touch(file)
    return drawing


def _write(file: Path, drawing: RobotDrawing, files: list) -> None:
    """Write `drawing` to cache file `file` atomically; nothing when that fails."""
    meta = {
        "format": _FORMAT,
        "collision": drawing.collision,
        "files": files,
        "frames": list(drawing.frames),
        "joints": [
            {
                "name": j.name,
                "kind": j.kind,
                "child": j.child,
                "origin": j.origin.ravel().tolist(),
                "axis": None if j.axis is None else j.axis.tolist(),
                "mimic": None if j.mimic is None else list(j.mimic),
            }
            for j in drawing.joints
        ],
        "meshes": [[m.name, m.link] for m in drawing.meshes],
    }
    arrays = {"meta": np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)}
    for i, m in enumerate(drawing.meshes):
        arrays[f"g{i}"] = np.frombuffer(m.glb, dtype=np.uint8)
        arrays[f"v{i}"] = m.vertices
        arrays[f"f{i}"] = m.faces
    write_atomically(file, lambda f: np.savez(f, **arrays))


# ------------------------------------------------------------------ building
def _build(urdf_path: Path, spec: str, geometry: str) -> tuple[RobotDrawing, list]:
    """The drawing and the mesh files it was built from: [uri, path, content hash or None
    when missing] each. Read by :mod:`pendant.web.mesh_files` where every mesh is a file it
    reads, else built with yourdfpy and trimesh."""
    own = _build_own(urdf_path, spec, geometry)
    if own is not None:
        return own
    return _build_trimesh(urdf_path, spec, geometry)


def _build_own(urdf_path: Path, spec: str, geometry: str) -> tuple[RobotDrawing, list] | None:
    """The drawing as :func:`_build_trimesh` builds it, read with the standard library's XML
    parser and :mod:`pendant.web.mesh_files`; None when the URDF or a mesh uses what only
    yourdfpy and trimesh read here (cylinders, spheres, scaled meshes, other formats, links
    that are not one tree, ...).

    The URDF is read as yourdfpy reads it: the root link is the first link that no joint
    has as its child; a link's visual meshes take the URDF material's colour (its own
    ``<color>``, else the robot's material of that name) unless the mesh file gives its
    own material; meshes are named by their element's name, else by their file's name,
    made unique as trimesh does."""
    import xml.etree.ElementTree as ET

    from .mesh_files import box_mesh, glb_bytes, read_mesh_file, transform_points, unique_name

    collision = geometry == "collision"
    try:
        root = ET.parse(urdf_path).getroot()
        if root.tag != "robot":
            return None
        colors = {}
        for m in root.findall("material"):
            colors[m.get("name")] = _urdf_color(m)
        links = [link.get("name") for link in root.findall("link")]
        if None in links or len(set(links)) != len(links):
            return None
        joints, parents = [], {}
        for j in root.findall("joint"):
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None or j.get("name") is None:
                return None
            axis = j.find("axis")
            mimic = j.find("mimic")
            joints.append(
                UrdfJoint(
                    j.get("name"),
                    j.get("type"),
                    child.get("link"),
                    _urdf_origin(j.find("origin")),
                    np.array(
                        [
                            float(v)
                            for v in (
                                axis.get("xyz", "1 0 0") if axis is not None else "1 0 0"
                            ).split()
                        ]
                    ),
                    None
                    if mimic is None
                    else (
                        mimic.get("joint"),
                        float(mimic.get("multiplier", 1.0)),
                        float(mimic.get("offset", 0.0)),
                    ),
                )
            )
            if child.get("link") in parents or len(joints[-1].axis) != 3:
                return None  # a link with two parents, an axis of other than 3 numbers
            parents[child.get("link")] = parent.get("link")
        roots = [name for name in links if name not in parents]
        if len(roots) != 1 or any(c not in links or p not in links for c, p in parents.items()):
            return None  # not one tree of links: yourdfpy and trimesh decide what it means
        if len({j.name for j in joints}) != len(joints):
            return None
        base = roots[0]
        nodes = set(links)

        def path(node: str) -> str:
            names, seen = [], set()
            while node != base:
                if node in seen:
                    raise ValueError("a loop of joints")
                seen.add(node)
                names.append(node)
                node = parents[node]
            return "/".join(names[::-1])

        frames = [path(j.child) for j in joints]
        asked, meshes, names = [], [], set()
        read: dict[str, list | None] = {}  # mesh file: its parts
        digests: dict[str, str] = {}  # mesh file: its content's hash
        for link in root.findall("link"):
            for element in link.findall("collision" if collision else "visual"):
                shape = element.find("geometry")
                if shape is None:
                    continue
                if shape.find("sphere") is not None or shape.find("cylinder") is not None:
                    return None
                box, mesh = shape.find("box"), shape.find("mesh")
                if box is not None:  # yourdfpy: a box before a mesh
                    parts, base_name = box_mesh(box.get("size", "")), None
                elif mesh is not None:
                    uri = mesh.get("filename")
                    if uri is None or mesh.get("scale") is not None:
                        return None
                    asked.append(uri)
                    file = _checked(uri, urdf_path, spec)
                    if not os.path.isfile(file):
                        continue  # left out, as yourdfpy does
                    suffix = os.path.splitext(file)[1].lower()
                    if collision and suffix != ".stl":
                        return None  # trimesh skips a file's materials for collision geometry
                    if file not in read:  # each file read, hashed and parsed once
                        with open(file, "rb") as f:
                            data = f.read()
                        digests[file] = hashlib.sha256(data).hexdigest()
                        read[file] = read_mesh_file(file, data)
                    parts = read[file]
                    if parts is None:
                        return None
                    base_name = os.path.basename(file)
                else:
                    continue
                color = None
                material = element.find("material")
                if not collision and material is not None:
                    color = _urdf_color(material)
                    if color is None:
                        color = colors.get(material.get("name"))
                origin = _urdf_origin(element.find("origin"))
                for part in parts:
                    start = element.get("name")  # "" too: trimesh then names it geometry_N
                    if start is None:
                        start = base_name or f"geometry_{len(names)}"
                    name = unique_name(start, names)
                    if unique_name(name, nodes) != name:
                        return None  # a mesh named as a link: trimesh names its node apart
                    names.add(name)
                    nodes.add(name)
                    placement = origin @ part.transform
                    if np.linalg.det(placement[:3, :3]) < 0:
                        return None  # a mirroring placement: trimesh turns the faces over
                    vertices = transform_points(part.vertices, placement)
                    rgba = None
                    if part.material is None and color is not None:
                        rgba = tuple(int(255 * c) for c in color)
                        if not all(0 <= c <= 255 for c in rgba):
                            return None  # left to yourdfpy, which says what is wrong
                    placed = np.asarray(vertices, dtype=np.float32)
                    faces = np.asarray(part.faces, dtype=np.uint32)
                    glb = glb_bytes(placed, faces, color=rgba, material=part.material)
                    lp = path(link.get("name"))
                    meshes.append(
                        DrawnMesh(
                            f"{lp}/{name}" if lp else name, link.get("name"), glb, placed, faces
                        )
                    )
    except (ET.ParseError, ValueError, KeyError, TypeError, AttributeError, ArithmeticError):
        return None
    except OSError:  # a mesh file that cannot be read: trimesh says why
        return None
    drawing = RobotDrawing(tuple(joints), tuple(frames), tuple(meshes), collision)
    return drawing, _mesh_files(asked, urdf_path, spec, digests)


def _urdf_origin(element) -> np.ndarray:
    """(4, 4) a URDF ``<origin>`` (identity when there is none): R = Rz(yaw) Ry(pitch)
    Rx(roll), as yourdfpy composes it."""
    if element is None:
        return np.eye(4)
    xyz = [float(v) for v in element.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in element.get("rpy", "0 0 0").split()]
    if len(xyz) != 3 or len(rpy) != 3:
        raise ValueError("origin")
    return transform_from_urdf_origin(xyz, rpy)


def _urdf_color(material) -> tuple[float, ...] | None:
    """The RGBA of a URDF material's ``<color>``, None when it has none."""
    color = material.find("color")
    if color is None:
        return None
    rgba = tuple(float(v) for v in color.get("rgba", "1 1 1 1").split())
    if len(rgba) != 4:
        raise ValueError("rgba")
    return rgba


def _build_trimesh(urdf_path: Path, spec: str, geometry: str) -> tuple[RobotDrawing, list]:
    """The drawing, built with yourdfpy and trimesh, and the mesh files it was built from."""
    import trimesh

    collision = geometry == "collision"
    asked: list[str] = []  # the mesh URIs yourdfpy asked for, the last one last

    def handler(fname: str) -> str:
        asked.append(fname)
        return _checked(fname, urdf_path, spec)

    urdf = _load_urdf(
        urdf_path,
        asked,
        spec,
        build_scene_graph=not collision,
        load_meshes=not collision,
        build_collision_scene_graph=collision,
        load_collision_meshes=collision,
        # one mesh per collision element, as for the visual meshes (yourdfpy's default
        # joins them per link through trimesh's deprecated Scene.dump(concatenate=True))
        force_collision_mesh=False,
        filename_handler=handler,
    )
    scene = urdf.collision_scene if collision else urdf.scene
    joints = []
    for j in urdf.joint_map.values():
        mimic = None
        if j.mimic is not None:
            mimic = (
                j.mimic.joint,
                float(j.mimic.multiplier if j.mimic.multiplier is not None else 1.0),
                float(j.mimic.offset if j.mimic.offset is not None else 0.0),
            )
        joints.append(
            UrdfJoint(
                j.name,
                j.type,
                j.child,
                np.eye(4) if j.origin is None else np.array(j.origin, dtype=float),
                None if j.axis is None else np.array(j.axis, dtype=float),
                mimic,
            )
        )
    frames: list[str] = []
    meshes: list[DrawnMesh] = []
    if scene is not None:
        parents = scene.graph.transforms.parents
        base = scene.graph.base_frame

        def path(node: str) -> str:
            names = []
            while node != base:
                names.append(node)
                node = parents[node]
            return "/".join(names[::-1])

        frames = [path(j.child) for j in joints]
        node_data = scene.graph.transforms.node_data
        for node in scene.graph.nodes_geometry:  # its node, named apart from a link's
            mesh = scene.geometry[node_data[node]["geometry"]]
            if not isinstance(mesh, trimesh.Trimesh):
                continue
            parent = parents[node]
            placed = mesh.copy()
            placed.apply_transform(urdf.get_transform(node, parent, collision_geometry=collision))
            with io.BytesIO() as buffer:  # as viser's add_mesh_trimesh does
                placed.export(buffer, file_type="glb")
                glb = buffer.getvalue()
            meshes.append(
                DrawnMesh(
                    path(node),
                    parents.get(node, node),
                    glb,
                    np.asarray(placed.vertices, dtype=np.float32),
                    np.asarray(placed.faces, dtype=np.uint32),
                )
            )
    drawing = RobotDrawing(tuple(joints), tuple(frames), tuple(meshes), collision)
    return drawing, _mesh_files(asked, urdf_path, spec)


def _mesh_files(asked: list[str], urdf_path: Path, spec: str, digests=None) -> list:
    """[uri, path, content hash or None when missing] of every mesh URI in `asked`, once
    each, in the order first asked for (what a cache file records); `digests`: the hashes of
    files already read, by path."""
    files = []
    for uri in dict.fromkeys(asked):
        p = _checked(uri, urdf_path, spec)
        if digests and p in digests:
            files.append([uri, p, digests[p]])
        else:
            files.append([uri, p, _file_hash(p) if os.path.isfile(p) else None])
    return files


def _load_urdf(path: Path, asked: list[str], spec: str, **options):
    """yourdfpy's URDF with its meshes; a mesh that trimesh cannot parse is a
    RobotLoadError naming it (the last one asked for), not the parser's exception."""
    import yourdfpy

    try:
        return yourdfpy.URDF.load(path, **options)
    except RobotLoadError:
        raise
    except Exception as exc:
        mesh = f"mesh {asked[-1]}" if asked else "its geometry"
        raise RobotLoadError(
            f"{path}: {mesh} cannot be read: {type(exc).__name__}: {str(exc)[:200]}",
            spec=spec,
        ) from exc
