"""Mutations of valid input files and the one-line rule, shared by the fuzz tests.

``tests/test_fuzz_worlds.py`` (``armplan-world/1``, hypothesis) and ``tests/test_fuzz_cells.py``
(``armplan-world/2``, URDF, SRDF, MoveIt YAML; seeded mutation lists) build their mutants from these
pieces: a serialiser that can write what ``json.dumps`` cannot (:class:`Raw` literals, duplicate keys
through :class:`Pairs`), the tree walkers, the odd values, seeded tree and XML mutators, and
:func:`run_cli`, which runs ``armplan`` in this process under a watchdog, with traced memory, CPU time
and every warning recorded.
"""
from __future__ import annotations

import copy
import io
import json
import math
import random
import resource
import signal
import time
import tracemalloc
import warnings
import xml.etree.ElementTree as ET
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass

# ----------------------------------------------------------------------------------------------
# a serialiser that can write what json.dumps cannot: raw literals and duplicate keys


class Raw:
    """A literal written verbatim (huge integers, NaN, deep nesting)."""

    def __init__(self, text: str) -> None:
        self.text = text


class Pairs:
    """An object written from key/value pairs, so a key can appear twice."""

    def __init__(self, pairs: list) -> None:
        self.pairs = pairs


def dump(v) -> str:
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, Pairs):
        return "{" + ", ".join(f"{json.dumps(str(k))}: {dump(x)}" for k, x in v.pairs) + "}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))}: {dump(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(dump(x) for x in v) + "]"
    return json.dumps(v)  # floats nan/inf become NaN/Infinity, which strict JSON refuses


def plain(v):
    """The tree without Raw/Pairs, for YAML (Raw literals become what YAML can say)."""
    if isinstance(v, Raw):
        t = v.text
        if t in ("NaN", "Infinity", "-Infinity"):
            return {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}[t]
        return t  # a string where a number was: a changed type
    if isinstance(v, Pairs):
        return {str(k): plain(x) for k, x in v.pairs}
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [plain(x) for x in v]
    return v


def paths_of(v, here=()):
    yield here
    if isinstance(v, dict):
        for k, x in v.items():
            yield from paths_of(x, here + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from paths_of(x, here + (i,))


def get(v, path):
    for k in path:
        v = v[k]
    return v


def put(root, path, value):
    if not path:
        return value
    get(root, path[:-1])[path[-1]] = value
    return root


WEIRD_STRINGS = ["", " ", "\n", "a\nb", "\r\n", "\t", "\x00", "\x1b[31mred", "\ud800", "x\udfffy", "\u2028",
                 "\u202egnp.", "名字", "🤖" * 50, "a" * 10_000, "2d-dense", "sphere", "box", "mm", "m", "unit",
                 "fanuc_r2000ic_165f", "armplan-world/1", "x-", "NaN", "1e999"]
NUMBERS = [0, -0.0, 1, -1, 0.5, 1e-300, 5e-324, 1e300, -1e300, 1e308, -1e308, 1e9, -1e9, 1e9 + 1, 2**53 + 1,
           2**63, -(2**63), 10**20, True, False]
RAW_NUMBERS = ["NaN", "Infinity", "-Infinity", "1e999", "-1e999", "1" + "0" * 400, "9" * 5000, "-" + "9" * 5000,
               "1." + "0" * 5000 + "1", "0e99999", "1E-99999"]
#: file names a path field may be changed to: missing, a folder, a device, a file of another kind, odd bytes
PATHS = ["", ".", "/", "/nonexistent/robot.urdf", "missing.urdf", "/dev/null", "/dev/zero", "/proc/self/status",
         "../../../../../../etc/hostname", "a\x00b", "x" * 5000, "package://nope/x.stl", "file:///dev/null",
         "robot.urdf", "robot.srdf", "tool.json", "world.json"]
SHAPES = [[], {}, [1, 2], [1, 2, 3], [0, 0, 0, 0], [0, 0, 0, 1], [[1, 2, 3]], {"a": 1}, [1, 2, 3, 4, 5, 6, 7],
          {"joints": [0, 0, 0, 0, 0, 0]}, {"joints": {}}, {"position": [0, 0, 0]}]


def odd_value(rng: random.Random):
    """One odd value: a number at the float range's edges, a raw literal, a weird string, a path, a shape."""
    k = rng.randrange(9)
    if k == 0:
        return rng.choice(NUMBERS)
    if k == 1:
        return Raw(rng.choice(RAW_NUMBERS))
    if k == 2:
        return rng.choice(WEIRD_STRINGS)
    if k == 3:
        return rng.choice(PATHS)
    if k == 4:
        return copy.deepcopy(rng.choice(SHAPES))
    if k == 5:
        return None
    if k == 6:
        return rng.choice([rng.uniform(-1e3, 1e3), rng.uniform(-10, 10), rng.randint(-10**6, 10**6)])
    if k == 7:
        return [rng.choice(NUMBERS + [math.nan, math.inf]) for _ in range(rng.randrange(5))]
    return rng.choice([math.nan, math.inf, -math.inf, 1e-9, -1e-9, 1e12, 3.0e9])


def shared_mutation(d, path, node, kind: str, pick, value, coin, *, depths, scales, nudges, shifts, keys):
    """The mutation kinds both fuzzers use, applied to ``node`` at ``path`` of ``d``: ``pick(seq)`` chooses
    one item, ``value()`` gives an odd value, ``coin()`` a bool (a seeded ``random.Random`` in
    :func:`mutate_tree`, hypothesis draws in ``test_fuzz_worlds.py``), in the order :func:`mutate_tree`
    has always drawn them, so that its case ids keep naming the same mutants. Returns ``(d, handled)``."""
    number = isinstance(node, (int, float)) and not isinstance(node, bool)
    if kind == "delete":
        if path:
            parent = get(d, path[:-1])
            if isinstance(parent, (dict, list)):
                del parent[path[-1]]
    elif kind == "replace":
        d = put(d, path, value())
    elif kind == "nest":
        depth = pick(depths)
        inner = dump(node) if not isinstance(node, (Raw, Pairs)) else "0"
        d = put(d, path, Raw("[" * depth + inner + "]" * depth))
    elif kind == "duplicate":
        if isinstance(node, dict) and node:
            k = pick(sorted(node, key=str))
            d = put(d, path, Pairs(list(node.items()) + [(k, value())]))
    elif kind == "unknown_key":
        if isinstance(node, dict):
            v = value()  # drawn before the key, as the assignment ``node[pick(keys)] = value()`` did
            node[pick(keys)] = v
    elif kind == "scale":
        if number:
            d = put(d, path, node * pick(scales))
    elif kind == "nudge":
        if number:
            d = put(d, path, node * pick(nudges) + pick(shifts))
    elif kind == "extension":
        if isinstance(d, dict):
            v = value()
            d["x-" + pick(WEIRD_STRINGS)] = v
    elif kind == "wrap":
        d = put(d, path, [node] if coin() else {"value": node})
    else:
        return d, False
    return d, True


def mutate_tree(rng: random.Random, tree, ops: int | None = None):
    """``tree`` (a parsed JSON/YAML file) after 1-3 seeded mutations: deleted keys and items, changed
    types and values, deep nesting, duplicate and unknown keys, scaled and nudged numbers, wrapped
    values, swapped siblings. Returns the mutated copy (may be a :class:`Raw`/:class:`Pairs` tree)."""
    d = copy.deepcopy(tree)
    for _ in range(ops or rng.randint(1, 3)):
        paths = list(paths_of(d))
        path = rng.choice(paths)
        kind = rng.choice(["delete", "delete", "replace", "replace", "replace", "nest", "duplicate", "unknown_key",
                           "scale", "scale", "nudge", "wrap", "swap", "extension", "negate", "stringify"])
        try:
            node = get(d, path)
        except (KeyError, IndexError, TypeError):
            continue
        d, done = shared_mutation(
            d, path, node, kind, rng.choice, lambda: odd_value(rng), lambda: rng.random() < 0.5,
            depths=[2, 63, 64, 65, 200, 5000, 100_000], scales=[-1, 0, 1e-300, 1e-9, 1e3, 1e6, 1e12, 1e300],
            nudges=[0.5, 0.99, 1.01, 2.0], shifts=[0, 0.1, -3, 1e-9],
            keys=WEIRD_STRINGS + ["x-extra", "radius", "Center", "pose", "joints", "file"])
        if done:
            continue
        number = isinstance(node, (int, float)) and not isinstance(node, bool)
        if kind == "negate" and number:
            d = put(d, path, -node)
        elif kind == "stringify" and (number or isinstance(node, (list, dict))):
            d = put(d, path, dump(node))  # dump: the node may hold Raw or Pairs of an earlier mutation
        elif kind == "swap" and path and isinstance(get(d, path[:-1]), (dict, list)):
            parent = get(d, path[:-1])
            keys = list(parent.keys()) if isinstance(parent, dict) else list(range(len(parent)))
            other = rng.choice(keys)
            parent[path[-1]], parent[other] = parent[other], parent[path[-1]]
    return d


#: the characters a one-byte change writes
BYTES = ["\x00", "\ufeff", "é", '"', "{", "]", ",", "\\", "\ud800", ":", "\n"]


def render_tree(tree, pick, coin, below, forms, chars=BYTES) -> tuple[str, str]:
    """``(suffix, text)`` of a (mutated) tree in a form picked from ``forms``: JSON, YAML (with and without an
    alias), truncated, one byte changed. ``pick(seq)``, ``coin()`` and ``below(n)`` (an int in ``[0, n)``) are
    the fuzzer's draws (seeded ``random.Random`` or hypothesis), in :func:`tree_text`'s order."""
    import yaml

    form = pick(forms)
    if form in ("yaml", "yaml_alias"):
        try:
            text = yaml.safe_dump(plain(tree), allow_unicode=coin())
        except (yaml.YAMLError, RecursionError, ValueError):
            text = dump(tree)  # JSON is YAML too
        if form == "yaml_alias":
            text = "x-anchor: &a [1, 2, 3]\nx-use: *a\n" + text
        return ".yaml", text
    text = dump(tree)
    if form == "truncated":
        text = text[:below(max(1, len(text)))]
    elif form == "bytes" and text:
        i = below(len(text))
        text = text[:i] + pick(chars) + text[i + 1:]
    return ".json", text


def tree_text(rng: random.Random, tree, yaml_ok: bool = True) -> tuple[str, str]:
    """:func:`render_tree` with a seeded ``random.Random`` (YAML forms only if ``yaml_ok``)."""
    return render_tree(tree, rng.choice, lambda: rng.random() < 0.5, rng.randrange,
                       ["json", "json", "json", "yaml", "yaml_alias", "truncated", "bytes"] if yaml_ok
                       else ["json", "json", "truncated", "bytes"])


# ----------------------------------------------------------------------------------------------
# XML (URDF, SRDF)

BAD_NUMBERS = ["", " ", "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "1e999", "1e-320", "0", "-0", "-1", "1e300",
               "-1e300", "a", "0x10", "1,5", "1 2", "1 2 3 4", "9" * 5000, "1e9", "-1e9", "½", "\u0661", "１"]
BAD_VECTORS = ["", "0 0", "0 0 0 0", "nan 0 0", "0 inf 0", "1e308 0 0", "1e300 1e300 1e300", "0 0 0", "a b c",
               "1e9 0 0", "-1e3 0 0", "1e-320 0 0", "1,0,0", "0 0 1e5"]
JOINT_TYPES = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical", "", "REVOLUTE"]
#: XML documents whose structure is hostile: an entity expansion bomb, an external entity, deep nesting
HOSTILE_XML = [
    '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
    '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">'
    '<!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"><!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">'
    '<!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;"><!ENTITY h "&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;">]>'
    '<robot name="&h;"/>',
    '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/hostname">]><robot name="&x;"/>',
    "<robot>" + "<link>" * 100_000 + "</link>" * 100_000 + "</robot>",
    "", "<robot", "<?xml version='1.0' encoding='utf-16'?><robot/>", "\ufeff<robot name='x'/>", "<robot>\x00</robot>",
]


def mutate_xml(rng: random.Random, text: str, extra=None) -> str:
    """``text`` (an XML file) after 1-3 seeded mutations: deleted and duplicated elements and attributes,
    bad numbers and vectors, scaled numbers, unknown joint types, cycles and missing parents, then
    sometimes truncated or a byte changed, or replaced by a hostile document. ``extra(rng, root)``:
    family-specific mutations of the parsed tree (mesh files, SRDF groups)."""
    if rng.random() < 0.04:
        return rng.choice(HOSTILE_XML)
    root = ET.fromstring(text)
    for _ in range(rng.randint(1, 3)):
        elems = list(root.iter())
        e = rng.choice(elems)
        kind = rng.choice(["delete", "delete", "duplicate", "attr_delete", "attr_bad", "attr_bad", "attr_scale",
                           "attr_scale", "joint_type", "relink", "rename", "extra", "extra", "extra"])
        parents = {c: p for p in root.iter() for c in p}
        if kind == "delete" and e is not root:
            parents[e].remove(e)
        elif kind == "duplicate" and e is not root:
            parents[e].append(copy.deepcopy(e))
        elif kind == "attr_delete" and e.attrib:
            del e.attrib[rng.choice(sorted(e.attrib))]
        elif kind == "attr_bad" and e.attrib:
            k = rng.choice(sorted(e.attrib))
            e.set(k, rng.choice(BAD_VECTORS if k in ("xyz", "rpy", "size", "scale") else BAD_NUMBERS + ["nope", "link_1"]))
        elif kind == "attr_scale" and e.attrib:
            k = rng.choice(sorted(e.attrib))
            try:
                vals = [float(x) for x in e.get(k).split()]
            except ValueError:
                continue
            f = rng.choice([0.0, -1.0, 1e-300, 1e-9, 1e3, 1e6, 1e12, 1e300])
            e.set(k, " ".join(repr(v * f) for v in vals))
        elif kind == "joint_type":
            js = root.findall("joint")
            if js:
                rng.choice(js).set("type", rng.choice(JOINT_TYPES))
        elif kind == "relink":  # a cycle, a missing parent, a child with two parents, a self loop
            js = root.findall("joint")
            links = [x.get("name", "") for x in root.findall("link")]
            if js and links:
                j = rng.choice(js)
                side = j.find(rng.choice(["parent", "child"]))
                if side is not None:
                    side.set("link", rng.choice(links + ["nope", ""]))
        elif kind == "rename" and e.get("name") is not None:
            e.set("name", rng.choice(["", "link_1", "joint_a1", "nope", "base_link", "\u202e", "a b", "x" * 300]))
        elif kind == "extra" and extra is not None:
            extra(rng, root)
    out = ET.tostring(root, encoding="unicode")
    r = rng.random()
    if r < 0.05:
        out = out[:rng.randrange(max(1, len(out)))]
    elif r < 0.1:
        i = rng.randrange(len(out))
        out = out[:i] + rng.choice(["\x00", "<", ">", "&", '"', "\ud800", "é"]) + out[i + 1:]
    return out


# ----------------------------------------------------------------------------------------------
# the CLI in this process, watched


class Hang(Exception):
    pass


@dataclass
class Run:
    code: int
    out: str
    err: str
    warnings: list
    peak: int  #: traced peak memory (bytes)
    cpu: float  #: CPU seconds of this process during the call
    wall: float


def run_cli(argv: list[str], watchdog_s: int = 60, trace: bool = True) -> Run:
    """``armplan ARGV`` in this process (``armplan.cli.main``): exit code, stdout, stderr, warnings, peak
    memory, CPU and wall time. A call running past ``watchdog_s`` raises :class:`Hang`.

    ``trace``: the peak is tracemalloc's (every Python and numpy allocation; slows the call 2-3x); without,
    the growth of the process's peak resident size during the call (``ru_maxrss``: 0 unless the call set a
    new high, so a bound on it bounds what the call can have used beyond the process's earlier peak)."""
    from armplan.cli import main

    def _alarm(signum, frame):
        raise Hang(f"armplan {' '.join(argv[:2])} took more than {watchdog_s} s")

    out, err = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(watchdog_s)
    if trace:
        tracemalloc.start()
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught, redirect_stdout(out), redirect_stderr(err):
            warnings.simplefilter("always")
            try:
                code = main(argv)
            except SystemExit as e:  # argparse
                code = int(e.code or 0)
        peak = tracemalloc.get_traced_memory()[1] if trace else \
            (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0) * 1024
    finally:
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        if trace:
            tracemalloc.stop()
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    return Run(code, out.getvalue(), err.getvalue(), list(caught), peak, cpu, wall)
