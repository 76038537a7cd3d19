"""The runtime's layering, checked from the source: no upward import, no cycle, no private name across modules.

Layers, bottom first (a module may import its own layer and those below):

    settings, errors, interrupts < config < io < core < analysis < simulation, study, optimization, sweeps < cli

``cableswing.generated`` (the conventions of the generated folder) is below
them all; ``cableswing.modeling`` (SymPy) may import only itself and
``generated``, and nothing in the runtime imports it. The package's own
``__init__`` (the public API, loaded lazily) is the top and is not checked.

Every import counts, also one inside a function: a lazy import hides a
cycle from Python, not from this test. import-linter's layers contract does
the upward check but not a cycle inside one layer, hence this test of our own.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = {
    "cableswing": ROOT / "runtime",
    "cableswing.modeling": ROOT / "modeling",
    "cableswing.generated": ROOT / "generated",
}
LAYERS = [
    ("cableswing.generated",),
    ("cableswing.settings", "cableswing.errors", "cableswing.interrupts"),
    ("cableswing.config",),
    ("cableswing.io",),
    ("cableswing.core",),
    ("cableswing.analysis",),
    ("cableswing.simulation", "cableswing.study", "cableswing.optimization", "cableswing.sweeps"),
    ("cableswing.cli", "cableswing.cli_text", "cableswing.cli_prefetch", "cableswing.__main__"),
]


def modules() -> dict[str, Path]:
    out = {}
    for pkg, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            rel = path.relative_to(folder).with_suffix("").parts
            if "generated" in pkg and len(rel) > 1:
                continue
            name = ".".join((pkg, *rel[:-1])) if rel[-1] == "__init__" else ".".join((pkg, *rel))
            if pkg == "cableswing" and rel[0] in ("modeling", "generated"):
                continue
            out[name] = path
    return out


def imports(name: str, path: Path) -> list[tuple[str, list[str]]]:
    """(imported module, names taken from it) for every import statement of a module."""
    is_pkg = path.name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            parent = base[: len(base) - node.level + 1] if node.level else []
            target = ".".join([*parent, *([node.module] if node.module else [])])
            out.append((target, [a.name for a in node.names]))
    return out


def edges(mods: dict[str, Path]) -> dict[str, set[str]]:
    """module -> the project modules it imports (``from pkg import mod`` counts as importing pkg.mod)."""
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, path in mods.items():
        for target, names in imports(m, path):
            for t in [target, *(f"{target}.{n}" for n in names)]:
                if t in mods and t != m:
                    graph[m].add(t)
    return graph


def rank(module: str) -> int | None:
    for k, group in enumerate(LAYERS):
        if any(module == g or module.startswith(g + ".") for g in group):
            return k
    return None


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    bad = []
    for m, targets in graph.items():
        for t in targets:
            if m.startswith("cableswing.modeling"):
                ok = t.startswith(("cableswing.modeling", "cableswing.generated"))
            elif t.startswith("cableswing.modeling"):
                ok = False
            else:
                ok = rank(m) is None or (rank(t) is not None and rank(t) <= rank(m))
            if not ok:
                bad.append(f"{m} imports {t}")
    return sorted(bad)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def private_imports(mods: dict[str, Path]) -> list[str]:
    bad = []
    for m, path in mods.items():
        for target, names in imports(m, path):
            if target in mods and target != m:
                bad += [f"{m} imports {target}.{n}" for n in names if n.startswith("_") and n != "__version__"]
    return sorted(bad)


CHECKED = {m: p for m, p in modules().items() if m != "cableswing"}


def test_every_runtime_module_has_a_layer():
    assert [m for m in CHECKED if not m.startswith("cableswing.modeling") and rank(m) is None] == []


def test_no_upward_import():
    assert upward_imports(edges(CHECKED)) == []


def test_no_import_cycle():
    assert cycles(edges(CHECKED)) == []


def test_no_private_name_crosses_a_module():
    assert private_imports(CHECKED) == []


@pytest.mark.parametrize(
    "graph, upward, cyclic",
    [
        ({"cableswing.core.a": {"cableswing.analysis.b"}, "cableswing.analysis.b": set()}, 1, 0),
        ({"cableswing.core.a": {"cableswing.core.b"}, "cableswing.core.b": {"cableswing.core.a"}}, 0, 1),
        ({"cableswing.config.x": {"cableswing.modeling.rig"}, "cableswing.modeling.rig": set()}, 1, 0),
        ({"cableswing.modeling.rig": {"cableswing.core.model"}, "cableswing.core.model": set()}, 1, 0),
        ({"cableswing.cli": {"cableswing.core.a"}, "cableswing.core.a": set()}, 0, 0),
    ],
)
def test_the_checks_catch_what_they_are_for(graph, upward, cyclic):
    assert len(upward_imports(graph)) == upward and len(cycles(graph)) == cyclic
