"""Mesh obstacles in armplan-world/2 (``{"type": "mesh", "file", "scale", "pose"}``): loaded with trimesh as
triangles behind the broad phase; outside a closed box mesh every arm clearance equals the clearance to the
same box as a box obstacle (the distance to a convex solid from outside is the distance to its surface)."""
from __future__ import annotations

import dataclasses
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
    # a closed mesh is a solid: wherever the box says contact, so does the mesh (inside it too)
    inside = cb < -1e-6
    assert inside.sum() >= 1 and np.all(cm[inside] < 0)
    assert mw.obstacles.solids and len(mw.obstacles.solids[0][1]) == 12


def _enclosing_box_world(tmp_path, closed: bool):
    """A box mesh (2.9 x 1.4 x 2.7 m) around the whole FANUC at its start configuration (a solid block
    that encases the robot: every link inside, none touching the surface)."""
    mesh = trimesh.creation.box(extents=(2.9, 1.4, 2.7))
    if not closed:
        mesh.update_faces(np.arange(len(mesh.faces)) != 0)  # one face missing: open, a surface
        assert not mesh.is_watertight
    mesh.export(tmp_path / "shell.stl")
    d = _world(tmp_path, {"type": "mesh", "id": "shell", "file": "shell.stl", "scale": 1000,
                          "pose": {"position": [650, 0, 350]}})
    d["start"] = {"joints": [0, 0, 0, 0, 0, 0]}
    d["goal"] = {"joints": [0, 5, -3, 20, -10, 30]}
    return load_world(_write(tmp_path, d))


def test_arm_inside_a_closed_mesh_collides(tmp_path):
    """Links wholly inside a closed mesh are in contact (static, continuous, planning); with the mesh open
    (one face removed) the same links are clear of the surface, as before."""
    from armplan.problems import make_problem

    m = load_robot("fanuc_r2000ic_165f")
    q0, q1 = np.zeros(6), np.radians([0, 5, -3, 20, -10, 30])
    closed, open_ = _enclosing_box_world(tmp_path, True), _enclosing_box_world(tmp_path / "..", False)
    surface = dataclasses.replace(closed.obstacles, solids=())  # the same triangles, no inside
    for broad in ("bvh", "flat"):
        cc = ArmCollision(m, closed.obstacles, broad_phase=broad)
        cs = ArmCollision(m, surface, broad_phase=broad)
        co = ArmCollision(m, open_.obstacles, broad_phase=broad)
        c_closed, c_surf = cc.clearances(q0), cs.clearances(q0)
        # reference: trimesh says which capsules lie inside; exactly those are reported -(surface distance) - radius
        from armplan.robot.collision import capsule_segments

        a, b = capsule_segments(m, q0)
        box = trimesh.creation.box(extents=(2.9, 1.4, 2.7),
                                   transform=trimesh.transformations.translation_matrix([0.65, 0, 0.35]))
        inn = box.contains(a) & box.contains(b) & (c_surf > 0)
        assert inn.all()
        rad = m.capsules.radius
        assert np.allclose(c_closed[inn], -(c_surf[inn] + rad[inn]) - rad[inn], atol=1e-9)
        assert np.array_equal(c_closed[~inn], c_surf[~inn])
        assert not cc.free(q0) and cs.free(q0) and co.free(q0)
        assert not cc.motion_check(q0, q1).free and not cc.motion_check(q0, q1, clearance=True).free
        assert co.motion_check(q0, q1).free  # an open mesh is a surface: inside it is free
    # the planners' problem refuses the start (inside), with the open shell it does not
    from armplan.planners import get

    r = get("rrt_connect_joint").solve(make_problem(closed, space="joint"), 0)
    assert not r and "start" in str(r.status).lower() + r.message.lower()


def test_start_inside_a_closed_mesh_is_refused(tmp_path):
    trimesh.creation.box(extents=(1, 1, 1)).export(tmp_path / "b.stl")
    d = _world(tmp_path, {"type": "mesh", "id": "crate", "file": "b.stl", "scale": 1000,
                          "pose": {"position": [1500, -1200, 200]}})
    with pytest.raises(WorldError, match=r"^world\.goal: .* lies inside obstacle 0 \(closed mesh 'crate'\)"):
        load_world(_write(tmp_path, d))


def test_mesh_errors_name_the_field(tmp_path):
    with pytest.raises(WorldError, match=r"^world\.obstacles\[0\]\.file: no such file"):
        load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "file": "missing.stl"})))
    trimesh.creation.box().export(tmp_path / "b.stl")
    with pytest.raises(WorldError, match=r"world\.obstacles\[0\]\.scale"):
        load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "file": "b.stl", "scale": -2})))
    with pytest.raises(WorldError, match=r"world\.obstacles\[0\]"):
        load_world(_write(tmp_path, _world(tmp_path, {"type": "mesh", "file": "b.stl", "size": 3})))
