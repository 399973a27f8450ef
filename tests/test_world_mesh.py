"""Mesh obstacles in armplan-world/2 (``{"type": "mesh", "file", "scale", "pose"}``): loaded with trimesh as
triangles behind the broad phase; outside a closed box mesh every arm clearance equals the clearance to the
same box as a box obstacle (the distance to a convex solid from outside is the distance to its surface)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from armplan.errors import WorldError
from armplan.robot.collision import ArmCollision
from armplan.robot.model import load_robot
from armplan.world import load_world

trimesh = pytest.importorskip("trimesh")


def _world(tmp_path, obstacle: dict) -> dict:
    return {"format": "armplan-world/2", "name": "mesh-cell", "units": {"length": "mm", "angle": "deg"},
            "bounds": {"lower": [-1000, -2500, -700], "upper": [3000, 2500, 2500]}, "robot": "fanuc_r2000ic_165f",
            "start": {"joints": [0, 0, 0, 0, -90, 0]}, "goal": [1500, -1200, 200], "obstacles": [obstacle]}


def _write(tmp_path, d: dict):
    f = tmp_path / "w.json"
    f.write_text(json.dumps(d))
    return f


@pytest.mark.parametrize("ext", ["stl", "obj", "ply"])
def test_mesh_box_equals_box_obstacle(tmp_path, ext):
    # a 0.4 x 0.6 x 0.3 m box, written in metres, used in a mm world: scale 1000
    trimesh.creation.box(extents=(0.4, 0.6, 0.3)).export(tmp_path / f"part.{ext}")
    pose = {"position": [1500, 900, 700], "orientation": [0, 0, 0.258819, 0.9659258]}
    mw = load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "id": "part", "file": f"part.{ext}",
                                                       "scale": 1000, "pose": pose})))
    assert mw.obstacles.n_triangles == 12 and len(mw.obstacles) == 12
    bw = load_world(_write(tmp_path, _world(tmp_path, {"type": "box", "size": [400, 600, 300], "pose": pose})))
    m = load_robot("fanuc_r2000ic_165f")
    q = m.random_configurations(400, 7)
    cm = ArmCollision(m, mw.obstacles).clearances(q)
    cb = ArmCollision(m, bw.obstacles).clearances(q)
    outside = cb > 1e-6
    assert outside.sum() > 1000
    assert np.allclose(cm[outside], cb[outside], atol=1e-6)  # STL and PLY store float32 vertices
    # touching or inside the box the shell is never nearer than the solid (signed distance <= 0 there)
    assert np.all(cm >= cb - 1e-6) and np.any(~outside)


def test_mesh_errors_name_the_field(tmp_path):
    with pytest.raises(WorldError, match=r"^world\.obstacles\[0\]\.file: no such file"):
        load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "file": "missing.stl"})))
    trimesh.creation.box().export(tmp_path / "b.stl")
    with pytest.raises(WorldError, match=r"world\.obstacles\[0\]\.scale"):
        load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "file": "b.stl", "scale": -2})))
    with pytest.raises(WorldError, match=r"world\.obstacles\[0\]"):
        load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "file": "b.stl", "size": 3})))
