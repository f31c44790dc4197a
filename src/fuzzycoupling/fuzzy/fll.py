"""The FuzzyLite Language (``.fll``): fuzzylite's native format, read and written.

:func:`read_fll` / :func:`loads_fll` give an
:class:`~fuzzycoupling.fuzzy.engine.Engine`; :func:`write_fll` / :func:`dumps_fll`
write one with ``repr``-exact numbers, so a round trip keeps every number.

Mapping
-------
* Sections ``Engine:``, ``InputVariable:``, ``OutputVariable:`` and ``RuleBlock:``
  with their ``key: value`` lines; ``description`` lines are skipped; ``#`` starts
  a comment line.
* Terms by fuzzylite class name, parameters in fuzzylite's order (``Gaussian mean
  sd`` is our ``Gaussian(sigma=sd, mean=mean)``, ``Bell center width slope`` our
  ``Bell(a=width, b=slope, c=center)``).  A trailing height of 1 is accepted;
  other heights and ``Function`` terms are refused.
* The system type follows the outputs' defuzzifiers: integral ones (Centroid,
  Bisector, MeanOfMaximum, SmallestOfMaximum, LargestOfMaximum) make Mamdani
  outputs; WeightedAverage/WeightedSum make Sugeno outputs (constant/linear
  terms) or Tsukamoto ones (monotonic terms); both kinds make a hybrid system.
  The integral resolution (``Centroid 200``) is ``OutputVariable.resolution``.
* The engine has one set of operators, so rule blocks must agree on the
  conjunction, disjunction and implication they set (``none`` sets nothing),
  the Mamdani outputs on their aggregation and defuzzifier; ``activation`` must
  be ``General`` (or ``none``); ``enabled: false`` is refused.
* ``default: nan``, ``lock-previous`` and ``lock-range`` map to the variables'
  fields.  An output variable in an antecedent (chained rules) is refused.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from os import PathLike
from typing import TypedDict, cast

from fuzzycoupling.files import write_text
from fuzzycoupling.fuzzy.engine import AndMethod, Defuzzifier, Engine, OrMethod, SystemType
from fuzzycoupling.fuzzy.fis import FisFormatError, FisWarning, read_system_text
from fuzzycoupling.fuzzy.membership import (
    TERMS,
    Bell,
    Constant,
    DiffSigmoid,
    Discrete,
    Gaussian,
    Gaussian2,
    Linear,
    ProdSigmoid,
    Sigmoid,
    Term,
    param_names,
)
from fuzzycoupling.fuzzy.rule import Rule
from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable

__all__ = ["dumps_fll", "loads_fll", "read_fll", "write_fll"]

TNORM_NAMES = {"min": "Minimum", "prod": "AlgebraicProduct",
               "bounded_difference": "BoundedDifference", "drastic_product": "DrasticProduct",
               "einstein_product": "EinsteinProduct", "hamacher_product": "HamacherProduct",
               "nilpotent_minimum": "NilpotentMinimum"}
SNORM_NAMES = {"max": "Maximum", "probor": "AlgebraicSum", "sum": "UnboundedSum",
               "bounded_sum": "BoundedSum", "normalized_sum": "NormalizedSum",
               "drastic_sum": "DrasticSum", "einstein_sum": "EinsteinSum",
               "hamacher_sum": "HamacherSum", "nilpotent_maximum": "NilpotentMaximum"}
DEFUZZ_NAMES = {"centroid": "Centroid", "bisector": "Bisector", "mom": "MeanOfMaximum",
                "som": "SmallestOfMaximum", "lom": "LargestOfMaximum",
                "wtaver": "WeightedAverage", "wtsum": "WeightedSum"}
_T_OF = {v: k for k, v in TNORM_NAMES.items()}
_S_OF = {v: k for k, v in SNORM_NAMES.items()}
_D_OF = {v: k for k, v in DEFUZZ_NAMES.items()}

# Where fuzzylite differs from our classes: its class name, and its parameter order
# (as our field names); every other term has our class name and MATLAB's order
_FUZZYLITE_NAME: dict[type[Term], str] = {
    Gaussian2: "GaussianProduct", DiffSigmoid: "SigmoidDifference",
    ProdSigmoid: "SigmoidProduct"}
_FUZZYLITE_ORDER: dict[type[Term], tuple[str, ...]] = {
    Gaussian: ("mean", "sigma"),
    Gaussian2: ("mean1", "sigma1", "mean2", "sigma2"),
    Bell: ("c", "a", "b"),
    Sigmoid: ("center", "slope"),
    DiffSigmoid: ("center1", "slope1", "slope2", "center2"),
    ProdSigmoid: ("center1", "slope1", "slope2", "center2"),
}


def _fuzzylite_order(cls: type[Term]) -> tuple[int, ...]:
    """``order[i]``: the fuzzylite position of our parameter ``i``."""
    fl = _FUZZYLITE_ORDER.get(cls, param_names(cls))
    return tuple(fl.index(n) for n in param_names(cls))


# fuzzylite class -> (our class, number of parameters, order): our parameter i is
# fuzzylite's parameter order[i] (Discrete and Linear take any number)
_TERMS: dict[str, tuple[type[Term], int, tuple[int, ...]]] = {
    _FUZZYLITE_NAME.get(cls, cls.__name__): (cls, len(param_names(cls)), _fuzzylite_order(cls))
    for cls in TERMS if param_names(cls)}
_CLASS_OF = {cls: name for name, (cls, _, _) in _TERMS.items()}
_REFUSED = {"Function": "Function terms (expressions) are not supported",
            "Activated": "Activated terms are internal to fuzzylite",
            "Aggregated": "Aggregated terms are internal to fuzzylite"}


def term_from_fuzzylite(cls_name: str, name: str, params: Sequence[float], n_inputs: int) -> Term:
    """Our term for fuzzylite class ``cls_name`` with fuzzylite-ordered ``params``."""
    if cls_name in _REFUSED:
        raise ValueError(f"term {name!r}: {_REFUSED[cls_name]}")
    if cls_name == "Discrete":
        return Discrete(name, tuple(params))
    if cls_name == "Linear":
        return Linear.of_inputs(name, params, n_inputs)
    if cls_name not in _TERMS:
        raise ValueError(f"term {name!r}: unknown term class {cls_name!r}; allowed: "
                         f"{sorted([*_TERMS, 'Discrete', 'Linear'])}")
    cls, n, order = _TERMS[cls_name]
    if len(params) == n + 1 and cls_name != "Constant":
        if params[-1] != 1.0:
            raise ValueError(f"term {name!r}: height {params[-1]!r} is not supported; allowed: "
                             "1 (or no height)")
        params = params[:n]
    if len(params) != n:
        raise ValueError(f"term {name!r}: {cls_name} takes {n} parameters, got {len(params)}")
    ours = [params[order[i]] for i in range(n)]
    return cls(name, *ours)


def term_to_fuzzylite(term: Term) -> tuple[str, tuple[float, ...]]:
    """The fuzzylite class name and fuzzylite-ordered parameters of ``term``."""
    extra = getattr(term, "extra_params", ())
    if extra:
        raise ValueError(f"term {term.name!r} carries unused .fis parameters {extra!r}; "
                         "fuzzylite formats cannot hold them")
    if isinstance(term, Discrete):
        return "Discrete", term.xy
    if isinstance(term, Linear):
        return "Linear", term.coefficients
    for cls in type(term).__mro__:
        if cls in _CLASS_OF:
            name = _CLASS_OF[cls]
            _, n, order = _TERMS[name]
            p = term.params
            return name, tuple(p[order.index(j)] for j in range(n))
    raise ValueError(f"term {term.name!r} ({type(term).__name__}) has no fuzzylite class")


# --------------------------------------------------------------------------- reading
@dataclass
class Block:
    """One section of a fuzzylite-style file: its kind, name, keys, terms and rules."""

    kind: str
    name: str
    line: int
    keys: dict[str, tuple[str, int]] = field(default_factory=dict)
    terms: list[tuple[str, int]] = field(default_factory=list)
    rules: list[tuple[str, int]] = field(default_factory=list)


class _Options(TypedDict, total=False):
    """The engine's operators, as the blocks of a file set them."""

    type: SystemType
    defuzzifier: Defuzzifier
    aggregation: OrMethod
    and_method: AndMethod
    or_method: OrMethod
    implication: AndMethod


_HEAD = re.compile(r"(Engine|InputVariable|OutputVariable|RuleBlock):\s*(.*)")
_KEY = re.compile(r"([a-z-]+):\s*(.*)")


def _num(tok: str, what: str, line: int, path: str | PathLike[str] | None) -> float:
    try:
        v = float(tok)
    except ValueError:
        raise FisFormatError(f"{what}: {tok[:40]!r} is not a number", line, path) from None
    if math.isinf(v) and tok.lower().lstrip("+-") not in ("inf", "infinity"):
        raise FisFormatError(f"{what}: {tok[:40]!r} overflows a float; allowed: finite "
                             "numbers", line, path)
    return v


class FllReader:
    """Builds an engine from FLL text (or from :class:`Block` objects)."""

    def __init__(self, text: str, path: str | PathLike[str] | None) -> None:
        self.text = text
        self.path = path

    def error(self, message: str, line: int | None) -> FisFormatError:
        return FisFormatError(message, line, self.path)

    def blocks(self) -> list[Block]:
        out: list[Block] = []
        for no, raw in enumerate(re.split(r"\r\n|\r|\n", self.text.lstrip("\ufeff")), start=1):
            s = raw.strip()
            if not s or s.startswith("#"):
                continue
            m = _HEAD.fullmatch(s)
            if m:
                out.append(Block(m.group(1), m.group(2).strip(), no))
                continue
            kv = _KEY.fullmatch(s)
            if not kv:
                raise self.error(f"expected 'key: value', got {s[:60]!r}", no)
            if not out:
                raise self.error(f"expected 'Engine: <name>' first, got {s[:60]!r}", no)
            key, value = kv.group(1), kv.group(2).strip()
            b = out[-1]
            if key == "term":
                b.terms.append((value, no))
            elif key == "rule":
                b.rules.append((value, no))
            elif key != "description":
                if key in b.keys:
                    raise self.error(f"duplicate key {key!r} in {b.kind} {b.name!r}", no)
                b.keys[key] = (value, no)
        if not out or out[0].kind != "Engine":
            raise self.error("expected 'Engine: <name>' first", 1)
        return out

    def flag(self, b: Block, key: str) -> bool:
        value, no = b.keys.get(key, ("false" if key != "enabled" else "true", b.line))
        if value not in ("true", "false"):
            raise self.error(f"{key}: expected true or false, got {value!r}", no)
        return value == "true"

    def variable(self, b: Block, n_inputs: int) -> InputVariable:
        allowed = {"enabled", "range", "lock-range"} | (
            {"aggregation", "defuzzifier", "default", "lock-previous", "lock-valid"}
            if b.kind == "OutputVariable" else set())
        for key, (_, no) in b.keys.items():
            if key not in allowed:
                raise self.error(f"unknown key {key!r} in {b.kind}; allowed: {sorted(allowed)}",
                                 no)
        if not self.flag(b, "enabled"):
            raise self.error(f"{b.kind} {b.name!r} is disabled (enabled: false); only enabled "
                             "variables are supported", b.keys["enabled"][1])
        if "range" not in b.keys:
            raise self.error(f"{b.kind} {b.name!r} has no range", b.line)
        rtext, rno = b.keys["range"]
        rng = [_num(t, "range", rno, self.path) for t in rtext.split()]
        if len(rng) != 2:
            raise self.error(f"range: expected 'lo hi', got {rtext!r}", rno)
        terms = []
        for text, no in b.terms:
            words = text.split()
            if len(words) < 2:
                raise self.error(f"term: expected '<name> <Class> <parameters>', got {text!r}",
                                 no)
            params = [_num(t, f"term {words[0]!r}", no, self.path) for t in words[2:]] \
                if words[1] not in ("Function",) else []
            try:
                terms.append(term_from_fuzzylite(words[1], words[0], params, n_inputs))
            except (TypeError, ValueError) as exc:
                raise self.error(str(exc), no) from None
        try:
            if b.kind == "InputVariable":
                return InputVariable(b.name, (rng[0], rng[1]), tuple(terms),
                                     lock_range=self.flag(b, "lock-range"))
            default_text, dno = b.keys.get("default", ("nan", b.line))
            default = _num(default_text, "default", dno, self.path)
            return OutputVariable(b.name, (rng[0], rng[1]), tuple(terms),
                                  lock_range=self.flag(b, "lock-range"), default=default,
                                  lock_previous=self.flag(b, "lock-previous"))
        except (TypeError, ValueError) as exc:
            raise self.error(str(exc), rno) from None

    def engine(self) -> Engine:
        return self.engine_from(self.blocks())

    def engine_from(self, blocks: list[Block]) -> Engine:
        """The engine of parsed blocks (the FCL reader builds them too)."""
        head = blocks[0]
        for key, (_, no) in head.keys.items():
            raise self.error(f"unknown key {key!r} in Engine; allowed: description", no)
        ins = [b for b in blocks if b.kind == "InputVariable"]
        outs_b = [b for b in blocks if b.kind == "OutputVariable"]
        if any(b.kind == "Engine" for b in blocks[1:]):
            raise self.error("a second 'Engine:' line; one engine per file", next(
                b.line for b in blocks[1:] if b.kind == "Engine"))
        inputs = [self.variable(b, len(ins)) for b in ins]
        outputs = [cast(OutputVariable, self.variable(b, len(ins))) for b in outs_b]
        options = self.output_options(outs_b, outputs)
        options.update(self.rule_options([b for b in blocks if b.kind == "RuleBlock"]))
        rules = [self.rule(text, no, inputs, outputs) for b in blocks for text, no in b.rules]
        try:
            return Engine(tuple(inputs), tuple(outputs), tuple(rules), name=head.name or "fis",
                          **options)
        except (TypeError, ValueError) as exc:
            raise self.error(str(exc), head.line) from None

    def rule(self, text: str, no: int, inputs: list[InputVariable],
             outputs: list[OutputVariable]) -> Rule:
        cond = re.split(r"\s+then\s+", text, maxsplit=1)[0]
        if "(" in cond:
            raise self.error(f"rule {text!r}: parentheses are not supported; write one "
                             "connective per rule", no)
        try:
            return Rule.parse(text, inputs, outputs)
        except (KeyError, ValueError) as exc:
            raise self.error(str(exc).strip('"'), no) from None

    def output_options(self, blocks: list[Block], outputs: list[OutputVariable]
                       ) -> _Options:
        mamdani: dict[str, tuple[str, int]] = {}
        weighted: dict[str, tuple[str, int]] = {}
        aggregations: dict[str, tuple[str, int]] = {}
        tsukamoto = False
        for j, (b, var) in enumerate(zip(blocks, list(outputs), strict=True)):
            dtext, dno = b.keys.get("defuzzifier", ("none", b.line))
            words = dtext.split() or ["none"]
            if words[0] not in _D_OF:
                raise self.error(f"defuzzifier: {words[0]!r} is not supported; allowed: "
                                 f"{sorted(_D_OF)}", dno)
            d = _D_OF[words[0]]
            if d in ("wtaver", "wtsum"):
                weighted[d] = (b.name, dno)
                sugeno = all(isinstance(t, Constant | Linear) for t in var.terms)
                tsukamoto = tsukamoto or not sugeno
                if len(words) > 1 and words[1] not in ("TakagiSugeno", "Tsukamoto",
                                                         "Automatic"):
                    raise self.error(f"defuzzifier: type {words[1]!r}; allowed: Automatic, "
                                     "TakagiSugeno, Tsukamoto", dno)
                continue
            mamdani[d] = (b.name, dno)
            if len(words) > 1:
                if not re.fullmatch(r"\d{1,8}", words[1]):
                    raise self.error(f"defuzzifier: resolution {words[1][:20]!r}; allowed: an "
                                     "integer in [1, 10**7]", dno)
                try:
                    outputs[j] = replace(var, resolution=int(words[1]))
                except ValueError as exc:
                    raise self.error(str(exc), dno) from None
            atext, ano = b.keys.get("aggregation", ("none", b.line))
            if atext != "none":
                if atext not in _S_OF:
                    raise self.error(f"aggregation: {atext!r} is not supported; allowed: "
                                     f"{sorted(_S_OF)}", ano)
                aggregations[_S_OF[atext]] = (b.name, ano)
        for what, seen in (("defuzzifier", mamdani), ("aggregation", aggregations),
                           ("weighted defuzzifier", weighted)):
            if len(seen) > 1:
                (n1, _), (n2, l2) = list(seen.values())[:2]
                raise self.error(f"outputs {n1!r} and {n2!r} use different {what}s; this "
                                 f"engine has one {what} for all outputs", l2)
        if mamdani and tsukamoto:
            raise self.error("Tsukamoto and Mamdani outputs in one engine are not supported",
                             blocks[0].line)
        kind: SystemType = "tsukamoto" if tsukamoto else (
            "hybrid" if mamdani and weighted else "mamdani" if mamdani else "sugeno")
        if kind == "hybrid" and "wtsum" in weighted:
            raise self.error("a hybrid engine's Sugeno outputs use WeightedAverage",
                             weighted["wtsum"][1])
        defuzz = next(iter(mamdani)) if mamdani else next(iter(weighted), "wtaver")
        return {"type": kind, "defuzzifier": cast(Defuzzifier, defuzz),
                "aggregation": cast(OrMethod, next(iter(aggregations), "max"))}

    def rule_options(self, blocks: list[Block]) -> _Options:
        chosen: dict[str, tuple[str, str, int]] = {}
        for b in blocks:
            for key, (value, no) in b.keys.items():
                if key == "enabled":
                    if not self.flag(b, key):
                        raise self.error("a disabled rule block is not supported", no)
                    continue
                if key == "activation":
                    if value not in ("General", "none"):
                        raise self.error(f"activation: {value!r} is not supported; allowed: "
                                         "General", no)
                    continue
                if key not in ("conjunction", "disjunction", "implication"):
                    raise self.error(f"unknown key {key!r} in RuleBlock; allowed: enabled, "
                                     "conjunction, disjunction, implication, activation", no)
                if value == "none":
                    continue
                table = _S_OF if key == "disjunction" else _T_OF
                if value not in table:
                    raise self.error(f"{key}: {value!r} is not supported; allowed: "
                                     f"{sorted(table)}", no)
                if key in chosen and chosen[key][0] != table[value]:
                    raise self.error(f"{key}: {value!r} differs from rule block "
                                     f"{chosen[key][1]!r}; this engine has one {key}", no)
                chosen[key] = (table[value], b.name, no)
        out: _Options = {}
        if "conjunction" in chosen:
            out["and_method"] = cast(AndMethod, chosen["conjunction"][0])
        if "disjunction" in chosen:
            out["or_method"] = cast(OrMethod, chosen["disjunction"][0])
        if "implication" in chosen:
            out["implication"] = cast(AndMethod, chosen["implication"][0])
        return out


def loads_fll(text: str, *, path: str | PathLike[str] | None = None) -> Engine:
    """Read a fuzzy system from FuzzyLite Language text.

    Raises :class:`~fuzzycoupling.fuzzy.FisFormatError` naming the line.
    """
    return FllReader(text, path).engine()


def read_fll(path: str | PathLike[str]) -> Engine:
    """Read a fuzzy system from a ``.fll`` file (as
    :func:`~fuzzycoupling.fuzzy.fis.read_system_text` reads it)."""
    return FllReader(read_system_text(path), path).engine()


# --------------------------------------------------------------------------- writing
def _n(x: float) -> str:
    return repr(float(x))


def check_name(what: str, name: str, *, fmt: str = ".fll", pattern: str = r"[^\s#:]+",
               rule: str = "names must be one word without '#' or ':'") -> str:
    """``name`` if a ``fmt`` file can hold it (it matches ``pattern``), else a
    ``ValueError`` naming ``what`` and the ``rule``."""
    if not re.fullmatch(pattern, name):
        raise ValueError(f"{what} {name!r} cannot be written to {fmt}: {rule}")
    return name


def check_rule_terms(engine: Engine) -> None:
    """Refuse what rule text cannot name: a term whose name an earlier term already has."""
    variables = engine.inputs + engine.outputs
    for r, rule in enumerate(engine.rules):
        for var, idx in zip(variables, rule.antecedent + rule.consequent, strict=True):
            if idx and var.term_index(var.terms[abs(idx) - 1].name) != abs(idx) - 1:
                raise ValueError(f"rule {r + 1} refers to term {abs(idx)} of {var.name!r}, "
                                 "whose name an earlier term has; rule text would name the "
                                 "first")


def dumps_fll(engine: Engine) -> str:
    """The ``.fll`` text of ``engine``, with ``repr``-exact numbers."""
    check_rule_terms(engine)
    out = [f"Engine: {check_name('engine name', engine.name)}"]
    for v in engine.inputs:
        out += [f"InputVariable: {check_name('variable name', v.name)}", "  enabled: true",
                f"  range: {_n(v.range[0])} {_n(v.range[1])}",
                f"  lock-range: {'true' if v.lock_range else 'false'}"]
        out += _terms(v)
    for o, v in enumerate(engine.outputs):
        kind = engine.output_kind(o)
        if kind == "mamdani":
            d = DEFUZZ_NAMES[engine.defuzzifier]
            defuzz = d if v.resolution is None else f"{d} {v.resolution}"
            agg = SNORM_NAMES[engine.aggregation]
        else:
            wt = engine.defuzzifier if engine.defuzzifier in ("wtaver", "wtsum") else "wtaver"
            defuzz = f"{DEFUZZ_NAMES[wt]} {'Tsukamoto' if kind == 'tsukamoto' else 'TakagiSugeno'}"
            agg = "none"
        out += [f"OutputVariable: {check_name('variable name', v.name)}", "  enabled: true",
                f"  range: {_n(v.range[0])} {_n(v.range[1])}",
                f"  lock-range: {'true' if v.lock_range else 'false'}",
                f"  aggregation: {agg}", f"  defuzzifier: {defuzz}",
                f"  default: {_n(v.default_value)}",
                f"  lock-previous: {'true' if v.lock_previous else 'false'}"]
        out += _terms(v)
    out += ["RuleBlock: rules", "  enabled: true",
            f"  conjunction: {TNORM_NAMES[engine.and_method]}",
            f"  disjunction: {SNORM_NAMES[engine.or_method]}",
            f"  implication: {TNORM_NAMES[engine.implication]}", "  activation: General"]
    out += [f"  rule: {r.text(engine.inputs, engine.outputs)}" for r in engine.rules]
    return "\n".join(out) + "\n"


def _terms(v: InputVariable) -> list[str]:
    lines = []
    for t in v.terms:
        cls, params = term_to_fuzzylite(t)
        lines.append(f"  term: {check_name('term name', t.name)} {cls} "
                     f"{' '.join(_n(p) for p in params)}")
    return lines


def write_fll(engine: Engine, path: str | PathLike[str]) -> None:
    """Write ``engine`` to ``path`` as a ``.fll`` file (UTF-8, LF line ends), atomically."""
    text = dumps_fll(engine)
    if engine.compat == "matlab":
        warnings.warn("compat='matlab' is an evaluation option; a .fll file does not hold it",
                      FisWarning, stacklevel=2)
    write_text(path, text)
