"""Fuzzing the world loader and the planners behind it (issue 11, "Malformed files, fuzzed").

Hypothesis mutates valid world files (deleted keys, changed types, huge and non-finite numbers, deep
nesting, duplicate keys, unicode, truncation, YAML with and without aliases, starts on obstacle
surfaces) and holds one rule for every file:

    it either loads and plans cleanly with a tiny budget (exit 0 or 1, one JSON object on stdout,
    nothing on stderr, no warning), or gives exit 2 and exactly one stderr line naming the field
    (``world.<path>: ...``) or the file (``world '<file>': ...``),

within bounded time (a 60 s watchdog per file) and memory (traced peak under 256 MiB per file).
The CLI runs in-process (``armplan.cli.main``) for speed; a few cases also run as real processes.

Size: ``ARMPLAN_TEST_SIZE=small`` (default, CI) runs 200 files, ``large`` runs 3,300.
"""
from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
from importlib import resources

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from cli_helpers import without_compile_notice
from fuzz_helpers import (BYTES, NUMBERS, RAW_NUMBERS, WEIRD_STRINGS, Raw, dump, get, paths_of, render_tree,
                          run_cli, shared_mutation)

yaml = pytest.importorskip("yaml")

N_FILES = {"small": 200, "large": 3300}[os.environ.get("ARMPLAN_TEST_SIZE", "small").strip().lower() or "small"]
BASES = {n: json.loads((resources.files("armplan") / "worlds" / f"{n}.json").read_text())
         for n in ("2d-sparse", "2d-dense", "3d-moderate", "arm-seed")}
ERROR_LINE = re.compile(r"^armplan: error: world(\.|:|\[| '| \")")
MEMORY_LIMIT = 256 * 2**20


values = st.one_of(
    st.sampled_from(NUMBERS),
    st.sampled_from(RAW_NUMBERS).map(Raw),
    st.sampled_from(WEIRD_STRINGS),
    st.none(),
    st.just([]), st.just({}), st.just([1, 2]), st.just([1, 2, 3]), st.just([[1, 2]]), st.just({"a": 1}),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=False, allow_infinity=False, width=64),
    st.text(max_size=20),
).map(copy.deepcopy)  # st.just values are shared objects: never mutate them in place


@st.composite
def mutated_tree(draw):
    name = draw(st.sampled_from(sorted(BASES)))
    d = copy.deepcopy(BASES[name])
    for _ in range(draw(st.integers(1, 3))):
        paths = list(paths_of(d))
        path = draw(st.sampled_from(paths))
        kind = draw(st.sampled_from(["delete", "replace", "replace", "nest", "duplicate", "unknown_key",
                                     "near_surface", "near_surface", "swap_bounds", "scale", "wrap", "nudge",
                                     "nudge", "extension"]))
        try:
            node = get(d, path)
        except (KeyError, IndexError, TypeError):
            continue
        d, done = shared_mutation(
            d, path, node, kind, lambda seq: draw(st.sampled_from(seq)), lambda: draw(values),
            lambda: draw(st.booleans()), depths=[2, 63, 64, 65, 200, 990, 5000, 100_000],
            scales=[-1, 0, 1e-300, 1e6, 1e12, 1e300], nudges=[0.5, 0.99, 1.01, 2.0], shifts=[0, 0.1, -3],
            keys=WEIRD_STRINGS + ["x-extra", "radius", "Center"])
        if done:
            continue
        if kind == "near_surface" and isinstance(d, dict) and isinstance(d.get("obstacles"), list) and d["obstacles"]:
            o = d["obstacles"][draw(st.integers(0, len(d["obstacles"]) - 1))]
            try:
                c = [float(x) for x in o["center"]]
                r = float(o["radius"]) if o.get("type") == "sphere" else float(o["size"][0]) / 2
                eps = draw(st.sampled_from([-1e-9, -1e-13, 0.0, 1e-15, 1e-13, 1e-12, 1e-11, 1e-9]))
                d[draw(st.sampled_from(["start", "goal"]))] = [c[0] + r * (1 + eps)] + c[1:]
            except (KeyError, TypeError, ValueError, IndexError, AttributeError):
                pass
        elif kind == "swap_bounds" and isinstance(d, dict) and isinstance(d.get("bounds"), dict):
            b = d["bounds"]
            b["lower"], b["upper"] = b.get("upper"), b.get("lower")
    return d


@st.composite
def world_file(draw):
    """``(suffix, text)`` of a mutated world file."""
    return render_tree(draw(mutated_tree()), lambda seq: draw(st.sampled_from(seq)), lambda: draw(st.booleans()),
                       lambda n: draw(st.integers(0, n - 1)),
                       ["json", "json", "json", "yaml", "yaml_alias", "truncated", "bytes"], BYTES[:-2])


# ----------------------------------------------------------------------------------------------
# the rule

PLANS = [
    ["--planner", "ccavoa", "--iterations", "3", "--population", "4"],
    ["--planner", "avoa", "--iterations", "3", "--population", "4"],
    ["--planner", "rrt", "--set", "max_iterations=200"],
    ["--planner", "memetic", "--time-limit", "0.05"],
    ["--planner", "astar", "--set", "max_expansions=2000"],
]


def cli(argv: list[str]) -> tuple[int, str, str, list, int]:
    """``armplan ARGV`` in this process under a 60 s watchdog with traced memory (:func:`fuzz_helpers.run_cli`)."""
    r = run_cli(argv, watchdog_s=60, trace=True)
    return r.code, r.out, r.err, r.warnings, r.peak


def check_rule(path: str, plan: list[str]) -> str:
    code, out, err, caught, peak = cli(["validate", path])
    assert peak < MEMORY_LIMIT, f"validate used {peak / 2**20:.0f} MiB"
    assert not caught, [str(w.message) for w in caught]
    if code == 2:
        lines = err.splitlines()
        assert len(lines) == 1 and ERROR_LINE.match(lines[0]), err
        assert out == ""
        return "refused"
    assert code == 0 and err == "" and out.startswith("ok: "), (code, out, err)
    if "arm world" in out:  # arm worlds load; planning them is the arm suite's business (slow)
        return "loaded"
    code, out, err, caught, peak = cli(["plan", path, "--json", *plan])
    err = without_compile_notice(err)  # a first compile in this process says so
    assert not caught, [str(w.message) for w in caught]
    assert peak < MEMORY_LIMIT, f"plan used {peak / 2**20:.0f} MiB"
    if code == 2:  # a world that loads may still be refused by a planner's own parameter check
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("armplan: error: ") and out == "", err
        return "refused-by-planner"
    assert code in (0, 1) and err == "", (code, err)
    res = json.loads(out)
    assert res["status"] in ("exact", "no-solution", "budget-exhausted", "invalid-start", "invalid-goal"), res
    assert res["status"] not in ("invalid-start", "invalid-goal"), f"the loader accepted it: {res['message']}"
    return "planned"


@settings(max_examples=N_FILES, deadline=None, suppress_health_check=list(HealthCheck))
@given(f=world_file(), plan=st.sampled_from(PLANS))
def test_every_mutated_file_loads_and_plans_or_is_refused_in_one_line(tmp_path_factory, f, plan):
    suffix, text = f
    p = tmp_path_factory.mktemp("fuzz") / f"world{suffix}"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    event(check_rule(str(p), plan))


# ----------------------------------------------------------------------------------------------
# a few real processes: the same rule through the installed entry point

BOMB = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))
SUBPROCESS_CASES = {
    "deep.json": "[" * 100_000 + "]" * 100_000,
    "bomb.yaml": BOMB,
    "surrogate.json": json.dumps({**BASES["2d-sparse"], "name": "\ud800"}),
    "bigint.json": dump({**BASES["2d-sparse"], "start": [Raw("9" * 5000), 0]}),
    "truncated.json": json.dumps(BASES["2d-dense"])[:100],
    "huge-bounds.json": json.dumps({**BASES["2d-sparse"], "bounds": {"lower": [-1e308, -1e308],
                                                                       "upper": [1e308, 1e308]}}),
}


@pytest.mark.parametrize("name", sorted(SUBPROCESS_CASES))
def test_real_process(tmp_path, name):
    p = tmp_path / name
    p.write_text(SUBPROCESS_CASES[name], encoding="utf-8", errors="surrogatepass")
    env = {**os.environ, "PYTHONIOENCODING": "utf-8"}
    r = subprocess.run([sys.executable, "-m", "armplan.cli", "plan", str(p), "--planner", "rrt"],
                       capture_output=True, env=env, timeout=120)
    err = r.stderr.decode("utf-8")
    assert r.returncode == 2 and r.stdout == b"", err
    lines = err.splitlines()
    assert len(lines) == 1 and ERROR_LINE.match(lines[0]), err
