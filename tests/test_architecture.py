"""The import graph of the three packages: no cycles, and the layers of docs/architecture.md.

Imports are read from the source with :mod:`ast`, function-level (lazy) imports included;
imports under ``if TYPE_CHECKING:`` are excluded because they never run.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("jacobidiff", "modfunc", "robid")

#: Layer of every jacobidiff module (docs/architecture.md); a module may import only from its
#: own layer or below. Subpackages are listed by their top name (``cli``, ``gui``).
JACOBIDIFF_LAYERS: dict[str, int] = {
    # 1. numerics
    "_validation": 1, "_convolution": 1, "_extensions": 1, "polynomials": 1, "moments": 1,
    "discretization": 1, "rejection": 1,
    # 2. design objects, filters, streams and their responses
    "designs": 2, "filters": 2, "streaming": 2, "streambank": 2, "edges": 2, "frequency": 2,
    "comparators": 2,
    # 3. analysis
    "cutoff": 3, "bounds": 3, "continuous": 3, "metrics": 3, "testing": 3, "spectra": 3,
    # 4. tuning and the automatic choice
    "tuning": 4, "autodesign": 4, "pareto": 4, "differentiate": 4, "bandwidth": 4, "specs": 4,
    # 5. adapters
    "plotting": 5, "export": 5, "fixedpoint": 5, "chunked": 5, "xarray": 5, "io": 5,
    # 6. front ends
    "cli": 6, "gui": 6, "__main__": 6,
}
#: Packages that may be imported by each package (the one-way dependency of DESIGN.md).
ALLOWED_PACKAGES = {"jacobidiff": {"jacobidiff"}, "modfunc": {"modfunc", "jacobidiff"},
                    "robid": {"robid", "modfunc", "jacobidiff"}}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    found = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            found[_module_name(path)] = path
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _import_nodes(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    found: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.append(node)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _targets(name: str, path: Path, node: ast.Import | ast.ImportFrom,
             modules: dict[str, Path]) -> set[str]:
    """Internal modules an import statement loads (the deepest existing module of each)."""
    if isinstance(node, ast.Import):
        bases = [alias.name for alias in node.names]
        names: list[str] = []
    else:
        if node.level:
            package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
            package = package[:len(package) - (node.level - 1)]
            base = ".".join(package + ([node.module] if node.module else []))
        else:
            base = node.module or ""
        bases = [base]
        names = [alias.name for alias in node.names]
    out = set()
    for base in bases:
        if base.split(".")[0] not in PACKAGES:
            continue
        hits = [f"{base}.{n}" for n in names if f"{base}.{n}" in modules]
        if hits:
            out.update(hits)
            if len(hits) < len(names):
                out.add(base)
        else:
            parts = base.split(".")
            while parts and ".".join(parts) not in modules:
                parts.pop()
            if parts:
                out.add(".".join(parts))
    out.discard(name)
    return out


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        deps: set[str] = set()
        for node in _import_nodes(tree):
            deps |= _targets(name, path, node, modules)
        graph[name] = deps
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def strongconnect(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    import sys

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10_000))
    try:
        for v in sorted(graph):
            if v not in index:
                strongconnect(v)
    finally:
        sys.setrecursionlimit(limit)
    return out


GRAPH = _graph()


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "jacobidiff" or len(parts) == 1:
        return None  # the package facade re-exports every layer
    return JACOBIDIFF_LAYERS.get(parts[1], -1)


def test_the_graph_sees_lazy_imports_but_not_type_checking_ones() -> None:
    source = (
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from .cutoff import cutoff\n"
        "def f():\n    from .bounds import error_bounds\n    from . import plotting\n"
    )
    path = ROOT / "jacobidiff" / "filters.py"
    nodes = _import_nodes(ast.parse(source))
    got = set().union(*(_targets("jacobidiff.filters", path, n, _modules()) for n in nodes))
    assert got == {"jacobidiff.bounds", "jacobidiff.plotting"}
    assert "jacobidiff.filters" in GRAPH["jacobidiff.designs"]


def test_cycle_detection_finds_a_planted_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycles(package: str) -> None:
    cycles = [c for c in _cycles(GRAPH) if c[0].split(".")[0] == package]
    assert not cycles, "import cycles (lazy imports included): " + "; ".join(
        " <-> ".join(c) for c in cycles)


def test_packages_depend_one_way() -> None:
    bad = [(m, d) for m, deps in GRAPH.items() for d in deps
           if d.split(".")[0] not in ALLOWED_PACKAGES[m.split(".")[0]]]
    assert not bad, f"imports against robid -> modfunc -> jacobidiff: {bad}"


def test_every_jacobidiff_module_has_a_layer() -> None:
    missing = sorted(m for m in GRAPH if _layer(m) == -1)
    assert not missing, (f"modules without a layer: {missing}; add them to JACOBIDIFF_LAYERS "
                         "here and to docs/architecture.md")


def test_jacobidiff_lower_layers_never_import_higher_ones() -> None:
    upward = []
    for module, deps in GRAPH.items():
        mine = _layer(module)
        if mine is None or mine < 0:
            continue
        for dep in deps:
            theirs = _layer(dep)
            if theirs is not None and theirs > mine:
                upward.append(f"{module} (layer {mine}) imports {dep} (layer {theirs})")
    assert not upward, "\n".join(upward)
