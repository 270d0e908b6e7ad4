"""A fuzzer for stack files: how ``wbqp.load_stack`` and the first ticks meet malformed YAML.

    python -m benchmarks.fuzz_stack [--files 10000] [--seed 0] [--jobs 2] [--timeout 2.0]
                                    [--hard-timeout 10.0] [--memory-gb 4] [--save DIR] [--no-reduce]
                                    [--out benchmarks/results]
    python -m benchmarks.fuzz_stack --show 1234 [--seed 0]     # print case 1234 and its mutations

Every case is a shipped ``tasks/*.yaml`` file (stack files, and a few scenario files) with
one to three mutations, drawn from a generator seeded by ``(seed, case index)``: the same
seed gives the same files, and any case can be regenerated alone (``--show``). Mutations are
structural (on the parsed document, written back as YAML: keys deleted, renamed or
duplicated, values of another type, huge and tiny numbers, non-finite spellings, negative
gains and weights, nested and empty lists, unknown types, long and non-ASCII names, deep
nesting, explicit tags, complex keys, anchors, aliases and a billion laughs, extreme ``dt``,
thousands of levels, damping blocks, out-of-range indices, a nonsense ``robot``) and
textual (on the bytes: truncation, byte flips, non-UTF-8 bytes, control characters, line
edits, tabs, line endings, extra documents, whole-file replacements).

Each case runs in a worker process (at most ``--jobs``; each loads CENTAURO once):
``load_stack(file, robot=centauro)`` (with ``robot=None`` for a share of the cases that
mutate the ``robot:`` key, so that the file's robot is loaded), then, if it loaded,
``IKController(robot, stack)`` and 5 ``step`` calls from ``robot.home()``, feeding ``q_next``
back. The load and the 5 ticks are timed. A worker that exceeds ``--hard-timeout`` is
killed and restarted; its address space is limited to ``--memory-gb`` (``RLIMIT_AS``), so an
unbounded allocation is a ``MemoryError`` in the worker. Outcomes:

* ``ran``: loaded and ticked, every q̇ and q_next finite;
* ``clean error``: a ``WbqpError`` whose message names the file and is under 500 characters;
* ``error without file name``: a ``WbqpError`` (at load, controller or step) whose message
  does not name the file;
* ``error message >= 500 chars``: a ``WbqpError`` naming the file, 500 characters or more;
* ``generic exception``: anything else, with its last traceback frames in and outside wbqp;
* ``non-finite output``: a tick returned NaN or inf;
* ``slow (> timeout)``: ran or failed cleanly, but load + 5 ticks took over ``--timeout`` s;
* ``hang (killed)``: killed after ``--hard-timeout`` s;
* ``crash (worker died)``: the worker process died (a signal, an abort).

The report has the counts, the outcomes per mutation kind and, for every class that is not
``ran`` or ``clean error``, up to 10 distinct examples (grouped by exception type and the
last wbqp frame), each with a reproducer reduced line by line (delta debugging, the same
outcome kept). It is printed and written, dated, to ``--out`` (``fuzz_stack_<date>.md``).
``--save DIR`` writes every case that is not clean into ``DIR/<class>/``, named by its
exception, wbqp frame, case number and mutation kinds, the reduced reproducers beside them
(``*.min.yaml``), and an index (``DIR/index.md``). :func:`run` is the entry point for a test.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import datetime
import json
import logging
import math
import os
import queue
import random
import re
import tempfile
import threading
import time
import traceback
from collections import Counter, defaultdict
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # one BLAS thread per worker
    os.environ.setdefault(_var, "1")

import multiprocessing as mp  # noqa: E402

import yaml  # noqa: E402

from ._report import machine_info, markdown_table, write_report  # noqa: E402

log = logging.getLogger(__name__)

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks"
TICKS = 5  # ticks per case after a successful load
LONG_MESSAGE = 500  # characters: a message this long or longer is its own outcome
EXAMPLES = 10  # distinct examples per outcome class in the report
REDUCE_TRIALS = 150  # candidate files per reduced example (delta debugging)
REDUCE_SECONDS = 30.0  # s per reduced example
MAX_BLOCK = 400  # characters per line of a reproducer shown in the report

RAN = "ran"
CLEAN = "clean error"
NO_FILE = "error without file name"
LONG = "error message >= 500 chars"
GENERIC = "generic exception"
NONFINITE = "non-finite output"
SLOW = "slow (> timeout)"
HANG = "hang (killed)"
CRASH = "crash (worker died)"
CLASSES = (RAN, CLEAN, NO_FILE, LONG, GENERIC, NONFINITE, SLOW, HANG, CRASH)
GOOD = (RAN, CLEAN)
SLUGS = {RAN: "ran", CLEAN: "clean", NO_FILE: "no_file_name", LONG: "long_message", GENERIC: "generic",
         NONFINITE: "non_finite", SLOW: "slow", HANG: "hang", CRASH: "crash"}
NOT_REDUCED = (SLOW, HANG, CRASH)  # each trial would take seconds


# ----------------------------------------------------------------------------- YAML writing

class Raw(str):
    """A YAML fragment written verbatim on one line (a tag, a special spelling, an anchor, flow text)."""


class RawBlock(str):
    """A YAML fragment of several lines, written indented below its key."""


class Key:
    """A mapping key written as ``text`` but distinct from every other key (duplicates, complex keys).

    ``explicit``: write it as YAML's explicit complex key (``? text`` then ``: value``).
    """

    def __init__(self, text: str, explicit: bool = False):
        self.text, self.explicit = text, explicit

    def __repr__(self) -> str:
        return f"Key({self.text!r})"


_PLAIN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = {"null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "yes", "Yes", "YES", "no",
             "No", "NO", "on", "On", "ON", "off", "Off", "OFF", "y", "Y", "n", "N"}


def yaml_float(x: float) -> str:
    """``x`` as a YAML 1.1 float (PyYAML reads ``1e+300``, without a dot, as a string)."""
    if math.isnan(x):
        return ".nan"
    if math.isinf(x):
        return ".inf" if x > 0 else "-.inf"
    text = repr(x)
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exp = text.split("e")
        text = f"{mantissa}.0e{exp}"
    return text


def yaml_scalar(v: Any) -> str:
    """A scalar (or a :class:`Raw` fragment) as YAML flow text."""
    if isinstance(v, (Raw, RawBlock)):
        return str(v)
    if isinstance(v, Key):
        return v.text
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return yaml_float(v)
    if isinstance(v, str):
        return v if _PLAIN.match(v) and v not in _RESERVED else json.dumps(v, ensure_ascii=False)
    return json.dumps(str(v), ensure_ascii=False)  # a date or another object PyYAML built


def yaml_flow(v: Any) -> str:
    """Any value as one line of YAML flow text."""
    if isinstance(v, list):
        return "[" + ", ".join(yaml_flow(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{yaml_scalar(k)}: {yaml_flow(x)}" for k, x in v.items()) + "}"
    return yaml_scalar(v)


def _flowable(v: Any, compact: bool = False) -> bool:
    if isinstance(v, RawBlock):
        return False
    if isinstance(v, dict):
        return not v or (compact and not _has_block(v) and len(yaml_flow(v)) <= 100)
    if isinstance(v, list):
        return not any(isinstance(x, (RawBlock, dict)) and x for x in v) and len(yaml_flow(v)) <= 120
    return True


def _has_block(v: Any) -> bool:
    if isinstance(v, RawBlock):
        return True
    items = v.values() if isinstance(v, dict) else v if isinstance(v, list) else ()
    return any(_has_block(x) for x in items)


def _block(node: Any, indent: int, compact: bool = False) -> list[str]:
    pad = " " * indent
    if isinstance(node, dict):
        lines = []
        for k, v in node.items():
            if isinstance(k, Key) and k.explicit:
                lines += [f"{pad}? {k.text}", f"{pad}: {yaml_flow(v) if not isinstance(v, RawBlock) else '~'}"]
                continue
            head = f"{pad}{yaml_scalar(k)}:"
            if isinstance(v, RawBlock):
                lines += [head] + [" " * (indent + 2) + line for line in v.splitlines()]
            elif _flowable(v, compact):
                lines.append(f"{head} {yaml_flow(v)}")
            else:
                lines += [head] + _block(v, indent + 2, compact)
        return lines
    if isinstance(node, list):
        return [f"{pad}- {yaml_flow(x)}" for x in node] if node else [f"{pad}[]"]
    if isinstance(node, RawBlock):
        return [pad + line for line in node.splitlines()]
    return [pad + yaml_scalar(node)]


def emit(doc: Any, compact: bool = False) -> str:
    """``doc`` (dicts, lists, scalars, :class:`Raw`, :class:`RawBlock`, :class:`Key`) as block-style YAML.

    ``compact``: short mappings on one line (``{type: CoM, gain: 1.0}``), for reproducers.
    """
    return "\n".join(_block(doc, 0, compact)) + "\n"


# ----------------------------------------------------------------------------- the document

@dataclass
class Slot:
    """A place in the document: ``parent[key]``, reached by ``path`` (``tasks.com.gain``)."""

    parent: Any
    key: Any
    path: str

    def get(self) -> Any:
        return self.parent[self.key]

    def set(self, value: Any) -> None:
        self.parent[self.key] = value


def slots(doc: Any, prefix: str = "", depth: int = 0) -> list[Slot]:
    """Every place in ``doc`` (mapping values and list items), depth first, Raw fragments not entered."""
    out: list[Slot] = []
    if depth > 40 or isinstance(doc, (Raw, RawBlock)):
        return out
    items = list(doc.items()) if isinstance(doc, dict) else list(enumerate(doc)) if isinstance(doc, list) else []
    for k, v in items:
        path = f"{prefix}.{_key_text(k)}" if prefix else _key_text(k)
        out.append(Slot(doc, k, path))
        out += slots(v, path, depth + 1)
    return out


def _key_text(k: Any) -> str:
    return k.text if isinstance(k, Key) else str(k)


@dataclass
class Context:
    """What a mutation may draw on: the seeded generator, the term types' fields, CENTAURO's names."""

    rng: random.Random
    fields: dict[str, list[str]]  # term type -> its stack-file keys
    frames: list[str]
    joints: list[str]  # actuated joints
    root_joint: str
    wheels: list[str]
    own_robot: bool = False  # load the file's own robot (robot=None)


def _tasks(doc: Any) -> dict | None:
    tasks = doc.get("tasks") if isinstance(doc, dict) else None
    return tasks if isinstance(tasks, dict) else None


def _task_defs(doc: Any) -> list[tuple[str, dict]]:
    tasks = _tasks(doc) or {}
    return [(n, d) for n, d in tasks.items() if isinstance(d, dict)]


def _type_of(spec: dict) -> str:
    kind = spec.get("type")
    return {"Cartesian": "Frame", "Com": "CoM", "Postural": "Posture"}.get(kind, kind) if isinstance(kind, str) else ""


def _pick_field(ctx: Context, doc: Any, wanted: tuple[str, ...]) -> tuple[str, dict, str] | None:
    """A task whose type has one of the ``wanted`` fields: (task name, its definition, the field)."""
    options = [(n, d, f) for n, d in _task_defs(doc) for f in ctx.fields.get(_type_of(d), []) if f in wanted]
    return ctx.rng.choice(options) if options else None


def _set_field(ctx: Context, doc: Any, wanted: tuple[str, ...], pool: list, kind: str) -> str:
    """Set one of the ``wanted`` fields of a task to a value from ``pool``; else mutate a random slot."""
    found = _pick_field(ctx, doc, wanted)
    value = _draw(ctx.rng, pool)
    if found is None:
        return _fallback(ctx, doc, value, kind)
    name, spec, key = found
    spec[key] = value
    return f"tasks.{name}.{key}={_short(value)}"


def _fallback(ctx: Context, doc: Any, value: Any, kind: str) -> str:
    """No task to mutate: put ``value`` at a random place (or at the top level)."""
    places = slots(doc)
    if places:
        slot = ctx.rng.choice(places)
        slot.set(value)
        return f"{slot.path}={_short(value)} ({kind}: no target)"
    return f"<whole>={_short(value)} ({kind}: no target)"


def _draw(rng: random.Random, pool: list) -> Any:
    """A fresh copy of a value from ``pool`` (callables are called with ``rng``)."""
    v = rng.choice(pool)
    return v(rng) if callable(v) else copy.deepcopy(v)


def _short(v: Any, n: int = 40) -> str:
    text = yaml_flow(v) if not isinstance(v, RawBlock) else f"<{len(v.splitlines())}-line block>"
    text = text.replace("\n", "\\n")
    return text if len(text) <= n else text[: n - 10] + f"…({len(text)})"


# ----------------------------------------------------------------------------- value pools

def _nested(depth: int, leaf: str = "1", kind: str = "list") -> Raw:
    """``depth`` nested flow lists or mappings around ``leaf``."""
    return Raw("[" * depth + leaf + "]" * depth if kind == "list" else "{a: " * depth + leaf + "}" * depth)


def _laughs(levels: int, width: int = 9) -> Raw:
    """A "billion laughs": ``levels`` anchors, each a list of ``width`` aliases of the one before."""
    parts = [f"&l0 [{', '.join(['lol'] * width)}]"]
    for k in range(1, levels):
        parts.append(f"&l{k} [{', '.join([f'*l{k - 1}'] * width)}]")
    return Raw("[" + ", ".join(parts) + "]")


HUGE_TINY = [1e300, 1e308, -1e308, 2**63, 2**64, -(2**63) - 1, 2**53, 2**53 + 1, 10**30, 1e-320, 5e-324, -1e-320, 0,
             -0.0, 1e-300, Raw("1.8e308"), Raw("-1.8e308"), Raw(".inf"), Raw("-.inf"), Raw(".nan"), Raw(".NaN"),
             Raw(".Inf"), Raw("+.inf"), Raw("1e300"), Raw("1e-320"), Raw("0x7fffffffffffffff"),
             Raw("0x10000000000000000"), Raw("0o777"), Raw("1_000_000"), Raw("1:30:00"), Raw("0b1111"), Raw("-0"),
             Raw("012"), Raw("1.0e+400"), "inf", "nan", "1e3"]
TYPE_SWAPS = ["abc", "", "  ", [], [1.0], ["a", "b"], {}, {"x": 1}, True, False, None, 0, 1.5, -1, [[1, 2], [3]],
              [None], {"type": "CoM"}, Raw("~"), Raw("yes"), Raw("off"), Raw("2001-12-14"),
              Raw("2001-12-14t21:59:43.10-05:00"), Raw("="), Raw("<<"), Raw("! 5"), Raw("''"), Raw("|-\n")]
TAGS = ["!!bool centauro", "!!float abc", "!!timestamp x", "!!map abc", "!!seq abc", "!!python/object:os.system {}",
        "!!python/object/apply:builtins.print [fuzz]", "!!python/name:os.system", "!!binary aGVsbG8=", "!!str 1",
        "!!int 1", "!!int abc", "!!null x", "!!set {a, b}", "!!omap [{a: 1}]", "!!pairs [{a: 1}]", "!custom x",
        "!<tag:yaml.org,2002:str> x", "!!float .inf", "!!merge x", "!!value x", "!<!> x", "! 1.5", "! [1, 2]"]
NAMES = [lambda r: "a" * 300, lambda r: "x" * 5000, "ступня", "手首", "🙂🤖", "e\u0301", "\u202eRTL", "a\u0000b", "a\nb",
         "a\tb", " ", "", "-", "?", "*a", "&a", "!x", "#x", "a: b", "{a}", "null", "true", "1", "0x1", "com ", "COM",
         "\ud800", "\x7f", "\u2028", "\ufeffcom", "..", "../x", "%s%n", "{0}"]
GAINS = [-1.0, -1e-9, 0, 0.0, 1e300, 1e308, 1e-320, 999.0, 1000.0, 1000.0001, 2000.0, 1e6, [1.0, 2.0], [1.0] * 200,
         [-1.0] * 3, [Raw(".nan")] * 3, [[1.0]], Raw(".nan"), Raw(".inf"), Raw("-.inf"), "fast", [], {"x": 1.0}]
WEIGHTS = [-1.0, -1e-300, 0, 0.0, 1e300, 1e308, 1e-320, 5e-324, Raw(".nan"), Raw(".inf"), [1.0, 2.0], [1.0] * 200,
           [], [[1.0]], [[[1.0]]], [1.0, [2.0, 3.0]], [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]], {"w": 1.0}, "1", True,
           lambda r: _nested(r.choice([2, 8, 31]), "1.0"), [0.0] * 3, [1e308] * 3, [-1.0, 1.0, 1.0]]
INDICES = [[6], [-1], [-7], [2**53], [2**53 + 1], [2**63 - 1], [2**31], [-(2**53)], [1e300], [0, 0], [2.0], ["0"],
           [True], [[0]], lambda r: list(range(100)), [], [5, 4, 3], 0, "0:3", {0: 1}, [None], [Raw(".nan")],
           lambda r: [r.randrange(-50, 50) for _ in range(r.randrange(1, 8))], [0, 1, 2, 3, 4, 5, 6]]
DT = [2**64, 2**63, 2**53, 2**53 + 1, 1e300, 0, 0.0, -0.001, -1e300, 1e-7, 1e-6, 1e-320, 5e-324, 10, 1, 0.5, 1e6,
      Raw(".nan"), Raw(".inf"), Raw("-.inf"), "0.001", True, [0.001], {}, Raw("1e-3"), Raw("1:00"), None]
DAMPING = [{2: {"step_limit": 1e300}}, {1: -1}, {1: -1.0}, {0: 1.0}, {99: 1.0}, {-1: 1.0}, {"2": 1.0}, {2.5: 1.0},
           {True: 1.0}, {2: Raw(".nan")}, {2: {"damping": Raw(".inf")}}, {2: {"step_limit": 0}},
           {2: {"step_limit": -1.0}}, {2: [1.0]}, {None: 1.0}, {2: {}}, {2: 1e300}, {1e300: 1.0}, {2**63: 1.0},
           {1: {"step_limit": 1e-320}}, {1: {"damping": 1e308, "step_limit": 1e308}}, {2: {"lambda": 1.0}},
           {Raw("2001-12-14"): 1.0}, [1.0], "1e-3", 1.0, {2: {"step_limit": Raw(".nan")}},
           {1: 1.0, 2: 1.0, 3: 1.0, 4: 1.0}, {1: 0.0}, {2: None}]
BACKENDS = ["default", "native", "nullspace", "daqp", "pinv", "weighted", "cascade-proxqp", "cascade-osqp",
            "cascade-daqp", "cascade-quadprog", "cascade-piqp", "cascade-clarabel", "Default", "", "native ",
            "cascade-nope", "../x", 123, [], None, {"name": "daqp"}, Raw("!!str native")]
BOOLS = [Raw("yes"), Raw("on"), Raw("off"), Raw("no"), Raw("Y"), Raw("n"), 1, 0, "true", None, [True], Raw("TRUE")]
VECTORS = [[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [1e300, 0.0, 0.0], [1e-320, 0.0, 0.0], [1.0, 0.0], [0.0, 0.0, 1.0, 0.0],
           [Raw(".nan"), 0.0, 1.0], [0.0, 0.0, 1e308], [1e308, 1e308, 1e308], "up", [[0.0, 0.0, 1.0]], [], 1.0,
           {"x": 0.0}, [True, False, True], ["0", "0", "1"], [0.4, 0.0, 0.0], [100.0, 0.0, 0.0]]
SCALARS = [-1.0, 0.0, 0, 1e300, 1e-320, Raw(".nan"), Raw(".inf"), 10.0, 1e6, -1e300, "x", [0.1], None]


def _robot_pool(ctx: Context) -> list:
    """Values of the ``robot:`` key: nonsense, long, paths to files and directories that are not robots."""
    centauro = ROOT / "robots" / "centauro"
    return ["foo", "", "x" * 300, "x" * 5000, "centauro.xacro", "../robots/centauro/centauro.urdf.xacro",
            "centauro.urdf.xacro", ".", "..", "/", str(centauro), str(ROOT / "robots"), str(centauro / "robot.yaml"),
            "robot.yaml", "missing.urdf", str(TASKS / "centauro_balance.yaml"), str(ROOT / "README.md"),
            str(ROOT / "pyproject.toml"), str(ROOT / "README.md") + ".urdf", "CENTAURO", " centauro", "centauro\u0000",
            "cent\u0000auro.yaml", "ро́бот", 123, 1.5, True, None, [], ["centauro"], {"name": "centauro"},
            Raw("!!bool centauro"), "~/robots/centauro", "$HOME", "centauro/robot.yaml", str(centauro) + "/",
            "x" * 300 + ".yaml", "a/" * 2100 + "robot.yaml", "/tmp", str(ROOT), "centauro", str(centauro / "README.md"),
            str(centauro / "robot.yaml") + "/", Raw("2001-12-14"), "centauro.yaml", "centauro.urdf", "\ud800"]


# ----------------------------------------------------------------------------- structural mutations

def m_delete_key(ctx: Context, doc: Any) -> str:
    """Delete a key anywhere (or a list item)."""
    places = slots(doc)
    if not places:
        return "nothing to delete"
    slot = ctx.rng.choice(places)
    del slot.parent[slot.key]
    return f"del {slot.path}"


def _typo(rng: random.Random, text: str) -> str:
    ops = [lambda s: s.upper(), lambda s: s.capitalize(), lambda s: s + "s", lambda s: s[:-1] or "x",
           lambda s: s + " ", lambda s: " " + s, lambda s: s.replace("_", "-"), lambda s: s[::-1],
           lambda s: s[:1] + s[2:3] + s[1:2] + s[3:] if len(s) > 3 else s + s, lambda s: s + "\u200b"]
    return rng.choice(ops)(text)


def m_rename_key(ctx: Context, doc: Any) -> str:
    """Rename a mapping key with a typo (case, plural, swapped letters, a zero-width space …)."""
    places = [s for s in slots(doc) if isinstance(s.parent, dict) and isinstance(s.key, str)]
    if not places:
        return "nothing to rename"
    slot = ctx.rng.choice(places)
    new = _typo(ctx.rng, slot.key)
    _rename(slot.parent, slot.key, new)
    return f"rename {slot.path} -> {new!r}"


def _rename(mapping: dict, old: Any, new: Any) -> None:
    """Rename key ``old`` of ``mapping`` to ``new``, in place and keeping the order."""
    items = [(new if k == old and type(k) is type(old) else k, v) for k, v in mapping.items()]
    mapping.clear()
    for k, v in items:
        mapping[k] = v


def m_duplicate_key(ctx: Context, doc: Any) -> str:
    """Write a key twice in one mapping (the copy with another value)."""
    places = [s for s in slots(doc) if isinstance(s.parent, dict) and not isinstance(s.key, Key)]
    if not places:
        return "nothing to duplicate"
    slot = ctx.rng.choice(places)
    other = ctx.rng.choice([slot.get(), _draw(ctx.rng, TYPE_SWAPS), _draw(ctx.rng, HUGE_TINY)])
    slot.parent[Key(yaml_scalar(slot.key))] = other
    return f"duplicate {slot.path}"


def m_swap_type(ctx: Context, doc: Any) -> str:
    """Replace a value with one of another type (str, list, dict, bool, null, a date …)."""
    places = slots(doc)
    value = _draw(ctx.rng, TYPE_SWAPS)
    if not places:
        return f"<whole>={_short(value)}"
    slot = ctx.rng.choice(places)
    slot.set(value)
    return f"{slot.path}={_short(value)}"


def m_extreme_number(ctx: Context, doc: Any) -> str:
    """Replace a number (or a value) with a huge, tiny or non-finite one, in several YAML spellings."""
    places = slots(doc)
    numeric = [s for s in places if isinstance(s.get(), (int, float)) and not isinstance(s.get(), bool)]
    value = _draw(ctx.rng, HUGE_TINY)
    pool = numeric if numeric and ctx.rng.random() < 0.8 else places
    if not pool:
        return f"<whole>={_short(value)}"
    slot = ctx.rng.choice(pool)
    slot.set(value)
    return f"{slot.path}={_short(value)}"


def m_negative(ctx: Context, doc: Any) -> str:
    """A negative (or zero) gain, weight, margin, scale or rate."""
    keys = ("gain", "weight", "margin", "scale", "rate_limit", "regulation_gain", "dead_zone", "limit_margin")
    value = ctx.rng.choice([-1.0, -1e-12, -1e300, -0.0, 0.0, -5, Raw("-.inf"), [-1.0, 1.0]])
    found = _pick_field(ctx, doc, keys) if ctx.rng.random() < 0.8 else None
    if found is None:
        defs = _task_defs(doc)
        if not defs:
            return _fallback(ctx, doc, value, "negative")
        name, spec = ctx.rng.choice(defs)
        spec["weight"] = value
        return f"tasks.{name}.weight={_short(value)}"
    name, spec, key = found
    spec[key] = value
    return f"tasks.{name}.{key}={_short(value)}"


def m_gain(ctx: Context, doc: Any) -> str:
    """A gain that is huge, zero, per-row of the wrong length, gain·dt > 1, nested or not a number."""
    return _set_field(ctx, doc, ("gain", "regulation_gain"), GAINS, "gain")


def m_weight(ctx: Context, doc: Any) -> str:
    """A weight that is negative, non-finite, per-row of the wrong length or nested deep in lists."""
    defs = _task_defs(doc)
    value = _draw(ctx.rng, WEIGHTS)
    if not defs:
        return _fallback(ctx, doc, value, "weight")
    name, spec = ctx.rng.choice(defs)
    spec["weight"] = value
    return f"tasks.{name}.weight={_short(value)}"


def m_nested_value(ctx: Context, doc: Any) -> str:
    """A number or list wrapped in lists (``[[w]]``, ``[w, [w]]``) or in a mapping."""
    places = [s for s in slots(doc) if isinstance(s.get(), (int, float, list)) and not isinstance(s.get(), bool)]
    if not places:
        return "nothing to nest"
    slot = ctx.rng.choice(places)
    v = slot.get()
    wrap = ctx.rng.choice([lambda x: [x], lambda x: [[x]], lambda x: [x, [x]], lambda x: {"value": x},
                           lambda x: [[[[[[x]]]]]], lambda x: [x, x]])
    slot.set(wrap(v))
    return f"{slot.path}: nested"


def m_empty_list(ctx: Context, doc: Any) -> str:
    """An empty list where a list is expected (``wheels: []`` for a Camber term, ``indices: []`` …)."""
    keys = ("wheels", "indices", "joints", "disabled_joints", "enabled_joints", "point", "normal", "hold_offset",
            "joint_weights", "reference", "limits")
    r = ctx.rng.random()
    if r < 0.7:
        found = _pick_field(ctx, doc, keys)
        if found is not None:
            name, spec, key = found
            spec[key] = ctx.rng.choice([[], {}, [[]]])
            return f"tasks.{name}.{key}={_short(spec[key])}"
    if isinstance(doc, dict):
        key = ctx.rng.choice(["levels", "constraints", "tasks", "damping"])
        if key == "levels" and isinstance(doc.get("levels"), list) and doc["levels"] and ctx.rng.random() < 0.5:
            k = ctx.rng.randrange(len(doc["levels"]))
            doc["levels"][k] = []
            return f"levels.{k}=[]"
        doc[key] = ctx.rng.choice([[], {}])
        return f"{key}={_short(doc[key])}"
    return "nothing to empty"


def m_unknown_type(ctx: Context, doc: Any) -> str:
    """An unknown (or almost right, or not a string) task type."""
    pool = ["Foo", "", "com", "CoM ", "Term", "Task", "Constraint", "Cartesian", "Com", "Postural", "frame", "Base",
            "Level", "Stack", "__init__", 123, None, ["CoM"], {"CoM": 1}, True, Raw("!!str CoM"), "CoM\u0000",
            lambda r: "T" * 300, "Frame.Frame", "wbqp.tasks.CoM", "JointPositionLimits", "CoMSupportPolygon"]
    defs = _task_defs(doc)
    value = _draw(ctx.rng, pool)
    if not defs:
        return _fallback(ctx, doc, value, "unknown_type")
    name, spec = ctx.rng.choice(defs)
    spec["type"] = value
    return f"tasks.{name}.type={_short(value)}"


def _rename_task(doc: dict, old: str, new: Any) -> None:
    """Rename task ``old`` to ``new`` in ``tasks``, ``levels`` and ``constraints`` alike."""
    _rename(doc["tasks"], old, new)

    def sub(v: Any) -> Any:
        if isinstance(v, list):
            return [sub(x) for x in v]
        return new if v == old and isinstance(v, str) else v

    for key in ("levels", "constraints"):
        if key in doc:
            doc[key] = sub(doc[key])


def m_task_name(ctx: Context, doc: Any) -> str:
    """Rename a task everywhere to a 300-character, 5000-character, non-ASCII or odd name."""
    defs = _task_defs(doc)
    new = _draw(ctx.rng, NAMES)
    if not defs:
        return _fallback(ctx, doc, new, "task_name")
    old = ctx.rng.choice(defs)[0]
    _rename_task(doc, old, new)
    return f"task {old!r} -> {_short(new)}"


def m_name_field(ctx: Context, doc: Any) -> str:
    """A frame, task or joint name field set to a long, non-ASCII, unknown, self- or cross-referencing name."""
    keys = ("distal_link", "base_link", "twist_from", "footprint_from")
    found = _pick_field(ctx, doc, keys)
    names = [n for n, _ in _task_defs(doc)]
    pool = NAMES + ["pelvis", "world", "universe", "wheel_1", "arm1_8", ctx.root_joint, "knee_pitch_1"] + names
    value = _draw(ctx.rng, pool + ([found[0]] * 3 if found else []))
    if found is None:
        return _fallback(ctx, doc, value, "name_field")
    name, spec, key = found
    spec[key] = value
    return f"tasks.{name}.{key}={_short(value)}"


def m_joints(ctx: Context, doc: Any) -> str:
    """Joint and wheel lists: unknown, duplicated, all, the root joint, strings, nested, enabled and disabled."""
    keys = ("wheels", "joints", "disabled_joints", "enabled_joints", "joint_weights", "reference", "limits")
    found = _pick_field(ctx, doc, keys)
    if found is None:
        return _fallback(ctx, doc, ["nope"], "joints")
    name, spec, key = found
    rng, j = ctx.rng, ctx.rng.choice(ctx.joints)
    if key == "wheels":
        pool = [[], [ctx.wheels[0]], [ctx.wheels[0]] * 2, ["nope"], ctx.wheels[0], [1], [ctx.wheels], ctx.wheels,
                ["pelvis"], ["j_wheel_1"], {}, ctx.wheels[::-1], ctx.wheels * 2, [None]]
    elif key in ("joint_weights", "limits"):
        pool = [{}, {j: -1.0}, {j: Raw(".nan")}, {j: 1e308}, {"nope": 1.0}, [1.0], [Raw(".nan")], 1e300, -1.0,
                {j: 0.0}, {j: "x"}, {j: [1.0, 2.0]}, {ctx.root_joint: 1.0}, {j: 1e-320}, {"j_wheel_1": 0.0}]
    elif key == "reference":
        pool = [[], [0.0] * 50, [0.0] * 49, [1e300] * 50, {j: 1e300}, {j: Raw(".nan")}, "home", {"nope": 0.0},
                {ctx.root_joint: 0.0}, {"j_wheel_1": 1e308}, [Raw(".inf")] * 50, {j: [0.0, 1.0]}]
    else:
        pool = [[], ["nope"], [j, j], ctx.joints, [ctx.root_joint], ["universe"], [1, 2], j, [[j]], [None],
                lambda r: r.sample(ctx.joints, r.randrange(1, len(ctx.joints))), [j + " "], ["j_wheel_1"]]
    value = _draw(rng, pool)
    spec[key] = value
    extra = ""
    if key in ("disabled_joints", "enabled_joints") and rng.random() < 0.3:
        other = "enabled_joints" if key == "disabled_joints" else "disabled_joints"
        if other in ctx.fields.get(_type_of(spec), []):
            spec[other] = [j]
            extra = f" + {other}"
    return f"tasks.{name}.{key}={_short(value)}{extra}"


def m_vector(ctx: Context, doc: Any) -> str:
    """A 3-vector field (``point``, ``hold_offset``, ``normal``) of the wrong length, zero, huge or non-finite."""
    return _set_field(ctx, doc, ("point", "hold_offset", "normal"), VECTORS, "vector")


def m_scalar_field(ctx: Context, doc: Any) -> str:
    """A scalar option (``margin``, ``scale``, ``rate_limit``, ``dead_zone`` …) out of range or of another type."""
    keys = ("margin", "scale", "rate_limit", "dead_zone", "regulation_gain", "limit_margin")
    return _set_field(ctx, doc, keys, SCALARS + HUGE_TINY[:6], "scalar")


def m_bool_field(ctx: Context, doc: Any) -> str:
    """A boolean option spelled ``yes``/``on``/``1``/``"true"``/null, or both ``position`` and ``orientation`` off."""
    found = _pick_field(ctx, doc, ("position", "orientation"))
    if found is not None and ctx.rng.random() < 0.25:
        name, spec, _ = found
        spec["position"] = spec["orientation"] = False
        return f"tasks.{name}: position and orientation false"
    keys = ("active", "position", "orientation", "feedback", "zero_steering_and_spin")
    return _set_field(ctx, doc, keys, BOOLS, "bool")


def m_indices(ctx: Context, doc: Any) -> str:
    """Row indices out of range, negative, huge, duplicated, not integers, nested or a scalar."""
    return _set_field(ctx, doc, ("indices",), INDICES, "indices")


def m_deep_nesting(ctx: Context, doc: Any) -> str:
    """A value nested 33 to 5000 levels deep (flow lists, flow mappings, block mappings, block sequences)."""
    rng = ctx.rng
    depth = rng.choice([33, 100, 500, 500, 1000, 5000])
    form = rng.choice(["list", "map", "block", "dash"])
    if form == "block":
        depth = min(depth, 700)  # the indentation grows with the depth: 700 levels is half a MiB
        value: Any = RawBlock("\n".join("  " * k + "a:" for k in range(depth)) + " 1")
    elif form == "dash":
        value = RawBlock("- " * depth + "1")
    else:
        value = _nested(depth, "1", form)
    places = slots(doc)
    if places and rng.random() < 0.8:
        slot = rng.choice(places)
        slot.set(value)
        return f"{slot.path}: {depth} deep ({form})"
    if isinstance(doc, dict):
        doc["description"] = value
    return f"description: {depth} deep ({form})"


def m_tag(ctx: Context, doc: Any) -> str:
    """An explicit YAML tag on a value (``!!bool centauro``, ``!!float abc``, ``!!python/object`` …)."""
    value = Raw(ctx.rng.choice(TAGS))
    places = slots(doc)
    if not places:
        return f"<whole>={value}"
    slot = ctx.rng.choice(places)
    slot.set(value)
    return f"{slot.path}={value}"


def m_complex_key(ctx: Context, doc: Any) -> str:
    """A complex key (``? [a, b]: 1``, ``[a, b]: 1``, ``{a: 1}: 2``) in some mapping."""
    rng = ctx.rng
    key = rng.choice([Key("[a, b]", explicit=True), Key("[a, b]"), Key("{a: 1}"), Key("{a: 1}", explicit=True),
                      Key("[com, pelvis]", explicit=True), Key("a", explicit=True), Key("[]"), Key("? x"),
                      Key("!!python/tuple [a, b]", explicit=True), Key("[[1]]")])
    maps = [s.get() for s in slots(doc) if isinstance(s.get(), dict)] + ([doc] if isinstance(doc, dict) else [])
    if not maps:
        return "no mapping for a complex key"
    target = rng.choice(maps)
    target[key] = rng.choice([1, {"type": "CoM"}, "x", None])
    return f"complex key {key.text}"


def m_anchors(ctx: Context, doc: Any) -> str:
    """Anchors and aliases: a shared task definition, a merge key, an undefined or recursive alias, an aliased key."""
    rng = ctx.rng
    defs = _task_defs(doc)
    form = rng.choice(["share", "merge", "undefined", "recursive", "levels", "key", "self"])
    if form in ("share", "merge") and len(defs) >= 2:
        (a, spec_a), (b, spec_b) = sorted(rng.sample(defs, 2), key=lambda d: list(doc["tasks"]).index(d[0]))
        doc["tasks"][a] = Raw(f"&d {yaml_flow(spec_a)}")
        doc["tasks"][b] = Raw("*d" if form == "share" else "{<<: *d, gain: 3.0}")
        return f"tasks.{b}: {'alias' if form == 'share' else 'merge'} of tasks.{a}"
    if form == "levels" and isinstance(doc, dict) and "levels" in doc:
        doc["levels"] = Raw(f"&lv {yaml_flow(doc['levels'])}")
        doc["constraints"] = Raw("*lv")
        return "constraints: alias of levels"
    if form == "key" and isinstance(doc, dict):
        doc["description"] = Raw("&k {a: 1}")
        doc[Key("*k")] = 1
        return "a mapping alias as a key"
    value = {"recursive": Raw("&r [1, *r]"), "self": Raw("&s {a: *s}")}.get(form, Raw("*nope"))
    places = slots(doc)
    if not places:
        return f"<whole>={value}"
    slot = rng.choice(places)
    slot.set(value)
    return f"{slot.path}={value}"


def m_laughs(ctx: Context, doc: Any) -> str:
    """A "billion laughs" (9 levels of 9 aliases), or a smaller expansion under the node bound."""
    rng = ctx.rng
    levels, width = rng.choice([(9, 9), (9, 9), (6, 10), (4, 9), (3, 20), (2, 140)])
    value = _laughs(levels, width)
    places = slots(doc)
    if places and rng.random() < 0.7:
        slot = rng.choice(places)
        slot.set(value)
        return f"{slot.path}: laughs {width}^{levels}"
    if isinstance(doc, dict):
        doc["description"] = value
    return f"description: laughs {width}^{levels}"


def _set_top(ctx: Context, doc: Any, key: str, pool) -> str:
    """The top-level ``key`` set to a value drawn from ``pool``."""
    value = _draw(ctx.rng, pool)
    if not isinstance(doc, dict):
        return f"no mapping for {key}"
    doc[key] = value
    return f"{key}={_short(value)}"


def m_dt(ctx: Context, doc: Any) -> str:
    """An extreme ``dt``: beyond int64, 1e300, 0, negative, tiny, not a number."""
    return _set_top(ctx, doc, "dt", DT)


def m_many_levels(ctx: Context, doc: Any) -> str:
    """Many terms: up to 3000 levels of CoM tasks, thousands of tasks in one level, or many hard constraints."""
    rng = ctx.rng
    n = rng.choice([20, 100, 300, 1000, 2400, 3000])
    form = rng.choice(["levels", "levels", "one level", "constraints", "frames"])
    tasks = _tasks(doc)
    if tasks is None:
        return "no tasks for many levels"
    names = [f"many_{k}" for k in range(n)]
    for k, name in enumerate(names):
        if form == "constraints":
            tasks[name] = {"type": "JointVelocityLimits"}
        elif form == "frames":
            tasks[name] = {"type": "Frame", "distal_link": ctx.frames[k % len(ctx.frames)]}
        else:
            tasks[name] = {"type": "CoM"} if n > 1000 else {"type": "CoM", "gain": 1.0}
    if form == "constraints":
        hard = doc.get("constraints") if isinstance(doc.get("constraints"), list) else []
        doc["constraints"] = hard + names
    else:
        levels = doc.get("levels") if isinstance(doc.get("levels"), list) else []
        doc["levels"] = levels + ([[n_] for n_ in names] if form in ("levels", "frames") else [names])
    return f"{n} x {form}"


def m_damping(ctx: Context, doc: Any) -> str:
    """A damping block with a huge step limit, a negative λ, a level out of range or of another type."""
    return _set_top(ctx, doc, "damping", DAMPING)


def m_robot(ctx: Context, doc: Any) -> str:
    """``robot:`` set to nonsense, a long string, a .xacro path, a directory, a file; half the time loaded itself."""
    value = _draw(ctx.rng, _robot_pool(ctx))
    ctx.own_robot = ctx.own_robot or ctx.rng.random() < 0.5
    if not isinstance(doc, dict):
        return "no mapping for robot"
    if ctx.rng.random() < 0.05:
        doc.pop("robot", None)
        return "del robot"
    doc["robot"] = value
    return f"robot={_short(value)}"


def m_backend(ctx: Context, doc: Any) -> str:
    """Another backend (each valid one), or an unknown one."""
    return _set_top(ctx, doc, "backend", BACKENDS)


def m_levels(ctx: Context, doc: Any) -> str:
    """``levels`` reshaped: empty, a string, a mapping, nested, a task twice, a constraint in a level, reversed …"""
    rng = ctx.rng
    if not isinstance(doc, dict):
        return "no mapping for levels"
    levels = doc.get("levels") if isinstance(doc.get("levels"), list) else []
    names = [n for lvl in levels for n in (lvl if isinstance(lvl, list) else [lvl])]
    hard = doc.get("constraints") if isinstance(doc.get("constraints"), list) else []
    first = names[0] if names else "com"
    forms: dict[str, Callable[[], Any]] = {
        "empty": lambda: [], "null": lambda: None, "string": lambda: first, "mapping": lambda: {1: [first]},
        "nested": lambda: [[levels]], "twice": lambda: levels + [[first]], "level is a number": lambda: levels + [1],
        "constraint in a level": lambda: levels + [[hard[0]]] if hard else levels + [[first]],
        "reversed": lambda: levels[::-1], "one per level": lambda: [[n] for n in names],
        "all in one": lambda: [names], "level of a mapping": lambda: levels + [{first: 1}],
        "empty level": lambda: levels + [[]], "undefined": lambda: levels + [["undefined_task"]],
    }
    form = rng.choice(sorted(forms))
    doc["levels"] = forms[form]()
    if form == "constraint in a level" and hard:
        doc["constraints"] = hard[1:]
    return f"levels: {form}"


def m_task_def(ctx: Context, doc: Any) -> str:
    """A task definition that is not a mapping, or a task name that is not a string (an int, a bool, null)."""
    rng = ctx.rng
    defs = _task_defs(doc)
    if not defs:
        return _fallback(ctx, doc, "CoM", "task_def")
    name, spec = rng.choice(defs)
    if rng.random() < 0.5:
        value = rng.choice([["type", "CoM"], "CoM", None, 1, {}, {"type": None}, {"type": ["CoM"]}, [spec]])
        doc["tasks"][name] = value
        return f"tasks.{name}={_short(value)}"
    new = rng.choice([1, True, None, 1.5, Raw("2001-12-14"), 0, -1])
    _rename_task(doc, name, new)
    return f"task name {name!r} -> {_short(new)}"


def m_unknown_key(ctx: Context, doc: Any) -> str:
    """An unknown key at the top level or in a task (``lambda``, ``Gain``, internal names like ``name``, ``self``)."""
    rng = ctx.rng
    if not isinstance(doc, dict):
        return "no mapping for an unknown key"
    defs = _task_defs(doc)
    if defs and rng.random() < 0.7:
        name, spec = rng.choice(defs)
        key = rng.choice(["lambda", "Gain", "gains", "weight ", "type2", "kp", "__class__", "__init__", "self",
                          "robot", "name", "default_disabled", "kwargs", "", "weights"])
        spec[key] = rng.choice([0.1, 1, "x", None])
        return f"tasks.{name}.{key!r} added"
    key = rng.choice(["robots", "Levels", "task", "lambda", "weights", "", "version", "scenario", "stack", "tasks "])
    doc[key] = rng.choice([1, "x", None, []])
    return f"top-level {key!r} added"


def _random_task(ctx: Context, kind: str) -> dict:
    """A definition of type ``kind`` with a few of its fields set to plausible or hostile values."""
    rng = ctx.rng
    spec: dict[str, Any] = {"type": kind}
    if kind == "Frame":
        spec["distal_link"] = rng.choice(ctx.frames)
    pools = {"gain": GAINS[:10], "indices": INDICES, "wheels": [ctx.wheels[:2], []], "margin": SCALARS,
             "base_link": ["pelvis", "world", rng.choice(ctx.frames)], "normal": VECTORS, "point": VECTORS,
             "hold_offset": VECTORS, "joints": [ctx.joints[:3], []], "twist_from": ["pelvis", "com", "self"],
             "footprint_from": ["footprint"], "scale": SCALARS, "rate_limit": SCALARS, "limits": [{}, 1e300, -1.0]}
    keys = [k for k in ctx.fields.get(kind, []) if k in pools]
    for key in rng.sample(keys, min(rng.randint(1, 3), len(keys))):
        spec[key] = _draw(rng, pools[key])
    return spec


def m_add_task(ctx: Context, doc: Any) -> str:
    """A new term of a random type, at a random or new level, or as a hard constraint (tasks there too)."""
    rng = ctx.rng
    tasks = _tasks(doc)
    if tasks is None:
        return "no tasks to add to"
    kind = rng.choice(sorted(ctx.fields))
    name = f"extra_{kind.lower()}"
    tasks[name] = _random_task(ctx, kind)
    where = rng.choice(["level", "new level", "constraints"])
    levels = doc.get("levels") if isinstance(doc.get("levels"), list) else None
    if where == "constraints" or not levels:
        hard = doc.get("constraints") if isinstance(doc.get("constraints"), list) else []
        doc["constraints"] = hard + [name]
        where = "constraints"
    elif where == "level" and isinstance(levels[0], list):
        rng.choice([lvl for lvl in levels if isinstance(lvl, list)] or [levels[0]]).append(name)
    else:
        levels.insert(rng.randrange(len(levels) + 1), [name])
    return f"add {kind} to {where}"


def m_move_task(ctx: Context, doc: Any) -> str:
    """Move a term between the levels and the hard constraints (a task made hard, a constraint given a level)."""
    rng = ctx.rng
    if not isinstance(doc, dict):
        return "no mapping to move in"
    levels = doc.get("levels") if isinstance(doc.get("levels"), list) else None
    hard = doc.get("constraints") if isinstance(doc.get("constraints"), list) else None
    if hard and levels and rng.random() < 0.5:
        name = hard.pop(rng.randrange(len(hard)))
        levels.insert(rng.randrange(len(levels) + 1), [name])
        return f"constraint {name!r} to a level"
    lists = [lvl for lvl in (levels or []) if isinstance(lvl, list) and lvl]
    if not lists:
        return "nothing to move"
    lvl = rng.choice(lists)
    name = lvl.pop(rng.randrange(len(lvl)))
    doc["constraints"] = (hard or []) + [name]
    if not lvl and rng.random() < 0.5:
        levels.remove(lvl)
    return f"task {name!r} to the constraints"


STRUCTURAL: dict[str, Callable[[Context, Any], str]] = {
    "delete_key": m_delete_key, "rename_key": m_rename_key, "duplicate_key": m_duplicate_key,
    "swap_type": m_swap_type, "extreme_number": m_extreme_number, "negative": m_negative, "gain": m_gain,
    "weight": m_weight, "nested_value": m_nested_value, "empty_list": m_empty_list, "unknown_type": m_unknown_type,
    "task_name": m_task_name, "name_field": m_name_field, "joints": m_joints, "vector": m_vector,
    "scalar_field": m_scalar_field, "bool_field": m_bool_field, "indices": m_indices, "deep_nesting": m_deep_nesting,
    "tag": m_tag, "complex_key": m_complex_key, "anchors": m_anchors, "laughs": m_laughs, "dt": m_dt,
    "many_levels": m_many_levels, "damping": m_damping, "robot": m_robot, "backend": m_backend, "levels": m_levels,
    "task_def": m_task_def, "unknown_key": m_unknown_key, "add_task": m_add_task, "move_task": m_move_task,
}


# ----------------------------------------------------------------------------- textual mutations

def t_truncate(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Cut the file at a random byte."""
    n = rng.randrange(len(data)) if data else 0
    return data[:n], f"truncate at {n}/{len(data)}"


def t_byte_flip(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Flip a bit, or replace a byte, at 1 to 8 random places."""
    if not data:
        return data, "flip: empty"
    buf = bytearray(data)
    k = rng.randint(1, 8)
    for _ in range(k):
        i = rng.randrange(len(buf))
        buf[i] = buf[i] ^ (1 << rng.randrange(8)) if rng.random() < 0.5 else rng.randrange(256)
    return bytes(buf), f"{k} byte flips"


def t_non_utf8(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Bytes that are not UTF-8 (an invalid sequence, a surrogate, Latin-1, UTF-16) or a UTF-8 BOM."""
    form = rng.choice(["insert", "insert", "latin-1", "utf-16", "bom"])
    if form == "utf-16":
        return data.decode("utf-8", "replace").encode("utf-16"), "UTF-16 with BOM"
    if form == "bom":
        return b"\xef\xbb\xbf" + data, "UTF-8 BOM"
    if form == "latin-1":
        return data.replace(b"com", b"c\xe9m", 1), "Latin-1 byte in a name"
    junk = rng.choice([b"\xff", b"\xfe\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\x80", b"\xe9", b"\xf4\x90\x80\x80",
                       b"\xc0\xaf", b"\xf8\x88\x80\x80\x80"])
    i = rng.randrange(len(data) + 1)
    return data[:i] + junk + data[i:], f"insert {junk!r} at {i}"


def t_control_char(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """A control or special character (NUL, ESC, NEL, LS, form feed, DEL) at a random place."""
    ch = rng.choice(["\x00", "\x1b", "\x85", "\u2028", "\x0c", "\x7f", "\x08", "\ufeff", "\r"]).encode("utf-8")
    i = rng.randrange(len(data) + 1)
    return data[:i] + ch + data[i:], f"insert {ch!r} at {i}"


def t_lines(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Delete, duplicate, swap or shuffle lines."""
    lines = data.splitlines(keepends=True)
    if len(lines) < 2:
        return data, "lines: too few"
    form = rng.choice(["delete", "duplicate", "swap", "shuffle"])
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    if form == "delete":
        del lines[i]
    elif form == "duplicate":
        lines.insert(i, lines[i])
    elif form == "swap":
        lines[i], lines[j] = lines[j], lines[i]
    else:
        rng.shuffle(lines)
    return b"".join(lines), f"{form} line(s) {i}" + (f", {j}" if form == "swap" else "")


def t_indent(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """A tab for an indent, a line shifted by a space, or every indent removed."""
    lines = data.splitlines(keepends=True)
    if not lines:
        return data, "indent: empty"
    form = rng.choice(["tab", "shift", "dedent all"])
    i = rng.randrange(len(lines))
    if form == "tab":
        lines[i] = re.sub(rb"^ +", b"\t", lines[i]) if lines[i].startswith(b" ") else b"\t" + lines[i]
    elif form == "shift":
        lines[i] = b" " + lines[i]
    else:
        lines = [line.lstrip(b" ") for line in lines]
    return b"".join(lines), f"indent: {form} at line {i}"


def t_documents(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Extra documents or directives (``---``, ``...``, ``%YAML``, ``%TAG``)."""
    form = rng.choice(["second doc", "end marker", "yaml 1.1", "yaml 2.0", "tag directive", "empty second"])
    out = {"second doc": data + b"---\nfoo: 1\n", "end marker": data + b"...\n", "yaml 1.1": b"%YAML 1.1\n---\n" + data,
           "yaml 2.0": b"%YAML 2.0\n---\n" + data, "tag directive": b"%TAG !e! tag:yaml.org,2002:\n---\n" + data,
           "empty second": data + b"---\n"}[form]
    return out, f"documents: {form}"


def t_line_endings(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """CRLF, CR-only or mixed line endings."""
    form = rng.choice(["CRLF", "CR", "mixed"])
    if form == "CRLF":
        return data.replace(b"\n", b"\r\n"), "CRLF"
    if form == "CR":
        return data.replace(b"\n", b"\r"), "CR"
    return data.replace(b"\n", b"\r\n", data.count(b"\n") // 2), "mixed line endings"


def t_long_line(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """A long comment or description (10 kB to just over 1 MiB)."""
    n = rng.choice([10_000, 200_000, (1 << 20) - 200, (1 << 20) + 1])
    if rng.random() < 0.5:
        return data + b"#" + b"x" * n + b"\n", f"comment of {n} bytes"
    return data + b"description: " + b"x" * n + b"\n", f"description of {n} bytes"


WHOLE_FILES = [b"", b"null\n", b"[]\n", b"42\n", b"~", b"# only a comment\n", b"---\n", b"---\n...\n", b"{", b"[",
               b"'", b"\"\\x\"\n", b"&a", b"*a", b"? ", b"a: b: c\n", b"\x00" * 100,
               b"levels: [[a]]\ntasks: {a: {type: CoM}}\n",
               b"%TAG !e! tag:yaml.org,2002:\n---\nrobot: !e!float abc\n", b"tasks: {}\nlevels: []\n",
               b"levels: [[a]]\ntasks: {a: {type: CoM}, a: {type: Posture}}\n", b"!!map {}\n",
               b"levels: [[a]]\ntasks:\n  a:\n    type: CoM\n    gain: 1e3\n", b"- - - - -\n", b"\t\n", b"- a\nb: c\n"]


def t_whole_file(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """The whole file replaced (empty, null, a list, a number, a lone bracket, a tiny stack …)."""
    i = rng.randrange(len(WHOLE_FILES))
    return WHOLE_FILES[i], f"whole file #{i}: {WHOLE_FILES[i][:30]!r}"


TEXTUAL: dict[str, Callable[[random.Random, bytes], tuple[bytes, str]]] = {
    "truncate": t_truncate, "byte_flip": t_byte_flip, "non_utf8": t_non_utf8, "control_char": t_control_char,
    "lines": t_lines, "indent": t_indent, "documents": t_documents, "line_endings": t_line_endings,
    "long_line": t_long_line, "whole_file": t_whole_file,
}
TEXTUAL_SHARE = 0.25  # of the mutations drawn


# ----------------------------------------------------------------------------- cases

@dataclass
class Case:
    """One generated stack file: its bytes, where it came from and how it was mutated."""

    index: int
    seed_file: str
    kinds: list[str]
    mutations: list[str]
    content: bytes
    own_robot: bool  # load with robot=None (the file's robot)

    @property
    def label(self) -> str:
        return f"case {self.index} ({self.seed_file}: {'; '.join(self.mutations)})"


@dataclass
class Seeds:
    """The shipped files to mutate and what mutations draw on (CENTAURO's names, the term types' fields)."""

    files: list[tuple[str, str, Any]]  # (name, text, parsed document)
    weights: list[float]
    fields: dict[str, list[str]]
    frames: list[str]
    joints: list[str]
    root_joint: str
    wheels: list[str]

    @classmethod
    def load(cls) -> Seeds:
        """The ``tasks/*.yaml`` files (scenario files at a twentieth of a stack file's weight) and CENTAURO's names."""
        import wbqp
        from wbqp.stackfile import parameters
        from wbqp.terms import registered

        files, weights = [], []
        for path in sorted(TASKS.glob("*.yaml")):
            text = path.read_text()
            doc = yaml.safe_load(text)
            files.append((path.name, text, doc))
            weights.append(0.05 if isinstance(doc, dict) and "scenario" in doc else 1.0)
        types = registered()
        robot = wbqp.load_robot("centauro")
        return cls(files, weights, {k: list(parameters(c)) for k, c in types.items()}, list(robot.frame_names), list(robot.actuated_joint_names), robot.joint_names[0],
                   list(robot.wheel_frames))


def make_case(seeds: Seeds, seed: int, index: int) -> Case:
    """Case ``index`` of run ``seed``: a shipped file with 1 to 3 mutations, from its own generator."""
    rng = random.Random(f"wbqp-fuzz-stack/{seed}/{index}")
    name, text, original = seeds.files[rng.choices(range(len(seeds.files)), seeds.weights)[0]]
    ctx = Context(rng, seeds.fields, seeds.frames, seeds.joints, seeds.root_joint, seeds.wheels,
                  own_robot=rng.random() < 0.03)
    count = rng.choices([1, 2, 3], [0.4, 0.35, 0.25])[0]
    picks = [rng.choice(sorted(TEXTUAL)) if rng.random() < TEXTUAL_SHARE else rng.choice(sorted(STRUCTURAL))
             for _ in range(count)]
    structural = [k for k in picks if k in STRUCTURAL]
    textual = sorted((k for k in picks if k in TEXTUAL), key=lambda k: k != "whole_file")
    mutations = []
    if structural:
        doc = copy.deepcopy(original)
        for kind in structural:
            mutations.append(f"{kind}: {STRUCTURAL[kind](ctx, doc)}")
        data = emit(doc).encode("utf-8", "surrogatepass")
    else:
        data = text.encode()
    for kind in textual:
        data, what = TEXTUAL[kind](rng, data)
        mutations.append(f"{kind}: {what}")
    return Case(index, name, structural + textual, mutations, data, ctx.own_robot)


# ----------------------------------------------------------------------------- the worker

def _frame_text(frame: traceback.FrameSummary) -> str:
    """``wbqp/stackfile.py:123 (_term)`` for wbqp, ``yaml/constructor.py:…`` for site-packages, else the file name."""
    parts = Path(frame.filename).parts
    if "site-packages" in parts:
        rel = "/".join(parts[parts.index("site-packages") + 1:])
    elif "wbqp" in parts:
        rel = "/".join(parts[len(parts) - 1 - parts[::-1].index("wbqp"):])
    else:
        rel = parts[-1] if parts else frame.filename
    return f"{rel}:{frame.lineno} ({frame.name})"


def _frames(exc: BaseException) -> tuple[str, str, str]:
    """(the last traceback frame in wbqp, the last frame anywhere, that frame's source line)."""
    import wbqp

    pkg = str(Path(wbqp.__file__).resolve().parent)
    frames = traceback.extract_tb(exc.__traceback__)
    inside = [f for f in frames if str(Path(f.filename).resolve()).startswith(pkg)]
    last = frames[-1] if frames else None
    return (_frame_text(inside[-1]) if inside else "-", _frame_text(last) if last else "-",
            (inside[-1].line or "") if inside else "")


def execute(path: str, robot: Any, own_robot: bool) -> dict:
    """Load ``path`` (with ``robot``, or its own robot), build the controller and run 5 ticks: a plain dict outcome."""
    import numpy as np

    import wbqp
    from wbqp.errors import WbqpError

    stage, t0, loaded = "load", time.perf_counter(), None
    try:
        stack = wbqp.load_stack(path, robot=None if own_robot else robot)
        stage, loaded = "controller", time.perf_counter() - t0
        r = stack.robot if own_robot and stack.robot is not None else robot
        ctrl = wbqp.IKController(r, stack)
        stage = "step"
        q = r.home()
        for k in range(TICKS):
            qdot, q = ctrl.step(q)
            if not (np.isfinite(qdot).all() and np.isfinite(q).all()):
                return {"status": "nonfinite", "stage": f"step {k + 1}", "seconds": time.perf_counter() - t0,
                        "load_seconds": loaded}
        return {"status": "ok", "stage": "step", "seconds": time.perf_counter() - t0, "load_seconds": loaded}
    except Exception as exc:  # noqa: BLE001 - every exception is an outcome here
        seconds = time.perf_counter() - t0
        try:
            message = str(exc)
        except Exception as inner:  # noqa: BLE001
            message = f"<str() raised {type(inner).__name__}>"
        wbqp_frame, last_frame, line = _frames(exc)
        names = (path in message) or (str(Path(path).resolve()) in message)
        return {"status": "error", "stage": stage, "seconds": seconds, "load_seconds": loaded,
                "wbqp_error": isinstance(exc, WbqpError),
                "type": f"{type(exc).__module__}.{type(exc).__qualname__}".removeprefix("builtins."),
                "message": message[:2000], "length": len(message), "names_file": names, "wbqp_frame": wbqp_frame,
                "last_frame": last_frame, "line": line.strip()}


class _Count(logging.Handler):
    """Counts wbqp's warnings (a failed level, held configuration) without printing them."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.n = 0

    def emit(self, record: logging.LogRecord) -> None:
        self.n += 1


def _serve(conn: Any, memory: int) -> None:
    """A worker: load CENTAURO once, then run the paths sent to it until it gets None."""
    import resource

    if memory > 0:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    import warnings

    warnings.simplefilter("ignore")
    import wbqp

    counter = _Count()
    logger = logging.getLogger("wbqp")
    logger.addHandler(counter)
    logger.propagate = False
    robot = wbqp.load_robot("centauro")
    conn.send("ready")
    while True:
        job = conn.recv()
        if job is None:
            return
        counter.n = 0
        out = execute(job[0], robot, job[1])
        out["warnings"] = counter.n
        conn.send(out)


class Worker:
    """A worker process with a hard per-case timeout: killed and restarted when it hangs or dies."""

    def __init__(self, hard_timeout: float, memory: int):
        self.hard_timeout, self.memory = hard_timeout, memory
        self.proc: Any = None
        self.conn: Any = None

    def _start(self) -> None:
        ctx = mp.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(child, self.memory), daemon=True)
        self.proc.start()
        child.close()
        if not self.conn.poll(120) or self.conn.recv() != "ready":
            raise RuntimeError("a fuzz worker did not start")

    def run(self, path: Path, own_robot: bool) -> dict:
        """The outcome of one case (``status`` hang or crash when the worker did not answer)."""
        if self.proc is None or not self.proc.is_alive():
            self._start()
        t0 = time.perf_counter()
        self.conn.send((str(path), own_robot))
        try:
            if self.conn.poll(self.hard_timeout):
                return self.conn.recv()
            status = "hang"
        except (EOFError, ConnectionError, OSError):
            status = "crash"
        self.proc.join(0.05)
        code = self.proc.exitcode
        self.stop()
        return {"status": status, "stage": "?", "seconds": time.perf_counter() - t0, "exitcode": code}

    def stop(self) -> None:
        """Kill this worker's process (the one it started)."""
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join(5)
            self.conn.close()
        self.proc = self.conn = None


class WorkerPool:
    """``jobs`` workers lent to threads one at a time."""

    def __init__(self, jobs: int, hard_timeout: float, memory: int = 4 << 30):
        self.free: queue.Queue[Worker] = queue.Queue()
        self.all = [Worker(hard_timeout, memory) for _ in range(jobs)]
        for w in self.all:
            self.free.put(w)

    @contextlib.contextmanager
    def worker(self) -> Iterator[Worker]:
        w = self.free.get()
        try:
            yield w
        finally:
            self.free.put(w)

    def close(self) -> None:
        for w in self.all:
            if w.proc is not None and w.proc.is_alive():
                with contextlib.suppress(OSError, BrokenPipeError):
                    w.conn.send(None)
                w.proc.join(5)
            w.stop()


# ----------------------------------------------------------------------------- outcomes

@dataclass
class Result:
    """The outcome of one case."""

    case: Case
    outcome: str
    stage: str
    seconds: float
    exc_type: str = ""
    message: str = ""
    length: int = 0
    wbqp_frame: str = ""
    last_frame: str = ""
    line: str = ""
    warnings: int = 0
    exitcode: int | None = None
    load_seconds: float | None = None  # of ``seconds``, the load (None: it did not load)
    underlying: str = ""  # the outcome of a slow case had it been fast (ran, clean error)
    saved: str = ""
    reduced: bytes | None = None
    reduced_message: str = ""  # the reproducer's own message (its path and values may differ)

    @property
    def group(self) -> tuple[str, ...]:
        """What makes two failures the same: the class, exception type and last wbqp frame.

        Hangs and crashes (no exception): their mutation kinds; non-finite output: the tick and
        the kinds; slow cases: what they would have been (ran, or the clean error and its frame).
        """
        kinds = "+".join(sorted(set(self.case.kinds)))
        if self.outcome in (HANG, CRASH):
            return (self.outcome, "", kinds)
        if self.outcome == NONFINITE:
            return (self.outcome, self.stage, kinds)
        if self.outcome == SLOW:
            return (self.outcome, self.underlying, self.exc_type, self.wbqp_frame)
        return (self.outcome, self.exc_type, self.wbqp_frame, self.stage if self.outcome == NO_FILE else "")


def classify(case: Case, raw: dict, timeout: float) -> Result:
    """The outcome class of a worker's answer (see the module docstring)."""
    status = raw["status"]
    res = Result(case, "", raw.get("stage", "?"), raw.get("seconds", 0.0), warnings=raw.get("warnings", 0),
                 exitcode=raw.get("exitcode"), load_seconds=raw.get("load_seconds"))
    if status in ("hang", "crash"):
        res.outcome = HANG if status == "hang" else CRASH
        return res
    if status == "nonfinite":
        res.outcome = NONFINITE
        return res
    if status == "error":
        res.exc_type, res.message, res.length = raw["type"], raw["message"], raw["length"]
        res.wbqp_frame, res.last_frame, res.line = raw["wbqp_frame"], raw["last_frame"], raw["line"]
        if not raw["wbqp_error"]:
            res.outcome = GENERIC
        elif not raw["names_file"]:
            res.outcome = NO_FILE
        elif raw["length"] >= LONG_MESSAGE:
            res.outcome = LONG
        else:
            res.outcome = CLEAN
    else:
        res.outcome = RAN
    if res.outcome in GOOD and res.seconds > timeout:
        res.outcome, res.underlying = SLOW, res.outcome
    return res


@dataclass
class Summary:
    """A fuzz run: the counts per outcome and every case that was not ``ran`` or ``clean error``."""

    files: int
    seed: int
    jobs: int
    timeout: float
    hard_timeout: float
    counts: dict[str, int]
    failures: list[Result]
    by_kind: dict[str, Counter]  # mutation kind -> Counter of outcomes
    seconds: list[float]  # load + ticks per case (hangs and crashes excepted)
    warned: int  # cases that ran with wbqp warnings (a failed level, a held configuration)
    wall: float = 0.0
    reduce_wall: float = 0.0
    memory_gb: float = 0.0
    sources: Counter = field(default_factory=Counter)

    @property
    def bad(self) -> int:
        """The number of cases that were neither ``ran`` nor ``clean error``."""
        return sum(n for k, n in self.counts.items() if k not in GOOD)

    def groups(self, outcome: str) -> list[list[Result]]:
        """The failures of one class grouped (:attr:`Result.group`), largest group first, cases in order."""
        by: dict[tuple, list[Result]] = defaultdict(list)
        for r in self.failures:
            if r.outcome == outcome:
                by[r.group].append(r)
        return sorted(by.values(), key=lambda g: (-len(g), g[0].case.index))


# ----------------------------------------------------------------------------- reduction

class _Budget:
    """Tests left and a deadline, shared by the reduction passes of one example."""

    def __init__(self, tests: int, seconds: float):
        self.tests, self.deadline = tests, time.perf_counter() + seconds

    def spend(self) -> bool:
        """Take one test; False when none are left or the time is up."""
        if self.tests <= 0 or time.perf_counter() > self.deadline:
            return False
        self.tests -= 1
        return True


def ddmin(items: list, keeps: Callable[[list], bool], budget: _Budget) -> list:
    """Delta debugging (complements only): drop chunks of ``items`` while ``keeps`` holds, within ``budget``."""
    n = 2
    while len(items) >= 2:
        chunk = math.ceil(len(items) / n)
        for start in range(0, len(items), chunk):
            if not budget.spend():
                return items
            candidate = items[:start] + items[start + chunk:]
            if keeps(candidate):
                items, n = candidate, max(n - 1, 2)
                break
        else:
            if n >= len(items):
                break
            n = min(2 * n, len(items))
    return items


def _units(doc: dict) -> list[tuple]:
    """What a structural reduction may drop: whole tasks (with their references), top-level keys, task fields."""
    tasks = doc.get("tasks") if isinstance(doc.get("tasks"), dict) else {}
    return ([("task", n) for n in tasks] + [("top", k) for k in doc if k != "tasks"]
            + [("field", n, k) for n, d in tasks.items() if isinstance(d, dict) for k in d if k != "type"])


def _without(doc: dict, dropped: list[tuple]) -> dict:
    """``doc`` without the ``dropped`` units (a task leaves ``levels`` and ``constraints`` too, and empty levels go)."""
    out = copy.deepcopy(doc)
    tasks = out.get("tasks") if isinstance(out.get("tasks"), dict) else {}
    gone = set()
    for unit in dropped:
        if unit[0] == "top":
            out.pop(unit[1], None)
        elif unit[0] == "field" and isinstance(tasks.get(unit[1]), dict):
            tasks[unit[1]].pop(unit[2], None)
        elif unit[0] == "task":
            tasks.pop(unit[1], None)
            gone.add(unit[1])

    def keep(v: Any) -> bool:
        return not (isinstance(v, str) and v in gone)

    if isinstance(out.get("levels"), list):
        levels = [[x for x in lvl if keep(x)] if isinstance(lvl, list) else lvl for lvl in out["levels"] if keep(lvl)]
        out["levels"] = [lvl for lvl in levels if lvl != []]
    if isinstance(out.get("constraints"), list):
        out["constraints"] = [x for x in out["constraints"] if keep(x)]
    return out


def _structure(content: bytes) -> dict | None:
    """The file as a plain mapping, if PyYAML's safe loader reads it as one (else no structural reduction)."""
    try:
        doc = yaml.safe_load(content)
    except (yaml.YAMLError, ValueError, RecursionError):
        return None
    return doc if isinstance(doc, dict) else None


def reduce_case(res: Result, worker: Worker, tmp: Path, timeout: float, budget: int = REDUCE_TRIALS,
                seconds: float = REDUCE_SECONDS) -> bytes:
    """A small file that still gives ``res``'s group: delta debugging on the stack's units, then on lines.

    The units (tasks, top-level keys, task fields) are dropped from the parsed file and the rest
    written back compactly; that pass is skipped when the file does not parse, grows when
    rewritten (aliases expanded) or loses its outcome (a textual trigger). The line pass follows.
    """
    spent = _Budget(budget, seconds)
    counter = [0]

    def same(data: bytes) -> bool:
        counter[0] += 1
        path = tmp / f"reduce_{res.case.index}_{counter[0]}.yaml"
        path.write_bytes(data)
        try:
            again = classify(res.case, worker.run(path, res.case.own_robot), timeout)
        finally:
            path.unlink(missing_ok=True)
        return again.group == res.group

    best = res.case.content
    doc = _structure(best)
    if doc is not None:
        def rewrite(dropped: list[tuple]) -> bytes:
            return emit(_without(doc, dropped), compact=True).encode("utf-8", "surrogatepass")

        if len(rewrite([])) <= len(best) and spent.spend() and same(rewrite([])):  # (aliases expand when rewritten)
            units = _units(doc)
            def dropping(cand: list[tuple]) -> list[tuple]:
                keep = set(cand)
                return [u for u in units if u not in keep]

            best = rewrite(dropping(ddmin(units, lambda cand: same(rewrite(dropping(cand))), spent)))
    lines = best.splitlines(keepends=True)
    return b"".join(ddmin(lines, lambda cand: same(b"".join(cand)), spent)) if lines else best


# ----------------------------------------------------------------------------- the run

def run(files: int, seed: int, jobs: int = 1, timeout: float = 2.0, hard_timeout: float = 10.0,
        save: Path | None = None, reduce: bool = True, progress: bool = False, memory_gb: float = 4.0) -> Summary:
    """Generate ``files`` cases from ``seed``, run them on ``jobs`` workers and classify them.

    ``reduce``: shrink one example of each failure group (at most :data:`EXAMPLES` per class)
    to a small reproducer. ``save``: write every failing case (and the reproducers) there.
    ``memory_gb``: each worker's address-space limit (``RLIMIT_AS``; 0: none), so that a case
    that allocates without bound fails in its worker (a ``MemoryError``) instead of on the machine.
    """
    seeds = Seeds.load()
    t0 = time.perf_counter()
    pool = WorkerPool(jobs, hard_timeout, int(memory_gb * (1 << 30)))
    results: list[Result] = []
    lock = threading.Lock()
    with tempfile.TemporaryDirectory(prefix="fuzz_stack_") as tmpdir:
        tmp = Path(tmpdir)

        def one(index: int) -> None:
            case = make_case(seeds, seed, index)
            path = tmp / f"case_{index:05d}.yaml"
            path.write_bytes(case.content)
            with pool.worker() as w:
                res = classify(case, w.run(path, case.own_robot), timeout)
            path.unlink(missing_ok=True)
            with lock:
                results.append(res)
                if progress and len(results) % 500 == 0:
                    log.info("%d/%d cases, %.0f s: %s", len(results), files, time.perf_counter() - t0,
                             dict(Counter(r.outcome for r in results)))

        try:
            with ThreadPoolExecutor(max_workers=jobs) as ex:
                list(ex.map(one, range(files)))
            wall = time.perf_counter() - t0
            results.sort(key=lambda r: r.case.index)
            summary = _summarise(results, files, seed, jobs, timeout, hard_timeout, wall)
            summary.memory_gb = memory_gb
            t1 = time.perf_counter()
            if reduce:
                _reduce_examples(summary, pool, tmp, timeout)
            summary.reduce_wall = time.perf_counter() - t1
        finally:
            pool.close()
    if save is not None:
        save_failures(summary, save)
    return summary


def _summarise(results: list[Result], files: int, seed: int, jobs: int, timeout: float, hard_timeout: float,
               wall: float) -> Summary:
    counts = {c: 0 for c in CLASSES}
    by_kind: dict[str, Counter] = defaultdict(Counter)
    sources: Counter = Counter()
    for r in results:
        counts[r.outcome] += 1
        sources[r.case.seed_file] += 1
        for k in set(r.case.kinds):
            by_kind[k][r.outcome] += 1
    return Summary(files, seed, jobs, timeout, hard_timeout, counts, [r for r in results if r.outcome not in GOOD],
                   dict(by_kind), [r.seconds for r in results if r.outcome not in (HANG, CRASH)],
                   sum(1 for r in results if r.outcome == RAN and r.warnings), wall, sources=sources)


def _reduce_examples(summary: Summary, pool: WorkerPool, tmp: Path, timeout: float) -> None:
    """Reduce the first case of each reported group (classes of :data:`NOT_REDUCED` excepted), on the pool's workers."""
    todo = [g[0] for c in CLASSES if c not in GOOD and c not in NOT_REDUCED for g in summary.groups(c)[:EXAMPLES]]

    def one(res: Result) -> None:
        with pool.worker() as w:
            res.reduced = reduce_case(res, w, tmp, timeout)
            path = tmp / f"reduced_{res.case.index}.yaml"
            path.write_bytes(res.reduced)
            res.reduced_message = w.run(path, res.case.own_robot).get("message", "")
            path.unlink()

    with ThreadPoolExecutor(max_workers=len(pool.all)) as ex:
        list(ex.map(one, todo))


def _slug(text: str, n: int = 60) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-")[:n]


def save_failures(summary: Summary, out: Path) -> None:
    """Write every failing case into ``out/<class>/`` (reduced reproducers as ``*.min.yaml``) and ``out/index.md``."""
    out.mkdir(parents=True, exist_ok=True)
    for c in CLASSES:
        d = out / SLUGS[c]
        if d.is_dir():
            for old in d.glob("*.yaml"):
                old.unlink()
    rows = []
    for r in summary.failures:
        where = _slug(r.wbqp_frame.split(" ")[0].replace("/", ".")) if r.wbqp_frame and r.wbqp_frame != "-" else ""
        parts = [p for p in (_slug(r.exc_type.split(".")[-1], 40), where) if p]
        name = "__".join(parts + [f"case{r.case.index:05d}", _slug("+".join(r.case.kinds), 60)])
        d = out / SLUGS[r.outcome]
        d.mkdir(exist_ok=True)
        (d / f"{name}.yaml").write_bytes(r.case.content)
        r.saved = str(d / f"{name}.yaml")
        if r.reduced is not None:
            (d / f"{name}.min.yaml").write_bytes(r.reduced)
        rows.append([str(r.case.index), r.outcome, r.exc_type or "-", r.wbqp_frame or "-",
                     _cell(r.message or "", 160), f"{r.seconds:.2f}", f"`{SLUGS[r.outcome]}/{name}.yaml`",
                     _cell("; ".join(r.case.mutations), 200)])
    lines = [f"# fuzz_stack failures (seed {summary.seed}, {summary.files} cases)", "",
             *markdown_table(["case", "outcome", "exception", "wbqp frame", "message", "s", "file", "mutations"],
                             rows, "lllllrll")]
    (out / "index.md").write_text("\n".join(lines) + "\n")


# ----------------------------------------------------------------------------- the report

def _cell(text: str, n: int = 200) -> str:
    text = text.replace("\n", "\\n").replace("|", "\\|").replace("`", "'")
    return text if len(text) <= n else text[: n - 12] + f"… ({len(text)} chars)"


def _snippet(data: bytes, max_lines: int = 25) -> str:
    """A file's bytes for a Markdown code block: escaped where not UTF-8 or not printable, long lines cut."""
    text = data.decode("utf-8", "backslashreplace")
    text = "".join(ch if ch in "\n\t" or ch.isprintable() else ch.encode("unicode_escape").decode() for ch in text)
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    shown = [line if len(line) <= MAX_BLOCK else line[: MAX_BLOCK - 20] + f" … ({len(line)} chars)"
             for line in lines[:max_lines]]
    if len(lines) > max_lines:
        shown.append(f"# … {len(lines) - max_lines} more lines")
    return "\n".join(shown).replace("```", "` ` `")


def _example(k: int, group: list[Result]) -> list[str]:
    r = group[0]
    error = f"`{r.exc_type}` at `{r.wbqp_frame}`"
    title = {SLOW: f"would be {r.underlying}" + (f": {error}" if r.exc_type else ""), HANG: r.group[2],
             CRASH: r.group[2], NONFINITE: f"{r.stage}, {r.group[2]}"}.get(r.outcome, error)
    cases = ", ".join(str(g.case.index) for g in group[:8]) + (" …" if len(group) > 8 else "")
    times = sorted(g.seconds for g in group)
    split = f" (load {r.load_seconds:.2f} s)" if r.load_seconds is not None else ""
    out = [f"### {k}. {title} — {len(group)} case{'s' if len(group) > 1 else ''}", "",
           f"- cases: {cases}; stage: {r.stage}; load + ticks {r.seconds:.2f} s{split}"
           + (f", in the group {times[0]:.2f} to {times[-1]:.2f} s" if len(group) > 1 and r.outcome == SLOW else "")
           + (f"; worker exit code {r.exitcode}" if r.outcome == CRASH else "")]
    if r.exc_type:
        out.append(f"- message ({r.length} chars): `{_cell(r.message, 300)}`")
        out.append(f"- last frame: `{r.last_frame}`" + (f"; last wbqp frame `{r.wbqp_frame}`: `{_cell(r.line, 120)}`"
                                                       if r.wbqp_frame != "-" else ""))
    out.append(f"- example: {_cell(r.case.label, 300)}" + (f", saved as `{r.saved}`" if r.saved else ""))
    body, what = ((r.reduced, "reduced by delta debugging") if r.reduced is not None
                  else (r.case.content, "as generated"))
    size = f"{len(body)} bytes, {len(body.splitlines())} lines"
    out += ["", f"Reproducer ({what}, {size}):", "", "```yaml", _snippet(body), "```", ""]
    if r.reduced is not None and r.reduced_message:
        out += [f"Its message: `{_cell(r.reduced_message, 300)}`", ""]
    return out


def report_lines(summary: Summary, command: str) -> list[str]:
    """The Markdown report of a run."""
    info = machine_info()
    n = max(sum(summary.counts.values()), 1)
    secs = sorted(summary.seconds) or [0.0]
    lines = [f"# fuzz_stack — {datetime.date.today().isoformat()}", "",
             f"`{command}`: {summary.files} mutated stack files from the shipped `tasks/*.yaml` (seed {summary.seed}), "
             f"each run in a worker process (jobs {summary.jobs}): `load_stack(file, robot=centauro)` (the file's "
             f"own robot for some `robot:` mutations), then `IKController` and {TICKS} `step` calls from home. Slow: "
             f"load + ticks over {summary.timeout:g} s; hang: killed after {summary.hard_timeout:g} s. Each worker's "
             f"address space is limited to {summary.memory_gb:g} GiB (RLIMIT_AS; 0: no limit). See the module "
             "docstring of `benchmarks/fuzz_stack.py`.", "",
             f"Machine: {info['cpu']}, {info['cores']} cores, Python {info['python']}, wbqp {info['wbqp']}. "
             f"Run: {summary.wall:.0f} s ({summary.files / max(summary.wall, 1e-9):.1f} cases/s), reducing the "
             f"examples {summary.reduce_wall:.0f} s. Load + ticks per case: median {_pct(secs, 50) * 1e3:.1f} ms, "
             f"p99 {_pct(secs, 99) * 1e3:.0f} ms, max {secs[-1]:.2f} s.", "",
             "## Outcomes", "",
             *markdown_table(["outcome", "cases", "share"],
                             [[c, str(summary.counts[c]), f"{summary.counts[c] / n:.1%}"] for c in CLASSES]), "",
             f"{summary.warned} of the `ran` cases logged wbqp warnings (a failed level or a held configuration). "
             "Cases per shipped file: " + ", ".join(f"`{k}` {n}" for k, n in sorted(summary.sources.items())) + ".", "",
             "## Outcomes per mutation kind", "",
             "A case with several mutations counts under each of its kinds.", ""]
    short = {c: c.split(" (")[0].replace("error message >= 500 chars", ">= 500 chars") for c in CLASSES}
    rows = [[k, str(sum(cnt.values()))] + [str(cnt.get(c, 0)) for c in CLASSES]
            for k, cnt in sorted(summary.by_kind.items())]
    lines += markdown_table(["mutation", "cases"] + [short[c] for c in CLASSES], rows) + [""]
    for c in CLASSES:
        if c in GOOD:
            continue
        groups = summary.groups(c)
        lines += [f"## {c}: {summary.counts[c]} cases, {len(groups)} groups", ""]
        if not groups:
            lines += ["None.", ""]
            continue
        for k, group in enumerate(groups[:EXAMPLES], 1):
            lines += _example(k, group)
        if len(groups) > EXAMPLES:
            rest = groups[EXAMPLES:]
            lines += [f"{len(rest)} more groups ({sum(len(g) for g in rest)} cases): "
                      + "; ".join(f"{_cell(' '.join(g[0].group[1:3]), 80)} ×{len(g)}" for g in rest[:20]), ""]
    return lines


def _pct(sorted_values: list[float], p: float) -> float:
    k = min(len(sorted_values) - 1, max(0, math.ceil(p / 100 * len(sorted_values)) - 1))
    return sorted_values[k]


# ----------------------------------------------------------------------------- command line

def show(seed: int, index: int) -> None:
    """Print case ``index`` of run ``seed``: its mutations, then the file."""
    case = make_case(Seeds.load(), seed, index)
    print(f"# {case.label}; own robot: {case.own_robot}")
    print(case.content.decode("utf-8", "backslashreplace"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--files", type=int, default=10_000, help="number of generated stack files")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--timeout", type=float, default=2.0, help="s: load + ticks above this is 'slow'")
    parser.add_argument("--hard-timeout", type=float, default=10.0, help="s: a worker is killed after this")
    parser.add_argument("--save", type=Path, default=None, help="write every failing case into this directory")
    parser.add_argument("--memory-gb", type=float, default=4.0, help="GiB: each worker's RLIMIT_AS (0: none)")
    parser.add_argument("--no-reduce", action="store_true", help="do not reduce the examples")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    parser.add_argument("--show", type=int, default=None, metavar="N", help="print case N and exit")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if args.show is not None:
        show(args.seed, args.show)
        return
    summary = run(args.files, args.seed, args.jobs, args.timeout, args.hard_timeout, args.save,
                  reduce=not args.no_reduce, progress=True, memory_gb=args.memory_gb)
    command = (f"python -m benchmarks.fuzz_stack --files {args.files} --seed {args.seed} --jobs {args.jobs} "
               f"--timeout {args.timeout:g} --hard-timeout {args.hard_timeout:g} --memory-gb {args.memory_gb:g}"
               + (f" --save {args.save}" if args.save else ""))
    write_report(report_lines(summary, command), args.out, "fuzz_stack")


if __name__ == "__main__":
    main()
