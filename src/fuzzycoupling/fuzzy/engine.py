"""Fuzzy inference systems: variables, rules and the :class:`Engine`.

The vocabulary is fuzzylite's (``Engine``, ``InputVariable``, ``OutputVariable``,
``Term``, ``Rule``) and the semantics are MATLAB's Fuzzy Logic Toolbox (type-1
Mamdani and Sugeno).  Two evaluation modes exist:

* **exact** (default): inputs outside their range are clamped to it (or refused,
  with ``on_out_of_range="error"``); NaN or inf inputs raise :class:`ValueError`
  naming the input; Mamdani outputs are defuzzified exactly over the output
  range (see :mod:`fuzzycoupling.fuzzy.kernel`); when no rule fires, an output
  takes its declared ``default``.
* **matlab** (``matlab=True``): reproduces ``evalfis``: Mamdani defuzzification
  over ``num_samples`` (101) points of the output range; a NaN input, or no rule
  firing, gives the middle of each output range; inputs are not clamped.

Evaluation accepts scalars or arrays (broadcast against each other); a scalar
call returns a Python ``float`` (or a tuple of floats for several outputs) and
gives bit-for-bit the same numbers as the same point inside a batch.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.fuzzy.membership import Constant, Linear, Term
from fuzzycoupling.validate import check_real, invalid

__all__ = [
    "Engine",
    "InputVariable",
    "OutputVariable",
    "Rule",
    "rule_table",
]

TNORMS = ("min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum")
SNORMS = ("max", "probor", "sum", "bounded_sum", "normalized_sum", "drastic_sum", "einstein_sum",
          "hamacher_sum", "nilpotent_maximum")
HEDGES = ("not", "very", "somewhat", "extremely", "seldom", "any")
AndMethod = Literal["min", "prod", "bounded_difference", "drastic_product", "einstein_product",
                    "hamacher_product", "nilpotent_minimum"]
OrMethod = Literal["max", "probor", "sum", "bounded_sum", "normalized_sum", "drastic_sum",
                   "einstein_sum", "hamacher_sum", "nilpotent_maximum"]
ImpMethod = AndMethod
AggMethod = OrMethod
Defuzzifier = Literal["centroid", "bisector", "mom", "som", "lom", "wtaver", "wtsum"]
SystemType = Literal["mamdani", "sugeno", "tsukamoto", "hybrid"]
Compat = Literal["exact", "matlab", "fuzzylite"]

# what the compiled kernel implements; everything else takes the general path
_AND = {"min": k.AND_MIN, "prod": k.AND_PROD}
_OR = {"max": k.OR_MAX, "probor": k.OR_PROBOR}
_IMP = {"min": k.IMP_MIN, "prod": k.IMP_PROD}
_AGG = {"max": k.AGG_MAX, "sum": k.AGG_SUM, "probor": k.AGG_PROBOR}
_DEFUZZ = {
    "centroid": k.DEF_CENTROID, "bisector": k.DEF_BISECTOR, "mom": k.DEF_MOM,
    "som": k.DEF_SOM, "lom": k.DEF_LOM, "wtaver": k.DEF_WTAVER, "wtsum": k.DEF_WTSUM,
}
_TYPES = {"mamdani": k.TYPE_MAMDANI, "sugeno": k.TYPE_SUGENO}
_ALL_TYPES = ("mamdani", "sugeno", "tsukamoto", "hybrid")
MAX_MAGNITUDE = 1e150
_NUMBER_TYPES = frozenset({float, int})
_FLOAT_TYPE = frozenset({float})
_TSUKAMOTO = ("rampmf", "sigmf", "smf", "zmf", "concavemf")
"""Largest magnitude of a range end or a parameter: centroid moments square it."""


def _choice(field_name: str, value: object, allowed: Mapping[str, int] | Sequence[str]) -> None:
    if value not in allowed:
        raise invalid(field_name, value, f"one of {sorted(allowed)}")


def _check_range(owner: str, rng: tuple[float, float], degenerate: bool = False
                 ) -> tuple[float, float]:
    try:
        lo, hi = (float(rng[0]), float(rng[1]))
    except (TypeError, ValueError, IndexError):
        raise invalid(f"{owner}.range", rng, "a pair (lo, hi) of numbers") from None
    ok = lo <= hi if degenerate else lo < hi
    if not (math.isfinite(lo) and math.isfinite(hi)) or not ok:
        rel = "<=" if degenerate else "<"
        raise invalid(f"{owner}.range", rng, f"finite, with lo {rel} hi")
    if max(abs(lo), abs(hi)) > MAX_MAGNITUDE:
        raise invalid(f"{owner}.range", rng, f"within [-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] "
                      "at both ends (beyond, the centroid's moments overflow)")
    return lo, hi


def _duplicates(names: Sequence[str]) -> list[str]:
    return sorted(n for n, c in Counter(names).items() if c > 1)


def _check_terms(owner: str, terms: Sequence[Term]) -> tuple[Term, ...]:
    terms = tuple(terms)
    for t in terms:
        if not isinstance(t, Term):
            raise invalid(f"{owner}.terms", t, "Term objects", TypeError)
        for p in t.params:
            if abs(p) > MAX_MAGNITUDE and not math.isinf(p):
                raise invalid(f"{owner} term {t.name!r} parameter", p,
                              f"within [-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] (beyond, its "
                              "arithmetic overflows)")
    # duplicate term names are allowed, as in MATLAB (rules index terms); a rule's
    # text names the first term of that name, as in fuzzylite
    return terms


@dataclass(frozen=True)
class InputVariable:
    """An input with a range ``(lo, hi)`` and named terms.

    Term names may repeat (MATLAB files do this); rule text then names the first.
    ``lock_range`` (fuzzylite) clamps the input to its range in fuzzylite mode; the
    exact mode always clamps (or refuses, see ``Engine.on_out_of_range``).
    """

    name: str
    range: tuple[float, float]
    terms: tuple[Term, ...] = ()
    lock_range: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise invalid("InputVariable.name", self.name, "a non-empty string")
        owner = f"InputVariable {self.name!r}"
        object.__setattr__(self, "range", _check_range(owner, self.range))
        object.__setattr__(self, "terms", _check_terms(owner, self.terms))
        for t in self.terms:
            if isinstance(t, Constant | Linear):
                raise invalid(f"{owner} term {t.name!r}", t.mf_type, "a membership function "
                              "(constant and linear are Sugeno output terms)", TypeError)

    def term_index(self, name: str) -> int:
        """0-based index of the term called ``name``."""
        index = self.__dict__.get("_term_index")
        if index is None:
            index = {}
            for i, t in enumerate(self.terms):
                index.setdefault(t.name, i)
            object.__setattr__(self, "_term_index", index)
        if name in index:
            return int(index[name])
        raise KeyError(f"variable {self.name!r} term = {name!r}: must be one of "
                       f"{[t.name for t in self.terms]}")


@dataclass(frozen=True)
class OutputVariable(InputVariable):
    """An output with a range, named terms and the value it takes when no rule fires.

    ``default=None`` means the middle of the range; ``default=nan`` (fuzzylite's
    ``default: nan``) returns NaN when no rule fires.  ``lock_range`` clamps the
    output to its range; ``lock_previous`` (fuzzylite mode only) repeats the
    previous row's value when no rule fires; ``resolution`` is the number of
    samples of fuzzylite's integral defuzzifiers (``None``: fuzzylite's default,
    1000).  A Sugeno output (constant/linear
    terms only) may have a degenerate range ``lo == hi``: it is unused.
    """

    default: float | None = None
    lock_previous: bool = False
    resolution: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise invalid("OutputVariable.name", self.name, "a non-empty string")
        owner = f"OutputVariable {self.name!r}"
        terms = _check_terms(owner, self.terms)
        sugeno = bool(terms) and all(isinstance(t, Constant | Linear) for t in terms)
        object.__setattr__(self, "range", _check_range(owner, self.range, degenerate=sugeno))
        object.__setattr__(self, "terms", terms)
        if self.default is not None:
            d = float(self.default)
            if math.isinf(d) or (d == d and abs(d) > MAX_MAGNITUDE):
                raise invalid(f"{owner}.default", self.default,
                              f"finite with |default| <= {MAX_MAGNITUDE:g}, or nan")
            object.__setattr__(self, "default", d)
        if self.resolution is not None and (
                not isinstance(self.resolution, int) or not 1 <= self.resolution <= 10**7):
            raise invalid(f"{owner}.resolution", self.resolution,
                          "None or an integer in [1, 10**7]")

    @property
    def default_value(self) -> float:
        """The no-rule-fired value (the declared default, else the middle of the range)."""
        if self.default is None:
            return 0.5 * (self.range[0] + self.range[1])
        return self.default


@dataclass(frozen=True)
class Rule:
    """One rule in MATLAB's index form, with fuzzylite's hedges.

    ``antecedent[i]`` is the 1-based term index of input ``i``, 0 for "don't care",
    and negative for NOT; ``consequent[o]`` likewise for output ``o`` (0 = this rule
    does not drive that output; negative = the complement of the output term, as in
    MATLAB).  ``connective`` is ``"and"`` or ``"or"``, and the firing strength is
    multiplied by ``weight`` (0 <= weight <= 1).  A rule with a single condition
    is stored with ``"and"``: both connectives give that condition's degree.

    ``hedges`` is empty or holds one tuple per input then per output: the hedges
    written between ``is`` and the term, outermost first (an antecedent's leading
    ``not`` is the sign of its index instead).  On an input they modify the
    membership degree; on an output they modify the rule's activation degree, as in
    fuzzylite.  ``("any",)`` on an input with index 0 is fuzzylite's ``x is any``:
    degree 1, which counts in an OR rule.

    ``chained`` holds antecedent clauses on outputs, ``(output, signed term index,
    hedges)``: fuzzylite's chained rules, whose degree is the activation that the
    earlier rules gave that output term (aggregated by the engine's aggregation).
    """

    antecedent: tuple[int, ...]
    consequent: tuple[int, ...]
    weight: float = 1.0
    connective: Literal["and", "or"] = "and"
    hedges: tuple[tuple[str, ...], ...] = ()
    chained: tuple[tuple[int, int, tuple[str, ...]], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "antecedent", tuple(int(i) for i in self.antecedent))
        object.__setattr__(self, "consequent", tuple(int(i) for i in self.consequent))
        w = check_real("Rule.weight", self.weight, nonnegative=True)  # 10**400 too
        if not w <= 1.0:
            raise invalid("Rule.weight", self.weight, "in [0, 1]")
        object.__setattr__(self, "weight", w)
        if self.connective not in ("and", "or"):
            raise invalid("Rule.connective", self.connective, "'and' or 'or'")
        hedges = tuple(tuple(h) for h in self.hedges)
        n = len(self.antecedent) + len(self.consequent)
        if hedges and len(hedges) != n:
            raise invalid("Rule.hedges", hedges,
                          f"empty or {n} tuples (one per input and output)")
        for hs in hedges:
            for h in hs:
                if h not in HEDGES:
                    raise invalid("Rule.hedges entry", h, f"one of {list(HEDGES)}")
        for i, hs in enumerate(hedges[: len(self.antecedent)]):
            if "any" in hs and (hs[-1] != "any" or self.antecedent[i] != 0):
                raise invalid(f"Rule.hedges[{i}]", hs, "'any' only as the last hedge of an "
                              "input whose index is 0 (it stands for the term)")
        for i, hs in enumerate(hedges[len(self.antecedent):], len(self.antecedent)):
            if "any" in hs:
                raise invalid(f"Rule.hedges[{i}]", hs, "without 'any' (it cannot modify an "
                              "output)")
        object.__setattr__(self, "hedges", hedges if any(hedges) else ())
        chained = tuple((int(o), int(t), tuple(h)) for o, t, h in self.chained)
        for o, t, hs in chained:
            if t == 0 or o < 0 or o >= len(self.consequent) or not set(hs) <= set(HEDGES) - {
                    "any"}:
                raise invalid("Rule.chained entry", (o, t, hs),
                              "(output index, non-zero term index, hedges)")
        object.__setattr__(self, "chained", chained)
        clauses = sum(1 for p, i in enumerate(self.antecedent) if i or self.hedges_of(p))
        if clauses + len(chained) == 1:
            object.__setattr__(self, "connective", "and")  # one clause: AND and OR agree

    def hedges_of(self, position: int) -> tuple[str, ...]:
        """The hedges of input ``position`` (outputs follow the inputs)."""
        return self.hedges[position] if self.hedges else ()

    @classmethod
    def parse(cls, text: str, inputs: Sequence[InputVariable],
              outputs: Sequence[OutputVariable]) -> Rule:
        """Parse ``"if e is NB and de is not very Z then f is NVB [with 0.5]"``.

        One connective per rule (all ``and`` or all ``or``), as in MATLAB; hedges
        ``not very somewhat extremely seldom any`` as in fuzzylite.
        """
        m = re.fullmatch(r"\s*if\s+(.+?)\s+then\s+(.+?)(?:\s+with\s+(\S+))?\s*", text,
                         re.I | re.S)
        if not m:
            raise invalid("rule", text, "'if <conditions> then <outputs> [with <weight>]'")
        cond, cons, weight = m.group(1), m.group(2), m.group(3)
        parts_and = re.split(r"\s+and\s+", cond, flags=re.I)
        parts_or = re.split(r"\s+or\s+", cond, flags=re.I)
        if len(parts_and) > 1 and len(parts_or) > 1:
            raise invalid("rule", text, "written with one connective ('and' or 'or', not "
                          "both)")
        connective: Literal["and", "or"] = "or" if len(parts_or) > 1 else "and"
        parts = parts_or if connective == "or" else parts_and
        n_in = len(inputs)
        idx = [0] * (n_in + len(outputs))
        hedges: list[tuple[str, ...]] = [()] * len(idx)
        positions = {v.name: i for i, v in enumerate(inputs)}
        positions.update({v.name: n_in + o for o, v in enumerate(outputs)})
        variables = [*inputs, *outputs]
        chained: list[tuple[int, int, tuple[str, ...]]] = []

        def clause(p: str, output: bool) -> None:
            words = p.split()
            if len(words) < 3 or words[1].lower() != "is":
                raise invalid(f"rule {text!r}: clause", p, "'<variable> is [hedges] <term>'")
            pos = positions.get(words[0], -1)
            if pos >= n_in and not output:
                var = variables[pos]
                *raw_c, term_c = words[2:]
                hs_c = [h.lower() for h in raw_c]
                sign = 1
                if hs_c and hs_c[0] == "not":
                    hs_c, sign = hs_c[1:], -1
                if any(h not in HEDGES or h == "any" for h in hs_c):
                    raise invalid(f"rule {text!r}: clause", p,
                                  f"written with hedges among {list(HEDGES)[:-1]}")
                chained.append((pos - n_in, sign * (var.term_index(term_c) + 1), tuple(hs_c)))
                return
            if (pos >= n_in) != output or pos < 0:
                kind = "output" if output else "input"
                known = [v.name for v in (outputs if output else inputs)]
                raise invalid(f"rule {text!r}: variable", words[0],
                              f"an {kind}, one of {known}")
            if idx[pos] != 0 or hedges[pos]:
                raise invalid(f"rule {text!r}: variable", words[0], "named once")
            var = variables[pos]
            *raw, term = words[2:]
            hs = [h.lower() for h in raw]
            if term == "any" and not output and "any" not in {t.name for t in var.terms}:
                hedges[pos] = (*hs, "any")
                return
            bad = [h for h in hs if h not in HEDGES or h == "any"]
            if bad:
                raise invalid(f"rule {text!r}: hedge", bad[0],
                              f"one of {[h for h in HEDGES if h != 'any']}")
            ti = var.term_index(term) + 1
            if hs and hs[0] == "not" and not output:
                hs, ti = hs[1:], -ti
            idx[pos] = ti
            hedges[pos] = tuple(hs)

        for p in parts:
            clause(p, False)
        for p in re.split(r"\s+and\s+", cons, flags=re.I):
            clause(p, True)
        try:
            w = float(weight) if weight else 1.0
        except ValueError:
            raise invalid(f"rule {text!r}: weight", weight, "a number") from None
        return cls(tuple(idx[:n_in]), tuple(idx[n_in:]), w, connective, tuple(hedges),
                   tuple(chained))

    def text(self, inputs: Sequence[InputVariable], outputs: Sequence[OutputVariable]) -> str:
        """The rule as ``if ... then ... [with w]`` text (what :meth:`parse` reads)."""
        def clause(var: InputVariable, index: int, hs: tuple[str, ...], output: bool) -> str:
            words = [var.name, "is"]
            if index < 0 and output:
                raise invalid(f"rule {self} consequent of {var.name!r}", index,
                              ">= 0 to be written as rule text (a MATLAB NOT complement has "
                              "no rule-text form)")
            if index < 0:
                words.append("not")
            words += list(hs)
            if index != 0:
                words.append(var.terms[abs(index) - 1].name)
            return " ".join(words)

        n_in = len(inputs)
        ante = [clause(v, i, self.hedges_of(p), False) for p, (v, i) in
                enumerate(zip(inputs, self.antecedent, strict=True))
                if i != 0 or self.hedges_of(p)]
        ante += [clause(outputs[o], t, hs, False) for o, t, hs in self.chained]
        cons = [clause(v, i, self.hedges_of(n_in + p), True) for p, (v, i) in
                enumerate(zip(outputs, self.consequent, strict=True)) if i != 0]
        out = f"if {f' {self.connective} '.join(ante)} then {' and '.join(cons)}"
        return out if self.weight == 1.0 else f"{out} with {self.weight!r}"


def rule_table(table: Sequence[Sequence[str]], inputs: tuple[InputVariable, InputVariable],
               output: OutputVariable) -> tuple[Rule, ...]:
    """Rules of a two-input table: ``table[i][j]`` is the output term for
    (term ``i`` of ``inputs[0]``, term ``j`` of ``inputs[1]``), as in Fig. 3."""
    a, b = inputs
    if len(table) != len(a.terms) or any(len(row) != len(b.terms) for row in table):
        raise invalid("rule table shape", f"{len(table)}x{[len(r) for r in table]}",
                      f"{len(a.terms)}x{len(b.terms)} ({a.name} rows x {b.name} columns)")
    return tuple(
        Rule((i + 1, j + 1), (output.term_index(name) + 1,))
        for i, row in enumerate(table)
        for j, name in enumerate(row)
    )


@dataclass(frozen=True)
class CompiledSpec:
    """A system compiled for the kernel: two flat arrays (see ``kernel.pack``).

    Compiled code evaluates row ``n`` of ``X`` into ``Y`` with
    ``kernel.infer_row(X, Y, n, spec.fspec, spec.ispec, fwork, iwork)``, where
    ``fwork, iwork = kernel.make_work(spec.ispec)`` is scratch space reused across calls.
    """

    fspec: NDArray[np.float64]
    ispec: NDArray[np.int64]


@dataclass(frozen=True)
class Engine:
    """A type-1 fuzzy inference system (Mamdani, Sugeno, Tsukamoto or hybrid).

    Parameters
    ----------
    inputs, outputs
        The variables, in declaration order; :meth:`evaluate` takes the inputs
        positionally in this order.
    rules
        The rule base.
    type
        ``"mamdani"``, ``"sugeno"``, ``"tsukamoto"`` (monotonic output terms,
        weighted average of their inverses) or ``"hybrid"`` (each output is
        Sugeno if its terms are constant/linear, Mamdani otherwise).
    and_method, or_method, implication, aggregation, defuzzifier
        Operators: the T-norms ``min prod bounded_difference drastic_product
        einstein_product hamacher_product nilpotent_minimum`` (AND, implication),
        the S-norms ``max probor sum bounded_sum normalized_sum drastic_sum
        einstein_sum hamacher_sum nilpotent_maximum`` (OR, aggregation);
        defuzzifier centroid/bisector/mom/som/lom (Mamdani) or wtaver/wtsum.
    on_out_of_range
        ``"clamp"`` (default) clamps an input to its range; ``"error"`` raises.
    compat
        ``"exact"`` (default), ``"matlab"`` (MATLAB's ``evalfis``) or
        ``"fuzzylite"`` (fuzzylite 6: integral defuzzifiers sampled at each
        output's ``resolution`` midpoints, ``default: nan``, lock-previous).
    matlab
        The older spelling of ``compat="matlab"``; kept in step with ``compat``.
    num_samples
        Output-range samples in MATLAB mode (``evalfis``'s ``NumSamplePoints``).
    """

    inputs: tuple[InputVariable, ...]
    outputs: tuple[OutputVariable, ...]
    rules: tuple[Rule, ...]
    name: str = "fis"
    type: SystemType = "mamdani"
    and_method: AndMethod = "min"
    or_method: OrMethod = "max"
    implication: ImpMethod = "min"
    aggregation: AggMethod = "max"
    defuzzifier: Defuzzifier = "centroid"
    on_out_of_range: Literal["clamp", "error"] = "clamp"
    matlab: bool | None = None
    num_samples: int = 101
    compat: Compat = "exact"
    _spec: CompiledSpec | None = field(init=False, repr=False, compare=False)
    _locked: bool = field(init=False, repr=False, compare=False)
    _scalar_kernel: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "inputs", tuple(self.inputs))
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "rules", tuple(self.rules))
        self._check_options()
        self._check_variables()
        self._check_outputs()
        self._check_rules()
        object.__setattr__(self, "_spec", self._compile() if self.compiled else None)
        object.__setattr__(self, "_locked", any(o.lock_range for o in self.outputs))
        # a scalar call of a one-output system of <= 4 inputs goes straight to the kernel
        object.__setattr__(self, "_scalar_kernel", self._spec is not None and not self._locked
                           and len(self.outputs) == 1 and len(self.inputs) <= 4)

    def _check_options(self) -> None:
        _choice("Engine.type", self.type, _ALL_TYPES)
        _choice("Engine.and_method", self.and_method, TNORMS)
        _choice("Engine.or_method", self.or_method, SNORMS)
        _choice("Engine.implication", self.implication, TNORMS)
        _choice("Engine.aggregation", self.aggregation, SNORMS)
        _choice("Engine.defuzzifier", self.defuzzifier, _DEFUZZ)
        _choice("Engine.compat", self.compat, ("exact", "matlab", "fuzzylite"))
        if self.matlab is not None and not isinstance(self.matlab, bool | np.bool_):
            raise invalid("Engine.matlab", self.matlab, "True, False or None")
        if self.matlab and self.compat == "fuzzylite":
            raise invalid("Engine.matlab", self.matlab, "False or None with compat='fuzzylite' "
                          "(give one of them; compat is 'exact', 'matlab' or 'fuzzylite')")
        if self.matlab is not None:
            compat = "matlab" if self.matlab else (
                "exact" if self.compat == "matlab" else self.compat)
            object.__setattr__(self, "compat", compat)
        object.__setattr__(self, "matlab", self.compat == "matlab")
        if self.on_out_of_range not in ("clamp", "error"):
            raise invalid("Engine.on_out_of_range", self.on_out_of_range, "'clamp' or 'error'")
        if not isinstance(self.num_samples, int) or self.num_samples < 2:
            raise invalid("Engine.num_samples", self.num_samples, "an integer >= 2")

    def _check_variables(self) -> None:
        if not self.inputs:
            raise invalid("Engine.inputs", self.inputs, "at least one InputVariable")
        if not self.outputs:
            raise invalid("Engine.outputs", self.outputs, "at least one OutputVariable")
        for i, v in enumerate(self.inputs):
            if not isinstance(v, InputVariable) or isinstance(v, OutputVariable):
                raise invalid(f"Engine.inputs[{i}]", v, "an InputVariable", TypeError)
        for i, v in enumerate(self.outputs):
            if not isinstance(v, OutputVariable):
                raise invalid(f"Engine.outputs[{i}]", v, "an OutputVariable", TypeError)
        dup = _duplicates([v.name for v in self.inputs + self.outputs])
        if dup:
            raise invalid("Engine variable names", dup, "unique (these repeat)")

    def output_kind(self, o: int) -> Literal["mamdani", "sugeno", "tsukamoto"]:
        """How output ``o`` is inferred (a hybrid system decides per output)."""
        if self.type == "hybrid":
            terms = self.outputs[o].terms
            sugeno = bool(terms) and all(isinstance(t, Constant | Linear) for t in terms)
            return "sugeno" if sugeno else "mamdani"
        return self.type

    def _check_outputs(self) -> None:
        weighted = self.defuzzifier in ("wtaver", "wtsum")
        if self.type in ("sugeno", "tsukamoto") and not weighted:
            raise invalid("Engine.defuzzifier", self.defuzzifier,
                          f"'wtaver' or 'wtsum' for a {self.type} system")
        if self.type == "mamdani" and weighted:
            raise invalid("Engine.defuzzifier", self.defuzzifier, "centroid, bisector, mom, "
                          "som or lom for a mamdani system (wtaver and wtsum need "
                          "type='sugeno')")
        if self.type == "hybrid" and weighted:
            raise invalid("Engine.defuzzifier", self.defuzzifier, "its Mamdani outputs' "
                          "(centroid, bisector, mom, som or lom) for a hybrid system; its "
                          "Sugeno outputs use wtaver")
        for o, out in enumerate(self.outputs):
            kind = self.output_kind(o)
            for t in out.terms:
                is_sugeno_term = isinstance(t, Constant | Linear)
                if kind == "sugeno" and not is_sugeno_term:
                    raise invalid(f"output {out.name!r} term {t.name!r}", t.mf_type,
                                  "constant or linear in a sugeno system", TypeError)
                if kind != "sugeno" and is_sugeno_term:
                    raise invalid(f"output {out.name!r} term {t.name!r}", t.mf_type,
                                  f"a membership function in a {kind} output", TypeError)
                if kind == "tsukamoto" and t.mf_type not in _TSUKAMOTO:
                    raise invalid(f"output {out.name!r} term {t.name!r}", t.mf_type,
                                  f"monotonic in a tsukamoto output, one of {list(_TSUKAMOTO)}",
                                  TypeError)
                if isinstance(t, Linear) and len(t.coefficients) != len(self.inputs) + 1:
                    raise invalid(
                        f"output {out.name!r} term {t.name!r} coefficients", t.coefficients,
                        f"{len(self.inputs) + 1} numbers (one per input and a constant), "
                        f"not {len(t.coefficients)}")

    def _check_rules(self) -> None:
        n_in, n_out = len(self.inputs), len(self.outputs)
        for r, rule in enumerate(self.rules):
            if not isinstance(rule, Rule):
                raise invalid(f"Engine.rules[{r}]", rule, "a Rule", TypeError)
            if len(rule.antecedent) != n_in or len(rule.consequent) != n_out:
                raise invalid(
                    f"Engine.rules[{r}] (antecedent, consequent) lengths",
                    (len(rule.antecedent), len(rule.consequent)),
                    f"({n_in}, {n_out}): the system's inputs and outputs")
            for idx, var in zip(rule.antecedent + rule.consequent, self.inputs + self.outputs,
                                strict=True):
                if abs(idx) > len(var.terms):
                    raise invalid(
                        f"Engine.rules[{r}] term index of {var.name!r}", idx,
                        f"in -{len(var.terms)}..{len(var.terms)} ({var.name!r} has "
                        f"{len(var.terms)} terms)")
            for o, t, _ in rule.chained:
                if o >= n_out or abs(t) > len(self.outputs[o].terms):
                    raise invalid(f"Engine.rules[{r}].chained entry", (o, t, _),
                                  "an existing output and term of it")

    @property
    def compiled(self) -> bool:
        """Whether the compiled kernel evaluates this system (else the numpy path does:
        fuzzylite terms, norms, hedges, Tsukamoto and hybrid systems, fuzzylite mode)."""
        if self.compat == "fuzzylite" or self.type not in _TYPES:
            return False
        if (self.and_method not in _AND or self.or_method not in _OR
                or self.implication not in _IMP or self.aggregation not in _AGG):
            return False
        if any(r.hedges or r.chained for r in self.rules):
            return False
        return all(t.kind != 0 for v in self.inputs + self.outputs for t in v.terms)

    # ------------------------------------------------------------------ compilation
    def _compile(self) -> CompiledSpec:
        variables = self.inputs + self.outputs
        n_in, n_out = len(self.inputs), len(self.outputs)
        tmax = max(1, max(len(v.terms) for v in variables))
        pmax = max([4, n_in + 1] + [len(t.params) for v in variables for t in v.terms])
        var_f = np.zeros((len(variables), 3))
        var_nterm = np.zeros(len(variables), dtype=np.int64)
        kinds = np.zeros((len(variables), tmax), dtype=np.int64)
        pars = np.zeros((len(variables), tmax, pmax))
        for vi, v in enumerate(variables):
            default = v.default_value if isinstance(v, OutputVariable) else 0.0
            var_f[vi] = (v.range[0], v.range[1], default)
            var_nterm[vi] = len(v.terms)
            for ti, t in enumerate(v.terms):
                kinds[vi, ti] = t.kind
                pars[vi, ti, : len(t.params)] = t.params
        n_rules = len(self.rules)
        rule_idx = np.zeros((max(n_rules, 0), n_in + n_out), dtype=np.int64)
        rule_w = np.zeros(n_rules)
        rule_or = np.zeros(n_rules, dtype=np.int64)
        for r, rule in enumerate(self.rules):
            rule_idx[r] = rule.antecedent + rule.consequent
            rule_w[r] = rule.weight
            rule_or[r] = 1 if rule.connective == "or" else 0
        out_terms = max(1, max(len(v.terms) for v in self.outputs))
        kmax = max(1, n_rules)
        if self.aggregation == "max" or (self.aggregation == "sum" and self.implication == "prod"):
            kmax = max(1, min(n_rules, 2 * out_terms))
        methods = (_AND[self.and_method], _OR[self.or_method], _IMP[self.implication],
                   _AGG[self.aggregation], _DEFUZZ[self.defuzzifier], _TYPES[self.type])
        fspec, ispec = k.pack(var_f, var_nterm, kinds, pars, rule_idx, rule_w, rule_or, n_in,
                              n_out, methods, bool(self.matlab), self.num_samples,
                              not self.matlab,
                              kmax)
        fspec.setflags(write=False)
        ispec.setflags(write=False)
        return CompiledSpec(fspec, ispec)

    @property
    def spec(self) -> CompiledSpec:
        """The compiled arrays, for calling :func:`~fuzzycoupling.fuzzy.kernel.infer_row`
        from other compiled code (only for systems the kernel evaluates: :attr:`compiled`)."""
        if self._spec is None:
            raise ValueError(f"engine {self.name!r} is evaluated by the numpy path (it uses "
                             "fuzzylite terms, norms, hedges, a Tsukamoto or hybrid type, or "
                             "compat='fuzzylite'); it has no compiled spec")
        return self._spec

    def _with_general_kernel(self) -> Engine:
        """Internal, for the benchmark and the tests that compare the kernel's paths: a
        copy whose compiled spec never takes the one-pass or the Ruspini centroid (see
        :func:`~fuzzycoupling.fuzzy.kernel.general_path_spec`).  The same results as the
        one-pass path; within a few ulps of the Ruspini path."""
        new = replace(self)
        if self._spec is not None:
            object.__setattr__(new, "_spec", CompiledSpec(*k.general_path_spec(
                self._spec.fspec, self._spec.ispec)))
        return new

    def with_options(self, **changes: object) -> Engine:
        """A copy with some fields changed, e.g. ``engine.with_options(compat="matlab")``."""
        if "compat" in changes and "matlab" not in changes:
            changes["matlab"] = None
        if "matlab" in changes and "compat" not in changes:
            changes["compat"] = "matlab" if changes["matlab"] else "exact"
        return replace(self, **changes)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ evaluation
    def _check_inputs(self, X: NDArray[np.float64]) -> None:
        if self.compat != "exact":
            return
        for i, var in enumerate(self.inputs):
            col = X[:, i]
            bad = ~np.isfinite(col)
            if bad.any():
                v = float(col[bad][0])
                raise invalid(f"input {var.name!r}", v, "finite")
            if self.on_out_of_range == "error":
                lo, hi = var.range
                out = (col < lo) | (col > hi)
                if out.any():
                    v = float(col[out][0])
                    raise invalid(f"input {var.name!r}", v, f"in its range [{lo!r}, {hi!r}]")

    def _run(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        self._check_inputs(X)
        if self._spec is not None:
            Y = np.empty((X.shape[0], len(self.outputs)))
            k.evaluate_into(X, Y, self._spec.fspec, self._spec.ispec)
        else:
            from fuzzycoupling.fuzzy import _general

            Y = _general.evaluate(self, X)
        for o, out in enumerate(self.outputs):
            if out.lock_range:
                np.clip(Y[:, o], out.range[0], out.range[1], out=Y[:, o])
        return Y

    def evaluate_rows(self, X: ArrayLike) -> NDArray[np.float64]:
        """Evaluate an (N, n_inputs) array of rows; returns an (N, n_outputs) array.

        In fuzzylite mode the rows are a sequence: ``lock_previous`` outputs repeat
        the previous row's value when no rule fires.
        """
        Xa = np.ascontiguousarray(X, dtype=np.float64)
        if Xa.ndim != 2 or Xa.shape[1] != len(self.inputs):
            raise invalid("rows shape", Xa.shape, f"(N, {len(self.inputs)})")
        return self._run(Xa)

    def evaluate(self, *inputs: ArrayLike) -> float | tuple[float, ...] | NDArray[np.float64] \
            | tuple[NDArray[np.float64], ...]:
        """Evaluate the system: ``engine.evaluate(e, de)``.

        Inputs are taken positionally in declaration order and broadcast against
        each other.  Returns the output (float for scalar inputs, array of the
        broadcast shape otherwise), or a tuple of them for several outputs.
        """
        n_in = len(self.inputs)
        if len(inputs) != n_in:
            names = [v.name for v in self.inputs]
            raise invalid("evaluate() number of inputs", len(inputs), f"{n_in} {names}",
                          TypeError)
        kinds = set(map(type, inputs))
        if kinds <= _NUMBER_TYPES or all(isinstance(x, float | int) for x in inputs):
            xs: list[float] = (list(inputs) if kinds == _FLOAT_TYPE  # type: ignore[arg-type]
                               else [float(v) for v in inputs])  # type: ignore[arg-type]
            # the checks of _check_inputs, without numpy's cost; a finite sum says that
            # every input is finite
            if self.compat == "exact" and (self.on_out_of_range == "error"
                                           or not math.isfinite(sum(xs))):
                for var, x in zip(self.inputs, xs, strict=True):
                    if not math.isfinite(x):
                        raise invalid(f"input {var.name!r}", x, "finite")
                    if self.on_out_of_range == "error" and not (
                            var.range[0] <= x <= var.range[1]):
                        raise invalid(f"input {var.name!r}", x,
                                      f"in its range [{var.range[0]!r}, {var.range[1]!r}]")
            spec = self._spec
            if self._scalar_kernel and spec is not None:
                xs += [0.0] * (4 - n_in)
                return float(k.evaluate_scalars(xs[0], xs[1], xs[2], xs[3], spec.fspec,
                                                spec.ispec))
            X = np.array([xs], dtype=np.float64)
            if self._spec is not None and not self._locked:
                Y = np.empty((1, len(self.outputs)))
                k.evaluate_into(X, Y, self._spec.fspec, self._spec.ispec)
            else:
                Y = self._run(X)
            if Y.shape[1] == 1:
                return float(Y[0, 0])
            return tuple(float(v) for v in Y[0])
        arrs = np.broadcast_arrays(*[np.asarray(x, dtype=np.float64) for x in inputs])
        shape = arrs[0].shape
        Y = self._run(np.stack([a.ravel() for a in arrs], axis=1))
        if not shape:
            vals = tuple(float(v) for v in Y[0])
            return vals[0] if len(vals) == 1 else vals
        outs = tuple(Y[:, o].reshape(shape) for o in range(Y.shape[1]))
        return outs[0] if len(outs) == 1 else outs

    __call__ = evaluate

    def __str__(self) -> str:
        """The system as MATLAB ``.fis`` text, or as ``.fll`` text when a ``.fis`` file
        cannot hold it (see :func:`fuzzycoupling.fuzzy.dumps_fis`)."""
        from fuzzycoupling.fuzzy.fis import dumps_fis  # fis builds on engine, not vice versa
        from fuzzycoupling.fuzzy.fll import dumps_fll

        try:
            return dumps_fis(self)
        except ValueError:
            return dumps_fll(self)
