"""The benchmarks' import graph, checked from the source: no cycle, and every import one the source shows.

The benchmark scripts import each other by file name (``from bench_common import say``: a script's folder is
the first entry of ``sys.path``). Every import counts, also one inside a function, as in
``tests/test_layers.py``, whose cycle search this uses. An import the AST does not show (``__import__``,
``importlib.import_module``) or a module put into ``sys.modules`` by hand would hide an edge or a cycle, so
neither is allowed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from .test_layers import cycles

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def scripts() -> dict[str, Path]:
    return {p.stem: p for p in sorted(BENCHMARKS.glob("*.py"))}


def edges(sources: dict[str, str]) -> dict[str, set[str]]:
    """benchmark module -> the benchmark modules it imports."""
    graph: dict[str, set[str]] = {m: set() for m in sources}
    for m, text in sources.items():
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                names = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names = [node.module.split(".")[0]]
            else:
                continue
            graph[m] |= {n for n in names if n in sources and n != m}
    return graph


def hidden_imports(sources: dict[str, str]) -> list[str]:
    """Imports or module bindings the AST graph cannot see: ``__import__``, ``import_module``, ``sys.modules``
    (but for ``sys.modules[__name__]``, a script passing itself to ``bench_common.case_main``: a read)."""
    bad = set()
    for m, text in sources.items():
        tree = ast.parse(text)
        own = {
            id(node.value)
            for node in ast.walk(tree)
            if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Name) and node.slice.id == "__name__"
        }
        for node in ast.walk(tree):
            if isinstance(node, ast.Name) and node.id == "__import__":
                bad.add(f"{m}: __import__")
            elif isinstance(node, ast.Attribute) and node.attr == "import_module":
                bad.add(f"{m}: import_module")
            elif isinstance(node, ast.Attribute) and node.attr == "modules" and id(node) not in own:
                bad.add(f"{m}: sys.modules")
    return sorted(bad)


SOURCES = {m: p.read_text() for m, p in scripts().items()}


def test_the_benchmarks_import_no_cycle():
    assert cycles(edges(SOURCES)) == []


def test_every_benchmark_import_is_visible_in_the_source():
    assert hidden_imports(SOURCES) == []


def test_the_runner_reaches_every_case_through_plain_imports():
    graph = edges(SOURCES)
    cases = {"swing_baselines", "n_scaling", "model_generation", "batch_throughput", "peak_memory", "targets"}
    assert cases | {"time_to_accuracy"} <= graph["bench"]
    assert all("bench" not in graph[m] for m in graph)  # nothing imports the runner back


@pytest.mark.parametrize(
    "sources, cyclic, hidden",
    [
        ({"a": "import b", "b": "def f():\n    from a import x\n"}, 1, 0),  # a lazy import closes a cycle
        ({"a": "import b", "b": "import numpy"}, 0, 0),
        ({"a": "import sys\nsys.modules.setdefault('b', sys.modules['a'])", "b": ""}, 0, 1),
        ({"a": "m = __import__('b')", "b": ""}, 0, 1),
        ({"a": "import sys\nmain(sys.modules[__name__])", "b": ""}, 0, 0),
    ],
)
def test_the_checks_catch_what_they_are_for(sources, cyclic, hidden):
    assert len(cycles(edges(sources))) == cyclic and len(hidden_imports(sources)) == hidden


def top_level_names(text: str) -> set[str]:
    names = set()
    for node in ast.parse(text).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names |= {t.id for t in targets if isinstance(t, ast.Name)}
    return names


def runner_cases() -> dict[str, str]:
    """The runner's CASES: case number -> module name, read from bench.py."""
    for node in ast.parse(SOURCES["bench"]).body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "CASES":
            return {k.value: v.id for k, v in zip(node.value.keys, node.value.values)}
    raise AssertionError("bench.py has no CASES")


def child_tasks(text: str) -> set[str]:
    """The keys of a module's CHILDREN dict (the tasks ``--child TASK`` runs)."""
    for node in ast.parse(text).body:
        if isinstance(node, (ast.Assign, ast.AnnAssign)) and isinstance(node.value, ast.Dict):
            target = node.target if isinstance(node, ast.AnnAssign) else node.targets[0]
            if getattr(target, "id", "") == "CHILDREN":
                return {k.value for k in node.value.keys}
    return set()


def test_every_case_has_the_runners_interface():
    """What bench.py and bench_common.case_main call: add_arguments, run, report, CHILDREN, and the main guard."""
    cases = runner_cases()
    assert sorted(cases, key=int) == [str(k) for k in range(1, 8)]
    for module in cases.values():
        text = SOURCES[module]
        assert {"add_arguments", "run", "report", "CHILDREN"} <= top_level_names(text), module
        assert "case_main(sys.modules[__name__]" in text, module


def test_every_fresh_process_names_a_task_its_module_has():
    """run_child("module", "task", ...) in any benchmark: module.CHILDREN has "task" (else the child exits with
    a KeyError only when the hour-long run reaches it)."""
    calls = []
    for m, text in SOURCES.items():
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "run_child":
                calls.append((m, node.args[0].value, node.args[1].value))
    assert {(c, t) for _, c, t in calls} >= {("n_scaling", "prepare"), ("batch_throughput", "batch")}
    for m, case, task in calls:
        assert task in child_tasks(SOURCES[case]), f"{m}: run_child({case!r}, {task!r})"
