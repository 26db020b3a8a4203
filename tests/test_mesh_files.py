"""Mesh files read by pendant itself (pendant/web/mesh_files.py) for a robot's drawing: the
drawing equals the one yourdfpy and trimesh build, on every shipped robot and on COLLADA and
STL files written here to use what the reader handles (polylists, nested nodes, materials,
transparency, URDF colours, merged vertices); what it leaves to trimesh is left to trimesh,
which still builds it or says what is wrong. The GLBs it writes are read back by trimesh's
glTF reader, an independent one."""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import trimesh

from pendant import Robot
from pendant.errors import RobotLoadError
from pendant.kinematics import catalog
from pendant.web import mesh_files, robot_drawing
from pendant.web.cache import CACHE_ENV
from pendant.web.robot_drawing import load_drawing

ROOT = Path(__file__).resolve().parent.parent

LEFT_TO_TRIMESH = {("rr_planar", "visual"), ("rtt_cylindrical", "visual")}
"""Drawings this reader does not build: their URDFs draw cylinders."""


def decode_glb(glb: bytes) -> dict:
    """What a GLB of one mesh holds (read with trimesh's glTF reader)."""
    scene = trimesh.load(io.BytesIO(glb), file_type="glb", process=False)
    (mesh,) = scene.geometry.values()
    out = {"vertices": np.asarray(mesh.vertices), "faces": np.asarray(mesh.faces)}
    visual = mesh.visual
    out["kind"] = visual.kind
    if visual.kind == "vertex":
        out["colors"] = np.asarray(visual.vertex_colors)
    material = getattr(visual, "material", None)
    if material is not None:
        out["material"] = (
            np.asarray(material.baseColorFactor).tolist(),
            material.roughnessFactor,
            material.metallicFactor,
            None
            if material.emissiveFactor is None
            else np.asarray(material.emissiveFactor).tolist(),
            material.doubleSided,
            material.alphaMode,
        )
    return out


def assert_draws_the_same(own, ref) -> None:
    """`own` (our build) and `ref` (trimesh's) draw the same: names, joints, frames, mesh
    files, every mesh's triangles, vertices (to float32 rounding) and colours."""
    (a, files_a), (b, files_b) = own, ref
    assert files_a == files_b
    assert a.collision == b.collision
    assert a.frames == b.frames
    assert [(j.name, j.kind, j.child, j.mimic) for j in a.joints] == [
        (j.name, j.kind, j.child, j.mimic) for j in b.joints
    ]
    for ja, jb in zip(a.joints, b.joints, strict=True):
        np.testing.assert_allclose(ja.origin, jb.origin, rtol=0, atol=1e-15)
        assert np.array_equal(ja.axis, jb.axis)
    assert [(m.name, m.link) for m in a.meshes] == [(m.name, m.link) for m in b.meshes]
    for ma, mb in zip(a.meshes, b.meshes, strict=True):
        assert ma.vertices.dtype == np.float32 and ma.faces.dtype == np.uint32
        assert np.array_equal(ma.faces, mb.faces), ma.name
        np.testing.assert_allclose(ma.vertices, mb.vertices, rtol=0, atol=2e-8, err_msg=ma.name)
        ga, gb = decode_glb(ma.glb), decode_glb(mb.glb)
        assert np.array_equal(ga["faces"], gb["faces"]), ma.name
        assert np.array_equal(ga["vertices"], ma.vertices.astype(np.float64)), ma.name
        assert ga["kind"] == gb["kind"], ma.name
        if "colors" in gb:
            assert np.array_equal(ga["colors"], gb["colors"]), ma.name
        assert ("material" in ga) == ("material" in gb), ma.name
        if "material" in gb:
            assert json.dumps(ga["material"]) == json.dumps(gb["material"]), ma.name


def builds(urdf: Path, geometry: str, spec: str = "test"):
    own = robot_drawing._build_own(urdf, spec, geometry)
    ref = robot_drawing._build_trimesh(urdf, spec, geometry)
    return own, ref


# ---------------------------------------------------------------- the shipped robots
@pytest.mark.parametrize("geometry", ["visual", "collision"])
@pytest.mark.parametrize("name", catalog.available_robots())
def test_every_shipped_robot_is_drawn_as_trimesh_draws_it(name, geometry):
    urdf = Path(Robot.load(name).urdf_path)
    own, ref = builds(urdf, geometry, name)
    if (name, geometry) in LEFT_TO_TRIMESH:
        assert own is None
        return
    assert own is not None, "read by trimesh, not by pendant"
    assert_draws_the_same(own, ref)
    if name.startswith("ur") and geometry == "visual":
        # COLLADA with several materials per file: the names trimesh gives the parts
        assert any(m.name.endswith(".dae_1") for m in own[0].meshes)


def test_a_first_start_reads_the_ur5_without_trimesh(tmp_path):
    """An empty cache: the UR5's COLLADA and STL meshes (visual and collision) are read
    without importing trimesh, yourdfpy, pycollada or scipy."""
    probe = textwrap.dedent(
        """
        import json, sys
        from pathlib import Path
        from pendant import Robot
        from pendant.web.robot_drawing import load_drawing
        urdf = Path(Robot.load("ur5").urdf_path)
        n = [len(load_drawing(urdf, "ur5", g).meshes) for g in ("visual", "collision")]
        heavy = [m for m in ("trimesh", "yourdfpy", "collada", "scipy") if m in sys.modules]
        print(json.dumps({"meshes": n, "heavy": heavy}))
        """
    )
    env = dict(os.environ, **{CACHE_ENV: str(tmp_path / "cache")})
    r = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["heavy"] == []
    assert out["meshes"][0] > 7 and out["meshes"][1] == 8
    assert list((tmp_path / "cache").glob("*.drawing.pcache"))  # and cached


# ---------------------------------------------------------------- files written here
NS = "http://www.collada.org/2005/11/COLLADASchema"


def effect(eid: str, diffuse: str, *, shininess=None, emission=None, alpha=None) -> str:
    extra = ""
    if emission is not None:
        extra += f"<emission><color>{emission}</color></emission>"
    extra += f"<diffuse><color>{diffuse}</color></diffuse>"
    if shininess is not None:
        extra += f"<shininess><float>{shininess}</float></shininess>"
    if alpha is not None:
        extra += f'<transparent opaque="A_ONE"><color>1 1 1 {alpha}</color></transparent>'
        extra += "<transparency><float>1</float></transparency>"
    return (
        f'<effect id="{eid}"><profile_COMMON><technique sid="common"><phong>{extra}'
        "</phong></technique></profile_COMMON></effect>"
    )


def geometry(gid: str, positions, normals, primitives: str) -> str:
    pos = " ".join(f"{v:.9g}" for v in np.ravel(positions))
    nor = " ".join(f"{v:.9g}" for v in np.ravel(normals))
    return f"""
    <geometry id="{gid}"><mesh>
      <source id="{gid}-pos">
        <float_array id="{gid}-pos-a" count="{np.size(positions)}">{pos}</float_array>
        <technique_common><accessor source="#{gid}-pos-a" count="{len(positions)}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <source id="{gid}-nor">
        <float_array id="{gid}-nor-a" count="{np.size(normals)}">{nor}</float_array>
        <technique_common><accessor source="#{gid}-nor-a" count="{len(normals)}" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="{gid}-v"><input semantic="POSITION" source="#{gid}-pos"/></vertices>
      {primitives}
    </mesh></geometry>"""


def inputs(gid: str) -> str:
    return (
        f'<input semantic="VERTEX" source="#{gid}-v" offset="0"/>'
        f'<input semantic="NORMAL" source="#{gid}-nor" offset="1"/>'
    )


def collada_file(path: Path, *, node_extra: str = "", primitive_extra: str = "") -> Path:
    """A COLLADA file using what the reader handles: two geometries (one a polylist of
    quads and a pentagon, one triangles in two primitives), nested nodes placed by
    matrices, three materials (transparent, shiny, emissive), a primitive whose material
    is not bound, a line set and a camera."""
    rng = np.random.default_rng(7)
    pos_a = rng.uniform(-0.1, 0.1, (9, 3))
    pos_a[8] = pos_a[0] + 1e-10  # merged with vertex 0 (1e-8 apart at most)
    nor_a = rng.normal(size=(4, 3))
    nor_a /= np.linalg.norm(nor_a, axis=1)[:, None]
    # a quad, a pentagon, a quad; corners: (vertex, normal)
    corners = [(0, 0), (1, 0), (2, 0), (3, 0)]
    corners += [(4, 1), (5, 1), (6, 1), (7, 1), (8, 1)]
    corners += [(8, 0), (2, 2), (6, 3), (0, 2)]
    poly = (
        f'<polylist material="shiny" count="3">{inputs("ga")}'
        f"<vcount>4 5 4</vcount><p>{' '.join(f'{v} {n}' for v, n in corners)}</p></polylist>"
        f'<lines count="1">{inputs("ga")}<p>0 0 1 0</p></lines>'
    )
    pos_b = rng.uniform(-0.2, 0.2, (6, 3))
    nor_b = np.eye(3)
    tris_1 = "0 0 1 0 2 0  2 1 3 1 4 1  4 2 5 2 0 2"
    tris_2 = "1 0 3 0 5 0  0 1 2 1 4 1"
    tris = (
        f'<triangles material="glass" count="3">{inputs("gb")}<p>{tris_1}</p></triangles>'
        f'<triangles material="unbound" count="2">{inputs("gb")}<p>{tris_2}</p></triangles>'
        f"{primitive_extra}"
    )
    c, s = np.cos(0.7), np.sin(0.7)
    rot = f"{c} {-s} 0 0.05 {s} {c} 0 -0.02 0 0 1 0.1 0 0 0 1"
    tilt = "1 0 0 0 0 0 -1 0.03 0 1 0 0 0 0 0 1"
    text = f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="{NS}" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_cameras><camera id="cam"><optics><technique_common><perspective><xfov>40</xfov>
    <znear>0.1</znear><zfar>10</zfar></perspective></technique_common></optics></camera>
  </library_cameras>
  <library_effects>
    {effect("glass-fx", "0.2 0.5 0.9 1", shininess="10", alpha="0.5")}
    {effect("shiny-fx", "0.9 0.3 0.1 1", shininess="50", emission="0.1 0 0.05 1")}
  </library_effects>
  <library_materials>
    <material id="glass-m" name="glass"><instance_effect url="#glass-fx"/></material>
    <material id="shiny-m" name="shiny"><instance_effect url="#shiny-fx"/></material>
  </library_materials>
  <library_geometries>
    {geometry("ga", pos_a, nor_a, poly)}
    {geometry("gb", pos_b, nor_b, tris)}
  </library_geometries>
  <library_visual_scenes><visual_scene id="scene">
    <node id="camera"><matrix>1 0 0 1 0 1 0 0 0 0 1 2 0 0 0 1</matrix>
      <instance_camera url="#cam"/></node>
    <node id="outer"><matrix>{rot}</matrix>{node_extra}
      <instance_geometry url="#ga"><bind_material><technique_common>
        <instance_material symbol="shiny" target="#shiny-m"/>
      </technique_common></bind_material></instance_geometry>
      <node id="inner"><matrix>{tilt}</matrix>
        <instance_geometry url="#gb"><bind_material><technique_common>
          <instance_material symbol="glass" target="#glass-m"/>
        </technique_common></bind_material></instance_geometry>
      </node>
    </node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
"""
    path.write_text(text)
    return path


def binary_stl(path: Path, triangles: np.ndarray) -> Path:
    records = np.zeros(len(triangles), dtype=mesh_files._STL_RECORD)
    records["vertices"] = triangles
    path.write_bytes(b"\0" * 80 + np.uint32(len(triangles)).tobytes() + records.tobytes())
    return path


def urdf_file(folder: Path, visuals: str, collisions: str = "") -> Path:
    text = f"""<?xml version="1.0"?>
<robot name="parts">
  <material name="teal"><color rgba="0.1 0.6 0.55 1"/></material>
  <link name="base">{visuals}{collisions}</link>
  <link name="arm"><visual><geometry><mesh filename="part.stl"/></geometry>
    <material name="teal"/></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.1 0 0.3" rpy="0.3 -0.2 1.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <link name="tip"/>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="tip"/></joint>
</robot>
"""
    path = folder / "parts.urdf"
    path.write_text(text)
    return path


@pytest.fixture
def parts(tmp_path) -> Path:
    """A folder with the COLLADA file, a binary STL with duplicated corners, and a URDF
    using them with origins, a URDF colour by name and one inline, a box and a named mesh."""
    collada_file(tmp_path / "part.dae")
    rng = np.random.default_rng(3)
    corners = rng.uniform(-0.05, 0.05, (5, 3)).astype(np.float32)
    binary_stl(tmp_path / "part.stl", corners[[[0, 1, 2], [2, 1, 3], [3, 4, 0], [0, 2, 4]]])
    return tmp_path


VISUALS = """
    <visual><origin xyz="0 0.1 0.02" rpy="0.1 0.2 0.3"/>
      <geometry><mesh filename="part.dae"/></geometry>
      <material name="red"><color rgba="0.8 0.1 0.1 1"/></material></visual>
    <visual name="named"><geometry><mesh filename="part.stl"/></geometry>
      <material name="teal"/></visual>
    <visual><origin xyz="0.2 0 0"/><geometry><box size="0.02 0.04 0.06"/></geometry>
      <material name="half"><color rgba="0.5 0.5 0.5 0.5"/></material></visual>
    <visual><geometry><mesh filename="part.dae"/></geometry></visual>"""
COLLISIONS = """
    <collision><geometry><mesh filename="part.stl"/></geometry></collision>
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>"""


@pytest.mark.parametrize("geometry", ["visual", "collision"])
def test_files_using_everything_the_reader_reads_are_drawn_as_trimesh_draws_them(parts, geometry):
    urdf = urdf_file(parts, VISUALS, COLLISIONS)
    own, ref = builds(urdf, geometry)
    assert own is not None
    assert_draws_the_same(own, ref)
    meshes = own[0].meshes
    if geometry == "visual":
        names = [m.name for m in meshes]
        # the COLLADA file's three triangle primitives, twice; the named STL; the box
        assert names.count("part.dae") == 1 and "part.dae_5" in names
        assert "named" in names and "arm/part.stl" in names
        glbs = [decode_glb(m.glb) for m in meshes]
        # URDF colours, the file's materials, and neither (the unbound primitive of the
        # second part.dae, which has no URDF material)
        assert {g["kind"] for g in glbs} == {"vertex", "texture", None}
        alphas = [g["material"][0][3] for g in glbs if "material" in g]
        assert min(alphas) == 128  # the transparent material (alpha 0.5, 8 bits)
        # the polylist of 13 corners: 2 + 3 + 2 triangles; vertex 8 merged with vertex 0
        # where they share a normal
        assert len(meshes[0].faces) == 7
    else:
        assert len(meshes) == 2


def test_vertices_are_merged_as_trimesh_merges_them():
    """Random corners of random meshes, copies of one another, 1e-10 apart (merged), 3e-8
    apart (not merged), with and without normals (merged to 1e-2)."""
    rng = np.random.default_rng(11)
    offsets = np.array([0.0, 1e-10, 3e-8])
    normal_table = rng.choice([-1.0, 0.0, 0.004, 1.0], (5, 3))
    for _ in range(40):
        n = int(rng.integers(3, 200))
        base = rng.uniform(-1, 1, (n, 3))
        corners = 3 * int(rng.integers(1, 300))
        pick, off, nor = rng.integers(0, n, corners), rng.integers(0, 3, corners), None
        vertices = base[pick] + offsets[off][:, None]
        faces = np.arange(corners).reshape(-1, 3)
        for with_normals in (False, True):
            code = pick * 3 + off
            if with_normals:
                nor = rng.integers(0, len(normal_table), corners)
                code = code * len(normal_table) + nor
            normals = normal_table[nor] if with_normals else None
            ref = trimesh.Trimesh(vertices, faces, vertex_normals=normals, process=True)
            for codes in (None, code):  # compared per corner, or once per copy
                v, f = mesh_files.merge_vertices(vertices, faces, normals, codes)
                assert np.array_equal(v, ref.vertices)
                assert np.array_equal(f, ref.faces)


@pytest.mark.parametrize(
    "start,taken",
    [
        ("a.dae", set()),
        ("a.dae", {"a.dae"}),
        ("a.dae", {"a.dae", "a.dae_1"}),
        ("part_3", {"part_3"}),
        ("part_x", {"part_x"}),
        (None, {"geometry_0"}),
        ("", set()),
    ],
)
def test_names_are_made_unique_as_trimesh_makes_them(start, taken):
    assert mesh_files.unique_name(start, taken) == trimesh.util.unique_name(start, taken)


# ---------------------------------------------------------------- left to trimesh
TEXTURED = (
    '<triangles material="shiny" count="1">'
    '<input semantic="VERTEX" source="#gb-v" offset="0"/>'
    '<input semantic="TEXCOORD" source="#gb-nor" offset="1"/><p>0 0 1 1 2 2</p></triangles>'
)


@pytest.mark.parametrize(
    "case",
    ["textured", "translate", "ascii stl", "obj", "scaled", "cylinder", "named like a link"]
    + ["colour out of range"],
)
def test_what_the_reader_leaves_to_trimesh_is_still_drawn(parts, case):
    mesh = '<mesh filename="part.dae"/>'
    extra = ""
    if case == "textured":
        collada_file(parts / "part.dae", primitive_extra=TEXTURED.replace('"shiny"', '"glass"'))
    elif case == "translate":
        collada_file(parts / "part.dae", node_extra="<translate>0 0 1</translate>")
    elif case == "ascii stl":
        m = trimesh.creation.box()
        (parts / "ascii.stl").write_text(trimesh.exchange.stl.export_stl_ascii(m))
        mesh = '<mesh filename="ascii.stl"/>'
    elif case == "obj":
        (parts / "part.obj").write_text(trimesh.creation.box().export(file_type="obj"))
        mesh = '<mesh filename="part.obj"/>'
    elif case == "scaled":
        mesh = '<mesh filename="part.stl" scale="0.001 0.001 0.001"/>'
    elif case == "cylinder":
        mesh = '<cylinder radius="0.1" length="0.2"/>'
    elif case == "named like a link":
        extra = ' name="arm"'
    material = ""
    if case == "colour out of range":
        mesh = '<mesh filename="part.stl"/>'
        material = '<material name="x"><color rgba="1.5 0 -0.2 1"/></material>'
    urdf = urdf_file(parts, f"<visual{extra}><geometry>{mesh}</geometry>{material}</visual>")
    assert robot_drawing._build_own(urdf, "test", "visual") is None
    try:
        drawing, _ = robot_drawing._build(urdf, "test", "visual")  # by trimesh
    except RobotLoadError as exc:  # or its clear error
        assert case == "colour out of range" and "parts.urdf" in str(exc)
    else:
        assert drawing.meshes


ODD_COLLADA = {
    "shininess -2": ("<float>50</float>", "<float>-2</float>"),
    "emission below 0": ("0.1 0 0.05 1", "-0.1 0 0.05 1"),
    "matrix not finite": ("1 0 0 0 0 0 -1 0.03", "nan 0 0 0 0 0 -1 0.03"),
    "primitive without p": ("<p>1 0 3 0 5 0  0 1 2 1 4 1</p>", ""),
    "normals of another mesh": ('source="#gb-nor"', 'source="#ga-nor"'),
    "uv without a material": ("</triangles>", "</triangles>" + TEXTURED.replace("shiny", "x")),
}
ODD_URDF = {
    "axis of two numbers": ('<axis xyz="0 0 1"/>', '<axis xyz="0 1"/>'),
    "a link with two parents": (
        '<link name="tip"/>',
        '<link name="tip"/><joint name="j3" type="fixed"><parent link="tip"/>'
        '<child link="arm"/></joint>',
    ),
    "two joints of one name": ('<joint name="j2"', '<joint name="j1"'),
    "two root links": ('<link name="tip"/>', '<link name="tip"/><link name="loose"/>'),
}


REFUSED = {"shininess -2", "emission below 0", "axis of two numbers", "a link with two parents"}
"""The odd files trimesh or yourdfpy refuse (the others they draw their way)."""


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")  # trimesh's NaN
@pytest.mark.parametrize("case", [*ODD_COLLADA, *ODD_URDF])
def test_odd_files_are_left_to_trimesh_without_a_traceback(parts, case, monkeypatch):
    """What pycollada, trimesh or yourdfpy make of these is theirs to say (they drop a
    geometry, raise, or draw it their way): the reader does not guess, and the drawing is
    built by them or refused with a RobotLoadError, never a traceback."""
    monkeypatch.setenv(CACHE_ENV, "off")
    urdf = urdf_file(parts, VISUALS)
    if case in ODD_COLLADA:
        old, new = ODD_COLLADA[case]
        path = parts / "part.dae"
        assert old in path.read_text()
        path.write_text(path.read_text().replace(old, new, 1))
    else:
        old, new = ODD_URDF[case]
        assert old in urdf.read_text()
        urdf.write_text(urdf.read_text().replace(old, new, 1))
    assert robot_drawing._build_own(urdf, "test", "visual") is None
    if case in REFUSED:
        with pytest.raises(RobotLoadError, match="parts.urdf"):
            load_drawing(urdf, "test", "visual")
    else:
        assert load_drawing(urdf, "test", "visual").meshes


SAME_AS_TRIMESH = {
    "a visual named empty": ('<visual name="named">', '<visual name="">'),
    "a binding outside technique_common": (
        "</technique_common></bind_material>",
        '</technique_common><technique profile="other">'
        '<instance_material symbol="shiny" target="#glass-m"/></technique></bind_material>',
    ),
}


@pytest.mark.parametrize("case", list(SAME_AS_TRIMESH))
def test_what_trimesh_reads_its_way_is_read_its_way(parts, case):
    urdf = urdf_file(parts, VISUALS)
    old, new = SAME_AS_TRIMESH[case]
    target = urdf if old in urdf.read_text() else parts / "part.dae"
    assert old in target.read_text()
    target.write_text(target.read_text().replace(old, new, 1))
    own, ref = builds(urdf, "visual")
    assert own is not None
    assert_draws_the_same(own, ref)


@pytest.mark.parametrize("damage", ["truncated", "not xml", "bad numbers", "nested deep"])
def test_a_broken_collada_file_gets_trimeshs_clear_error(parts, damage, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, "off")
    text = collada_file(parts / "part.dae").read_text()
    if damage == "truncated":
        text = text[: len(text) // 2]
    elif damage == "not xml":
        text = "this is not a mesh"
    elif damage == "bad numbers":
        text = text.replace("<vcount>4 5 4</vcount>", "<vcount>4 x 4</vcount>")
    else:
        deep = "<node>" * 5000 + "</node>" * 5000
        text = text.replace('<node id="inner">', f'{deep}<node id="inner">')
    (parts / "part.dae").write_text(text)
    urdf = urdf_file(parts, '<visual><geometry><mesh filename="part.dae"/></geometry></visual>')
    assert robot_drawing._build_own(urdf, "test", "visual") is None
    if damage == "bad numbers":  # pycollada skips the polylist it cannot read
        names = [m.name for m in load_drawing(urdf, "test", "visual").meshes]
        assert "part.dae" in names and len(names) == 3  # the other geometry's two and the STL
    else:  # trimesh's loader says what is wrong
        with pytest.raises(RobotLoadError, match="mesh part.dae cannot be read"):
            load_drawing(urdf, "test", "visual")


def test_a_missing_mesh_file_is_left_out_as_before(parts):
    (parts / "part.stl").unlink()
    urdf = urdf_file(parts, '<visual><geometry><mesh filename="part.dae"/></geometry></visual>')
    own, ref = builds(urdf, "visual")
    assert own is not None
    assert_draws_the_same(own, ref)
    assert [f[2] is None for f in own[1]] == [False, True]  # part.stl: recorded missing


def test_copied_robot_folder_reads_the_same(tmp_path):
    """The IRB 120's own STL files, copied: the drawing is read, and equals trimesh's."""
    folder = tmp_path / "irb120"
    shutil.copytree(ROOT / "robots" / "irb120", folder)
    own, ref = builds(folder / "irb120.urdf", "visual")
    assert own is not None
    assert_draws_the_same(own, ref)
