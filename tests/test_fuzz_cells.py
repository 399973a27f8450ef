"""Fuzzing ``armplan-world/2`` cells and the files behind them (issue 11, "Malformed files, fuzzed").

Four families of seeded mutants, each case reproducible from its id alone (``random.Random("urdf-17")``):

* ``world2``: world files (``arm-cell``, a UR5 cell with every obstacle kind, tool, attached object and
  allowed collisions, an rk6 cell converted from MoveIt) with deleted keys, changed types, huge, negative
  and non-finite numbers, deep nesting, unicode and surrogates, newlines, duplicate keys, truncation, YAML;
* ``urdf``: the robots' URDFs (rk6 with package:// meshes, the UR5) with deleted and duplicated elements
  and attributes, bad numbers, 1e308 lengths, cycles, missing parents, unknown joint types, missing,
  unresolvable and corrupt meshes (NaN and 1e38 vertices, truncated files), zero and negative limits,
  huge inertias, mimic joints, entity bombs;
* ``srdf``: the SRDFs with unknown groups and links, bad ``group_state`` values, groups of groups (cycles),
  ``disable_collisions`` on unknown links, and the world's ``group`` changed;
* ``moveit``: MoveIt scenes and requests (``tests/data/new_robot``) for ``armplan convert moveit``.

The rule, through the real CLI entry point in this process (:func:`fuzz_helpers.run_cli`): ``validate``
(and ``convert``) exits 0 with ``ok:`` / ``wrote``, or exit 2 with exactly ONE stderr line
``armplan: error: <field or file>: ...``; no traceback, no warning, nothing else on stderr, at most
:data:`CPU_LIMIT_S` CPU seconds and :data:`MEMORY_LIMIT` of memory per call (traced by tracemalloc for
``validate`` and ``convert``; for plans, the growth of the process's peak resident size), a 60 s watchdog
stopping a hang. Every :data:`PLAN_EVERY`-th mutant (25th in CI, 10th in the large run) that validates is also planned with ``--time-limit 1``
(the default cycle-time preset, sometimes ``--preset paper``), under the same bounds: exit 0 with a
finite result, a clean failure (exit 1, a status and a reason) or exit 2 in one line.

Size (``ARMPLAN_TEST_SIZE``): ``small`` (CI) runs :data:`N_SMALL` mutants per family, ``large`` 1,500.
``ARMPLAN_FUZZ_LOG=FILE`` appends one JSON line per case (family, case, outcome or violation), which
the large run is counted from.
"""
from __future__ import annotations

import json
import math
import os
import random
import re
import shutil
import struct
import xml.etree.ElementTree as ET
from importlib import resources
from pathlib import Path

import pytest

from fuzz_helpers import PATHS, mutate_tree, mutate_xml, run_cli, tree_text

yaml = pytest.importorskip("yaml")
pytest.importorskip("trimesh")

SIZE = os.environ.get("ARMPLAN_TEST_SIZE", "small").strip().lower() or "small"
N_SMALL = {"world2": 60, "urdf": 40, "srdf": 30, "moveit": 40}
N = {f: (n if SIZE == "small" else 1500) for f, n in N_SMALL.items()}
if os.environ.get("ARMPLAN_FUZZ_CASES"):  # a development knob: this many mutants per family
    N = dict.fromkeys(N_SMALL, int(os.environ["ARMPLAN_FUZZ_CASES"]))
#: plan every k-th mutant that validates (a plan costs ~1 s, validation ~10-100 ms)
PLAN_EVERY = 25 if SIZE == "small" else 10
CPU_LIMIT_S = 5.0  #: per call: validate, convert, a plan with --time-limit 1 (its trajectory included)
MEMORY_LIMIT = 256 * 2**20
#: what an error line may start with: the world's field, the robot's files, the tool, MoveIt's inputs
ERROR_LINE = re.compile(r"^armplan: error: (world|urdf|srdf|tool|scene|request|--)[.:\[ '\"]")
#: a world that loads may still be refused by the problem or planner a plan asks for (``--preset paper`` on
#: joint-space ends names the problem key ``space``)
PLAN_ERROR_LINE = re.compile(r"^armplan: error: (world|urdf|srdf|tool|--|space|preset)[.:\[ '\"]")
#: stderr lines a successful call may print (numba's first compile; the self-collision pairs left unchecked)
NOTES = re.compile(r"^armplan: (compiling numba kernels|note: self-collision pairs left unchecked)")

HERE = Path(__file__).parent
PKG = HERE / "data" / "new_robot" / "rk6_description"
RK6_URDF, RK6_SRDF = PKG / "urdf" / "rk6.urdf", PKG / "srdf" / "rk6.srdf"
UR5_URDF = HERE / "robot" / "data" / "ur5_dh.urdf"
PROBLEMS = HERE / "data" / "new_robot" / "problems"
MOVEIT = {"rk6_cell": ("rk6", RK6_URDF, RK6_SRDF), "rk6_shelf": ("rk6", RK6_URDF, RK6_SRDF),
          "track_line": ("rk6_track", PKG / "urdf" / "rk6_track.urdf", PKG / "srdf" / "rk6_track.srdf")}
UR5_SRDF = """<?xml version="1.0"?>
<robot name="ur5_dh">
  <group name="manipulator"><chain base_link="base_link" tip_link="tool0"/></group>
  <group name="wrist"><joint name="joint4"/><joint name="joint5"/><joint name="joint6"/></group>
  <group name="both"><group name="manipulator"/></group>
  <group_state name="home" group="manipulator">
    <joint name="joint1" value="0"/><joint name="joint2" value="-1.5"/><joint name="joint3" value="1.5"/>
    <joint name="joint4" value="0"/><joint name="joint5" value="1.5"/><joint name="joint6" value="0"/>
  </group_state>
  <disable_collisions link1="base_link" link2="link1" reason="Adjacent"/>
  <disable_collisions link1="link4" link2="link6" reason="Never"/>
</robot>
"""
UR5_START = [0.3, -1.2, 1.1, -0.4, 1.4, 0.2]
UR5_GOAL = [-0.9, -1.6, 1.3, 0.3, 1.2, -0.5]


def ur5_world(urdf: str, srdf: str | None = None) -> dict:
    """A UR5 cell with every obstacle kind, a tool, an attached object, allowed collisions, controller frames."""
    tet = [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]
    robot = {"urdf": urdf, "name": "ur5", "self_collision_samples": 500}
    if srdf is not None:
        robot.update(srdf=srdf, group="manipulator")
    return {
        "format": "armplan-world/2", "name": "ur5-cell", "description": "fuzz base: every obstacle kind",
        "units": {"length": "mm", "angle": "rad"},
        "bounds": {"lower": [-1200, -1200, -600], "upper": [1200, 1200, 1400]},
        "robot": robot, "frame": "base_link",
        "tool": {"format": "armplan-tool/1", "name": "probe", "tcp": {"xyz": [0, 0, 0.12], "rpy": [0, 0, 0]},
                 "mass": 0.5, "com": [0, 0, 0.05], "geometry": [{"capsule": {"p0": [0, 0, 0.02], "p1": [0, 0, 0.1],
                                                                             "radius": 0.02}}]},
        "tool_frame": {"number": 1, "xyz": [0, 0, 120], "wpr": [0, 0, 0]},
        "user_frame": {"number": 2, "xyz": [500, 0, 0], "wpr": [0, 0, 1.5]},
        "start": {"joints": {f"joint{i + 1}": v for i, v in enumerate(UR5_START)}},
        "goal": {"joints": UR5_GOAL},
        "obstacles": [
            {"type": "box", "id": "floor", "size": [2000, 2000, 20], "center": [0, 0, -40]},
            {"type": "box", "id": "fence", "size": [40, 800, 600],
             "pose": {"position": [-1150, 0, 300], "orientation": [0, 0, 0.3826834, 0.9238795]}},
            {"type": "sphere", "id": "ball", "center": [0, 900, 900], "radius": 80},
            {"type": "cylinder", "id": "post", "height": 1000, "radius": 50, "center": [700, -700, 500]},
            {"type": "capsule", "id": "pipe", "radius": 30, "p0": [-800, -800, 1200], "p1": [800, -800, 1200]},
            {"type": "capsule", "id": "bar", "radius": 20, "length": 400,
             "pose": {"position": [800, 800, 200], "orientation": [0.7071068, 0, 0, 0.7071068]}},
            {"type": "mesh", "id": "wedge", "vertices": tet, "triangles": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
             "scale": 1000, "pose": {"position": [-700, 700, 0]}},
            {"type": "mesh", "id": "spindle", "file": str(PKG / "meshes" / "collision" / "spindle.stl"),
             "scale": [1, 1, 1], "pose": {"position": [600, 0, -20]}}],
        "attached": [{"id": "cable", "link": "link3", "geometry": [{"sphere": {"center": [0, 0, 0.1], "radius": 0.03}}],
                      "touch_links": ["link4"]}],
        "allowed_collisions": [["link1", "link3"], ["base_link", "floor"]],
        "x-note": "fuzz base",
    }


def make_bases(d: Path, warm_up: bool = True) -> dict:
    """The valid worlds every mutant starts from (written to ``d``); ``warm_up``: plan each once, so that numba's
    first load and compile are not counted as a mutant's cost."""
    from armplan.convert.moveit import convert

    arm_cell = json.loads((resources.files("armplan") / "worlds" / "arm-cell.json").read_text())
    rk6 = convert(PROBLEMS / "rk6_cell" / "scene0001.yaml", PROBLEMS / "rk6_cell" / "request0001.yaml",
                  RK6_URDF, RK6_SRDF)
    ur5 = ur5_world(str(UR5_URDF))
    for name, w in (("arm-cell", arm_cell), ("rk6", rk6), ("ur5", ur5)):
        p = d / f"{name}.json"
        p.write_text(json.dumps(w))
        if warm_up and name != "ur5":  # the UR5 plans with the rk6's kernels (a URDF chain in joint space)
            r = run_cli(["plan", str(p), "--json", "--time-limit", "1"], watchdog_s=600)
            assert r.code == 0, (name, r.err)
    return {"worlds": {"arm-cell": arm_cell, "rk6": rk6, "ur5": ur5}, "rk6_world": rk6, "ur5_world": ur5}


@pytest.fixture(scope="module")
def bases(tmp_path_factory) -> dict:
    """:func:`make_bases` in a temporary folder."""
    return make_bases(tmp_path_factory.mktemp("fuzz-bases"))


# ----------------------------------------------------------------------------------------------
# the rule


def _log(family: str, i: int, outcome: str) -> None:
    f = os.environ.get("ARMPLAN_FUZZ_LOG")
    if f:
        with open(f, "a", encoding="utf-8") as fh:
            fh.write(json.dumps({"family": family, "case": i, "outcome": outcome}) + "\n")


def _bounded(r, what: str) -> None:
    assert not r.warnings, f"{what}: warnings {[str(w.message)[:200] for w in r.warnings]}"
    assert r.peak < MEMORY_LIMIT, f"{what}: traced peak {r.peak / 2**20:.0f} MiB"
    assert r.cpu < CPU_LIMIT_S, f"{what}: {r.cpu:.1f} s CPU"


def _refused(r, what: str, line: re.Pattern = ERROR_LINE) -> bool:
    """True for exit 2 with one well-formed line; asserts the rule otherwise."""
    if r.code != 2:
        return False
    lines = _quiet(r.err).splitlines()
    assert len(lines) == 1 and line.match(lines[0]) and r.out == "", f"{what}: exit 2 with {r.err!r}"
    return True


def _quiet(err: str) -> str:
    return "".join(x for x in err.splitlines(True) if not NOTES.match(x))


def _finite(v) -> bool:
    if isinstance(v, float):
        return math.isfinite(v)
    if isinstance(v, list):
        return all(_finite(x) for x in v)
    return True


def check_world(path: Path, plan: bool, rng: random.Random) -> str:
    """The rule for one world file: ``validate``, then (``plan``) a plan with ``--time-limit 1``."""
    r = run_cli(["validate", str(path)])
    _bounded(r, "validate")
    if _refused(r, "validate"):
        return "refused"
    assert r.code == 0 and r.out.startswith("ok: ") and _quiet(r.err) == "", f"validate: exit {r.code}, {r.err!r}"
    if not plan:
        return "valid"
    extra = rng.choice([[], [], ["--preset", "paper", "--iterations", "3", "--population", "4"],
                        ["--planner", "rrt_connect_joint"]])
    r = run_cli(["plan", str(path), "--json", "--time-limit", "1", *extra], trace=False)  # traced: 2-3x slower
    _bounded(r, "plan")
    if _refused(r, "plan", PLAN_ERROR_LINE):  # a world that loads may be refused by a preset or planner
        return "refused-by-planner"
    assert r.code in (0, 1) and _quiet(r.err) == "", f"plan: exit {r.code}, {r.err!r}"
    res = json.loads(r.out)
    # joint-space ends are checked against the limits when a world loads, against collisions by the planner:
    # a start in contact is a clean failure with its reason (the link and the obstacle)
    assert res["status"] in ("exact", "no-solution", "budget-exhausted", "unreachable", "invalid-start",
                             "invalid-goal"), res["status"]
    assert res["success"] == (r.code == 0) and res.get("message"), res
    if res["success"]:
        assert _finite(res["length"]) and _finite(res.get("joint_path") or []), res
    return "planned" if res["success"] else "plan-failed"


def _write_world(d: Path, world: dict, rng: random.Random) -> Path:
    suffix, text = tree_text(rng, mutate_tree(rng, world))
    p = d / f"world{suffix}"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    return p


# ----------------------------------------------------------------------------------------------
# families


def case_world2(rng: random.Random, d: Path, bases: dict) -> Path:
    name = rng.choice(sorted(bases["worlds"]))
    return _write_world(d, bases["worlds"][name], rng)


def _corrupt_mesh(rng: random.Random, src: Path, dst: Path) -> None:
    """A copy of a mesh file with NaN or huge vertices, cut short, emptied, or as text garbage."""
    data = bytearray(src.read_bytes())
    kind = rng.choice(["nan", "huge", "truncate", "empty", "garbage", "count"])
    binary_stl = src.suffix == ".stl" and not data[:5].startswith(b"solid")
    if kind in ("nan", "huge") and binary_stl and len(data) > 84 + 50:
        value = struct.pack("<f", math.nan if kind == "nan" else 3.0e38)
        for _ in range(rng.randint(1, 4)):
            tri = rng.randrange((len(data) - 84) // 50)
            off = 84 + 50 * tri + 12 + 4 * rng.randrange(9)
            data[off:off + 4] = value
    elif kind in ("nan", "huge"):
        text = data.decode("utf-8", "replace")
        word = "nan" if kind == "nan" else "1e38"
        text = re.sub(r"(?m)^v (\S+)", lambda m: f"v {word}" if rng.random() < 0.3 else m.group(0), text)
        data = bytearray(text.encode())
    elif kind == "truncate":
        data = data[:rng.randrange(max(1, len(data)))]
    elif kind == "empty":
        data = bytearray()
    elif kind == "garbage":
        data = bytearray(b"solid x\nfacet normal a b c\nouter loop\nvertex 1 2\nendloop\n")
    elif binary_stl:  # a triangle count far beyond the file
        data[80:84] = struct.pack("<I", 2**31)
    dst.write_bytes(bytes(data))


def _urdf_extra(d: Path):
    meshes = sorted((PKG / "meshes" / "collision").iterdir())

    def extra(rng: random.Random, root: ET.Element) -> None:
        kind = rng.choice(["mesh_file", "mesh_corrupt", "limits", "inertia", "mimic", "axis", "geometry"])
        if kind in ("mesh_file", "mesh_corrupt"):
            ms = list(root.iter("mesh"))
            if not ms:  # the UR5 has primitives: give one link a mesh
                links = root.findall("link")
                col = ET.SubElement(rng.choice(links), "collision")
                ms = [ET.SubElement(ET.SubElement(col, "geometry"), "mesh",
                                    filename="package://rk6_description/meshes/collision/spindle.stl")]
            m = rng.choice(ms)
            if kind == "mesh_file":
                m.set("filename", rng.choice(PATHS + ["package://rk6_description/meshes/collision/missing.stl",
                                                      "package://rk6_description/package.xml",
                                                      "package://rk6_description/urdf/robot.urdf",
                                                      "package://other_pkg/meshes/x.stl", "package://",
                                                      "file://" + str(d), "../meshes/collision/base.stl"]))
            else:
                src = rng.choice([x for x in meshes if x.is_file()])
                dst = d / f"bad{rng.randrange(10**6)}{src.suffix}"
                _corrupt_mesh(rng, src, dst)
                m.set("filename", str(dst))
        elif kind == "limits":
            lims = list(root.iter("limit"))
            if lims:
                e = rng.choice(lims)
                e.set(rng.choice(["lower", "upper", "velocity", "effort"]),
                      rng.choice(["0", "-1", "1e-300", "1e300", "-1e300", "1e308", "nan", "-0", "3.3e-5", "1e9"]))
        elif kind == "inertia":
            es = list(root.iter("inertia")) + list(root.iter("mass"))
            if es:
                e = rng.choice(es)
                k = rng.choice(sorted(e.attrib) or ["value"])
                e.set(k, rng.choice(["1e300", "-1e300", "1e308", "-5", "1e30", "1e-300", "nan", "0"]))
        elif kind == "mimic":
            js = [j for j in root.findall("joint") if j.get("type") != "fixed"]
            if js:
                ET.SubElement(rng.choice(js), "mimic", joint=rng.choice(js).get("name", ""),
                              multiplier=rng.choice(["1", "nan", "1e308"]))
        elif kind == "axis":
            ax = list(root.iter("axis"))
            if ax:
                rng.choice(ax).set("xyz", rng.choice(["0 0 0", "1e-300 0 0", "nan 0 0", "1e308 1e308 0", "0 0 1e-13"]))
        else:
            gs = list(root.iter("geometry"))
            if gs:
                g = rng.choice(gs)
                for c in list(g):
                    g.remove(c)
                shape = rng.choice(["sphere", "box", "cylinder", "capsule", "cone", "none"])
                if shape != "none":
                    attrs = {"sphere": {"radius": "1e3"}, "box": {"size": "1e3 1e-300 1e3"},
                             "cylinder": {"radius": "0", "length": "1e3"}, "capsule": {"radius": "-1", "length": "2"},
                             "cone": {"radius": "1"}}[shape]
                    ET.SubElement(g, shape, **attrs)
    return extra


def _robot_package(d: Path) -> None:
    """A copy of the rk6 package layout in ``d`` (meshes linked), so that mutated URDFs find package:// files."""
    pkg = d / "rk6_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").symlink_to(PKG / "meshes")
    shutil.copy(PKG / "package.xml", pkg / "package.xml")


def case_urdf(rng: random.Random, d: Path, bases: dict) -> Path:
    _robot_package(d)
    robot = rng.choice(["rk6", "rk6", "ur5"])
    urdf = d / "rk6_description" / "urdf" / "robot.urdf"
    if robot == "rk6":
        urdf.write_text(mutate_xml(rng, RK6_URDF.read_text(), _urdf_extra(d)), encoding="utf-8", errors="surrogatepass")
        world = json.loads(json.dumps(bases["rk6_world"]))
        world["robot"]["urdf"] = str(urdf)
        world["robot"]["package_dirs"] = {"rk6_description": str(d / "rk6_description")}
    else:
        urdf.write_text(mutate_xml(rng, UR5_URDF.read_text(), _urdf_extra(d)), encoding="utf-8", errors="surrogatepass")
        world = ur5_world(str(urdf))
    p = d / "world.json"
    p.write_text(json.dumps(world), encoding="utf-8")
    return p


def _srdf_extra(links: list[str], joints: list[str]):
    def extra(rng: random.Random, root: ET.Element) -> None:
        kind = rng.choice(["chain", "state", "disable", "group_of_groups", "joint_group", "group_name"])
        names = links + ["nope", "", "link_1 ", "\u202elink"]
        if kind == "chain":
            chs = list(root.iter("chain"))
            if chs:
                rng.choice(chs).set(rng.choice(["base_link", "tip_link"]), rng.choice(names))
        elif kind == "state":
            ss = list(root.iter("group_state"))
            if ss:
                s = rng.choice(ss)
                js = s.findall("joint")
                if js and rng.random() < 0.7:
                    rng.choice(js).set("value", rng.choice(["nan", "", "1e308", "a b", "inf", "1 2 3", "99", "-99",
                                                            "1e999", "0x1"]))
                else:
                    s.set(rng.choice(["group", "name"]), rng.choice(["nope", "", "manipulator", "wrist"]))
        elif kind == "disable":
            ET.SubElement(root, "disable_collisions", link1=rng.choice(names), link2=rng.choice(names),
                          reason=rng.choice(["Never", "", "\n"]))
        elif kind == "group_of_groups":
            a, b = rng.choice([("loop", "loop"), ("a", "b"), ("b", "a"), ("x", "manipulator")])
            g = ET.SubElement(root, "group", name=a)
            ET.SubElement(g, "group", name=b)
            if rng.random() < 0.5:
                root.insert(0, g)  # the first group: the default
        elif kind == "joint_group":
            g = ET.SubElement(root, "group", name=rng.choice(["manipulator", "jg", ""]))
            for _ in range(rng.randint(0, 3)):
                ET.SubElement(g, "joint", name=rng.choice(joints + ["nope", ""]))
            if rng.random() < 0.5:
                root.insert(0, g)
        else:
            gs = root.findall("group")
            if gs:
                rng.choice(gs).set("name", rng.choice(["", "nope", "wrist", "manipulator "]))
    return extra


def case_srdf(rng: random.Random, d: Path, bases: dict) -> Path:
    srdf = d / "robot.srdf"
    if rng.random() < 0.6:
        links = [f"link_{i}" for i in range(1, 7)] + ["base_link", "world", "tcp", "spindle", "flange"]
        joints = [f"joint_a{i}" for i in range(1, 7)]
        srdf.write_text(mutate_xml(rng, RK6_SRDF.read_text(), _srdf_extra(links, joints)), encoding="utf-8",
                        errors="surrogatepass")
        world = json.loads(json.dumps(bases["rk6_world"]))
        world["robot"]["srdf"] = str(srdf)
    else:
        links = [f"link{i}" for i in range(1, 7)] + ["base_link", "tool0"]
        srdf.write_text(mutate_xml(rng, UR5_SRDF, _srdf_extra(links, [f"joint{i}" for i in range(1, 7)])),
                        encoding="utf-8", errors="surrogatepass")
        world = ur5_world(str(UR5_URDF), str(srdf))
    if rng.random() < 0.25:
        world["robot"]["group"] = rng.choice(["nope", "", "wrist", "both", "loop", "a", "jg", 3, None])
    p = d / "world.json"
    p.write_text(json.dumps(world), encoding="utf-8")
    return p


def case_moveit(rng: random.Random, d: Path, bases: dict) -> Path | None:
    """Mutated scene and/or request -> ``armplan convert moveit``; the written world, or None when refused."""
    scenario = rng.choice(sorted(MOVEIT))
    _, urdf, srdf = MOVEIT[scenario]
    k = rng.randint(1, 10)
    files = []
    which = rng.choice(["scene", "request", "both"])
    for part in ("scene", "request"):
        src = PROBLEMS / scenario / f"{part}{k:04d}.yaml"
        if which in (part, "both"):
            suffix, text = tree_text(rng, mutate_tree(rng, yaml.safe_load(src.read_text())))
            f = d / f"{part}{suffix}"
            f.write_text(text, encoding="utf-8", errors="surrogatepass")
            files.append(str(f))
        else:
            files.append(str(src))
    out = d / "world.json"
    argv = ["convert", "moveit", *files, "--urdf", str(urdf), "--srdf", str(srdf), "-o", str(out)]
    if rng.random() < 0.1:
        argv += ["--group", rng.choice(["nope", "", "manipulator"])]
    r = run_cli(argv)
    _bounded(r, "convert")
    if _refused(r, "convert"):
        return None
    assert r.code == 0 and r.out.startswith("wrote ") and _quiet(r.err) == "", f"convert: exit {r.code}, {r.err!r}"
    return out


CASES = {"world2": case_world2, "urdf": case_urdf, "srdf": case_srdf, "moveit": case_moveit}


@pytest.mark.parametrize("case", [f"{f}-{i}" for f in CASES for i in range(N[f])])
def test_mutant_loads_and_plans_or_is_refused_in_one_line(bases, tmp_path, case):
    family, i = case.rsplit("-", 1)
    rng = random.Random(case)
    try:
        path = CASES[family](rng, tmp_path, bases)
        outcome = "convert-refused" if path is None else check_world(path, int(i) % PLAN_EVERY == 0, rng)
    except BaseException as e:
        _log(family, int(i), f"VIOLATION {type(e).__name__}: {str(e)[:300]}")
        raise
    _log(family, int(i), outcome)


# ----------------------------------------------------------------------------------------------
# regressions: every violation found, as the exact mutant (a fuzz case id, or one edit of the UR5's URDF)

#: fuzz cases that broke the rule before their fix
FOUND = [
    "urdf-49",  # axis "1e308 1e308 0": RuntimeWarning 'overflow encountered in dot' leaked (validate)
    "world2-449",  # an inline mesh's triangle index 2**63: OverflowError traceback (np.array(..., int64))
    "urdf-777",  # a corrupt STL (a 3e38 vertex): 'invalid value encountered in cast' leaked from trimesh's loading
    "urdf-933",  # a mesh file name of 5,000 characters: OSError 'File name too long' traceback (Path.is_file)
]


@pytest.mark.parametrize("case", FOUND)
def test_found_mutant_now_holds_the_rule(bases, tmp_path, case):
    family, i = case.rsplit("-", 1)
    rng = random.Random(case)
    path = CASES[family](rng, tmp_path, bases)
    check_world(path, True, rng)


_J1_LIMIT = 'lower="-6.283185307179586" upper="6.283185307179586" velocity="3.15"'
_LINK2 = '<link name="link2">\n    <inertial><mass value="8.393"/>'
#: one edit of ``ur5_dh.urdf`` (old text, new text; the first occurrence) -> what the one error line must say.
#: Before each fix: the traceback, warning, hang or unsafe model in the comment.
URDF_EDITS = {
    # OverflowError traceback: numpy's uniform() over a 1e308-wide range (self-collision sampling)
    "limit-1e308": ((_J1_LIMIT, 'lower="-1e308" upper="1e308" velocity="3.15"'), "urdf.joint[joint1].limit.lower"),
    # RuntimeError traceback in the time-optimal timing (a 1e300 s motion)
    "velocity-1e-300": ((_J1_LIMIT, _J1_LIMIT.replace("3.15", "1e-300")), "urdf.joint[joint1].limit.velocity"),
    # 11.6 s CPU for one plan (30,000 trajectory samples; 1e-9: NaN, 'q[0][0]: must be finite' exit 2)
    "velocity-0.001": ((_J1_LIMIT, _J1_LIMIT.replace("3.15", "0.001")), "urdf.joint[joint1].limit.velocity"),
    # NaN in the jerk-limited timing, warnings leaked, exit 2 'q[0][0]: must be finite, got nan'
    "velocity-1e3": ((_J1_LIMIT, _J1_LIMIT.replace("3.15", "1e3")), "urdf.joint[joint1].limit.velocity"),
    # RuntimeWarning 'overflow encountered in matmul' (the inertia rotated into the body frame)
    "inertia-1e308": ((_LINK2, _LINK2.replace('<mass value="8.393"/>', '<origin rpy="0.3 0 0"/><mass value="8.393"/>'
                                              '<inertia ixx="1e308" iyy="1e308" izz="1e308"/>')),
                      "urdf.link[link2].inertial.inertia.ixx"),
    "mass-1e300": ((_LINK2, _LINK2.replace("8.393", "1e300")), "urdf.link[link2].inertial.mass.value"),
    # RecursionError traceback (the default tip's walk looped round the cycle)
    "two-parents": (("</robot>", '<joint name="jx" type="fixed"><parent link="link5"/><child link="link2"/></joint>'
                                 "</robot>"), "link 'link2' is already the child of joint 'joint2'"),
    "self-loop": (("</robot>", '<joint name="jx" type="fixed"><parent link="link3"/><child link="link3"/></joint>'
                               "</robot>"), "urdf.joint[jx]: parent and child are the same link"),
    # a second link of one name silently replaced the first (its geometry and inertia lost)
    "duplicate-link": (("<link name=\"tool0\"/>", '<link name="tool0"/><link name="link3"/>'), "urdf.link[link3]: two links"),
    # a capsule of radius -1: no distance test ever finds it in contact (an unsafe model, loaded silently)
    "negative-radius": (('<sphere radius="0.06"/>', '<sphere radius="-1"/>'), "urdf.link[link1].collision[0].sphere.radius"),
    "negative-box": (('<cylinder radius="0.075" length="0.08"/>', '<box size="0.1 -0.1 0.1"/>'),
                     "urdf.link[base_link].collision[0].box.size"),
}


@pytest.mark.parametrize("name", sorted(URDF_EDITS))
def test_urdf_edit_is_refused_in_one_line(tmp_path, name):
    (old, new), field = URDF_EDITS[name]
    text = UR5_URDF.read_text()
    assert old in text
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(text.replace(old, new, 1))
    p = tmp_path / "world.json"
    p.write_text(json.dumps(ur5_world(str(urdf))))
    r = run_cli(["validate", str(p)])
    _bounded(r, "validate")
    assert _refused(r, "validate") and field in r.err, r.err


def test_world_mesh_file_name_too_long_is_refused_in_one_line(tmp_path):
    """A world mesh ``file`` of 5,000 characters (OSError 'File name too long' from Path.is_file before)."""
    w = ur5_world(str(UR5_URDF))
    w["obstacles"][-1]["file"] = "x" * 5000
    p = tmp_path / "world.json"
    p.write_text(json.dumps(w))
    r = run_cli(["validate", str(p)])
    assert _refused(r, "validate") and "world.obstacles[7].file: no such file" in r.err, r.err


def test_deep_urdf_chain_loads_without_recursion(tmp_path):
    """3,000 fixed links below the flange (a RecursionError in the default tip's walk before)."""
    from armplan.robot.urdf import load_urdf

    extra = "".join(f'<link name="d{i}"/><joint name="dj{i}" type="fixed"><parent link="{"tool0" if i == 0 else f"d{i - 1}"}"/>'
                    f'<child link="d{i}"/></joint>' for i in range(3000))
    m = load_urdf(UR5_URDF.read_text().replace("</robot>", extra + "</robot>"), tip_link="tool0")
    assert m.dof == 6


@pytest.mark.parametrize("value", [3.0e38, -5.0e3])
def test_urdf_mesh_with_bad_vertices_is_refused(tmp_path, value):
    """A binary STL with a vertex 3e38 m away: its cover was fitted and loaded silently before (capsules of 1e38 m
    radius: every configuration in contact). A NaN vertex is dropped with its faces by trimesh on load."""
    data = bytearray((PKG / "meshes" / "collision" / "spindle.stl").read_bytes())
    data[84 + 12:84 + 16] = struct.pack("<f", value)
    (tmp_path / "bad.stl").write_bytes(bytes(data))
    text = UR5_URDF.read_text().replace('<sphere radius="0.06"/>', '<mesh filename="bad.stl"/>', 1)
    (tmp_path / "robot.urdf").write_text(text)
    p = tmp_path / "world.json"
    p.write_text(json.dumps(ur5_world(str(tmp_path / "robot.urdf"))))
    r = run_cli(["validate", str(p)])
    assert _refused(r, "validate") and "urdf.link[link1].collision[0]: mesh 'bad.stl' has vertices" in r.err, r.err


@pytest.mark.xfail(strict=True, reason="open (trajectory/topp.py, not a loader): with one joint 30x faster than the "
                   "others the Newton step of _crossing_times diverges, NaN times leak 'invalid value' warnings and "
                   "the plan ends in exit 2 'q[0][0]: must be finite, got nan' (LOG.md, session 8)")
def test_open_one_fast_joint_times_without_nan(tmp_path, bases):
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(UR5_URDF.read_text().replace(_J1_LIMIT, _J1_LIMIT.replace("3.15", "100"), 1))
    p = tmp_path / "world.json"
    p.write_text(json.dumps(ur5_world(str(urdf))))
    r = run_cli(["plan", str(p), "--json", "--time-limit", "1"], trace=False)
    assert r.code == 0 and not r.warnings, r.err
