"""C99 source of a compiled fuzzy system: the exact mode of
:func:`fuzzycoupling.fuzzy.kernel.infer_row`, statement for statement.

The generated evaluator reads the tables of the system's compiled spec
(``engine.spec.fspec`` / ``ispec``, the arrays the numba kernel runs) printed with
round-tripping literals, and follows the kernel's operation order everywhere: the
rule groups, the fired-rule list, the per-term merge of implied sets, the
breakpoints of the output range, the upper envelope of the implied lines, and the
centroid summed outward from 0.  So for the same inputs it computes the same doubles
(IEEE-754 binary64, round to nearest, no contraction: ``-ffp-contract=off``).

Exported: type-1 Mamdani systems whose output sets are triangles or trapezoids,
with ``max`` or ``sum`` aggregation and any defuzzifier (centroid, bisector,
mom/som/lom: all exact on linear pieces) or ``probor`` aggregation with the centroid
or bisector (polynomial pieces, the kernel's Gauss-Legendre rule and nodes); Sugeno
systems (wtaver, wtsum).  Input sets may have any shape (the smooth ones need
``exp``/``pow`` from libm).  Refused, with :class:`ExportError` naming what: smooth
Mamdani output sets (their centroid is adaptive Gauss-Kronrod quadrature in Python),
``probor`` with mom/som/lom (a numerical search of the maxima), and MATLAB mode.
"""

from __future__ import annotations

import string
from dataclasses import dataclass

import numpy as np

from fuzzycoupling.export.ctemplate import fill, paste, sections, template
from fuzzycoupling.export.ctext import c_comment, c_doubles, c_ints
from fuzzycoupling.fuzzy import Engine
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.validate import invalid

__all__ = ["ExportError", "SpecTables", "fis_common_c", "fis_system_c", "spec_tables"]

_KIND_NAMES = {k.TRI: "TRI", k.TRAP: "TRAP", k.GAUSS: "GAUSS", k.GAUSS2: "GAUSS2",
               k.GBELL: "GBELL", k.SIG: "SIG", k.DSIG: "DSIG", k.PSIG: "PSIG",
               k.ZMF: "ZMF", k.SMF: "SMF", k.PIMF: "PIMF", k.CONST: "CONST",
               k.LINEAR: "LINEAR"}
_SMOOTH_NEEDS_LIBM = {k.GAUSS, k.GAUSS2, k.GBELL, k.SIG, k.DSIG, k.PSIG}


class ExportError(ValueError):
    """A system or scenario that the C exporter cannot reproduce exactly."""


@dataclass(frozen=True)
class SpecTables:
    """The tables of a compiled spec (``engine.spec``), cut out by the header offsets
    of :func:`fuzzycoupling.fuzzy.kernel.pack`."""

    n_in: int
    n_out: int
    tmax: int
    pmax: int
    n_rule: int
    kmax: int
    nbp: int
    npiece: int
    and_op: int
    or_op: int
    imp: int
    agg: int
    defuzz: int
    sugeno: bool
    clamp: bool
    matlab: bool
    var: np.ndarray      # (n_var, 3): lo, hi, default
    nterm: np.ndarray    # (n_var,)
    kind: np.ndarray     # (n_var, tmax)
    par: np.ndarray      # (n_var, tmax, pmax)
    rule: np.ndarray     # (n_rule, n_var)
    rule_w: np.ndarray   # (n_rule,)
    rule_or: np.ndarray  # (n_rule,)
    groups: np.ndarray   # (nterm[0] + 2,)
    rlist: np.ndarray    # (n_rule,)
    tcent: np.ndarray    # (n_out, tmax), NaN where none
    ruspini: bool        # the kernel's Ruspini path is on (header H_RUSPINI)
    rusp: np.ndarray     # (n_out, tmax + 1): flag, then each term's partition position
    ruspp: np.ndarray    # (n_out, tmax): each output's sorted peaks

    @property
    def n_var(self) -> int:
        """Inputs plus outputs."""
        return self.n_in + self.n_out


def spec_tables(fspec: np.ndarray, ispec: np.ndarray) -> SpecTables:
    """Cut the tables out of ``(fspec, ispec)`` (``engine.spec``)."""
    h = [int(v) for v in ispec[:k.HEADER]]
    n_in, n_out, nvar, tmax, pmax = (h[k.H_NIN], h[k.H_NOUT], h[k.H_NVAR], h[k.H_TMAX],
                                     h[k.H_PMAX])
    t0 = int(ispec[h[k.H_NTERM]])
    n_rule = int(ispec[h[k.H_RGRP] + t0 + 1])  # the rule groups end at the rule count

    def ints(off: int, n: int) -> np.ndarray:
        return np.asarray(ispec[off:off + n], dtype=np.int64)

    def floats(off: int, n: int) -> np.ndarray:
        return np.asarray(fspec[off:off + n], dtype=np.float64)

    return SpecTables(
        n_in=n_in, n_out=n_out, tmax=tmax, pmax=pmax, n_rule=n_rule, kmax=h[k.H_KMAX],
        nbp=h[k.H_NBP], npiece=k.piece_capacity(h[k.H_NBP], h[k.H_KMAX], h[k.H_AGG]),
        and_op=h[k.H_AND], or_op=h[k.H_OR],
        imp=h[k.H_IMP], agg=h[k.H_AGG], defuzz=h[k.H_DEFUZZ],
        sugeno=h[k.H_TYPE] == k.TYPE_SUGENO, clamp=h[k.H_CLAMP] != 0,
        matlab=h[k.H_MATLAB] != 0,
        var=floats(h[k.H_VAR], 3 * nvar).reshape(nvar, 3),
        nterm=ints(h[k.H_NTERM], nvar),
        kind=ints(h[k.H_KIND], nvar * tmax).reshape(nvar, tmax),
        par=floats(h[k.H_PAR], nvar * tmax * pmax).reshape(nvar, tmax, pmax),
        rule=ints(h[k.H_RULE], n_rule * nvar).reshape(n_rule, nvar),
        rule_w=floats(h[k.H_RULEW], n_rule), rule_or=ints(h[k.H_RULEOR], n_rule),
        groups=ints(h[k.H_RGRP], t0 + 2), rlist=ints(h[k.H_RLIST], n_rule),
        tcent=floats(h[k.H_TCENT], n_out * tmax).reshape(n_out, tmax),
        ruspini=h[k.H_RUSPINI] != 0,
        rusp=ints(h[k.H_RUSP], n_out * (tmax + 1)).reshape(n_out, tmax + 1),
        ruspp=floats(h[k.H_RUSPP], n_out * tmax).reshape(n_out, tmax))


def check_exportable(engine: Engine, tables: SpecTables) -> None:
    """Raise :class:`ExportError` for what the C evaluator does not reproduce."""
    where = f"fuzzy system {engine.name!r}"
    if tables.matlab:
        raise invalid(f"{where}: matlab", True, "False: only the exact mode is exported "
                      "(use engine.with_options(compat=\"exact\"))", ExportError)
    if tables.sugeno:
        return
    if tables.agg == k.AGG_PROBOR and tables.defuzz not in (k.DEF_CENTROID,
                                                            k.DEF_BISECTOR):
        raise invalid(f"{where}: defuzzifier", engine.defuzzifier, "'centroid' or "
                      "'bisector' with aggregation = 'probor' (with any other the maxima of "
                      "its polynomial pieces are searched numerically: not exported)",
                      ExportError)
    for o, var in enumerate(engine.outputs):
        for t, term in enumerate(var.terms):
            if int(tables.kind[tables.n_in + o, t]) not in (k.TRI, k.TRAP):
                raise ExportError(
                    f"{where}: output {var.name!r} set {term.name!r} is {term.mf_type}: "
                    "only piecewise-linear output sets (trimf, trapmf) are exported "
                    "(smooth sets are integrated by adaptive quadrature in Python)")


def needs_libm(tables: SpecTables) -> bool:
    """Whether the evaluator calls libm (exp/pow for smooth input sets, sqrt for the
    bisector)."""
    used = {int(v) for v in tables.kind[:tables.n_in].ravel()}
    return bool(used & _SMOOTH_NEEDS_LIBM) or (
        not tables.sugeno and tables.defuzz == k.DEF_BISECTOR)


def operation_bound(t: SpecTables) -> int:
    """Worst-case iterations of all loops of one evaluation (each iteration a few
    flops): memberships, rules, then per output the merge of implied sets, the
    breakpoints and their insertion sort, the pieces (under max aggregation the
    envelope walk: at most KMAX steps of 2·KMAX each per elementary interval) and
    the defuzzifier (Gauss-Legendre nodes times sets for probor, 200 bisection
    steps for its bisector)."""
    mu = t.n_in * t.tmax
    rules = t.n_rule * t.n_in
    if t.sugeno:
        return mu + rules + t.n_out * t.n_rule * (t.n_in + 1)
    km = t.kmax
    merge = t.n_rule * km
    sort = 6 * km + t.nbp * t.nbp // 2
    if t.agg == k.AGG_MAX:
        pieces = t.nbp * (3 * km + 2 * km * km)
    elif t.agg == k.AGG_SUM:
        pieces = t.nbp * 2 * km
    else:
        pieces = t.nbp
    gl = min(k.MAX_GL, (km + 3) // 2)
    if t.agg == k.AGG_PROBOR:
        defuzz = 2 * t.nbp * gl * km + (200 * gl * km if t.defuzz == k.DEF_BISECTOR else 0)
    else:
        defuzz = 3 * t.npiece
    return mu + rules + t.n_out * (merge + sort + pieces + defuzz)


# --------------------------------------------------------------------------- C text
def fis_common_c(prefix: str, kinds: set[int]) -> str:
    """The helpers every exported system of one file shares, for input shapes
    ``kinds`` (codes of :mod:`fuzzycoupling.fuzzy.kernel`): ``fis_common.c`` with the
    smooth shapes of ``fis_smooth.c`` that are used."""
    smooth = sections("fis_smooth.c")
    functions = ""
    if kinds & {k.SIG, k.DSIG, k.PSIG}:
        functions += smooth["sig"]
    if kinds & {k.ZMF, k.SMF, k.PIMF}:
        functions += smooth["zs"]
    # no smooth shape: the line of the cases stays, empty
    cases = "".join(smooth[_KIND_NAMES[c]] for c in sorted(kinds)
                    if _KIND_NAMES.get(c) in smooth) or "\n"
    return fill(template("fis_common.c"), prefix,
                blocks={"smooth_functions": functions, "smooth_cases": cases})


_OP_NAMES = {
    "and": {k.AND_MIN: "min", k.AND_PROD: "prod"},
    "or": {k.OR_MAX: "max", k.OR_PROBOR: "probor"},
}


def _gl_values(kmax: int) -> dict[str, str]:
    """Gauss-Legendre nodes and weights of the kernel (``GL_X``/``GL_W``, rows 1..n
    for the node counts (nset + 3) / 2 that can occur), for ``fis_gl.c``."""
    n = min(k.MAX_GL, (kmax + 3) // 2)
    return {"GLMAX": str(n), "GLX": _table(np.ascontiguousarray(k.GL_X[:n + 1, :n]), "d"),
            "GLW": _table(np.ascontiguousarray(k.GL_W[:n + 1, :n]), "d")}


def _rows(a: np.ndarray, fmt: str) -> str:
    """Nested initializer of a 2-D or 3-D table."""
    if a.ndim == 1:
        return "{ " + (c_doubles(a) if fmt == "d" else c_ints(a)) + " }"
    return "{ " + ", ".join(_rows(r, fmt) for r in a) + " }"


def _table(a: np.ndarray, fmt: str, comments: list[str] | None = None) -> str:
    lines = []
    for i, row in enumerate(a):
        c = f"  /* {c_comment(comments[i])} */" if comments else ""
        lines.append("    " + _rows(row, fmt) + ("," if i + 1 < len(a) else "") + c)
    return "\n".join(lines)


def _rule_text(engine: Engine) -> list[str]:
    """One comment per rule: ``e is NB and de is not Z -> f is NVB (weight)``."""
    variables = engine.inputs + engine.outputs
    n_in = len(engine.inputs)

    def clause(vi: int, idx: int) -> str:
        v = variables[vi]
        return f"{v.name} is {'not ' if idx < 0 else ''}{v.terms[abs(idx) - 1].name}"

    out = []
    for rule in engine.rules:
        ante = f" {rule.connective} ".join(clause(i, x) for i, x in enumerate(rule.antecedent)
                                           if x)
        cons = ", ".join(clause(n_in + o, x) for o, x in enumerate(rule.consequent) if x)
        out.append(f"{ante or 'always'} -> {cons or 'nothing'}"
                   + ("" if rule.weight == 1.0 else f" (weight {rule.weight!r})"))
    return out


def _describe(engine: Engine) -> list[str]:
    """One comment per variable: name, range and terms."""
    out = []
    for v in engine.inputs + engine.outputs:
        terms = ", ".join(f"{t.name} = {t.mf_type} {list(t.params)}" for t in v.terms)
        out.append(f"{v.name} [{v.range[0]!r}, {v.range[1]!r}]: {terms}")
    return out


def _stores_pieces(t: SpecTables) -> bool:
    """Whether a Mamdani output keeps all its pieces (bisector, maxima, probor)."""
    return t.defuzz != k.DEF_CENTROID or t.agg == k.AGG_PROBOR


def _mamdani_parts(t: SpecTables) -> list[str]:
    """The templates of a Mamdani system after its tables, in order (the kernel's
    stages its defuzzifier needs); the output with its defuzzifier's call."""
    stored = _stores_pieces(t)
    parts = [template("fis_work.c"), template("fis_pieces.c"), template("fis_envelope.c")]
    if stored:
        parts.append(template("fis_stored.c"))
        if t.agg == k.AGG_PROBOR:
            parts.append(template("fis_gl.c"))
        if t.defuzz in (k.DEF_CENTROID, k.DEF_BISECTOR):
            parts.append(template("fis_defuzz.c"))
    else:
        parts.append(template("fis_centroid.c"))
    if t.defuzz == k.DEF_BISECTOR:
        parts.append(template("fis_bisector.c"))
    if t.defuzz in (k.DEF_MOM, k.DEF_SOM, k.DEF_LOM):
        parts.append(template("fis_maxima.c"))
    if t.ruspini:
        parts += [template("fis_ruspini_tables.c"), template("fis_ruspini.c")]
    calls = sections("fis_defuzz_calls.c")
    call = {k.DEF_CENTROID: "centroid_stored" if stored else "centroid",
            k.DEF_BISECTOR: "bisector"}.get(t.defuzz, "maxima")
    parts.append(paste(template("fis_output_mamdani.c"), {
        "ruspini_call": calls["ruspini"] if t.ruspini else "",
        "defuzz_call": calls[call]}))
    return parts


def _table_values(engine: Engine, t: SpecTables, label: str) -> dict[str, str]:
    """The generated values of one system's templates (``${...}``)."""
    rule = t.rule if t.n_rule else np.zeros((1, t.n_var), dtype=np.int64)
    desc = (f"{engine.type}, and = {engine.and_method}, or = {engine.or_method}, "
            f"implication = {engine.implication}, aggregation = {engine.aggregation}, "
            f"defuzzifier = {engine.defuzzifier}, {t.n_rule} rules; {label}")
    numbers = {"N_IN": t.n_in, "N_OUT": t.n_out, "N_VAR": t.n_var, "TMAX": t.tmax,
               "PMAX": t.pmax, "N_RULE": t.n_rule, "RULE_ROWS": max(t.n_rule, 1),
               "KMAX": t.kmax, "NBP": t.nbp, "NPIECE": t.npiece, "T0": int(t.nterm[0]),
               "AND": t.and_op, "OR": t.or_op, "IMP": t.imp, "AGG": t.agg,
               "DEFUZZ": t.defuzz, "CLAMP": int(t.clamp), "OPS": operation_bound(t),
               "STACK": stack_bytes(t)}
    return {
        **{key: str(v) for key, v in numbers.items()},
        "ANDNAME": _OP_NAMES["and"][t.and_op], "ORNAME": _OP_NAMES["or"][t.or_op],
        "IMPNAME": engine.implication, "AGGNAME": engine.aggregation,
        "DEFNAME": engine.defuzzifier,
        "NAME": c_comment(repr(engine.name)), "DESC": c_comment(desc),
        "VAR": _table(t.var, "d", _describe(engine)), "NTERM": c_ints(t.nterm),
        "KIND": _table(t.kind, "i"), "PAR": _table(t.par, "d"),
        "RULE": _table(rule, "i", _rule_text(engine) if t.n_rule else None),
        "RULEW": c_doubles(t.rule_w if t.n_rule else [0.0]),
        "RULEOR": c_ints(t.rule_or if t.n_rule else [0]),
        "GROUP": c_ints(t.groups), "RLIST": c_ints(t.rlist if t.n_rule else [0]),
        "TCENT": _table(np.where(np.isfinite(t.tcent), t.tcent, 0.0), "d"),
        "TCENT_HAS": _table(np.isfinite(t.tcent).astype(np.int64), "i"),
        "RUSP": _table(t.rusp, "i"), "RUSPP": _table(t.ruspp, "d"),
        **_gl_values(t.kmax)}


def fis_system_c(engine: Engine, fspec: np.ndarray, ispec: np.ndarray, prefix: str,
                 system: str, label: str) -> str:
    """C text of one system: its tables and ``static void {prefix}_{system}_infer(const
    double *x, double *y)``.  ``fspec``/``ispec`` are the compiled arrays the kernel
    runs (``engine.spec``, or a coupling's ``engine_arrays``)."""
    t = spec_tables(fspec, ispec)
    check_exportable(engine, t)
    store = f"#define tpl_sys_STORE_PIECES {int(not t.sugeno and _stores_pieces(t))}\n"
    if t.sugeno:
        parts = [template("fis_tables.c"), store, template("fis_work.c"),
                 template("fis_output_sugeno.c")]
    else:
        mamdani = _mamdani_parts(t)
        parts = [template("fis_tables.c"), template("fis_tcent.c"), store, *mamdani]
    parts.append(template("fis_infer.c"))
    text = "".join(parts)
    values = _table_values(engine, t, label)   # for every kind of system: keep its own
    used = set(string.Template(text).get_identifiers())
    return fill(text, prefix, system=system, values={n: v for n, v in values.items() if n in used})


def stack_bytes(t: SpecTables) -> int:
    """Size of the evaluator's scratch struct on the stack (bytes, x86-64 C)."""
    rows = max(t.n_rule, 1)
    stored = not t.sugeno and _stores_pieces(t)
    doubles = t.kmax * 8 + t.nbp + t.n_in * (t.tmax + 1) + rows + 4 * (
        t.npiece if stored else t.kmax)
    return 8 * doubles + 4 * (4 * t.kmax + rows + 1)


def input_kinds(tables: SpecTables) -> set[int]:
    """Shape codes used by the inputs."""
    return {int(v) for v in tables.kind[:tables.n_in].ravel() if v}
