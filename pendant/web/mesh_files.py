"""Mesh files read without trimesh, and binary glTF written without it: what a robot's
drawing needs at a start without a cached drawing (:mod:`pendant.web.robot_drawing`).

Importing trimesh takes 0.6 s (scipy, networkx) and loading the UR5's COLLADA meshes through
pycollada 0.25 s more; this module reads the same files in about a tenth of that, with numpy
and the standard library's XML parser. It reads what robot descriptions use:

* binary STL;
* COLLADA 1.4/1.5 geometry made of ``<triangles>`` and ``<polylist>`` (fanned into
  triangles) of positions and normals, placed by ``<matrix>`` nodes, with
  ``profile_COMMON`` colours (diffuse, emission, shininess, the alpha of ``transparent``).

Anything else (ASCII STL, OBJ, texture coordinates, per-vertex colours, ``<translate>``-style node
transforms, instanced nodes, units other than metres, a file this reader cannot parse) is
reported as not read here (None), and the drawing is built by trimesh as before.

What is read is what trimesh makes of the same file, so that both builds draw the same:
sources as float32 (as pycollada parses them), vertices merged as ``Trimesh.process`` merges
them (positions to 1e-8, and normals to 1e-2 where the file has normals), materials as
trimesh's COLLADA loader turns them into glTF (colour as 8-bit RGBA, roughness
``sqrt(2 / (2 + shininess))``, no metal). ``tests/test_mesh_files.py`` compares both builds
on every shipped robot.
"""

from __future__ import annotations

import json
import math
import os
import struct
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Material",
    "MeshPart",
    "box_mesh",
    "glb_bytes",
    "merge_vertices",
    "read_collada",
    "read_mesh_file",
    "read_stl",
    "transform_points",
    "unique_name",
]

_MERGE_DIGITS = 8
"""Decimal digits of a vertex position that vertices are merged at (trimesh's tol.merge)."""
_NORMAL_DIGITS = 2
"""... and of a vertex normal, where the file gives normals."""


@dataclass(frozen=True)
class Material:
    """A glTF metallic-roughness material, as trimesh writes a COLLADA material."""

    rgba: tuple[int, int, int, int]
    """Base colour, 8 bits per channel."""
    roughness: float
    emissive: tuple[float, float, float]


@dataclass(frozen=True)
class MeshPart:
    """One triangle mesh of a mesh file, in the file's frame."""

    vertices: np.ndarray
    """(N, 3) float64 vertices, merged."""
    faces: np.ndarray
    """(M, 3) int64 vertex indices."""
    transform: np.ndarray
    """(4, 4) float64 placement in the file's frame (COLLADA nodes; identity for STL)."""
    material: Material | None
    """Its material; None when the file gives it none (a URDF colour then applies)."""


# ------------------------------------------------------------------ names
def unique_name(start: str | None, contains) -> str:
    """`start`, or with ``_N`` appended (counting on from a trailing ``_N`` of its own) when
    `contains` holds it: the names trimesh gives the geometry of a scene."""
    if start and start not in contains:
        return start
    increment = 0
    if start:
        formatter = start + "_{}"
        head, sep, tail = start.rpartition("_")
        if sep:
            try:
                increment = int(tail)
                formatter = head + "_{}"
            except ValueError:
                pass
    else:
        formatter = "geometry_{}"
    for i in range(increment + 1, 2 + increment + len(contains)):
        name = formatter.format(i)
        if name not in contains:
            return name
    raise ValueError("no unique name")  # pragma: no cover  (the loop covers every case)


# ------------------------------------------------------------------ vertices
def merge_vertices(
    vertices: np.ndarray,
    faces: np.ndarray,
    normals: np.ndarray | None = None,
    codes: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) with duplicate vertices merged and unused ones dropped, vertices in
    the order of their first use: vertices are the same when their positions agree to 1e-8
    and, if `normals` (one per vertex) are given, their normals to 1e-2 (``Trimesh.process``).

    `codes` (one int per vertex, optional) says which vertices are copies of one another
    (the same index into a file's arrays): they are compared once."""
    vertices = np.asarray(vertices, dtype=np.float64)
    referenced = np.zeros(len(vertices), dtype=bool)
    referenced[faces] = True
    used = np.flatnonzero(referenced)
    if codes is None:
        distinct, code_of = used, np.arange(len(used))
    else:
        _, first_of_code, code_of = np.unique(codes[used], return_index=True, return_inverse=True)
        distinct, code_of = used[first_of_code], code_of.ravel()
    keys = [vertices[distinct] * 10.0**_MERGE_DIGITS]
    if normals is not None:
        keys.append(np.asarray(normals, dtype=np.float64)[distinct] * 10.0**_NORMAL_DIGITS)
    rows = np.column_stack(keys).round().astype(np.int64)
    # sorted by every column, then by first use: a group's first row is its first use
    order = np.lexsort((distinct, *rows.T[::-1]))
    ranked = rows[order]
    starts = np.empty(len(order), dtype=bool)
    starts[:1] = True
    starts[1:] = (ranked[1:] != ranked[:-1]).any(axis=1)
    group = np.cumsum(starts) - 1  # per sorted row: its group
    first = distinct[order[starts]]  # per group: the vertex of its first use
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))  # groups numbered by first use
    merged = np.empty(len(order), dtype=np.int64)
    merged[order] = rank[group]
    remap = np.zeros(len(vertices), dtype=np.int64)
    remap[used] = merged[code_of]
    return vertices[np.sort(first)], remap[faces]


# ------------------------------------------------------------------ STL
_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])


def read_stl(data: bytes) -> list[MeshPart] | None:
    """The mesh of a binary STL file's content; None for an ASCII STL, a file without
    triangles or one whose length does not match its triangle count (left to trimesh, which
    says what is wrong)."""
    if len(data) < 84:
        return None
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) - 84 != count * _STL_RECORD.itemsize or count == 0:
        return None
    records = np.frombuffer(data, dtype=_STL_RECORD, offset=84, count=count)
    vertices = records["vertices"].reshape(-1, 3).astype(np.float64)
    if not np.isfinite(vertices).all():
        return None
    faces = np.arange(len(vertices), dtype=np.int64).reshape(-1, 3)
    vertices, faces = merge_vertices(vertices, faces)
    return [MeshPart(vertices, faces, np.eye(4), None)]


# ------------------------------------------------------------------ COLLADA
class _Unsupported(Exception):
    """Something this reader leaves to trimesh."""


_SHADERS = ("phong", "lambert", "blinn", "constant")  # the order pycollada looks for them


def read_collada(data: bytes) -> list[MeshPart] | None:
    """The triangle meshes of a COLLADA file in the order trimesh loads them, each with its
    placement and material; None when the file uses what this reader leaves to trimesh."""
    try:
        root = ET.fromstring(data)
        return _Collada(root).parts()
    except (
        _Unsupported,
        ET.ParseError,
        ValueError,
        KeyError,
        IndexError,
        TypeError,
        ArithmeticError,
        RecursionError,  # nodes nested thousands deep
    ):
        return None


class _Collada:
    def __init__(self, root: ET.Element):
        if not root.tag.endswith("}COLLADA"):
            raise _Unsupported
        self.ns = root.tag[: -len("COLLADA")]
        self.root = root
        asset = self._find(root, "asset")
        if asset is not None:
            unit = self._find(asset, "unit")
            if unit is not None and not math.isclose(float(unit.get("meter", "1")), 1.0):
                raise _Unsupported  # trimesh keeps the file's units; leave that case to it
            up = self._find(asset, "up_axis")
            if up is not None and (up.text or "").strip() not in ("Z_UP", ""):
                raise _Unsupported
        self.by_id = {e.get("id"): e for e in root.iter() if e.get("id") is not None}
        self.materials: dict[str, Material] = {}

    def _find(self, e: ET.Element, tag: str) -> ET.Element | None:
        return e.find(self.ns + tag)

    def _findall(self, e: ET.Element, tag: str) -> list[ET.Element]:
        return e.findall(self.ns + tag)

    def _ref(self, url: str | None) -> ET.Element:
        if not url or not url.startswith("#"):
            raise _Unsupported
        return self.by_id[url[1:]]

    # -------------------------------------------------------------- scene
    def parts(self) -> list[MeshPart]:
        scene = self._find(self.root, "scene")
        if scene is None:
            return []
        instance = self._find(scene, "instance_visual_scene")
        if instance is None:
            return []
        out: list[MeshPart] = []
        for node in self._findall(self._ref(instance.get("url")), "node"):
            self._node(node, np.eye(4), out)
        return out

    def _node(self, node: ET.Element, parent: np.ndarray, out: list[MeshPart]) -> None:
        matrix = np.eye(4, dtype=np.float32)
        if len(self._findall(node, "matrix")) > 1:
            raise _Unsupported
        for child in node:
            tag = child.tag[len(self.ns) :]
            if tag == "matrix":
                matrix = np.fromstring(child.text or "", dtype=np.float32, sep=" ").reshape(4, 4)
                if not np.isfinite(matrix).all():
                    raise _Unsupported
            elif tag in ("translate", "rotate", "scale", "lookat", "skew"):
                raise _Unsupported
            elif tag in ("instance_node", "instance_controller"):
                raise _Unsupported
        here = parent @ matrix
        for child in node:
            tag = child.tag[len(self.ns) :]
            if tag == "node":
                self._node(child, here, out)
            elif tag == "instance_geometry":
                self._geometry(child, here, out)

    def _geometry(self, instance: ET.Element, matrix: np.ndarray, out: list[MeshPart]) -> None:
        bound: dict[str, Material] = {}
        bind = self._find(instance, "bind_material")
        common = self._find(bind, "technique_common") if bind is not None else None
        for im in self._findall(common, "instance_material") if common is not None else []:
            bound[im.get("symbol")] = self._material(im.get("target"))  # pycollada's only
        geometry = self._ref(instance.get("url"))
        mesh = self._find(geometry, "mesh")
        if mesh is None:
            if len(geometry):
                raise _Unsupported  # convex_mesh, spline, brep
            return
        sources = {}
        for source in self._findall(mesh, "source"):
            sources[source.get("id")] = source
        vertices_el = self._find(mesh, "vertices")
        positions = None
        if vertices_el is not None:
            for inp in self._findall(vertices_el, "input"):
                if inp.get("semantic") == "POSITION":
                    positions = self._floats(_local(sources, inp.get("source")))
        for primitive in mesh:
            tag = primitive.tag[len(self.ns) :]
            if tag in ("lines", "linestrips", "source", "vertices", "extra"):
                continue
            if tag not in ("triangles", "polylist"):
                raise _Unsupported  # polygons, tristrips, trifans
            self._primitive(primitive, tag, sources, vertices_el, positions, bound, matrix, out)

    def _primitive(
        self, primitive, tag, sources, vertices_el, positions, bound, matrix, out
    ) -> None:
        inputs = self._findall(primitive, "input")
        if not inputs:
            raise _Unsupported
        stride = max(int(i.get("offset", "0")) for i in inputs) + 1
        vertex_offset = normal_offset = None
        normals_src = None
        material = bound.get(primitive.get("material"))
        for inp in inputs:
            semantic, offset = inp.get("semantic"), int(inp.get("offset", "0"))
            if semantic == "VERTEX":
                if vertices_el is None or inp.get("source") != "#" + vertices_el.get("id"):
                    raise _Unsupported
                if any(
                    i.get("semantic") != "POSITION" for i in self._findall(vertices_el, "input")
                ):
                    raise _Unsupported  # normals or colours inside <vertices>
                vertex_offset = offset
            elif semantic == "NORMAL":
                normal_offset = offset
                normals_src = self._floats(_local(sources, inp.get("source")))
            elif semantic == "COLOR":
                raise _Unsupported
            else:  # TEXCOORD (uv changes merging and the glTF), TEXTANGENT, ...
                raise _Unsupported
        if vertex_offset is None or positions is None:
            return  # pycollada: no vertex, trimesh skips it
        p = self._findall(primitive, "p")
        if len(p) != 1:
            raise _Unsupported  # none (pycollada drops the geometry) or one per polygon
        index = np.fromstring(p[0].text or "", dtype=np.int64, sep=" ")
        if tag == "polylist":
            vcount = self._find(primitive, "vcount")
            text = vcount.text or "" if vcount is not None else ""
            counts = np.fromstring(text, dtype=np.int64, sep=" ")
            index = _fan(index.reshape(-1, stride), counts).ravel()
        index = index.reshape(-1, 3, stride)
        if len(index) == 0:
            return
        vi = index[:, :, vertex_offset].reshape(-1)
        if vi.min() < 0 or vi.max() >= len(positions):
            raise _Unsupported
        vertices = positions[vi].astype(np.float64)
        normals = None
        if normal_offset is not None:
            ni = index[:, :, normal_offset].reshape(-1)
            if ni.min() < 0 or ni.max() >= len(normals_src):
                raise _Unsupported
            normals = normals_src[ni].astype(np.float64)
        if not np.isfinite(vertices).all():
            raise _Unsupported
        faces = np.arange(len(vertices), dtype=np.int64).reshape(-1, 3)
        codes = vi if normals is None else vi * (len(normals_src) + 1) + ni
        vertices, faces = merge_vertices(vertices, faces, normals, codes)
        out.append(MeshPart(vertices, faces, np.asarray(matrix, dtype=np.float64), material))

    def _floats(self, source: ET.Element) -> np.ndarray:
        array = self._find(source, "float_array")
        if array is None:
            raise _Unsupported
        data = np.fromstring(array.text or "", dtype=np.float32, sep=" ")
        stride = 1
        tc = self._find(source, "technique_common")
        accessor = self._find(tc, "accessor") if tc is not None else None
        if accessor is not None:
            stride = int(accessor.get("stride", "1"))
            if int(accessor.get("offset", "0")) != 0:
                raise _Unsupported
        if stride != 3 or len(data) % 3:
            raise _Unsupported
        return data.reshape(-1, 3)

    # -------------------------------------------------------------- materials
    def _material(self, url: str | None) -> Material:
        if url in self.materials:
            return self.materials[url]
        material = self._ref(url)
        effect = self._ref(self._find(material, "instance_effect").get("url"))
        profile = self._find(effect, "profile_COMMON")
        if profile is None:
            raise _Unsupported
        technique = self._find(profile, "technique")
        shader = None
        for name in _SHADERS:
            shader = self._find(technique, name)
            if shader is not None:
                break
        if shader is None:
            raise _Unsupported
        if effect.find(f".//{self.ns}extra//{self.ns}texture") is not None:
            raise _Unsupported  # a bump map
        diffuse = self._param(shader, "diffuse")
        emission = self._param(shader, "emission")
        shininess = self._param(shader, "shininess")
        transparent = self._param(shader, "transparent")
        base = (1.0, 1.0, 1.0, 1.0) if diffuse is None else tuple(diffuse)
        if transparent is not None:
            base = (*base[:3], float(transparent[3]))
        emissive = (0.0, 0.0, 0.0) if emission is None else tuple(float(v) for v in emission[:3])
        if (
            len(base) != 4
            or len(emissive) != 3
            or not all(0.0 <= v <= 1.0 for v in base + emissive)
        ):
            raise _Unsupported  # what trimesh makes of colours out of range is its own
        if shininess is not None and not 0.0 <= float(shininess) < math.inf:
            raise _Unsupported
        rgba = tuple(int(v) for v in np.round(np.asarray(base) * 255.0))
        roughness = 1.0 if shininess is None else math.sqrt(2.0 / (2.0 + float(shininess)))
        out = Material(rgba, roughness, emissive)
        self.materials[url] = out
        return out

    def _param(self, shader: ET.Element, name: str):
        node = self._find(shader, name)
        if node is None:
            return None
        children = list(node)
        if not children:
            raise _Unsupported
        value = children[0]
        tag = value.tag[len(self.ns) :]
        if tag == "color":
            return tuple(float(v) for v in (value.text or "").split())
        if tag == "float":
            return float(value.text)
        raise _Unsupported  # texture, param


def _local(sources: dict[str, ET.Element], url: str | None) -> ET.Element:
    """The `<source>` of this mesh that `url` (``#id``) names (pycollada looks no further)."""
    if not url or not url.startswith("#") or url[1:] not in sources:
        raise _Unsupported
    return sources[url[1:]]


def _fan(index: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """(T, 3, stride) the polygons of a polylist (their corners' index rows `index`, their
    corner counts `counts`) as triangle fans, as pycollada triangulates them."""
    if counts.sum() != len(index) or (counts < 3).any():
        raise _Unsupported
    ends = np.cumsum(counts)
    starts = ends - counts
    first = np.repeat(starts, counts - 2)
    within = np.concatenate([np.arange(1, c - 1) for c in counts]) if len(counts) else []
    second = first + np.asarray(within, dtype=np.int64)
    return np.stack([index[first], index[second], index[second + 1]], axis=1)


# ------------------------------------------------------------------ glTF
def glb_bytes(
    vertices: np.ndarray,
    faces: np.ndarray,
    *,
    color: tuple[int, int, int, int] | None = None,
    material: Material | None = None,
) -> bytes:
    """A binary glTF 2.0 of one triangle mesh: float32 `vertices` (N, 3) [m], `faces` (M, 3);
    one `color` (8-bit RGBA) given to every vertex (COLOR_0), or a `material`, or neither
    (the viewer's default). Without normals: viewers shade it flat, as trimesh's export is."""
    positions = np.ascontiguousarray(vertices, dtype=np.float32)
    indices = np.ascontiguousarray(faces, dtype=np.uint32)
    blobs = [indices.tobytes(), positions.tobytes()]
    accessors = [
        {
            "componentType": 5125,
            "type": "SCALAR",
            "bufferView": 0,
            "count": int(indices.size),
            "max": [int(indices.max())],
            "min": [int(indices.min())],
        },
        {
            "componentType": 5126,
            "type": "VEC3",
            "byteOffset": 0,
            "bufferView": 1,
            "count": len(positions),
            "max": positions.max(axis=0).tolist(),
            "min": positions.min(axis=0).tolist(),
        },
    ]
    primitive: dict = {"attributes": {"POSITION": 1}, "indices": 0, "mode": 4}
    tree: dict = {
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "asset": {"version": "2.0", "generator": "pendant"},
        "accessors": accessors,
        "meshes": [{"name": "geometry_0", "primitives": [primitive]}],
        "nodes": [{"name": "geometry_0", "mesh": 0}],
    }
    if color is not None:
        colors = np.empty((len(positions), 4), dtype=np.uint8)
        colors[:] = color
        blobs.append(colors.tobytes())
        accessors.append(
            {
                "componentType": 5121,
                "normalized": True,
                "type": "VEC4",
                "byteOffset": 0,
                "bufferView": 2,
                "count": len(positions),
                "max": list(color),
                "min": list(color),
            }
        )
        primitive["attributes"]["COLOR_0"] = 2
    if material is not None:
        primitive["material"] = 0
        tree["materials"] = [
            {
                "pbrMetallicRoughness": {
                    "baseColorFactor": [v / 255.0 for v in material.rgba],
                    "roughnessFactor": material.roughness,
                    "metallicFactor": 0.0,
                },
                "emissiveFactor": list(material.emissive),
                "doubleSided": False,
            }
        ]
    views, offset = [], 0
    for blob in blobs:
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob)})
        offset += len(blob)  # every blob is a multiple of 4 bytes long
    tree["bufferViews"] = views
    tree["buffers"] = [{"byteLength": offset}]
    text = json.dumps(tree, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary = b"".join(blobs)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return b"".join(
        [
            struct.pack("<4sII", b"glTF", 2, total),
            struct.pack("<I4s", len(text), b"JSON"),
            text,
            struct.pack("<I4s", len(binary), b"BIN\0"),
            binary,
        ]
    )


def transform_points(points: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """`points` (N, 3) placed by the (4, 4) `matrix`, computed as trimesh computes it (so the
    float32 vertices sent are the same): unchanged when `matrix` is within 1e-8 of the
    identity."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if np.abs(matrix - np.eye(4)).max() < 1e-8:
        return points.copy()
    stack = np.column_stack((points, np.ones(len(points))))
    return np.dot(matrix, stack.T).T[:, :3]


_BOX_CORNERS = np.array(
    [
        [-1, -1, -1],
        [-1, -1, 1],
        [-1, 1, -1],
        [-1, 1, 1],
        [1, -1, -1],
        [1, -1, 1],
        [1, 1, -1],
        [1, 1, 1],
    ],
    dtype=np.float64,
)
_BOX_FACES = np.array(
    [[1, 3, 0], [4, 1, 0], [0, 3, 2], [2, 4, 0], [1, 7, 3], [5, 1, 4]]
    + [[5, 7, 1], [3, 7, 2], [6, 4, 2], [2, 7, 6], [6, 5, 4], [7, 5, 6]],
    dtype=np.int64,
)
"""A box's corners and triangles, in the order trimesh makes a box primitive."""


def box_mesh(size) -> list[MeshPart]:
    """The mesh of a URDF ``<box size="x y z">`` centred on its frame [m]."""
    extents = np.array([float(v) for v in size.split()], dtype=np.float64)
    if extents.shape != (3,) or not np.isfinite(extents).all() or (extents <= 0).any():
        raise ValueError("box size")
    return [MeshPart(_BOX_CORNERS * (extents / 2.0), _BOX_FACES.copy(), np.eye(4), None)]


def read_mesh_file(path: str, data: bytes) -> list[MeshPart] | None:
    """The meshes in `data`, the content of the STL or COLLADA file `path` (by its suffix),
    or None when it is another format or uses what only trimesh reads here."""
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".stl":
        return read_stl(data)
    if suffix == ".dae":
        return read_collada(data)
    return None
