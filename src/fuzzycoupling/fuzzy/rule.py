"""Fuzzy rules: :class:`Rule` in MATLAB's index form with fuzzylite's hedges, its
``if ... then ...`` text, and :func:`rule_table` for a two-input table."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable
from fuzzycoupling.validate import check_real, invalid

__all__ = ["HEDGES", "Rule", "rule_table"]

HEDGES = ("not", "very", "somewhat", "extremely", "seldom", "any")
"""The hedges a rule may use (fuzzylite's), ``any`` only on an input of index 0."""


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
