"""The fuzzy package's files import one way, and an engine still prints as its file text."""

from __future__ import annotations

import ast
import warnings
from pathlib import Path

from fuzzycoupling.fuzzy import dumps_fis, dumps_fll, loads_fll, paper_engine

FUZZY = Path(__file__).resolve().parents[2] / "src" / "fuzzycoupling" / "fuzzy"
PREFIX = "fuzzycoupling.fuzzy"


def _module_name(path: Path) -> str:
    parts = path.relative_to(FUZZY).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join((PREFIX, *parts))


def _import_graph() -> dict[str, set[str]]:
    """Each module of the package -> the package's modules it imports anywhere in the
    file (module level, inside functions, under ``TYPE_CHECKING``)."""
    files = {_module_name(p): p for p in FUZZY.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 \
                        else package
                    base = f"{anchor}.{base}" if base else anchor
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in files else base
                           for a in node.names]
            found |= {t for t in targets if t in files and t != name}
        graph[name] = found
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                return [*stack[stack.index(m):], m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_no_two_files_import_each_other() -> None:
    cycle = _cycle(_import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_the_engine_does_not_import_its_file_formats() -> None:
    formats = {f"{PREFIX}.{m}" for m in ("fis", "fll", "fcl", "formats")}
    assert not _import_graph()[f"{PREFIX}.engine"] & formats


def test_an_engine_prints_as_fis_text_else_fll_text() -> None:
    engine = paper_engine()
    assert str(engine) == dumps_fis(engine)
    chained = loads_fll("""Engine: chained
InputVariable: x
  range: 0.0 1.0
  term: lo Triangle 0.0 0.0 1.0
OutputVariable: y
  range: 0.0 1.0
  defuzzifier: Centroid
  term: lo Triangle 0.0 0.0 1.0
RuleBlock: rules
  rule: if x is lo then y is lo
  rule: if y is lo then y is lo
""")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert str(chained) == dumps_fll(chained)  # a .fis file cannot hold chained rules
