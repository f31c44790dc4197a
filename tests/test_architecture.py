"""The package's shape: data flows one way, and each package's public names are listed.

Layers (lower never imports higher): ``validate`` (the value checks every constructor
uses) and ``files`` (reading and writing files) under everything; fuzzy and models at
the bottom; coupling on fuzzy; sim composes them; analysis, runtime and experiments
call the simulator; the CLI calls everything.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "fuzzycoupling"

#: what each package may import from fuzzycoupling
_BASE = {"validate", "files"}
ALLOWED = {
    "validate": set(),
    "files": set(),
    "scenarios": _BASE,
    "fuzzy": _BASE,
    "models": _BASE,
    "coupling": _BASE | {"fuzzy"},
    "sim": _BASE | {"scenarios", "fuzzy", "models", "coupling"},
    "analysis": _BASE | {"fuzzy", "models", "coupling", "sim"},
    "runtime": _BASE | {"fuzzy", "models", "coupling", "sim"},
    "experiments": _BASE | {"fuzzy", "models", "coupling", "sim", "analysis"},
    "export": _BASE | {"fuzzy", "models", "coupling", "sim"},
    "studio": _BASE | {"fuzzy", "models", "coupling", "sim", "analysis"},
}
PACKAGES = tuple(ALLOWED)


def _imported_packages(package: str) -> set[str]:
    """The packages of ``fuzzycoupling`` that package ``package``'s modules import."""
    graph = _module_graph()
    found = {target.split(".")[1] for module, targets in graph.items()
             if module.split(".")[1:2] == [package] for target in targets
             if target.count(".") >= 1}
    found.discard(package)
    return found


def test_every_package_has_a_layer() -> None:
    on_disk = {p.name for p in SRC.iterdir() if (p / "__init__.py").is_file()}
    assert on_disk - {"cli"} == set(PACKAGES)


@pytest.mark.parametrize("package", PACKAGES)
def test_no_package_imports_from_above(package: str) -> None:
    extra = _imported_packages(package) - ALLOWED[package]
    assert not extra, f"fuzzycoupling.{package} imports from {sorted(extra)}"


@pytest.mark.parametrize("package", PACKAGES)
def test_all_lists_the_public_names(package: str) -> None:
    mod = importlib.import_module(f"fuzzycoupling.{package}")
    exported = list(mod.__all__)
    assert len(exported) == len(set(exported)), "duplicate names in __all__"
    for name in exported:
        assert hasattr(mod, name), f"fuzzycoupling.{package}.__all__ names missing {name!r}"
    public = {n for n, v in vars(mod).items()
              if not n.startswith("_") and not isinstance(v, type(ast))}
    assert public <= set(exported), (
        f"fuzzycoupling.{package} exposes {sorted(public - set(exported))} "
        "without listing them in __all__")


def _private_imports_across_packages() -> list[str]:
    """``from fuzzycoupling.X._m import ...``, ``from fuzzycoupling.X import _m`` and
    ``import fuzzycoupling.X._m`` written outside package X (cli included)."""
    found = []
    for path in SRC.rglob("*.py"):
        here = path.relative_to(SRC).parts[0]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            for t in targets:
                parts = t.split(".")
                if parts[0] != "fuzzycoupling" or len(parts) < 3 or parts[1] == here:
                    continue
                if any(p.startswith("_") and not p.startswith("__") for p in parts[2:]):
                    found.append(f"{path.relative_to(SRC)}:{node.lineno}: {t}")
    return found


def test_no_private_imports_across_packages() -> None:
    bad = _private_imports_across_packages()
    assert not bad, "private modules imported from another package:\n" + "\n".join(bad)


def test_top_level_all() -> None:
    import fuzzycoupling

    for name in fuzzycoupling.__all__:
        assert hasattr(fuzzycoupling, name)


def _module_graph() -> dict[str, set[str]]:
    """Every module of ``src`` and the modules it imports, wherever the import stands
    (module level, inside a function, under ``TYPE_CHECKING``).  ``from P import n``
    is an edge to the module ``P.n`` when there is one, else to ``P``."""
    modules: dict[str, tuple[Path, bool]] = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        modules[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, (path, is_package) in modules.items():
        package = name if is_package else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([node.module] if node.module else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                           for a in node.names]
            graph[name] |= {t for t in targets if t in modules and t != name}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                group = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    group.append(member)
                    if member == node:
                        break
                if len(group) > 1:
                    groups.append(sorted(group))
    return groups


def test_cycle_finder_finds_a_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert _cycles(graph) == [["a", "b", "c"]]


def test_no_import_cycles() -> None:
    cycles = _cycles(_module_graph())
    assert not cycles, "modules that import each other, directly or around a loop:\n" + \
        "\n".join(" <-> ".join(c) for c in cycles)


def test_no_name_is_exported_by_two_packages() -> None:
    owners: dict[str, list[str]] = {}
    for package in PACKAGES:
        for name in importlib.import_module(f"fuzzycoupling.{package}").__all__:
            owners.setdefault(name, []).append(package)
    twice = {n: p for n, p in owners.items() if len(p) > 1}
    assert not twice, f"names exported by more than one package: {twice}"


def test_the_engine_does_not_import_its_file_formats() -> None:
    """The formats import the engine, never the reverse (they register its text)."""
    formats = {f"fuzzycoupling.fuzzy.{m}" for m in ("fis", "fll", "fcl", "formats")}
    assert not _module_graph()["fuzzycoupling.fuzzy.engine"] & formats


def test_rooms_stay_small() -> None:
    """No module of ``src`` over 800 lines, no function over 80 lines outside the
    simulator's per-scenario loop (inlined by design)."""
    long_modules, long_functions = [], []
    for path in SRC.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        if len(text.splitlines()) > 800:
            long_modules.append(str(path.relative_to(SRC)))
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = (node.end_lineno or node.lineno) - node.lineno + 1
                where = f"{path.relative_to(SRC)}:{node.name}"
                if n > 80 and where != "sim/loop.py:_run_scenario":
                    long_functions.append(f"{where} ({n} lines)")
    assert not long_modules, long_modules
    assert not long_functions, long_functions
