"""The package's layers import only downwards (docs/design.md), checked on the source's syntax trees.

Every ``import`` of every module under ``src/armplan`` counts, also those inside functions (a lazy
import is still a dependency). Two checks:

* no import circle between the package's units (each subpackage is one unit, each top-level module
  is one unit), nor between the modules of one subpackage at import time;
* each unit imports only units of a lower or equal layer (the table in docs/design.md); in particular
  ``robot/`` imports nothing from problems, planners, trajectory or anything above.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

import armplan

SRC = Path(armplan.__file__).resolve().parent

#: layer of each unit (lower imports nothing from higher); the table of docs/design.md
LAYERS: dict[str, int] = {
    "errors": 0, "_validate": 0, "_json": 0, "params": 0, "backend": 0, "_io": 0, "_jit": 0, "_usage": 0,
    "geometry": 1, "result": 1,
    "world": 2, "world_v2": 2,
    "robot": 3,
    "trajectory": 4, "convert": 4,
    "problems": 5, "problem": 5,
    "planners": 6, "optimum": 6,
    "export": 7,
    "report": 8, "viz": 8,
    "bench": 9, "cli": 9, "__main__": 9, "armplan": 9,
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _is_module(name: str) -> bool:
    p = SRC.parent.joinpath(*name.split("."))
    return p.with_suffix(".py").exists() or (p / "__init__.py").exists()


def _imports(path: Path, top_level_only: bool = False) -> set[str]:
    """Modules of the package that ``path`` imports (resolved; ``from x import y`` -> ``x.y`` if a module)."""
    mod = _module_name(path)
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text(), str(path))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "armplan")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "armplan":
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.add(sub if _is_module(sub) else target)
    return out


def _unit(name: str) -> str:
    parts = name.split(".")
    return "armplan" if len(parts) == 1 else parts[1]


MODULES = sorted(SRC.rglob("*.py"))


def _unit_graph() -> dict[str, set[str]]:
    g: dict[str, set[str]] = {}
    for p in MODULES:
        u = _unit(_module_name(p))
        g.setdefault(u, set()).update(_unit(t) for t in _imports(p) if _unit(t) != u)
    return g


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of a directed graph as a list of nodes, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                c = visit(m)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None


def test_the_walk_sees_the_package():
    g = _unit_graph()
    assert {"robot", "problems", "planners", "trajectory", "geometry"} <= set(g)
    assert "robot" in g["problems"] and "problems" in g["planners"]  # the walker does resolve imports


def test_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_circle_between_units():
    c = _cycle(_unit_graph())
    assert c is None, "import circle: " + " -> ".join(c)


def test_no_import_circle_between_modules_at_import_time():
    g: dict[str, set[str]] = {}
    for p in MODULES:
        m = _module_name(p)
        # a package's __init__ re-exporting its own modules is not a circle of the modules themselves
        g[m] = {t for t in _imports(p, top_level_only=True) if t != m and not m.startswith(t + ".")}
    c = _cycle(g)
    assert c is None, "import circle: " + " -> ".join(c)


@pytest.mark.parametrize("unit", sorted(LAYERS))
def test_imports_only_point_down(unit):
    g = _unit_graph()
    if unit not in g:
        pytest.skip(f"{unit} does not exist (yet)")
    up = sorted(t for t in g[unit] if LAYERS.get(t, 99) > LAYERS[unit])
    assert not up, f"{unit} (layer {LAYERS[unit]}) imports from higher layers: {up}"


def test_every_unit_has_a_layer():
    missing = sorted(set(_unit_graph()) - set(LAYERS))
    assert not missing, f"add these to LAYERS and docs/design.md: {missing}"


def test_robot_is_the_model_layer():
    g = _unit_graph()
    assert not g["robot"] & {"problems", "problem", "planners", "trajectory", "outputs", "export", "bench", "cli",
                             "viz", "report"}, g["robot"]
