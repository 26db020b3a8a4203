"""Loading robots, their meshes included, warns of nothing: a user's terminal and our test
runs stay quiet (yourdfpy's default joined the collision meshes through trimesh's deprecated
``Scene.dump(concatenate=True)``, one DeprecationWarning per link)."""

from __future__ import annotations

import warnings

import pytest
import viser

from pendant import Robot
from pendant.kinematics.catalog import available_robots
from pendant.web.cache import CACHE_ENV
from pendant.web.robot_meshes import RobotMeshes


@pytest.fixture(scope="module")
def server():
    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


def test_loading_every_robot_warns_of_nothing():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for name in available_robots():
            Robot.load(name)
    assert [str(w.message) for w in caught] == []


# UR5 and Panda (meshes of example-robot-data), IRB 120 (STL meshes of its own folder)
@pytest.mark.parametrize("name", ["ur5", "panda", "irb120"])
@pytest.mark.parametrize("geometry", ["visual", "collision"])
def test_drawing_a_robot_with_its_meshes_warns_of_nothing(server, monkeypatch, name, geometry):
    monkeypatch.setenv(CACHE_ENV, "off")  # built with yourdfpy and trimesh, not read back
    robot = Robot.load(name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        meshes = RobotMeshes(server, robot, root=f"/{name}_{geometry}", geometry=geometry)
    assert [f"{w.category.__name__}: {w.message}" for w in caught] == []
    assert meshes.joint_poses(robot.home)  # the meshes were built, under the joint frames
