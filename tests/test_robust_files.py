"""Hostile and malformed world files: exit 2 and one line naming the field, never a traceback.

Each case is one that a new user (or a fuzzer) actually hit; see issue 11.
"""
from __future__ import annotations

import copy
import json
import subprocess
import sys
import warnings
from importlib import resources

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armplan import _validate as V
from armplan.errors import WorldError, one_line
from armplan.geometry import REL_TOL, point_issue
from armplan.problem import PointProblem
from armplan.world import load_world, world_from_dict
from cli_helpers import one_error_line, run_cli

BASE = json.loads((resources.files("armplan") / "worlds" / "2d-sparse.json").read_text())


def write(tmp_path, name: str, text: str):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    return p


def mutated(**changes) -> dict:
    d = copy.deepcopy(BASE)
    d.update(changes)
    return d


# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("text,expect", [
    ("[" * 100_000 + "]" * 100_000, "nested more than 64 levels deep"),
    ('{"a":' * 100_000 + "1" + "}" * 100_000, "nested more than 64 levels deep"),
    (json.dumps(BASE)[:-1] + ', "x-deep": ' + "[" * 200 + "]" * 200 + "}", "world.x-deep[0][0][0]"),
])
def test_deep_nesting(tmp_path, capsys, text, expect):
    code, out, err = run_cli(capsys, "validate", str(write(tmp_path, "deep.json", text)))
    assert code == 2 and expect in one_error_line(err)


@pytest.mark.parametrize("literal,expect", [
    ("9" * 5000, "<an integer of 5000 digits>"),       # Python refuses > 4300 digits outright
    ("1" + "0" * 400, "<an integer of 401 digits>"),   # beyond float: OverflowError before
    ("1e999", "got inf"),
    ("-1e999", "got -inf"),
])
def test_huge_numbers_name_the_field(tmp_path, capsys, literal, expect):
    text = json.dumps(BASE).replace('"radius": 4', '"radius": ' + literal, 1)
    code, _, err = run_cli(capsys, "validate", str(write(tmp_path, "big.json", text)))
    line = one_error_line(err)
    assert code == 2 and "world.obstacles[0].radius: must be a finite number > 0" in line and expect in line


def test_huge_integer_as_any_field_is_reported_by_field():
    d = mutated(name=V.HugeInt("9" * 5000))
    with pytest.raises(WorldError, match=r"world\.name: must be a string, got <an integer of 5000 digits>"):
        world_from_dict(d)
    with pytest.raises(WorldError, match=r"world\.start\[0\]: must be a finite number"):
        world_from_dict(mutated(start=[10 ** 400, 0]))


@pytest.mark.parametrize("bounds", [(-1e308, 1e308), (-1e10, 1e10), (0, 2e9)])
def test_coordinates_beyond_the_limit_are_refused_at_load(bounds):
    # they passed validation before and then crashed the planners (TypeError, ValueError, ...)
    lo, hi = bounds
    with pytest.raises(WorldError, match=r"world\.bounds\.(lower|upper)\[0\]: must be at most 1e\+09 in magnitude"):
        world_from_dict(mutated(bounds={"lower": [lo, lo], "upper": [hi, hi]}))


def test_limit_value_itself_plans_cleanly():
    w = world_from_dict(mutated(bounds={"lower": [-1e9, -1e9], "upper": [1e9, 1e9]}, obstacles=[]))
    from armplan import planners

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy overflow warning may leak either
        for name in ("ccavoa", "avoa", "rrt", "astar", "memetic"):
            kw = {"iterations": 3, "population": 4} if name in ("ccavoa", "avoa") else {}
            res = planners.get(name, **kw).solve(PointProblem(w), rng=0, time_limit_s=0.5)
            assert res.success, (name, res.message)


@pytest.mark.parametrize("fragment,field", [
    ('"radius": 4, "radius": 5', "world.obstacles[0].radius: duplicate key"),
    ('"name": "x", "name": "y"', "world.name: duplicate key"),
])
def test_duplicate_keys_are_refused_naming_the_key(tmp_path, capsys, fragment, field):
    text = json.dumps(BASE)
    text = (text.replace('"radius": 4', fragment, 1) if "radius" in fragment
            else "{" + fragment + ", " + text[1:].replace('"name": "2d-sparse", ', "", 1))
    code, _, err = run_cli(capsys, "validate", str(write(tmp_path, "dup.json", text)))
    assert code == 2 and field in one_error_line(err)


def test_duplicate_key_deep_inside_is_found():
    text = '{"format": "armplan-world/1", "x-a": [{"b": 1, "b": 2}]}'
    with pytest.raises(WorldError, match=r"^world\.x-a\[0\]\.b: duplicate key"):
        V.loads_json(WorldError, text, "world 't'", "world")


# ----------------------------------------------------------------------------------------------
# YAML

yaml = pytest.importorskip("yaml")

BOMB = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))


def test_yaml_world_loads_like_json(tmp_path):
    p = write(tmp_path, "w.yaml", yaml.safe_dump(BASE))
    w = load_world(p)
    ref = load_world("2d-sparse")
    assert w.name == ref.name and np.array_equal(w.obstacles.sphere_centers, ref.obstacles.sphere_centers)


def test_yaml_alias_bomb_is_refused_before_expanding(tmp_path, capsys):
    # 9**9 = 387 million strings if expanded; the alias is refused where it appears
    code, _, err = run_cli(capsys, "validate", str(write(tmp_path, "bomb.yaml", BOMB)))
    line = one_error_line(err)
    assert code == 2 and "aliases (*name) are not allowed" in line and "line 2" in line


def test_yaml_alias_inside_a_valid_world_is_refused(tmp_path):
    text = yaml.safe_dump(BASE) + "x-a: &anchor [1, 2]\nx-b: *anchor\n"
    with pytest.raises(WorldError, match="aliases"):
        load_world(write(tmp_path, "alias.yaml", text))


@pytest.mark.parametrize("text,expect", [
    (yaml.safe_dump(BASE) + "name: again\n", 'duplicate key "name"'),
    ("[" * 100_000 + "]" * 100_000, "nested more than 64 levels deep"),
    (yaml.safe_dump(BASE).replace("radius: 4", "radius: " + "9" * 5000, 1), "<an integer of 5000 digits>"),
    (yaml.safe_dump(BASE).replace("name: 2d-sparse", "name: 2020-01-01", 1), "world.name: must be a string"),
    (yaml.safe_dump(BASE).replace("radius: 4", "radius: .inf", 1), "got inf"),
    ("a: [1, 2\n", "not valid YAML"),
    ("? [a, b]\n: 1\n", "not valid YAML"),
])
def test_yaml_malformed(tmp_path, capsys, text, expect):
    code, _, err = run_cli(capsys, "validate", str(write(tmp_path, "bad.yaml", text)))
    assert code == 2 and expect in one_error_line(err)


# ----------------------------------------------------------------------------------------------
# text that would break the printing or the one-line rule


def test_lone_surrogate_in_name_is_refused_and_printing_survives(tmp_path):
    p = write(tmp_path, "s.json", json.dumps(mutated(name="cell\ud800")))  # json escapes it as \ud800
    out = subprocess.run([sys.executable, "-m", "armplan.cli", "validate", str(p)], capture_output=True,
                         env={"PYTHONIOENCODING": "utf-8", **_env()}, timeout=120)
    err = out.stderr.decode("utf-8")
    assert out.returncode == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "world.name: is not valid Unicode (lone surrogate \\ud800" in err


def test_lone_surrogate_in_a_key_prints_escaped(tmp_path, capsys):
    code, _, err = run_cli(capsys, "validate", str(write(tmp_path, "k.json", json.dumps(mutated(**{"na\ud800me": 1})))))
    assert code == 2 and "world.na\\ud800me: unknown key" in one_error_line(err)


@pytest.mark.parametrize("changes,field", [
    ({"name": "line one\nline two"}, "world.name: must be one line"),
    ({"units": "m\nm"}, "world.units: unknown value 'm\\nm'"),
    ({"bad\nkey\u2028": 1}, "world.bad\\nkey\\u2028: unknown key"),
    ({"robot": "fanuc\r\n\x1b[31m"}, "world.robot: unknown value 'fanuc\\r\\n\\x1b[31m'"),
])
def test_newlines_inside_values_keep_the_error_on_one_line(tmp_path, capsys, changes, field):
    code, _, err = run_cli(capsys, "validate", str(write(tmp_path, "n.json", json.dumps(mutated(**changes)))))
    assert code == 2 and field in one_error_line(err)


def test_one_line_escapes_every_line_break_and_cuts():
    s = one_line("a\nb\rc\x0bd\x0ce\x1cf\x85g\u2028h\u2029i\ud800" + "x" * 1000)
    assert len(s.splitlines()) == 1 and len(s) == 400 and s.endswith("...")
    assert s.encode("utf-8")  # encodable: no surrogate left


def test_short_is_bounded_for_huge_values():
    big = [list(range(1000))] * 100_000  # would be ~500 MB as JSON
    assert len(V.short(big)) <= 60 and V.short(big).startswith("[[0, 1, 2, 3, ...]")
    assert V.short(10 ** 5000) == "<an integer of about 5001 digits>"


def test_not_utf8_and_oversized_files(tmp_path, monkeypatch):
    p = tmp_path / "b.json"
    p.write_bytes(b'{"name": "\xff"}')
    with pytest.raises(WorldError, match="not UTF-8"):
        load_world(p)
    monkeypatch.setattr(V, "MAX_FILE_BYTES", 1000)
    p.write_text(json.dumps(BASE) + " " * 2000)
    with pytest.raises(WorldError, match="larger than the 0 MiB limit"):
        load_world(p)


def test_unusable_file_names():
    with pytest.raises(WorldError, match="no such file and no bundled world"):
        load_world("a\x00b")
    with pytest.raises(WorldError, match="not a usable file name"):
        load_world("a\x00b.json")
    with pytest.raises(WorldError, match="File name too long|not a usable file name"):
        load_world("x" * 5000 + ".json")


# ----------------------------------------------------------------------------------------------
# a start or goal on an obstacle's surface: the loader and the planners agree, and say why


@pytest.mark.parametrize("eps,loads", [(0.0, False), (1e-15, False), (1e-12, False), (1e-9, True)])
def test_start_near_a_surface(eps, loads):
    c, r = BASE["obstacles"][0]["center"], BASE["obstacles"][0]["radius"]
    d = mutated(start=[c[0] + r * (1 + eps), c[1]])
    if loads:
        w = world_from_dict(d)
        assert PointProblem(w).check_endpoints() is None
    else:
        with pytest.raises(WorldError, match=r"world\.start: \(16, 10\) is .* from the surface of obstacle 0 "
                                             r"\(sphere at \(12, 10\), radius 4\), closer than the collision tolerance"):
            world_from_dict(d)


def _agree(p, c, r, box: bool):
    """The loader accepts the start exactly when the planners' own predicate calls it free."""
    obs = ({"type": "box", "center": c, "size": [2 * r, 2 * r]} if box else
           {"type": "sphere", "center": c, "radius": r})
    d = mutated(start=list(p), obstacles=[obs])
    try:
        w = world_from_dict(d)
    except WorldError as e:
        assert "world.start" in str(e) and ("surface" in str(e) or "inside" in str(e)), str(e)
        return False
    prob = PointProblem(w)
    assert prob.check_endpoints() is None
    assert prob.points_free(w.start[None])[0]
    return True


def test_loader_and_planners_agree_near_surfaces():
    rng = np.random.default_rng(5)
    outcomes = set()
    for k in range(400):
        c = rng.uniform(10, 40, 2)
        r = rng.uniform(0.5, 5)
        u = rng.normal(size=2)
        u /= np.linalg.norm(u)
        box = bool(k % 2)
        if box:
            u = np.array([1.0, rng.uniform(-1, 1)])
        rel = rng.choice([-1e-10, -1e-13, 0.0, 1e-14, 1e-13, 5e-12, 2e-11, 1e-10])
        p = c + u * r * (1 + rel) if not box else c + u * r + np.array([r * rel, 0.0])
        if not (np.all(p >= 0) and np.all(p <= 50)):
            continue
        outcomes.add(_agree(p, c.tolist(), float(r), box))
    assert outcomes == {True, False}  # both sides of the tolerance were exercised


def test_point_issue_matches_the_predicates():
    w = load_world("2d-dense")
    rng = np.random.default_rng(1)
    P = rng.uniform(-2, 52, (500, 2))
    free = PointProblem(w).points_free(P)
    issues = [point_issue(p, w.lower, w.upper, w.obstacles) for p in P]
    assert [i is None for i in issues] == free.tolist()
    for i in issues:
        if i is not None and i.kind != "bounds":
            assert (i.distance < 0) == (i.kind == "inside") and i.tolerance > 0
            assert i.kind == "inside" or i.distance < i.tolerance
    assert REL_TOL == 1e-12


def _env():
    import os

    return {k: v for k, v in os.environ.items() if k != "PYTHONIOENCODING"}


def test_planners_say_why_an_endpoint_is_invalid():
    import dataclasses

    from armplan import planners

    w = load_world("2d-sparse")
    cases = {(16.0, 10.0): "from the surface of sphere 0 (center (12, 10), radius 4): closer than the collision "
                           "tolerance", (15.0, 10.0): "lies inside sphere 0", (-1.0, 0.0): "lies outside the bounds"}
    for p, why in cases.items():
        prob = PointProblem(dataclasses.replace(w, start=np.array(p)))  # a World built around the loader
        res = planners.get("rrt").solve(prob, rng=0)
        assert res.status.value == "invalid-start" and why in res.message, res.message


# ----------------------------------------------------------------------------------------------
# the nesting pre-scan that lets valid JSON skip the tree walk


def _depth(v) -> int:
    """Reference: nesting of lists and objects by recursion over the parsed value."""
    if isinstance(v, dict):
        return 1 + max((_depth(x) for x in v.values()), default=0)
    if isinstance(v, list):
        return 1 + max((_depth(x) for x in v), default=0)
    return 0


_tricky = st.text(alphabet=st.sampled_from('ab"\\[]{}\n\u00e9\u2028 :,'), max_size=8)
_json = st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False, allow_infinity=False)
                     | _tricky, lambda kids: st.lists(kids, max_size=4) | st.dictionaries(_tricky, kids, max_size=4),
                     max_leaves=30)


@given(_json, st.booleans(), st.booleans())
def test_json_nesting_equals_the_recursive_depth(value, ascii_only, indent):
    text = json.dumps(value, ensure_ascii=ascii_only, indent=1 if indent else None)
    assert V.json_nesting(text) == _depth(value)


@pytest.mark.parametrize("levels", [63, 64, 65])
def test_nesting_limit_is_the_same_with_and_without_the_pre_scan(levels):
    text = json.dumps(BASE)[:-1] + ', "x-deep": ' + "[" * (levels - 1) + "]" * (levels - 1) + "}"
    data = json.loads(text)
    walk_fails = False
    try:
        V.check_tree(WorldError, data, "world")
    except WorldError:
        walk_fails = True
    assert walk_fails == (levels > V.MAX_DEPTH)
    if walk_fails:
        with pytest.raises(WorldError, match=r"^world\.x-deep\[0\].*: nested more than 64 levels deep$"):
            V.loads_json(WorldError, text, "world 't'", "world")
    else:
        assert V.loads_json(WorldError, text, "world 't'", "world")["x-deep"]
