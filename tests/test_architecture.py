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
    "fuzzy": _BASE,
    "models": _BASE,
    "coupling": _BASE | {"fuzzy"},
    "sim": _BASE | {"fuzzy", "models", "coupling"},
    "analysis": _BASE | {"fuzzy", "models", "coupling", "sim"},
    "runtime": _BASE | {"fuzzy", "models", "coupling", "sim"},
    "experiments": _BASE | {"fuzzy", "models", "coupling", "sim", "analysis"},
    "export": _BASE | {"fuzzy", "models", "coupling", "sim"},
    "studio": _BASE | {"fuzzy", "models", "coupling", "sim", "analysis"},
}
PACKAGES = tuple(ALLOWED)


def _imported_packages(package: str) -> set[str]:
    found: set[str] = set()
    for path in (SRC / package).rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                parts = name.split(".")
                if parts[0] == "fuzzycoupling" and len(parts) > 1:
                    found.add(parts[1])
    found.discard(package)
    return found


def test_every_package_has_a_layer() -> None:
    on_disk = {p.name for p in SRC.iterdir() if (p / "__init__.py").is_file()}
    assert on_disk - {"scenarios", "cli"} == set(PACKAGES)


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
