import json
import math
from importlib import resources

import numpy as np
import pytest

from armplan.errors import RobotModelError, UnknownNameError
from armplan.robot import bundled_robots, load_robot, robot_from_dict


def _data(name="fanuc_r2000ic_165f"):
    return json.loads((resources.files("armplan") / "models" / f"{name}.json").read_text())


def test_bundled_models_load():
    assert bundled_robots() == ["fanuc_r2000ic_165f", "fanuc_r2000ic_165f_paper"]
    m = load_robot()
    assert m.name == "fanuc_r2000ic_165f" and load_robot(None) is m
    assert m.chain.origins.shape == (6, 4, 4) and m.chain.axes.shape == (6, 3)
    assert m.chain.masses.shape == (6,) and m.chain.coms.shape == (6, 3) and m.chain.inertias.shape == (6, 3, 3)
    assert np.allclose(m.chain.gravity, [0, 0, -9.81])
    assert np.allclose(m.chain.base[:3, 3], [0, 0, -0.670])  # fanuc_world -> base_link
    assert math.isclose(m.chain.masses.sum() + m.base_inertial["mass"], 1090.6, rel_tol=1e-4)
    assert np.allclose(np.degrees(m.lower), [-185, -60, -132, -360, -125, -360], atol=1e-6)
    assert np.allclose(np.degrees([m.coupled_lower[0], m.coupled_upper[0]]), [-79, 180], atol=1e-4)
    assert len(m.capsules) == 11 and m.capsules.names[0] == "base_link/main"
    p = load_robot("fanuc_r2000ic_165f_paper")
    assert np.allclose(p.chain.origins[:, :3, 3].sum(0), [0.265 + 1.015, 0, 0.575 + 0.865])
    assert not p.chain.origins.flags.writeable


def test_convention_roundtrip(model):
    q = np.random.default_rng(0).normal(size=(5, 6))
    u = model.to_urdf(q)
    assert np.allclose(u[:, 2], q[:, 2] + q[:, 1]) and np.allclose(model.from_urdf(u), q)
    assert np.allclose(model.to_urdf(q[0]), u[0])


def test_limits(model):
    q = np.zeros(6)
    assert model.within_limits(q) and model.limit_excess(q) == 0
    bad = np.radians([0, -50, -40, 0, 0, 0])  # J2+J3 = -90 deg < -79 deg although J3 is within its own range
    assert not model.within_limits(bad)
    assert math.isclose(model.limit_excess(bad), math.radians(11), rel_tol=1e-4)
    r = model.random_configurations(500, 1)
    assert model.within_limits(r).all()
    assert np.all(model.phi_limits(r) <= 7 + 1e-9) and model.phi_limits(model.mid) < 1e-2


def test_unknown_name():
    with pytest.raises(UnknownNameError, match="unknown robot 'fanuc'.*valid: fanuc_r2000ic_165f"):
        load_robot("fanuc")


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["joints"][2].__setitem__("axis", [0, 2, 0]), r"robot.joints\[2\].axis: must be a unit vector"),
    (lambda d: d["joints"].pop(), r"robot.joints: must be a list of 6 joints"),
    (lambda d: d["links"][1]["inertial"].__setitem__("mass", -1), r"robot.links\[1\].inertial.mass: must be"),
    (lambda d: d["links"][3]["capsules"][0].__setitem__("radius", 0), r"capsules\[0\].radius: must be a finite number > 0"),
    (lambda d: d["joints"][0].__setitem__("lower", 9.0), r"robot.joints\[0\]: lower = 9 must be < upper"),
    (lambda d: d.__setitem__("colour", 1), r"robot.colour: unknown key"),
    (lambda d: d["joints"][1].pop("velocity"), r"robot.joints\[1\].velocity: missing required key"),
    (lambda d: d["frames"].__setitem__("default", "wrld"), r"robot.frames.default: unknown frame 'wrld'"),
    (lambda d: d.__setitem__("format", "x/2"), r"robot.format: unsupported format"),
])
def test_bad_files_name_the_field(edit, match):
    d = _data()
    edit(d)
    with pytest.raises(RobotModelError, match=match):
        robot_from_dict(d)


def test_bad_file_paths(tmp_path):
    with pytest.raises(RobotModelError, match="file not found"):
        load_robot(str(tmp_path / "none.json"))
    f = tmp_path / "bad.json"
    f.write_text("{nope")
    with pytest.raises(RobotModelError, match="not valid JSON"):
        load_robot(str(f))
    f.write_text(json.dumps(_data()))
    assert load_robot(str(f)).name == "fanuc_r2000ic_165f"
