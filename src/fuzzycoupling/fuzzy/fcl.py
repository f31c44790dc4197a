"""IEC 61131-7 Fuzzy Control Language (``.fcl``), read and written.

The dialect is the one fuzzylite, jFuzzyLogic and PLC tools share::

    FUNCTION_BLOCK tipper
    VAR_INPUT  service: REAL;  END_VAR
    VAR_OUTPUT tip: REAL;      END_VAR
    FUZZIFY service
      RANGE := (0 .. 10);
      TERM poor := Trapezoid 0 0 2.5 5;      (fuzzylite class and parameters)
      TERM good := (2.5, 0) (5, 1) (7.5, 0); (IEC points: a Discrete term)
    END_FUZZIFY
    DEFUZZIFY tip
      RANGE := (0 .. 30);
      TERM cheap := 5;                       (a singleton: a Sugeno constant)
      METHOD : COGS;                         (COG COA MM LM RM COGS COGSS)
      ACCU : MAX;
      DEFAULT := nan | NC;                   (NC: keep the previous value)
    END_DEFUZZIFY
    RULEBLOCK rules
      AND : MIN;  OR : MAX;  ACT : MIN;
      RULE 1 : if service is poor then tip is cheap;
    END_RULEBLOCK
    END_FUNCTION_BLOCK

Comments are ``// ...`` to the end of the line and ``(* ... *)``.  ``LOCK :
RANGE;`` in a FUZZIFY or DEFUZZIFY block sets ``lock_range``.  FCL has no field
for the integral resolution: the writer refuses an output with one.  Everything
else maps as in :mod:`fuzzycoupling.fuzzy.fll`, whose reader builds the engine.
"""

from __future__ import annotations

import re
from os import PathLike

from fuzzycoupling.files import write_text
from fuzzycoupling.fuzzy.engine import Engine
from fuzzycoupling.fuzzy.fis import FisFormatError, read_system_text
from fuzzycoupling.fuzzy.fll import (
    DEFUZZ_NAMES,
    SNORM_NAMES,
    TNORM_NAMES,
    Block,
    FllReader,
    _n,
    check_name,
    check_rule_terms,
    term_to_fuzzylite,
)
from fuzzycoupling.fuzzy.membership import Constant, Discrete, Term
from fuzzycoupling.fuzzy.variable import InputVariable

__all__ = ["dumps_fcl", "loads_fcl", "read_fcl", "write_fcl"]

FCL_TNORMS = {"min": "MIN", "prod": "PROD", "bounded_difference": "BDIF",
              "drastic_product": "DPROD", "einstein_product": "EPROD",
              "hamacher_product": "HPROD", "nilpotent_minimum": "NMIN"}
FCL_SNORMS = {"max": "MAX", "probor": "ASUM", "sum": "SUM", "bounded_sum": "BSUM",
              "normalized_sum": "NSUM", "drastic_sum": "DSUM", "einstein_sum": "ESUM",
              "hamacher_sum": "HSUM", "nilpotent_maximum": "NMAX"}
FCL_DEFUZZ = {"centroid": "COG", "bisector": "COA", "mom": "MM", "som": "LM", "lom": "RM",
              "wtaver": "COGS", "wtsum": "COGSS"}
_T = {v: TNORM_NAMES[k] for k, v in FCL_TNORMS.items()}
_S = {v: SNORM_NAMES[k] for k, v in FCL_SNORMS.items()} | {"UNBOUNDEDSUM": "UnboundedSum"}
_D = {v: DEFUZZ_NAMES[k] for k, v in FCL_DEFUZZ.items()}
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:inf|nan)"


def _strip_comments(text: str) -> list[tuple[int, str]]:
    """Lines with their 1-based numbers, comments removed (``(* *)`` may span lines)."""
    out = []
    in_block = False
    for no, raw in enumerate(re.split(r"\r\n|\r|\n", text.lstrip("\ufeff")), start=1):
        s = raw
        kept = ""
        while s:
            if in_block:
                end = s.find("*)")
                if end < 0:
                    s = ""
                    continue
                s, in_block = s[end + 2:], False
                continue
            start = s.find("(*")
            line_c = s.find("//")
            if line_c >= 0 and (start < 0 or line_c < start):
                kept += s[:line_c]
                s = ""
            elif start >= 0:
                kept += s[:start]
                s, in_block = s[start + 2:], True
            else:
                kept += s
                s = ""
        out.append((no, kept.strip()))
    return out


class _FclReader:
    def __init__(self, text: str, path: str | PathLike[str] | None) -> None:
        self.text = text
        self.path = path
        self.fll = FllReader("", path)

    def error(self, message: str, line: int | None) -> FisFormatError:
        return FisFormatError(message, line, self.path)

    def engine(self) -> Engine:
        lines = [(no, s) for no, s in _strip_comments(self.text) if s]
        if not lines or not re.fullmatch(r"FUNCTION_BLOCK(\s+\S+)?", lines[0][1]):
            raise self.error("expected 'FUNCTION_BLOCK <name>' first",
                             lines[0][0] if lines else 1)
        head = Block("Engine", lines[0][1][len("FUNCTION_BLOCK"):].strip(), lines[0][0])
        declared: dict[str, list[tuple[str, int]]] = {"VAR_INPUT": [], "VAR_OUTPUT": []}
        blocks: dict[str, Block] = {}
        rule_blocks: list[Block] = []
        block: Block | None = None
        section: str | None = None
        ended = False
        for no, s in lines[1:]:
            if ended:
                raise self.error(f"text after END_FUNCTION_BLOCK: {s[:40]!r}", no)
            word = s.split()[0]
            if section is None and block is None:
                if word in declared:
                    section = word
                    continue
                m = re.fullmatch(r"(FUZZIFY|DEFUZZIFY|RULEBLOCK)(?:\s+(\S+))?", s)
                if m:
                    kind = {"FUZZIFY": "InputVariable", "DEFUZZIFY": "OutputVariable",
                            "RULEBLOCK": "RuleBlock"}[m.group(1)]
                    block = Block(kind, m.group(2) or "", no)
                    if kind == "RuleBlock":
                        rule_blocks.append(block)
                    elif block.name in blocks:
                        raise self.error(f"a second block for {block.name!r}", no)
                    else:
                        blocks[block.name] = block
                    continue
                if s == "END_FUNCTION_BLOCK":
                    ended = True
                    continue
                raise self.error(f"expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, "
                                 f"RULEBLOCK or END_FUNCTION_BLOCK, got {s[:40]!r}", no)
            if section is not None:
                if s == "END_VAR":
                    section = None
                    continue
                m = re.fullmatch(r"(\S+?)\s*:\s*REAL\s*(?:RANGE\s*:?=?.*)?;", s)
                if not m:
                    raise self.error(f"expected '<name> : REAL;' in {section}, got {s[:40]!r}",
                                     no)
                declared[section].append((m.group(1), no))
                continue
            if block is not None and s in ("END_FUZZIFY", "END_DEFUZZIFY", "END_RULEBLOCK"):
                block = None
                continue
            if block is not None:
                self.statement(block, s, no)
        if not ended:
            raise self.error("no END_FUNCTION_BLOCK", lines[-1][0])
        return self.build(head, declared, blocks, rule_blocks)

    def build(self, head: Block, declared: dict[str, list[tuple[str, int]]],
              blocks: dict[str, Block], rule_blocks: list[Block]) -> Engine:
        ordered: list[Block] = [head]
        for section, kind in (("VAR_INPUT", "InputVariable"), ("VAR_OUTPUT", "OutputVariable")):
            for name, no in declared[section]:
                b = blocks.pop(name, None)
                if b is None or b.kind != kind:
                    what = "FUZZIFY" if kind == "InputVariable" else "DEFUZZIFY"
                    raise self.error(f"variable {name!r} is declared in {section} but has no "
                                     f"{what} block", no)
                ordered.append(b)
        for b in blocks.values():
            raise self.error(f"block for {b.name!r}, which no VAR_INPUT/VAR_OUTPUT declares",
                             b.line)
        accu = [b.keys.pop("accu") for b in rule_blocks if "accu" in b.keys]
        for b in ordered:
            if b.kind == "OutputVariable" and "aggregation" not in b.keys and accu:
                b.keys["aggregation"] = accu[0]
        return self.fll.engine_from(ordered + rule_blocks)

    def statement(self, b: Block, s: str, no: int) -> None:
        if not s.endswith(";") and not s.upper().startswith("RULE"):
            raise self.error(f"expected a statement ending in ';', got {s[:40]!r}", no)
        body = s[:-1].strip() if s.endswith(";") else s
        m = re.fullmatch(r"RULE\s+\S+\s*:\s*(.+)", body, re.S)
        if m and b.kind == "RuleBlock":
            b.rules.append((m.group(1).strip(), no))
            return
        m = re.fullmatch(r"RANGE\s*:=\s*\(\s*(\S+)\s*\.\.\s*(\S+)\s*\)", body)
        if m and b.kind != "RuleBlock":
            b.keys["range"] = (f"{m.group(1)} {m.group(2)}", no)
            return
        m = re.fullmatch(r"TERM\s+(\S+)\s*:=\s*(.+)", body)
        if m and b.kind != "RuleBlock":
            b.terms.append((self.term(m.group(1), m.group(2).strip(), no), no))
            return
        m = re.fullmatch(r"([A-Z]+)\s*:=?\s*(.+)", body)
        if not m:
            raise self.error(f"cannot read {s[:60]!r}", no)
        self.keyword(b, m.group(1), m.group(2).strip(), no)

    def keyword(self, b: Block, key: str, value: str, no: int) -> None:
        allowed = {"RuleBlock": {"AND": ("conjunction", _T), "OR": ("disjunction", _S),
                                 "ACT": ("implication", _T), "ACCU": ("accu", _S)},
                   "OutputVariable": {"METHOD": ("defuzzifier", _D),
                                      "ACCU": ("aggregation", _S)},
                   "InputVariable": {}}[b.kind]
        if key in allowed:
            name, table = allowed[key]
            if value.upper() not in table:
                raise self.error(f"{key}: {value!r} is not supported; allowed: "
                                 f"{sorted(table)}", no)
            b.keys[name] = (table[value.upper()], no)
            return
        if key == "DEFAULT" and b.kind == "OutputVariable":
            parts = [p.strip() for p in value.split("|")]
            b.keys["default"] = (parts[0], no)
            if len(parts) > 1:
                if parts[1:] != ["NC"]:
                    raise self.error(f"DEFAULT: {value!r}; allowed: '<value>' or "
                                     "'<value> | NC'", no)
                b.keys["lock-previous"] = ("true", no)
            return
        if key == "LOCK" and b.kind != "RuleBlock":
            for part in (p.strip().upper() for p in value.split("|")):
                if part == "RANGE":
                    b.keys["lock-range"] = ("true", no)
                elif part == "PREVIOUS" and b.kind == "OutputVariable":
                    b.keys["lock-previous"] = ("true", no)
                else:
                    raise self.error(f"LOCK: {part!r}; allowed: RANGE, PREVIOUS", no)
            return
        raise self.error(f"{key} is not supported in this block", no)

    def term(self, name: str, text: str, no: int) -> str:
        """The term as FLL text ``name Class params``."""
        if re.fullmatch(_NUM, text):
            return f"{name} Constant {text}"
        if text.startswith("("):
            pts = re.findall(r"\(\s*(\S+?)\s*,\s*(\S+?)\s*\)", text)
            if not pts or re.sub(r"\(\s*\S+?\s*,\s*\S+?\s*\)", "", text).strip():
                raise self.error(f"TERM {name}: expected points '(x, y) (x, y) ...', got "
                                 f"{text[:60]!r}", no)
            return f"{name} Discrete {' '.join(f'{x} {y}' for x, y in pts)}"
        return f"{name} {text}"


def loads_fcl(text: str, *, path: str | PathLike[str] | None = None) -> Engine:
    """Read a fuzzy system from FCL text; raises :class:`~fuzzycoupling.fuzzy.FisFormatError`."""
    return _FclReader(text, path).engine()


def read_fcl(path: str | PathLike[str]) -> Engine:
    """Read a fuzzy system from a ``.fcl`` file (as
    :func:`~fuzzycoupling.fuzzy.fis.read_system_text` reads it)."""
    return _FclReader(read_system_text(path), path).engine()


# --------------------------------------------------------------------------- writing
def _name(what: str, name: str) -> str:
    return check_name(what, name, fmt=".fcl", pattern=r"[A-Za-z_][A-Za-z0-9_]*",
                      rule="FCL names are identifiers (letters, digits, '_', not starting "
                      "with a digit)")


def _term(t: Term) -> str:
    if isinstance(t, Constant):
        return _n(t.value)
    if isinstance(t, Discrete):
        return " ".join(f"({_n(x)}, {_n(y)})" for x, y in zip(t.xy[0::2], t.xy[1::2],
                                                               strict=True))
    cls, params = term_to_fuzzylite(t)
    return f"{cls} {' '.join(_n(p) for p in params)}"


def _fuzzify(v: InputVariable, keyword: str) -> list[str]:
    out = [f"{keyword} {_name('variable name', v.name)}",
           f"  RANGE := ({_n(v.range[0])} .. {_n(v.range[1])});"]
    out += [f"  TERM {_name('term name', t.name)} := {_term(t)};" for t in v.terms]
    if v.lock_range:
        out.append("  LOCK : RANGE;")
    return out


def dumps_fcl(engine: Engine) -> str:
    """The ``.fcl`` text of ``engine``, with ``repr``-exact numbers."""
    check_rule_terms(engine)
    out = [f"FUNCTION_BLOCK {_name('engine name', engine.name)}", "", "VAR_INPUT"]
    out += [f"  {_name('variable name', v.name)}: REAL;" for v in engine.inputs]
    out += ["END_VAR", "", "VAR_OUTPUT"]
    out += [f"  {_name('variable name', v.name)}: REAL;" for v in engine.outputs]
    out += ["END_VAR", ""]
    for v in engine.inputs:
        out += [*_fuzzify(v, "FUZZIFY"), "END_FUZZIFY", ""]
    for o, v in enumerate(engine.outputs):
        if v.resolution is not None:
            raise ValueError(f"output {v.name!r}: FCL has no field for the integral "
                             f"resolution {v.resolution}; write .fll, or drop it with "
                             "dataclasses.replace(output, resolution=None)")
        kind = engine.output_kind(o)
        method = engine.defuzzifier if kind == "mamdani" or engine.type != "hybrid" else "wtaver"
        out += _fuzzify(v, "DEFUZZIFY")
        out.append(f"  METHOD : {FCL_DEFUZZ[method]};")
        if kind == "mamdani":
            out.append(f"  ACCU : {FCL_SNORMS[engine.aggregation]};")
        out.append(f"  DEFAULT := {_n(v.default_value)}{' | NC' if v.lock_previous else ''};")
        out += ["END_DEFUZZIFY", ""]
    out += ["RULEBLOCK rules", f"  AND : {FCL_TNORMS[engine.and_method]};",
            f"  OR : {FCL_SNORMS[engine.or_method]};",
            f"  ACT : {FCL_TNORMS[engine.implication]};"]
    out += [f"  RULE {i + 1} : {r.text(engine.inputs, engine.outputs)};"
            for i, r in enumerate(engine.rules)]
    out += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK"]
    return "\n".join(out) + "\n"


def write_fcl(engine: Engine, path: str | PathLike[str]) -> None:
    """Write ``engine`` to ``path`` as a ``.fcl`` file (UTF-8, LF line ends), atomically."""
    write_text(path, dumps_fcl(engine))
