"""World loading and validation: every malformed file gets a one-line error naming the field."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from armplan.errors import ArmplanError, WorldError
from armplan.world import bundled_worlds, load_world, world_from_dict

SHARED = Path(__file__).resolve().parents[2] / "shared" / "benchmarks"

BASE = {
    "format": "armplan-world/1",
    "name": "t",
    "bounds": {"lower": [0, 0], "upper": [10, 10]},
    "start": [0, 0],
    "goal": [10, 10],
    "obstacles": [{"type": "sphere", "center": [5, 5], "radius": 1},
                  {"type": "box", "center": [2, 8], "size": [1, 2]}],
}


def mutate(fn):
    d = copy.deepcopy(BASE)
    fn(d)
    return d


def test_bundled_worlds_match_shared_copies():
    names = bundled_worlds()
    assert names == ["2d-dense", "2d-sparse", "3d-moderate", "arm-cell", "arm-seed", "arm-workcell"]
    if SHARED.exists():  # the package ships copies of the benchmark worlds, unchanged but for x- keys
        for n in names:
            if n == "arm-cell":  # our armplan-world/2 example, not a benchmark world
                continue
            a = json.loads((SHARED / f"{n}.json").read_text())
            b = json.loads(load_world_text(n))
            b = {k: v for k, v in b.items() if not k.startswith("x-")}
            assert a == b


def load_world_text(name):
    from importlib import resources

    return (resources.files("armplan") / "worlds" / f"{name}.json").read_text()


def test_units_are_converted_to_si():
    w = load_world("arm-seed")
    assert w.units == "mm" and w.scale == 1e-3
    np.testing.assert_allclose(w.start, [-0.5, 1.2, 0.6])
    np.testing.assert_allclose(w.obstacles.sphere_radii, [0.18, 0.22, 0.16])
    np.testing.assert_allclose(w.to_file_units(w.goal), [300, 200, 2500])
    wc = load_world("arm-workcell")
    np.testing.assert_allclose(wc.obstacles.box_half[0], [0.219, 0.058, 0.1605])
    assert wc.reference_path.shape == (8, 3)
    d = load_world("2d-dense")
    assert d.scale == 1.0 and d.dim == 2 and len(d.obstacles) == 14


def test_world_arrays_are_read_only():
    w = load_world("2d-sparse")
    with pytest.raises(ValueError):
        w.start[0] = 3.0


def test_valid_base():
    w = world_from_dict(BASE)
    assert w.obstacles.n_spheres == 1 and w.obstacles.n_boxes == 1


CASES = [
    ("not an object", lambda d: d.clear() or d.update({"x": 1}), "world.format: missing required key"),
    ("missing key", lambda d: d.pop("goal"), "world.goal: missing required key"),
    ("unknown key", lambda d: d.update({"obstacle": []}), "world.obstacle: unknown key (did you mean 'obstacles'?)"),
    ("x- key ok", None, None),
    ("wrong version", lambda d: d.update({"format": "armplan-world/3"}), "world.format: unsupported format version"),
    ("dimension 4", lambda d: d.update({"start": [0, 0, 0, 0]}), "world.start: must have 2 or 3 numbers"),
    ("dimension 1", lambda d: d.update({"start": [0]}), "world.start: must have 2 or 3 numbers"),
    ("mixed dims", lambda d: d["obstacles"][0].update({"center": [5, 5, 5]}),
     "world.obstacles[0].center: must have 2 numbers"),
    ("mixed dims goal", lambda d: d.update({"goal": [1, 2, 3]}), "world.goal: must have 2 numbers"),
    ("string number", lambda d: d["obstacles"][0].update({"radius": "1"}),
     "world.obstacles[0].radius: must be a finite number > 0, got \"1\""),
    ("negative radius", lambda d: d["obstacles"][0].update({"radius": -1}),
     "world.obstacles[0].radius: must be a finite number > 0, got -1"),
    ("zero box size", lambda d: d["obstacles"][1].update({"size": [1, 0]}),
     "world.obstacles[1].size[1]: must be a finite number > 0, got 0"),
    ("bool", lambda d: d.update({"start": [True, 0]}), "world.start[0]: must be a finite number"),
    ("inverted bounds", lambda d: d["bounds"].update({"lower": [0, 11]}), "world.bounds: lower[1] = 11 must be < upper[1] = 10"),
    ("unknown type", lambda d: d["obstacles"][0].update({"type": "spher"}),
     "world.obstacles[0].type: unknown value 'spher' (did you mean 'sphere'?)"),
    ("box with radius", lambda d: d["obstacles"][1].update({"radius": 2}), "world.obstacles[1].radius: unknown key"),
    ("unknown unit", lambda d: d.update({"units": "cm"}), "world.units: unknown value 'cm'"),
    ("unknown robot", lambda d: d.update({"robot": "fanuc_r2000ic_165"}),
     "world.robot: unknown value 'fanuc_r2000ic_165' (did you mean 'fanuc_r2000ic_165f'?)"),
    ("start outside", lambda d: d.update({"start": [-1, 0]}), "world.start: (-1, 0) lies outside the bounds"),
    ("goal outside", lambda d: d.update({"goal": [10, 10.5]}), "world.goal: (10, 10.5) lies outside the bounds"),
    ("start in sphere", lambda d: d.update({"start": [5.5, 5]}), "world.start: (5.5, 5) lies inside obstacle 0"),
    ("goal in box", lambda d: d.update({"goal": [2, 8.5]}), "world.goal: (2, 8.5) lies inside obstacle 1 (box"),
    ("obstacles not list", lambda d: d.update({"obstacles": {}}), "world.obstacles: must be a list"),
    ("bounds not object", lambda d: d.update({"bounds": [0, 1]}), "world.bounds: must be an object"),
    ("bounds missing upper", lambda d: d["bounds"].pop("upper"), "world.bounds.upper: missing required key"),
    ("name not string", lambda d: d.update({"name": 3}), "world.name: must be a string, got 3"),
    ("frame without robot", lambda d: d.update({"frame": "base_link"}), "world.frame: only arm worlds"),
    ("obstacle missing type", lambda d: d["obstacles"][0].pop("type"), "world.obstacles[0].type: missing required key"),
    ("reference path short", lambda d: d.update({"reference_path": {"points": [[0, 0]]}}),
     "world.reference_path.points: must be a list of at least 2 points"),
]


@pytest.mark.parametrize("label,fn,expected", CASES, ids=[c[0] for c in CASES])
def test_malformed_worlds(label, fn, expected):
    if fn is None:
        d = mutate(lambda d: d.update({"x-note": {"anything": 1}}))
        assert world_from_dict(d).extras == {"x-note": {"anything": 1}}
        return
    d = mutate(fn)
    with pytest.raises(WorldError) as ei:
        world_from_dict(d)
    msg = str(ei.value)
    assert isinstance(ei.value, ValueError) and isinstance(ei.value, ArmplanError)
    assert expected in msg, msg
    assert "\n" not in msg


@pytest.mark.parametrize("text,expected", [
    ("{", "not valid JSON"),
    ('{"format": "armplan-world/1", "name": "t", "start": [NaN, 0]}', "NaN is not a JSON number"),
    ('{"start": [Infinity, 0]}', "Infinity is not a JSON number"),
    ("[1, 2]", "world: must be a JSON object"),
    ("", "not valid JSON"),
])
def test_bad_files(tmp_path, text, expected):
    f = tmp_path / "w.json"
    f.write_text(text)
    with pytest.raises(WorldError) as ei:
        load_world(f)
    assert expected in str(ei.value)


def test_unreadable_and_missing_files(tmp_path):
    with pytest.raises(WorldError, match="file not found"):
        load_world(tmp_path / "nope.json")
    d = tmp_path / "dir.json"
    d.mkdir()
    with pytest.raises(WorldError, match="cannot read file"):
        load_world(d)
    b = tmp_path / "bin.json"
    b.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(WorldError, match="cannot read file"):
        load_world(b)


def test_nan_in_dict_is_rejected():
    d = mutate(lambda d: d["obstacles"][0].update({"center": [float("nan"), 1]}))
    with pytest.raises(WorldError, match=r"world.obstacles\[0\].center\[0\]: must be a finite number, got nan"):
        world_from_dict(d)


def test_unknown_bundled_name_suggests():
    with pytest.raises(WorldError, match="did you mean '3d-moderate'"):
        load_world("3d-moderat")


def test_arm_world_needs_units():
    d = mutate(lambda d: d.update({"robot": "fanuc_r2000ic_165f", "start": [0, 0, 0], "goal": [1, 1, 1],
                                   "bounds": {"lower": [0, 0, 0], "upper": [2, 2, 2]}, "obstacles": []}))
    with pytest.raises(WorldError, match="world.units: an arm world needs physical units"):
        world_from_dict(d)
    d["units"] = "m"
    assert world_from_dict(d).is_arm


# ----------------------------------------------------------------------------------------------
# the bulk obstacle check (world._obstacles_fast) against the per-obstacle one


def _random_obstacles(rng, n, dim):
    out = []
    for _ in range(n):
        c = [float(x) if rng.random() < 0.5 else int(x) for x in rng.uniform(-50, 50, dim)]
        if rng.random() < 0.5:
            out.append({"type": "sphere", "center": c, "radius": float(rng.uniform(0.1, 3))})
        else:
            out.append({"type": "box", "center": c, "size": [float(s) for s in rng.uniform(0.1, 3, dim)]})
    return out


BAD_VALUES = [True, None, "1", float("nan"), float("inf"), -1.0, 0, 0.0, 2e9, 10 ** 400, [1.0], {"a": 1}]


@pytest.mark.parametrize("dim", [2, 3])
def test_bulk_obstacle_check_equals_the_per_obstacle_check(dim):
    """Every accepted list gives the per-obstacle loop's arrays bit for bit; every list the loop refuses
    the bulk path refuses too (so the loop names the field)."""
    from armplan.world import _obstacles_checked, _obstacles_fast

    rng = np.random.default_rng(7)
    for trial in range(300):
        obs = _random_obstacles(rng, int(rng.integers(0, 8)), dim)
        if obs and trial % 3:
            o = obs[int(rng.integers(len(obs)))]
            key = ["center", "radius" if o["type"] == "sphere" else "size", "type", "extra"][int(rng.integers(4))]
            v = BAD_VALUES[int(rng.integers(len(BAD_VALUES)))]
            if key in ("center", "size") and rng.random() < 0.7:
                o[key][int(rng.integers(dim))] = v  # a bad number inside a vector
            elif key == "extra":
                o["x-note" if rng.random() < 0.5 else "radus"] = 1
            else:
                o[key] = v
        fast = _obstacles_fast(copy.deepcopy(obs), dim)
        try:
            ref = _obstacles_checked(copy.deepcopy(obs), dim, "world")
        except WorldError:
            assert fast is None, obs
            continue
        if fast is None:  # only x- extension keys may send a valid list the slow way
            assert any(k.startswith("x-") for o in obs for k in o), obs
            continue
        for k in range(4):  # centres, radii, centres, half sizes: as the caller builds its arrays
            shape = (-1,) if k == 1 else (-1, dim)
            a, b = np.array(fast[k], dtype=float).reshape(shape), np.array(ref[k], dtype=float).reshape(shape)
            assert a.shape == b.shape and a.tobytes() == b.tobytes()
        assert list(fast[4]) == ref[4] and list(fast[5]) == ref[5]


def test_ten_thousand_boxes_load_like_one():
    """The bulk path on a big file: same obstacles as the per-obstacle path, and a bad value deep
    inside is still named by its index."""
    rng = np.random.default_rng(3)
    obs = [{"type": "box", "center": [float(x) for x in rng.uniform(20, 80, 3)], "size": [1.0, 2.0, 3.0]}
           for _ in range(10_000)]
    d = {"format": "armplan-world/1", "name": "big", "bounds": {"lower": [0, 0, 0], "upper": [100, 100, 100]},
         "start": [1, 1, 1], "goal": [99, 99, 99], "obstacles": obs}
    w = world_from_dict(d)
    np.testing.assert_array_equal(w.obstacles.box_centers, np.array([o["center"] for o in obs]))
    np.testing.assert_array_equal(w.obstacles.box_half, np.tile([0.5, 1.0, 1.5], (10_000, 1)))
    obs[7777]["size"][2] = -3
    with pytest.raises(WorldError, match=r"^world\.obstacles\[7777\]\.size\[2\]: must be a finite number > 0, got -3$"):
        world_from_dict(d)
