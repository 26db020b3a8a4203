"""The robot's drawing and its cache on disk (pendant/web/robot_drawing.py): a hit equals a
cold build, down to every message the scene sends; a miss, a corrupt file, an edited, removed
or hostile mesh file and an unwritable folder behave; the folder stays bounded; and a start,
with a warm cache or an empty one, imports neither trimesh nor yourdfpy."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import viser

from pendant import Robot
from pendant.errors import RobotLoadError
from pendant.web import cache as web_cache
from pendant.web import robot_drawing
from pendant.web.cache import CACHE_ENV, cache_dir
from pendant.web.robot_drawing import load_drawing
from pendant.web.robot_meshes import RobotMeshes

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv(CACHE_ENV, str(folder))
    return folder


@pytest.fixture
def builds(monkeypatch) -> list:
    """The drawings built (cache misses), as (urdf, geometry)."""
    seen = []
    build = robot_drawing._build

    def counting(urdf_path, spec, geometry):
        seen.append((Path(urdf_path).name, geometry))
        return build(urdf_path, spec, geometry)

    monkeypatch.setattr(robot_drawing, "_build", counting)
    return seen


@pytest.fixture
def irb120_copy(tmp_path) -> Path:
    """The IRB 120's URDF and STL meshes in a folder of the test's own."""
    folder = tmp_path / "irb120"
    shutil.copytree(ROOT / "robots" / "irb120", folder)
    return folder / "irb120.urdf"


def assert_same_drawing(a, b) -> None:
    assert a.collision == b.collision
    assert a.frames == b.frames
    assert [(j.name, j.kind, j.child, j.mimic) for j in a.joints] == [
        (j.name, j.kind, j.child, j.mimic) for j in b.joints
    ]
    for ja, jb in zip(a.joints, b.joints, strict=True):
        assert np.array_equal(ja.origin, jb.origin)
        assert (ja.axis is None) == (jb.axis is None)
        if ja.axis is not None:
            assert np.array_equal(ja.axis, jb.axis)
    assert len(a.meshes) == len(b.meshes)
    for ma, mb in zip(a.meshes, b.meshes, strict=True):
        assert (ma.name, ma.link) == (mb.name, mb.link)
        assert ma.glb == mb.glb
        assert ma.vertices.dtype == mb.vertices.dtype == np.float32
        assert ma.faces.dtype == mb.faces.dtype == np.uint32
        assert np.array_equal(ma.vertices, mb.vertices)
        assert np.array_equal(ma.faces, mb.faces)


def cache_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.drawing.pcache"))


# ---------------------------------------------------------------- hit and miss
@pytest.mark.parametrize("name", ["ur5", "panda", "irb120", "rr_planar"])
@pytest.mark.parametrize("geometry", ["visual", "collision"])
def test_a_cached_drawing_equals_a_cold_build(cache, builds, name, geometry):
    urdf = Path(Robot.load(name).urdf_path)
    cold = load_drawing(urdf, name, geometry)  # a miss: built and written
    assert builds == [(urdf.name, geometry)]
    assert len(cache_files(cache)) == 1
    warm = load_drawing(urdf, name, geometry)  # a hit: read back, nothing built
    assert builds == [(urdf.name, geometry)]
    assert_same_drawing(warm, cold)
    # irb120 and the chapter's arms have no collision geometry: a drawing without meshes
    assert bool(cold.meshes) == (geometry == "visual" or name in ("ur5", "panda"))


def record_scene(build) -> list:
    """Every scene message `build(server)` queues on a fresh server, as (type, fields) with
    arrays as bytes."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    messages = []
    interface = server.scene._websock_interface
    queue = interface.queue_message
    interface.queue_message = lambda m: (messages.append(m), queue(m))
    try:
        build(server)
    finally:
        interface.queue_message = queue
        server.stop()

    def plain(v):
        if isinstance(v, np.ndarray):
            return (str(v.dtype), v.shape, v.tobytes())
        if isinstance(v, (list, tuple)):
            return tuple(plain(x) for x in v)
        if hasattr(v, "__dataclass_fields__"):
            return tuple((k, plain(getattr(v, k))) for k in v.__dataclass_fields__)
        return v

    return [(type(m).__name__, plain(m)) for m in messages]


@pytest.mark.parametrize("geometry", ["visual", "collision"])
def test_the_scene_from_the_cache_is_the_scene_of_a_cold_start(
    tmp_path, monkeypatch, builds, ur5, geometry
):
    """The robot, its tinted copy and a ghost send the same messages (GLBs, vertices,
    faces, names, poses) with caching off, from an empty cache and from a warm one."""

    def draw(server):
        meshes = RobotMeshes(server, ur5, root="/robot", geometry=geometry)
        meshes.ghost("/ghost", color=(90, 90, 200), opacity=0.4).set_q(ur5.home + 0.2)
        meshes.set_tint("warning")

    monkeypatch.setenv(CACHE_ENV, "off")
    off = record_scene(draw)
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    cold = record_scene(draw)
    n = len(builds)
    warm = record_scene(draw)
    assert len(builds) == n  # nothing built the third time
    assert any(t == "GlbMessage" for t, _ in off)
    assert any(t == "MeshMessage" for t, _ in off)
    assert off == cold == warm


def test_caching_off_writes_nothing(tmp_path, monkeypatch, builds, ur5):
    monkeypatch.setenv(CACHE_ENV, "off")
    assert cache_dir() is None
    monkeypatch.chdir(tmp_path)
    load_drawing(Path(ur5.urdf_path), "ur5", "collision")
    load_drawing(Path(ur5.urdf_path), "ur5", "collision")
    assert len(builds) == 2
    assert list(tmp_path.iterdir()) == []


def test_the_default_folder_is_the_users_cache(monkeypatch, tmp_path):
    monkeypatch.delenv(CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_dir() == tmp_path / "pendant"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache_dir() == Path.home() / ".cache" / "pendant"


# ---------------------------------------------------------------- going wrong
@pytest.mark.parametrize(
    "damage",
    [
        lambda p: p.write_bytes(b"not a zip at all"),
        lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),  # truncated
        lambda p: p.write_bytes(b""),
    ],
    ids=["garbage", "truncated", "empty"],
)
def test_a_corrupt_cache_file_is_built_again_and_replaced(cache, builds, irb120_copy, damage):
    cold = load_drawing(irb120_copy, "irb120", "visual")
    (file,) = cache_files(cache)
    damage(file)
    again = load_drawing(irb120_copy, "irb120", "visual")
    assert len(builds) == 2
    assert_same_drawing(again, cold)
    load_drawing(irb120_copy, "irb120", "visual")  # the file was written anew: a hit
    assert len(builds) == 2


def test_a_cache_file_with_bad_arrays_is_built_again(cache, builds, irb120_copy):
    cold = load_drawing(irb120_copy, "irb120", "visual")
    (file,) = cache_files(cache)
    with np.load(file) as data:
        arrays = dict(data)
    arrays["f0"] = arrays["f0"] + np.uint32(10**6)  # faces pointing past the vertices
    with open(file, "wb") as f:
        np.savez(f, **arrays)
    assert_same_drawing(load_drawing(irb120_copy, "irb120", "visual"), cold)
    assert len(builds) == 2


def test_an_unwritable_cache_folder_means_building_every_time(tmp_path, monkeypatch, builds):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    monkeypatch.setenv(CACHE_ENV, str(blocker / "cache"))  # below a file: cannot be made
    urdf = Path(Robot.load("irb120").urdf_path)
    a = load_drawing(urdf, "irb120", "visual")
    b = load_drawing(urdf, "irb120", "visual")
    assert len(builds) == 2
    assert_same_drawing(a, b)
    assert [p.name for p in tmp_path.iterdir()] == ["a_file"]


def test_an_edited_mesh_file_is_read_again(cache, builds, monkeypatch, irb120_copy):
    before = load_drawing(irb120_copy, "irb120", "visual")
    meshes = irb120_copy.parent / "meshes"
    # link_1's body drawn with the base's body: another mesh file's content
    shutil.copyfile(meshes / "base_link_body.stl", meshes / "link_1_body.stl")
    after = load_drawing(irb120_copy, "irb120", "visual")
    assert len(builds) == 2
    changed = [a.name for a, b in zip(before.meshes, after.meshes, strict=True) if a.glb != b.glb]
    assert len(changed) == 1 and "link_1" in changed[0]
    monkeypatch.setenv(CACHE_ENV, "off")
    assert_same_drawing(after, load_drawing(irb120_copy, "irb120", "visual"))


def test_a_removed_mesh_file_is_left_out_at_the_next_read(cache, builds, irb120_copy):
    before = load_drawing(irb120_copy, "irb120", "visual")
    (irb120_copy.parent / "meshes" / "link_2_dark.stl").unlink()
    after = load_drawing(irb120_copy, "irb120", "visual")
    assert len(builds) == 2
    assert len(after.meshes) == len(before.meshes) - 1


def test_an_edited_urdf_is_another_drawing(cache, builds, irb120_copy):
    load_drawing(irb120_copy, "irb120", "visual")
    text = irb120_copy.read_text()
    irb120_copy.write_text(text.replace("link_2_dark.stl", "link_3_dark.stl"))
    load_drawing(irb120_copy, "irb120", "visual")
    assert len(builds) == 2
    assert len(cache_files(cache)) == 2


def test_other_library_versions_are_another_drawing(cache, builds, monkeypatch, irb120_copy):
    assert "trimesh-" in robot_drawing._versions()  # as installed here
    load_drawing(irb120_copy, "irb120", "visual")
    monkeypatch.setattr(robot_drawing, "_versions", lambda: "0.1.0;1.1.1;trimesh-99.0")
    load_drawing(irb120_copy, "irb120", "visual")
    assert len(builds) == 2
    assert len(cache_files(cache)) == 2


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_cached_mesh_that_became_a_fifo_is_refused_without_reading_it(cache, builds, irb120_copy):
    load_drawing(irb120_copy, "irb120", "visual")
    mesh = irb120_copy.parent / "meshes" / "link_1_body.stl"
    mesh.unlink()
    os.mkfifo(mesh)  # reading it would hang
    with pytest.raises(RobotLoadError, match="link_1_body.stl"):
        load_drawing(irb120_copy, "irb120", "visual")


def test_the_cache_folder_is_kept_under_its_limit(cache, builds, monkeypatch, irb120_copy):
    urdf = Path(Robot.load("rr_planar").urdf_path)
    load_drawing(urdf, "rr_planar", "visual")
    (first,) = cache_files(cache)
    os.utime(first, (1, 1))  # long unused
    monkeypatch.setattr(web_cache, "CACHE_LIMIT", first.stat().st_size + 1)
    load_drawing(irb120_copy, "irb120", "visual")
    files = cache_files(cache)
    assert len(files) == 1 and files[0] != first  # the old one went, the new one stayed
    assert not list(cache.glob(".tmp-*"))  # no temporary file left behind


def test_trimming_removes_only_pendants_files(tmp_path):
    folder = tmp_path / "shared"
    folder.mkdir()
    theirs = folder / "notes.txt"
    theirs.write_bytes(b"x" * 1000)
    old, new = folder / "a.drawing.pcache", folder / "b.drawing.pcache"
    old.write_bytes(b"x" * 1000)
    new.write_bytes(b"x" * 1000)
    os.utime(old, (1, 1))
    stale = folder / ".tmp-dead.pcache"  # left by a process that died writing it
    stale.write_bytes(b"x")
    os.utime(stale, (1, 1))
    web_cache.trim(folder, keep=new, limit=1500)
    assert sorted(p.name for p in folder.iterdir()) == ["b.drawing.pcache", "notes.txt"]
    with pytest.raises(ValueError, match="pcache"):
        web_cache.write_atomically(folder / "notes.txt", lambda f: f.write(b""))


# ---------------------------------------------------------------- the start
PROBE = r"""
import json, sys
import viser
from pendant import Robot
from pendant.cell import ProgramStore
from pendant.web import PendantApp
# the whole start of `pendant serve` (icons, panels, scene), not only the robot's meshes
server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
app = PendantApp(
    server, Robot.load("ur5"), ProgramStore(sys.argv[1]), "demo_ur5.pnd", geometry="visual",
    run_loop=False,
)
app.settle()
meshes = len(app.scene.meshes._meshes)
app.close()
server.stop()
heavy = [m for m in ("trimesh", "yourdfpy", "scipy", "networkx") if m in sys.modules]
print(json.dumps({"heavy": heavy, "meshes": meshes}))
"""


def test_a_start_imports_neither_trimesh_nor_yourdfpy(tmp_path):
    env = dict(os.environ, **{CACHE_ENV: str(tmp_path / "cache")})
    programs = tmp_path / "programs"
    programs.mkdir()
    shutil.copyfile(ROOT / "programs" / "demo_ur5.pnd", programs / "demo_ur5.pnd")
    runs = []
    for _ in range(2):  # the first fills the cache
        r = subprocess.run(
            [sys.executable, "-c", PROBE, str(programs)],
            capture_output=True,
            text=True,
            env=env,
            cwd=ROOT,
            timeout=300,
            check=False,
        )
        assert r.returncode == 0, r.stderr
        runs.append(json.loads(r.stdout.strip().splitlines()[-1]))
    assert runs[0]["heavy"] == []  # a miss reads the UR5's files itself (mesh_files.py)
    assert runs[1]["heavy"] == []
    assert runs[0]["meshes"] == runs[1]["meshes"] > 0


def test_a_browser_connecting_to_a_warm_start_receives_the_whole_robot(tmp_path, monkeypatch, ur5):
    """`pendant serve` with the visual meshes, its drawing from the cache: a client that
    connects as soon as it is ready gets every mesh of the robot, the GLBs a cold build
    makes, under the robot's root."""
    from tests.support.serve import ServeProcess
    from tests.support.wire import RawClient

    program = tmp_path / "programs" / "demo_ur5.pnd"
    program.parent.mkdir()
    shutil.copyfile(ROOT / "programs" / "demo_ur5.pnd", program)
    env = {CACHE_ENV: str(tmp_path / "cache")}
    ServeProcess(program, host="127.0.0.1", meshes="visual", env=env, timeout=120).stop()
    assert cache_files(tmp_path / "cache")  # the first start filled the cache
    monkeypatch.setenv(CACHE_ENV, "off")
    cold = load_drawing(Path(ur5.urdf_path), "ur5", "visual")
    expected = {f"/robot/{m.name}": m.glb for m in cold.meshes}
    server = ServeProcess(program, host="127.0.0.1", meshes="visual", env=env, timeout=120)
    try:
        assert "ready" in server.output()
        client = RawClient(server.port, origin=f"http://127.0.0.1:{server.port}")
        try:
            got = {}

            def robot_glb(m):
                if m.get("type") == "GlbMessage" and m["name"] in expected:
                    got[m["name"]] = m["props"]["glb_data"]
                return len(got) == len(expected)

            client.wait_for(robot_glb, timeout=60)
        finally:
            client.close()
    finally:
        server.stop()
    assert got == expected
