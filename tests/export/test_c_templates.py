"""The exporters' C checked as C: every kind of export compiled with the flags of
``export c``, each static template (``export/templates``) compiled on its own, and
``gcc -fanalyzer`` over both, which must find nothing.

A static template is compiled with the declarations it uses and does not define
itself: the types, constants, tables and function prototypes of an export that
contains it (prefix ``tpl``, so that its names are the template's own).  Functions
a template defines for the others, or uses from them, are "defined but not used" or
"used but never defined" on their own; those two messages are the only ones allowed.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from functools import cache
from pathlib import Path

import pytest

from fuzzycoupling.export import CExport, export_fis, export_scenario
from fuzzycoupling.export.c import CFLAGS
from fuzzycoupling.export.ctemplate import paste, sections, template, template_names
from fuzzycoupling.fuzzy import Engine, InputVariable, OutputVariable, Rule, paper_engine
from fuzzycoupling.fuzzy.membership import (
    Bell,
    Constant,
    DiffSigmoid,
    Gaussian,
    Gaussian2,
    Linear,
    PiShape,
    ProdSigmoid,
    Sigmoid,
    SShape,
    Trapezoid,
    Triangle,
    ZShape,
)
from fuzzycoupling.sim import load_scenario

GCC = shutil.which("gcc")

#: templates of generated text (tables, headers, the .fis file's frame): checked in
#: the exports only
GENERATED = {"fis_tables.c", "fis_tcent.c", "fis_gl.c", "fis_ruspini_tables.c", "fis.c",
             "fis.h", "scenario.h"}
STATIC = [n for n in template_names() if n not in GENERATED]

#: the blocks a template needs filled to be a whole function (others stay empty)
CHECK_BLOCKS = {
    "fis_common.c": {"smooth_functions": "", "smooth_cases": "\n"},
    "fis_output_mamdani.c": {"ruspini_call": "",
                             "defuzz_call": sections("fis_defuzz_calls.c")["centroid_stored"]},
    **{n: {"latch_fault": sections("coupling_fault.c")["latch_fault"]}
       for n in ("pid_tail.c", "pid_step.c", "fuzzy_step.c", "spring_damper_step.c")},
}

ALLOWED = re.compile(r"used but never defined|defined but not used|"
                     r"declared 'static' but never defined")


def _need_gcc() -> str:
    if GCC is None:
        pytest.skip("gcc not on PATH (the template and analyzer checks need gcc)")
    return GCC


# --------------------------------------------------------------------------- samples
def _tri(name: str, a: float, b: float, c: float) -> Triangle:
    return Triangle(name, a, b, c)


def _mamdani(name: str, aggregation: str, defuzzifier: str, **kw: str) -> Engine:
    x = InputVariable("x", (-1.0, 1.0), (_tri("n", -2.0, -1.0, 0.5), _tri("p", -0.5, 1.0, 2.0)))
    y = InputVariable("y", (-1.0, 1.0), (Trapezoid("lo", -2.0, -1.0, -0.2, 0.4),
                                         _tri("hi", -0.3, 1.0, 2.0)))
    z = OutputVariable("z", (-1.0, 1.0), (_tri("a", -1.0, -0.5, 0.2),
                                          Trapezoid("b", -0.4, 0.0, 0.3, 0.9),
                                          _tri("c", 0.1, 0.6, 1.0)), default=0.25)
    rules = (Rule((1, 1), (1,)), Rule((2, -1), (3,), 0.7), Rule((-1, 2), (2,), 1.0, "or"),
             Rule((0, 2), (-2,)))
    return Engine((x, y), (z,), rules, name=name, aggregation=aggregation,
                  defuzzifier=defuzzifier, **kw)


def _smooth() -> Engine:
    """Every smooth input shape (sig, dsig, psig, z, s, pi, gauss, gauss2, bell)."""
    x = InputVariable("x", (-1.0, 1.0), (
        Gaussian("g", 0.3, 0.0), Gaussian2("g2", 0.2, -0.3, 0.3, 0.2), Bell("b", 0.4, 2.0, 0.5),
        Sigmoid("s", 5.0, 0.0), DiffSigmoid("d", 8.0, -0.5, 8.0, 0.5)))
    y = InputVariable("y", (-1.0, 1.0), (
        ProdSigmoid("p", 6.0, -0.4, -6.0, 0.4), ZShape("z", -0.5, 0.2), SShape("sh", -0.2, 0.6),
        PiShape("pi", -0.8, -0.2, 0.1, 0.7)))
    z = OutputVariable("z", (-1.0, 1.0), (_tri("a", -1.0, -0.5, 0.2), _tri("c", 0.1, 0.6, 1.0)))
    rules = tuple(Rule((i % 5 + 1, i % 4 + 1), (i % 2 + 1,)) for i in range(9))
    return Engine((x, y), (z,), rules, name="smooth")


def _sugeno() -> Engine:
    x = InputVariable("x", (-1.0, 1.0), (_tri("n", -2.0, -1.0, 0.5), Gaussian("p", 0.4, 0.5)))
    out = OutputVariable("y", (-5.0, 5.0), (Constant("c", 1.5), Linear("l", (0.5, -2.0))))
    return Engine((x,), (out,), (Rule((1,), (1,)), Rule((-2,), (2,), 0.5)), name="sugeno",
                  type="sugeno", defuzzifier="wtaver")


@cache
def _fis_samples() -> dict[str, Engine]:
    return {"centroid": _mamdani("centroid", "max", "centroid"),
            "sum_mom": _mamdani("sum_mom", "sum", "mom", implication="prod"),
            "lom": _mamdani("lom", "max", "lom"),
            "probor_centroid": _mamdani("probor_c", "probor", "centroid"),
            "probor_bisector": _mamdani("probor_b", "probor", "bisector", and_method="prod",
                                        or_method="probor"),
            "bisector": _mamdani("bisector", "max", "bisector"),
            "ruspini": paper_engine(0.1), "smooth": _smooth(), "sugeno": _sugeno()}


_SCENARIOS = {"pid": ("paper_exp1_pid", None), "fuzzy": ("paper_exp1_fuzzy", None),
              "adaptive": ("reproduce_exp1_adaptive", None),
              "spring_damper": ("reproduce_exp1_spring_damper", None),
              "none": ("reproduce_exp1_adaptive", "none")}


@cache
def sample(name: str, prefix: str = "fc") -> CExport:
    """The export called ``name`` (a key of the scenario or fuzzy samples)."""
    if name in _SCENARIOS:
        scenario, kind = _SCENARIOS[name]
        sc = load_scenario(scenario)
        if kind is not None:
            sc = sc.with_values(coupling__type=kind)
        return export_scenario(sc, prefix=prefix)
    return export_fis(_fis_samples()[name], prefix=prefix, source=name)


SAMPLES = [*_SCENARIOS, *_fis_samples()]


def _compile(cmd: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=cwd)


# --------------------------------------------------------------------------- exports
@pytest.mark.parametrize("name", SAMPLES)
def test_export_compiles_with_the_export_flags(name: str, tmp_path: Path) -> None:
    cc = shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler (cc) on PATH")
    e = sample(name)
    e.write(tmp_path)
    res = _compile([cc, *CFLAGS.split(), "-c", "fc.c", "-o", "fc.o"], tmp_path)
    assert res.returncode == 0 and not res.stderr, res.stderr


def test_samples_use_every_static_template() -> None:
    """Each static template is in some sample (with prefix ``tpl``), so the exports'
    checks cover it too; the template-only files are the exceptions."""
    texts = "".join(sample(n, "tpl").header + sample(n, "tpl").source for n in SAMPLES)
    for name in STATIC:
        names = _defined(template(name))
        if name in ("fis_smooth.c", "fis_defuzz_calls.c", "coupling_fault.c",
                    "state_fields.h"):
            continue   # sections only: the function around them is there for the check
        assert names and all(n in texts for n in names), (name, names)


# --------------------------------------------------------------------------- templates
_CPP = ('#ifdef __cplusplus\nextern "C" {\n#endif\n', '#ifdef __cplusplus\n}\n#endif\n')


def _item_end(lines: list[str], i: int) -> int:
    """The line after the top-level item starting at line ``i``: braces balanced and
    the line ends in ``;`` or ``}``."""
    depth, j = 0, i
    while j < len(lines):
        code = re.sub(r"/\*.*?\*/", "", lines[j]).rstrip()
        depth += code.count("{") - code.count("}")
        j += 1
        if depth == 0 and code.endswith((";", "}")):
            break
    return j


def _items(text: str) -> list[tuple[str, str, str]]:
    """Top-level items of C text: ``(kind, name, text)`` with kind ``"fn"`` (a
    function definition or declaration), ``"type"`` (a struct typedef) or ``"other"``
    (preprocessor lines, comments, tables, enums, blank lines)."""
    for marker in _CPP:
        text = text.replace(marker, "")
    lines = text.splitlines(keepends=True)
    out: list[tuple[str, str, str]] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("/*"):
            j = i + 1
            while "*/" not in lines[j - 1]:
                j += 1
        elif not line.strip() or line[0].isspace() or line.startswith("#"):
            j = i + 1
        else:
            j = _item_end(lines, i)
        chunk = "".join(lines[i:j])
        i = j
        head = chunk.split("{", 1)[0]
        typedef = re.match(r"typedef struct (\w+)", chunk)
        fn = re.match(r"[^=(/#]*?\b(\w+)\s*\(", head)
        if typedef:
            out.append(("type", typedef.group(1), chunk))
        elif fn and not chunk.startswith(("static const", "enum")):
            out.append(("fn", fn.group(1), chunk))
        else:
            out.append(("other", "", chunk))
    return out


def _defined(text: str) -> set[str]:
    return {name for kind, name, _ in _items(text) if kind != "other"}


def _prototype(chunk: str) -> str:
    """A function's declaration without ``static``/``inline`` (so a template alone
    may use it)."""
    head = chunk.split("{", 1)[0].rstrip() + ";\n" if "{" in chunk else chunk
    return re.sub(r"^static\s+(inline\s+)?", "", head)


#: the samples (prefix ``tpl``) whose declarations a template uses: the first gives
#: everything, the others their functions' prototypes
_HOSTS = {"fis_output_sugeno.c": ("sugeno",), "fis_smooth.c": ("smooth",),
          "fis_ruspini.c": ("ruspini",), "fis_maxima.c": ("sum_mom",),
          "fis_centroid.c": ("centroid",),
          "fis_defuzz_calls.c": ("ruspini", "centroid", "probor_bisector", "sum_mom"),
          "spring_damper_step.c": ("spring_damper",), "pid_step.c": ("pid",),
          "none_step.c": ("none",)}


def _context(name: str, skip: set[str]) -> str:
    """Declarations for template ``name`` from its hosts (prefix ``tpl``) but those
    of the names in ``skip`` (what the template defines): functions as prototypes,
    the rest as it is."""
    hosts = _HOSTS.get(name) or (("probor_bisector",) if name.startswith("fis_") else
                                 ("fuzzy",))
    out: list[str] = []
    seen = set(skip)
    for n, host in enumerate(hosts):
        e = sample(host, "tpl")
        for kind, item, chunk in _items(e.source.replace('#include "tpl.h"\n', e.header)):
            if item in seen or any(re.search(rf"\b{s}\b", chunk) for s in skip
                                   if kind == "fn" and s.endswith("work")):
                continue
            if kind == "fn":
                seen.add(item)
                out.append(_prototype(chunk))
            elif n == 0:
                out.append(chunk)
    return "".join(out)


def _template_unit(name: str, tmp: Path) -> Path:
    """Template ``name`` on its own, after the declarations it uses, as a file."""
    text = paste(template(name), CHECK_BLOCKS.get(name, {})) if name in CHECK_BLOCKS else \
        template(name)
    ctx = "#include <math.h>\n" + _context(name, _defined(text))
    path = tmp / name.replace(".h", "_h.c")
    path.write_text(ctx + "\n/* ---- template " + name + " */\n" + text, encoding="utf-8")
    return path


def _unexpected(stderr: str) -> list[str]:
    """gcc's warnings and errors but the two a template alone must give."""
    return [ln for ln in stderr.splitlines()
            if re.search(r"\b(warning|error):", ln) and not ALLOWED.search(ln)]


@pytest.mark.parametrize("name", STATIC)
def test_static_template_compiles_on_its_own(name: str, tmp_path: Path) -> None:
    gcc = _need_gcc()
    unit = _template_unit(name, tmp_path)
    flags = [f for f in CFLAGS.split() if f != "-Werror"]
    res = _compile([gcc, *flags, "-fsyntax-only", str(unit)], tmp_path)
    assert res.returncode == 0 and not _unexpected(res.stderr), res.stderr


# --------------------------------------------------------------------------- -fanalyzer
def _analyze(path: Path, tmp: Path) -> list[str]:
    """The analyzer's findings in ``path``, compiled with the export flags but
    unoptimized: at -O2 gcc 12 folds away the paths the analyzer would follow (a
    double free goes unreported)."""
    gcc = _need_gcc()
    flags = [f for f in CFLAGS.split() if f not in ("-Werror", "-O2")]
    res = _compile([gcc, *flags, "-fanalyzer", "-c", str(path), "-o", str(tmp / "a.o")], tmp)
    assert res.returncode == 0, res.stderr
    return [ln for ln in res.stderr.splitlines() if re.search(r"\b(warning|error):", ln)]


@pytest.mark.parametrize("name", SAMPLES)
def test_analyzer_finds_nothing_in_the_exports(name: str, tmp_path: Path) -> None:
    e = sample(name)
    e.write(tmp_path)
    assert _analyze(tmp_path / "fc.c", tmp_path) == []


@pytest.mark.parametrize("name", STATIC)
def test_analyzer_finds_nothing_in_the_static_templates(name: str, tmp_path: Path) -> None:
    found = _analyze(_template_unit(name, tmp_path), tmp_path)
    assert [ln for ln in found if not ALLOWED.search(ln)] == []


def test_analyzer_reports_a_defect(tmp_path: Path) -> None:
    """The check above can fail: with these flags gcc reports a double free."""
    bad = tmp_path / "bad.c"
    bad.write_text("#include <stdlib.h>\nvoid bad(void)\n{\n    int *p = malloc(4);\n"
                   "    free(p);\n    free(p);\n}\n", encoding="utf-8")
    assert any("double-free" in ln for ln in _analyze(bad, tmp_path))
