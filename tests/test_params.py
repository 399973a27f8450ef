"""Declared parameters: the one validator, frozen params, with_params, the --json schema, backends."""
from __future__ import annotations

import copy
import json
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import armplan.backend as B
from armplan import planners
from armplan.errors import InputError, InvalidChoiceError, UnknownNameError
from armplan.params import FrozenParams, Param, check, describe, extend
from armplan.planners.base import Planner

from cli_helpers import without_compile_notice

INT = Param("n", 3, "int", "a count", range=(2, None))
FLOAT = Param("x", 0.5, "float", "a share", range=(0.0, 1.0), open=(True, False))
BOOL = Param("flag", True, "bool", "a switch")
CHOICE = Param("mode", "fast", "str", "a mode", choices=("fast", "slow"))
NULLABLE = Param("step", None, "float", "a step; null: automatic", range=(0.0, None), open=(True, False))
DECLS = (INT, FLOAT, BOOL, CHOICE, NULLABLE)


# ------------------------------------------------------------------------------------------------
# the validator


def test_types_are_strict_and_bool_is_not_an_int():
    assert INT.validate(np.int64(5)) == 5 and type(INT.validate(np.int64(5))) is int
    for bad in (True, False, 2.0, "3", None, [3]):
        with pytest.raises(InputError, match=r"^n: must be an integer >= 2, got "):
            INT.validate(bad)
    assert FLOAT.validate(1) == 1.0 and type(FLOAT.validate(1)) is float  # ints are numbers
    for bad in (True, np.bool_(False), "0.5", float("nan"), float("inf"), 10**400):
        with pytest.raises(InputError, match=r"^x: must be a finite number in \(0, 1\], got "):
            FLOAT.validate(bad)
    assert BOOL.validate(np.bool_(False)) is False
    for bad in (0, 1, "true", None):
        with pytest.raises(InputError, match="^flag: must be true or false"):
            BOOL.validate(bad)


def test_ranges_open_and_closed_ends():
    assert INT.validate(2) == 2
    with pytest.raises(InputError, match="got 1$"):
        INT.validate(1)
    assert FLOAT.validate(1.0) == 1.0  # closed upper end
    with pytest.raises(InputError, match=r"in \(0, 1\], got 0$"):
        FLOAT.validate(0)  # open lower end, and the message shows the value as given
    assert Param("y", 0.0, "float", "d", range=(None, 0.0)).interval_text() == "<= 0"
    with pytest.raises(InputError, match="must be a finite number <= 0"):
        Param("y", 0.0, "float", "d", range=(None, 0.0)).validate(1e-300)


def test_nullable_and_choices():
    assert NULLABLE.validate(None) is None and NULLABLE.validate(2) == 2.0
    with pytest.raises(InputError, match=r"^step: must be a finite number > 0 or null, got 0$"):
        NULLABLE.validate(0)
    with pytest.raises(InputError, match="^n: must be an integer >= 2, got null$"):
        INT.validate(None)
    with pytest.raises(InvalidChoiceError, match=r"^mode: must be one of fast, slow, got \"slw\" "
                                                  r"\(did you mean 'slow'\?\)$") as e:
        CHOICE.validate("slw")
    assert isinstance(e.value, UnknownNameError) and isinstance(e.value, InputError)
    with pytest.raises(InvalidChoiceError, match="^mode: must be one of fast, slow, got 1$"):
        CHOICE.validate(1)


def test_a_label_renames_the_field():
    with pytest.raises(InputError, match="^--seed: must be an integer >= 0, got -1$"):
        Param("seed", 0, "int", "d", range=(0, None)).validate(-1, label="--seed")


def test_declarations_are_checked():
    with pytest.raises(ValueError, match="type"):
        Param("a", 1, "integer", "d")
    with pytest.raises(InputError):  # a default outside its own range
        Param("a", 0, "int", "d", range=(1, None))
    with pytest.raises(ValueError, match="twice"):
        check((INT, INT), {}, owner="t")


def test_check_fills_defaults_in_order_and_names_unknown_keys():
    p = check(DECLS, {"x": 1, "n": np.int32(4)}, owner="planner 't'")
    assert list(p) == ["n", "x", "flag", "mode", "step"] and p["n"] == 4 and p["x"] == 1.0
    with pytest.raises(UnknownNameError, match=r"^planner 't': unknown parameter 'mdoe' \(did you mean 'mode'\?\); "
                                                r"valid: flag, mode, n, step, x$"):
        check(DECLS, {"mdoe": "fast"}, owner="planner 't'")


def test_extend_replaces_in_place_and_drops():
    out = extend(DECLS, Param("n", 5, "int", "more"), Param("z", 1, "int", "new"), drop=("flag",))
    assert [p.name for p in out] == ["n", "x", "mode", "step", "z"] and out[0].default == 5


@given(st.one_of(st.integers(-10, 10), st.floats(allow_nan=True), st.booleans(), st.none(), st.text(max_size=3)))
def test_validator_accepts_exactly_the_declared_values(v):
    ok = (isinstance(v, int) and not isinstance(v, bool) and v >= 2)
    try:
        INT.validate(v)
        assert ok
    except InputError as e:
        assert not ok and str(e).startswith("n: ")
    okf = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) and 0 < v <= 1
    try:
        FLOAT.validate(v)
        assert okf
    except InputError as e:
        assert not okf and str(e).startswith("x: ")


# ------------------------------------------------------------------------------------------------
# frozen params on planners


def test_params_are_read_only_and_with_params_copies():
    pl = planners.get("ccavoa", population=10)
    for mutate in (lambda p: p.__setitem__("population", 1), lambda p: p.update(population=1),
                   lambda p: p.pop("population"), lambda p: p.clear(), lambda p: p.setdefault("x", 1),
                   lambda p: p.__delitem__("population")):
        with pytest.raises(TypeError, match="read-only"):
            mutate(pl.params)
    with pytest.raises(AttributeError):
        pl.params = {}  # type: ignore[misc]
    assert pl.params["population"] == 10
    new = pl.with_params(iterations=7)
    assert type(new) is type(pl) and new.params["iterations"] == 7 and new.params["population"] == 10
    assert pl.params["iterations"] == 500  # the original is unchanged
    with pytest.raises(InputError, match="^population: must be an integer >= 2, got 1$"):
        pl.with_params(population=1)
    with pytest.raises(UnknownNameError, match="did you mean 'iterations'"):
        pl.with_params(iteration=3)


def test_frozen_params_are_json_pickle_and_copy_friendly():
    p = planners.get("avoa").params
    assert json.loads(json.dumps(p)) == dict(p)
    q = pickle.loads(pickle.dumps(p))
    assert isinstance(q, FrozenParams) and q == p
    assert copy.deepcopy(p) == p and dict(p) == p
    pl = pickle.loads(pickle.dumps(planners.get("rrt", goal_bias=0.2)))
    assert pl.params["goal_bias"] == 0.2


def test_legacy_defaults_only_planner_is_inferred():
    class Legacy(Planner):
        name = "legacy-test"
        defaults = {"tries": 3, "share": 0.5, "on": True}

        def _plan(self, problem, rng, deadline):  # pragma: no cover - not run
            raise NotImplementedError

    assert [p.name for p in Legacy.PARAMS] == ["tries", "share", "on"]
    assert Legacy(tries=5).params["tries"] == 5
    with pytest.raises(InputError, match="^on: must be true or false"):
        Legacy(on=1)


# ------------------------------------------------------------------------------------------------
# the --json schema of every planner


def _schema_ok(name: str, schema: dict) -> None:
    assert schema, name
    for k, v in schema.items():
        assert {"default", "type", "doc", "nullable"} <= set(v), (name, k)
        assert v["type"] in ("int", "float", "number", "bool", "str", "any"), (name, k)
        assert isinstance(v["doc"], str) and v["doc"], (name, k)
        if "range" in v:
            assert len(v["range"]) == 2 and v["type"] in ("int", "float", "number")
        if "choices" in v:
            assert v["default"] in v["choices"] or (v["default"] is None and v["nullable"]), (name, k)
        json.dumps(v)


def test_every_planner_describes_every_parameter():
    rows = planners.describe()
    assert {"avoa", "ccavoa", "rrt", "astar", "memetic", "rrt_connect_joint"} <= {r["name"] for r in rows}
    for r in rows:
        cls = planners.registry[r["name"]]
        assert list(r["params"]) == list(cls.defaults), r["name"]
        assert {k: v["default"] for k, v in r["params"].items()} == dict(cls.defaults)
        _schema_ok(r["name"], r["params"])
        cls()  # the declared defaults validate
    cc = next(r for r in rows if r["name"] == "ccavoa")["params"]
    assert cc["population"] == {"default": 50, "type": "int", "range": [2, None], "interval": ">= 2",
                                "nullable": False, "doc": cc["population"]["doc"]}
    assert cc["eta"]["range"] == [0.0, 4.0] and cc["eta"]["interval"] == "in (0, 4]"
    assert cc["cauchy_mode"]["choices"] == ["greedy", "always"]
    assert cc["backend"]["choices"] == list(B.BACKENDS)
    # the hand-written checks are gone: the declarations reject what they used to
    for name, bad in [("rrt", {"goal_bias": 1.5}), ("astar", {"max_cells": 0}), ("memetic", {"seed_share": 1.0}),
                      ("memetic", {"seed": "prm"}), ("rrt_connect_joint", {"step_size": 0}),
                      ("ccavoa", {"chaotic_init": 1}), ("avoa", {"population": True})]:
        with pytest.raises(InputError, match=f"^{next(iter(bad))}: "):
            planners.get(name, **bad)


def test_external_planners_have_schemas():
    pytest.importorskip("mealpy")
    pl = planners.get("mealpy:OriginalAVOA")
    s = type(pl).param_schema()
    assert s["p1"]["type"] == "number" and "mealpy" in s["p1"]["doc"] and s["population"]["range"] == [5, 10000]
    if "ompl:RRTConnect" in planners.names():
        o = planners.registry["ompl:RRTConnect"].param_schema()
        assert o["time_limit_s"]["nullable"] is False and o["simplify_share"]["interval"] == "in [0, 1)"
        with pytest.raises(InputError, match="^time_limit_s: must be a finite number > 0, got null"):
            planners.get("ompl:RRTConnect", time_limit_s=None)


# ------------------------------------------------------------------------------------------------
# planner names (issue 11)


def test_planner_names_case_insensitive_with_short_suggestions():
    assert planners.get("CCAVOA").name == "ccavoa" and planners.canonical("Rrt") == "rrt"
    with pytest.raises(UnknownNameError) as e:
        planners.get("ccavao")
    msg = str(e.value)
    assert "did you mean 'ccavoa'?" in msg and len(msg) < 300 and "OriginalGWO" not in msg
    pytest.importorskip("mealpy")
    assert planners.canonical("mealpy:originalgwo") == "mealpy:OriginalGWO"
    with pytest.raises(UnknownNameError) as e:
        planners.get("mealpy:OriginalGWOO")
    assert "did you mean 'mealpy:OriginalGWO'?" in str(e.value) and len(str(e.value)) < 300


# ------------------------------------------------------------------------------------------------
# backends


def test_backend_resolution(monkeypatch):
    assert B.resolve("numpy") == "numpy"
    assert B.resolve("auto") == ("numba" if B.NUMBA_AVAILABLE else "numpy")
    with pytest.raises(InvalidChoiceError, match=r"^problem.backend: must be one of auto, numba, numpy, got "
                                                  r"\"numbaa\" \(did you mean 'numba'\?\)$"):
        B.resolve("numbaa", field="problem.backend")
    with pytest.raises(InputError, match="^backend: must be one of auto, numba, numpy, got null$"):
        B.resolve(None)  # type: ignore[arg-type]
    monkeypatch.setattr(B, "NUMBA_AVAILABLE", False)
    assert B.resolve("auto") == "numpy"
    with pytest.raises(InputError, match="^trajectory.backend: 'numba' was asked for but numba does not import"):
        B.resolve("numba", field="trajectory.backend")


def test_one_spelling_of_the_backends():
    import pathlib

    src = pathlib.Path(B.__file__).parent
    hits = [str(p.relative_to(src)) for p in src.rglob("*.py")
            if '("auto", "numba", "numpy")' in p.read_text() and p.name != "backend.py"]
    assert hits == []


def test_describe_is_json():
    json.dumps(describe(DECLS))


# ------------------------------------------------------------------------------------------------
# problem keys and --set routing


def _constructor_keys(cls) -> set[str]:
    import inspect

    out: set[str] = set()
    for c in cls.__mro__:
        if "__init__" in c.__dict__ and c.__module__.startswith("armplan."):
            out |= {n for n, p in inspect.signature(c.__init__).parameters.items()
                    if p.default is not inspect.Parameter.empty}
    return out


def test_problem_declarations_match_the_constructors():
    from armplan.problems import ArmProblem, DualLoopArmProblem, PointProblem, Problem

    for cls in (Problem, PointProblem, ArmProblem, DualLoopArmProblem):
        assert {p.name for p in cls.PARAMS} == _constructor_keys(cls), cls.__name__
        for p in cls.PARAMS:
            assert p.doc


def test_problem_keys_are_validated_by_their_declarations():
    from armplan.problems import PointProblem, make_problem

    with pytest.raises(InputError, match="^alpha: must be a finite number > 0, got true$"):
        make_problem("2d-dense", alpha=True)
    with pytest.raises(InputError, match="^beta: must be a finite number > 0 or null, got -1$"):
        PointProblem("2d-dense", beta=-1)
    with pytest.raises(UnknownNameError, match=r"unknown key 'alhpa' \(did you mean 'alpha'\?\)"):
        make_problem("2d-dense", alhpa=1.0)
    with pytest.raises(InputError, match="^margin: only for arm worlds, and '2d-dense' is a point world$"):
        make_problem("2d-dense", margin=0.01)
    with pytest.raises(InputError, match=r"^depth: must be an integer in \[1, 20\], got 0$"):
        make_problem("arm-seed", depth=0)
    with pytest.raises(InputError, match="^smoothing: must be true or false, got 1$"):
        make_problem("arm-seed", dual_loop=True, smoothing=1)
    assert make_problem("arm-seed", depth=4).depth == 4
    assert make_problem("2d-dense", alpha=2).alpha == 2.0


def test_set_routes_by_declaration():
    from armplan.cli import route_sets

    assert route_sets({"iterations": 5, "alpha": 2.0}, "ccavoa", "point") == ({"iterations": 5}, {"alpha": 2.0})
    assert route_sets({"depth": 4, "population": 8}, "CCAVOA", "arm") == ({"population": 8}, {"depth": 4})
    assert route_sets({"backend": "numpy"}, "rrt", "point") == ({}, {"backend": "numpy"})
    with pytest.raises(InputError, match=r"^--set backend: both planner 'ccavoa' and the point problem have a key "
                                         r"'backend'; write --set planner.backend=\.\.\. or --set problem.backend="):
        route_sets({"backend": "numpy"}, "ccavoa", "point")
    assert route_sets({"planner.backend": "numpy", "problem.backend": "numba"}, "ccavoa", "point") == (
        {"backend": "numpy"}, {"backend": "numba"})
    assert route_sets({"margin": 0.01}, "rrt", "point") == ({}, {"margin": 0.01})  # the problem names its kind
    with pytest.raises(UnknownNameError, match=r"^--set dpeth: unknown parameter 'dpeth' \(did you mean 'depth'\?\)"):
        route_sets({"dpeth": 4}, "ccavoa", "arm")


def test_cli_set_depth_on_an_arm_world_and_problems_listing(capsys):
    from armplan.cli import main

    code = main(["plan", "arm-seed", "--iterations", "3", "--population", "6", "--no-trajectory", "--json",
                 "--set", "depth=4"])
    out, err = capsys.readouterr()
    assert code in (0, 1) and without_compile_notice(err) == "" and json.loads(out)["world"] == "arm-seed"
    assert main(["plan", "2d-dense", "--set", "backend=numpy"]) == 2
    assert "planner.backend" in capsys.readouterr().err
    assert main(["problems", "--json"]) == 0
    rows = {r["kind"]: r for r in json.loads(capsys.readouterr().out)["problems"]}
    assert set(rows) >= {"point", "arm"}
    for r in rows.values():
        _schema_ok(r["kind"], r["params"])
    assert rows["arm"]["params"]["depth"]["range"] == [1, 20] and "dual_loop" in rows["arm"]["params"]
    assert rows["point"]["shared_with_planners"]["backend"] == ["avoa", "ccavoa", "cycle_time"]
    assert "margin" not in rows["point"]["params"] and "samples" not in rows["arm"]["params"]


def test_planner_docstring_is_the_one_source_of_its_docs():
    """description = the docstring's first paragraph, reference = its References section, and the
    docstring's Parameters section is written from PARAMS (every declared name, its doc)."""
    planners.names()  # import the built-in planners
    for cls in (planners.base.registry[n] for n in ("rrt", "rrt_connect_joint", "astar", "visibility")):
        doc = cls.__doc__
        assert cls.description and " ".join(doc.split("\n\n")[0].split()) == cls.description
        assert cls.reference and cls.reference.split(",")[0] in doc.split("References\n----------\n")[1]
        section = doc.split("Parameters\n----------\n")[1]
        assert section.index("\nReferences\n") > 0
        for p in cls.PARAMS:
            assert f"{p.name} : {p.type}" in section and p.doc in section

    class Doc(Planner):
        """One line
        summary.

        References
        ----------
        Someone, 2000
        """

        name = "doc-test"
        PARAMS = (INT,)

        def _plan(self, problem, rng, deadline):  # pragma: no cover - never run
            raise AssertionError

    assert Doc.description == "One line summary." and Doc.reference == "Someone, 2000"
    assert "n : int, >= 2, default 3\n    a count" in Doc.__doc__
