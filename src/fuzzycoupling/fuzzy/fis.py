"""MATLAB Fuzzy Logic Toolbox ``.fis`` files: read and write type-1 systems.

:func:`read_fis` / :func:`loads_fis` turn a ``.fis`` file into an
:class:`~fuzzycoupling.fuzzy.engine.Engine`; :func:`write_fis` / :func:`dumps_fis`
write one back in the ``Version=2.0`` layout of MATLAB's ``writeFIS``, with
``repr``-exact numbers, so a write/read round trip keeps every number bit for bit.
What the reader accepts, how it decides on imperfect files and what a ``.fis`` file
cannot hold: ``docs/fis-format.md``.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, make_dataclass
from os import PathLike
from typing import Literal, cast

from fuzzycoupling.files import read_bytes, write_text
from fuzzycoupling.fuzzy.engine import (
    SNORMS,
    TNORMS,
    AndMethod,
    Defuzzifier,
    Engine,
    OrMethod,
    SystemType,
)
from fuzzycoupling.fuzzy.membership import TERMS, Discrete, Linear, Term, param_names
from fuzzycoupling.fuzzy.rule import Rule
from fuzzycoupling.fuzzy.variable import MAX_MAGNITUDE, InputVariable, OutputVariable

__all__ = [
    "FisFormatError",
    "FisWarning",
    "dumps_fis",
    "loads_fis",
    "read_fis",
    "write_fis",
]


class FisFormatError(ValueError):
    """A ``.fis`` file is malformed or uses something this reader does not support.

    ``line`` is the 1-based line number (``None`` when the problem is not on one
    line) and ``path`` the file, when known.
    """

    def __init__(self, message: str, line: int | None = None,
                 path: str | PathLike[str] | None = None) -> None:
        self.message = message
        self.line = line
        self.path = None if path is None else str(path)
        where = []
        if self.path is not None:
            where.append(self.path)
        if line is not None:
            where.append(f"line {line}")
        super().__init__(f"{', '.join(where)}: {message}" if where else message)


class FisWarning(UserWarning):
    """A ``.fis`` file was read or written with a documented leniency."""


# --------------------------------------------------------------------------- MF types
# Shape class and number of parameters the shape uses, by MATLAB name (fuzzylite's
# terms too, in fuzzylite's parameter order); discretemf and linear take any number
_SHAPES: dict[str, tuple[type[Term], int]] = {
    cls.mf_type: (cls, len(param_names(cls))) for cls in TERMS if param_names(cls)}
_SUGENO_MF = ("constant", "linear")
_REFUSED_MF = {"function": "fuzzylite Function terms (expressions) are not supported"}
# fuzzylite's (and Octave's) rule-index fractions for hedges
_HEDGE_CODES = {1: ("seldom",), 5: ("somewhat",), 20: ("very",), 30: ("extremely",),
                40: ("very", "very"), 99: ("any",)}
_CODE_OF_HEDGES = {v: k for k, v in _HEDGE_CODES.items()}


def _with_extra_params(base: type[Term]) -> type[Term]:
    """A subclass of ``base`` that also carries the unused parameters of a file."""
    name = f"{base.__name__}WithExtraParams"
    cls = make_dataclass(
        name,
        [("extra_params", tuple[float, ...], field(default=(), kw_only=True))],
        bases=(base,),
        frozen=True,
    )
    cls.__module__ = __name__
    cls.__qualname__ = name
    cls.__doc__ = (f"A {base.__name__} read from a .fis file with more parameters than the "
                   "shape uses; ``extra_params`` holds them so they are written back.")
    return cast(type[Term], cls)


_EXTRA: dict[type[Term], type[Term]] = {cls: _with_extra_params(cls) for cls, _ in
                                        _SHAPES.values() if cls.kind != 0}
# module-level names, so that the generated classes pickle
globals().update({cls.__name__: cls for cls in _EXTRA.values()})


def _make_term(mf_type: str, name: str, params: Sequence[float], n_inputs: int) -> Term:
    if mf_type == "discretemf":
        return Discrete(name, tuple(params))
    if mf_type == "linear":
        return Linear.of_inputs(name, params, n_inputs)
    cls, n = _SHAPES[mf_type]
    if len(params) < n:
        raise ValueError(f"{mf_type} needs {n} parameters, got {len(params)}")
    if len(params) > n and cls not in _EXTRA:
        raise ValueError(f"{mf_type} takes {n} parameters, got {len(params)}")
    if len(params) > n:
        # a Callable, since the type checker cannot see the generated extra_params field
        make: Callable[..., Term] = _EXTRA[cls]
        return make(name, *params[:n], extra_params=tuple(params[n:]))
    return cls(name, *params)


def _file_params(term: Term) -> tuple[float, ...]:
    extra: tuple[float, ...] = getattr(term, "extra_params", ())
    return tuple(term.params) + tuple(extra)


# --------------------------------------------------------------------------- reading
_METHODS: dict[str, tuple[str, ...]] = {
    "AndMethod": TNORMS,
    "OrMethod": SNORMS,
    "ImpMethod": TNORMS,
    "AggMethod": SNORMS,
    "DefuzzMethod": ("centroid", "bisector", "mom", "som", "lom", "wtaver", "wtsum"),
}
_SYSTEM_KEYS = ("Name", "Type", "Version", "NumInputs", "NumOutputs", "NumRules",
                *_METHODS)
_TYPE2 = ("type-2 fuzzy systems are not supported: this reader handles type-1 files "
          "(no Version line, or any Version but 3.x)")
_KNOWN_VERSIONS = ("1.0", "2.0", "2", "6.0")  # 6.0: fuzzylite's export

_SECTION = re.compile(r"\[\s*(System|Input(\d+)|Output(\d+)|Rules)\s*\]")
_MF_KEY = re.compile(r"MF(\d+)")
_KEY_VALUE = re.compile(r"([A-Za-z]+\d*)\s*=\s*(.*)", re.S)
_QUOTED = re.compile(r"'(.*)'")
_VECTOR = re.compile(r"\[([^\]]*)\]")
_MF = re.compile(r"'(?P<name>.*)'\s*:\s*'(?P<type>[^']*)'\s*,\s*\[(?P<params>[^\]]*)\]"
                 r"(?P<rest>.*)")
_RULE = re.compile(r"(?P<idx>[^()]*?)\s*\(\s*(?P<w>[^)]*?)\s*\)\s*:\s*(?P<conn>\S+)")
_INDEX = re.compile(r"[-+]?\d{1,9}(\.\d*)?")


@dataclass
class _Entry:
    value: str
    line: int


@dataclass
class _Section:
    name: str
    line: int
    entries: dict[str, _Entry] = field(default_factory=dict)
    rules: list[_Entry] = field(default_factory=list)
    mfs: list[_Entry] = field(default_factory=list)
    mf_duplicates: bool = False


def _decode(data: bytes) -> str:
    for encoding in ("utf-8-sig", "cp1252"):
        try:
            return data.decode(encoding)
        except UnicodeDecodeError:
            pass
    return data.decode("latin-1")


class _Reader:
    def __init__(self, text: str, path: str | PathLike[str] | None) -> None:
        self.text = text
        self.path = path
        self.warnings: list[str] = []
        self.not_consequents: list[int] = []

    def error(self, message: str, line: int | None) -> FisFormatError:
        return FisFormatError(message, line, self.path)

    # ---------------------------------------------------------------- lexing
    def sections(self) -> dict[str, _Section]:
        sections: dict[str, _Section] = {}
        current: _Section | None = None
        text = self.text[1:] if self.text.startswith("\ufeff") else self.text
        for no, raw in enumerate(re.split(r"\r\n|\r|\n", text), start=1):
            s = raw.strip()
            if not s or s.startswith(("%", "#")):
                continue
            m = _SECTION.fullmatch(s)
            if m:
                name = m.group(1)
                number = m.group(2) or m.group(3)
                if number is not None and len(number) > 9:
                    raise self.error(f"section [{name[:20]}...]: the number has {len(number)} "
                                     "digits; allowed: at most 9", no)
                if number is not None and str(int(number)) != number:
                    raise self.error(f"section [{name}]: write the number without leading "
                                     f"zeros, e.g. [{name.rstrip('0123456789')}"
                                     f"{int(number)}]", no)
                if name in sections:
                    raise self.error(f"duplicate section [{name}] (first at line "
                                     f"{sections[name].line})", no)
                current = sections[name] = _Section(name, no)
                continue
            if s.startswith("["):
                raise self.error(f"unknown section {s!r}; expected [System], [Input<k>], "
                                 "[Output<k>] or [Rules]", no)
            if current is None:
                raise self.error(f"expected the [System] section, got {s!r}", no)
            if current.name == "Rules":
                current.rules.append(_Entry(re.split(r"[%#]", s, maxsplit=1)[0].strip(), no))
                continue
            kv = _KEY_VALUE.fullmatch(s)
            if not kv:
                raise self.error(f"expected 'Key=value' in [{current.name}], got {s!r}", no)
            key, value = kv.group(1), kv.group(2).strip()
            mf = _MF_KEY.fullmatch(key)
            if mf and len(mf.group(1)) > 9:
                raise self.error(f"{key[:20]}...: the MF number has {len(mf.group(1))} digits; "
                                 "allowed: at most 9", no)
            if mf and str(int(mf.group(1))) != mf.group(1):
                raise self.error(f"{key}: write the MF number without leading zeros, "
                                 f"e.g. MF{int(mf.group(1))}", no)
            if key in current.entries:
                if not mf:
                    raise self.error(f"duplicate key {key!r} in [{current.name}] (first at "
                                     f"line {current.entries[key].line})", no)
                current.mf_duplicates = True
                self.warnings.append(
                    f"{self.path or '.fis text'}, line {no}: duplicate key {key} in "
                    f"[{current.name}] (first at line {current.entries[key].line}); the MF "
                    "lines are read in file order, as MATLAB does")
            else:
                current.entries[key] = _Entry(value, no)
            if mf:
                current.mfs.append(_Entry(value, no))
        return sections

    # ---------------------------------------------------------------- values
    def string(self, e: _Entry, key: str) -> str:
        m = _QUOTED.fullmatch(e.value)
        if not m:
            raise self.error(f"{key}: expected a quoted string like {key}='...', "
                             f"got {e.value!r}", e.line)
        return m.group(1)

    def integer(self, e: _Entry, key: str) -> int:
        if not re.fullmatch(r"\d+", e.value):
            raise self.error(f"{key}: expected a non-negative integer, got {e.value!r}", e.line)
        if len(e.value) > 9:
            raise self.error(f"{key}: {e.value[:20]}... has {len(e.value)} digits; allowed: "
                             "at most 9", e.line)
        return int(e.value)

    def numbers(self, text: str, what: str, line: int) -> list[float]:
        out = []
        for tok in (t for t in re.split(r"[\s,]+", text.strip()) if t):
            try:
                v = float(tok)
            except ValueError:
                raise self.error(f"{what}: {tok[:40]!r} is not a number", line) from None
            if not math.isfinite(v) and tok.lower().lstrip("+-") not in ("inf", "infinity"):
                raise self.error(f"{what}: {tok[:40]!r} overflows a float; allowed: finite "
                                 "numbers", line)
            out.append(v)
        return out

    def require(self, sec: _Section, key: str) -> _Entry:
        if key not in sec.entries:
            raise self.error(f"[{sec.name}] has no {key}= line", sec.line)
        return sec.entries[key]

    def choice(self, sec: _Section, key: str) -> str:
        e = self.require(sec, key)
        v = self.string(e, key)
        if v not in _METHODS[key]:
            raise self.error(f"{key} {v!r} is not supported; expected one of "
                             f"{list(_METHODS[key])}", e.line)
        return v

    # ---------------------------------------------------------------- variables
    def variable(self, sec: _Section, kind: Literal["input", "output"], system_type: str,
                 n_inputs: int) -> InputVariable:
        allowed = {"Name", "Range", "NumMFs"}
        for key, e in sec.entries.items():
            if key not in allowed and not re.fullmatch(r"MF\d+", key):
                raise self.error(f"unknown key {key!r} in [{sec.name}]; expected Name, Range, "
                                 "NumMFs and MF1, MF2, ...", e.line)
        name_e = self.require(sec, "Name")
        name = self.string(name_e, "Name")
        if not name:
            raise self.error("Name: a variable needs a non-empty name", name_e.line)
        range_e = self.require(sec, "Range")
        m = _VECTOR.fullmatch(range_e.value)
        rng = self.numbers(m.group(1), "Range", range_e.line) if m else []
        if len(rng) != 2:
            raise self.error(f"Range: expected [lo hi], got {range_e.value!r}", range_e.line)
        lo, hi = rng
        sugeno_out = kind == "output" and system_type == "sugeno"
        if not (math.isfinite(lo) and math.isfinite(hi) and (lo <= hi if sugeno_out else lo < hi)):
            rel = "<=" if sugeno_out else "<"
            raise self.error(f"Range: expected finite lo {rel} hi, got {range_e.value!r}",
                             range_e.line)
        if max(abs(lo), abs(hi)) > MAX_MAGNITUDE:
            raise self.error(f"Range={range_e.value}: both ends must lie in "
                             f"[-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] (beyond, the centroid's "
                             "moments overflow)", range_e.line)
        n_mf_e = self.require(sec, "NumMFs")
        n_mf = self.integer(n_mf_e, "NumMFs")
        for key, e in sec.entries.items():
            if key.startswith("MF") and not 1 <= int(key[2:]) <= n_mf:
                raise self.error(f"{key} is beyond NumMFs={n_mf}", e.line)
        if sec.mf_duplicates:
            if len(sec.mfs) != n_mf:
                raise self.error(f"[{sec.name}] has NumMFs={n_mf} but {len(sec.mfs)} MF lines",
                                 n_mf_e.line)
        else:
            for j in range(1, n_mf + 1):
                if f"MF{j}" not in sec.entries:
                    raise self.error(f"[{sec.name}] has NumMFs={n_mf} but no MF{j}= line",
                                     n_mf_e.line)
        entries = sec.mfs if sec.mf_duplicates else [sec.entries[f"MF{j}"]
                                                     for j in range(1, n_mf + 1)]
        terms = [self.term(e, kind, system_type, n_inputs) for e in entries]
        first: dict[str, int] = {}
        for e, t in zip(entries, terms, strict=True):
            if t.name in first:
                self.warnings.append(f"{self.path or '.fis text'}, line {e.line}: MF name "
                                     f"{t.name!r} is used twice in [{sec.name}] (first at line "
                                     f"{first[t.name]}); rules index MFs, so both are kept")
            first.setdefault(t.name, e.line)
        try:
            if kind == "input":
                return InputVariable(name, (lo, hi), tuple(terms))
            return OutputVariable(name, (lo, hi), tuple(terms))
        except (TypeError, ValueError) as exc:
            raise self.error(str(exc), range_e.line) from None

    def term(self, e: _Entry, kind: str, system_type: str, n_inputs: int) -> Term:
        m = _MF.fullmatch(e.value)
        if not m:
            raise self.error(f"expected MF<k>='name':'type',[p1 p2 ...], got {e.value!r}",
                             e.line)
        rest = m.group("rest").strip()
        if rest.startswith(",") and "[" in rest:
            raise self.error(f"{_TYPE2} (this MF has lower-MF parameters {rest[1:]!r})",
                             e.line)
        if rest:
            raise self.error(f"unexpected text {rest!r} after the MF parameters", e.line)
        name, mf_type = m.group("name"), m.group("type")
        if mf_type in _REFUSED_MF:
            raise self.error(f"MF type {mf_type!r}: {_REFUSED_MF[mf_type]}", e.line)
        params = self.numbers(m.group("params"), "MF parameters", e.line)
        sugeno_out = kind == "output" and system_type == "sugeno"
        shapes = (*_SHAPES, "discretemf")
        allowed = _SUGENO_MF if sugeno_out else tuple(t for t in shapes if t != "constant")
        if kind == "output" and system_type == "hybrid":
            allowed = (*allowed, *_SUGENO_MF)
        if mf_type in _REFUSED_MF:
            raise self.error(f"MF type {mf_type!r}: {_REFUSED_MF[mf_type]}", e.line)
        if mf_type not in allowed:
            what = ("a sugeno output" if sugeno_out else
                    "a mamdani output" if kind == "output" else "an input")
            known = mf_type in shapes or mf_type == "linear"
            raise self.error(
                f"MF type {mf_type!r} {'cannot be used for' if known else 'is not supported for'}"
                f" {what}; expected one of {list(allowed)}", e.line)
        if not name:
            raise self.error("an MF needs a non-empty name", e.line)
        try:
            term = _make_term(mf_type, name, params, n_inputs)
        except (TypeError, ValueError) as exc:
            raise self.error(f"MF {name!r} ({mf_type}): {exc}", e.line) from None
        for p in term.params:
            if abs(p) > MAX_MAGNITUDE and not math.isinf(p):
                raise self.error(f"MF {name!r} ({mf_type}): parameter {p!r} must lie in "
                                 f"[-{MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] (beyond, its "
                                 "arithmetic overflows)", e.line)
        return term

    # ---------------------------------------------------------------- rules
    def rule(self, e: _Entry, inputs: Sequence[InputVariable],
             outputs: Sequence[OutputVariable], system_type: str) -> Rule:
        n_in, n_out = len(inputs), len(outputs)
        ins = "i1" if n_in == 1 else f"i1 ... i{n_in}"
        outs = "o1" if n_out == 1 else f"o1 ... o{n_out}"
        form = (f"expected '{ins}, {outs} (weight) : connective' with {n_in} input and "
                f"{n_out} output indices")
        m = _RULE.fullmatch(e.value)
        if not m:
            raise self.error(f"{form}, got {e.value!r}", e.line)
        idx_text = m.group("idx")
        if idx_text.count(",") > 1:
            raise self.error(f"{form}, got {e.value!r}", e.line)
        if "," in idx_text:
            ante_t, cons_t = (p.split() for p in idx_text.split(","))
        else:  # no comma: the first n_in indices are the antecedent
            toks = idx_text.split()
            ante_t, cons_t = toks[:n_in], toks[n_in:]
        if len(ante_t) != n_in or len(cons_t) != n_out:
            raise self.error(f"{form}, got {len(ante_t)} and {len(cons_t)} in {e.value!r}",
                             e.line)
        bad = [t for t in ante_t + cons_t if not _INDEX.fullmatch(t)]
        if bad:
            raise self.error(f"MF index {bad[0][:40]!r} is not an integer ({form})", e.line)
        codes = [self.index_code(t, e.line, form) for t in ante_t + cons_t]
        ante, cons = [c[0] for c in codes[:n_in]], [c[0] for c in codes[n_in:]]
        hedges = tuple(c[1] for c in codes)
        for idx, var, what in [(i, v, "input") for i, v in zip(ante, inputs, strict=True)] + [
                (i, v, "output") for i, v in zip(cons, outputs, strict=True)]:
            if abs(idx) > len(var.terms):
                raise self.error(f"index {idx} refers to MF {abs(idx)} of {what} {var.name!r}, "
                                 f"which has {len(var.terms)} MFs", e.line)
        if any("any" in h for h in hedges[n_in:]):
            raise self.error("the hedge code .99 ('any') cannot be used on an output", e.line)
        try:
            weight = float(m.group("w"))
        except ValueError:
            raise self.error(f"rule weight {m.group('w')!r} is not a number", e.line) from None
        if not 0.0 <= weight <= 1.0:
            raise self.error(f"rule weight {m.group('w')} must lie in [0, 1]", e.line)
        conn = m.group("conn")
        if conn not in ("1", "2"):
            raise self.error(f"connective {conn!r}: expected 1 (AND) or 2 (OR)", e.line)
        if system_type in ("sugeno", "tsukamoto") and any(i < 0 for i in cons):
            self.not_consequents.append(e.line)
        return Rule(tuple(ante), tuple(cons), weight, "and" if conn == "1" else "or", hedges)

    def index_code(self, tok: str, line: int, form: str) -> tuple[int, tuple[str, ...]]:
        """An MF index, possibly a float: ``2.000`` is 2; fuzzylite's and Octave's
        fractions are hedges (``.2`` very, ``.3`` extremely, ``-2.3`` not extremely)."""
        v = float(tok)
        whole = math.floor(abs(v))
        frac = round((abs(v) - whole) * 100)
        if abs((abs(v) - whole) * 100 - frac) > 1e-6 or frac not in (0, *_HEDGE_CODES):
            raise self.error(f"MF index {tok!r} is not an integer, nor an integer plus a hedge "
                             f"code .01/.05/.2/.3/.4/.99 ({form})", line)
        hs = _HEDGE_CODES.get(frac, ())
        sign = -1 if v < 0 else 1
        if hs == ("any",):
            if whole != 0:
                raise self.error(f"MF index {tok!r}: the hedge code .99 ('any') stands for "
                                 "the term, so its index must be 0", line)
            return 0, (("not",) if sign < 0 else ()) + hs
        if whole == 0 and hs:
            raise self.error(f"MF index {tok!r}: a hedge needs a term index", line)
        return sign * whole, hs

    # ---------------------------------------------------------------- system
    def check_version(self, system: _Section) -> None:
        """Refuse type-2 files first (their other content gives less helpful errors);
        note an unknown Version."""
        if "Version" in system.entries:
            ve = system.entries["Version"]
            if ve.value.startswith("3"):
                raise self.error(f"{_TYPE2}; this file has Version={ve.value}", ve.line)
            if ve.value not in _KNOWN_VERSIONS:
                self.warnings.append(f"{self.path or '.fis text'}, line {ve.line}: "
                                     f"Version={ve.value} is unknown (known: "
                                     f"{', '.join(_KNOWN_VERSIONS)}); read as Version=2.0")
        if "TypeReductionMethod" in system.entries:
            raise self.error(f"{_TYPE2}; this file has a TypeReductionMethod",
                             system.entries["TypeReductionMethod"].line)

    def engine(self) -> Engine:
        secs = self.sections()
        if "System" not in secs:
            raise self.error("no [System] section", None)
        system = secs["System"]
        self.check_version(system)
        for key, e in system.entries.items():
            if key not in _SYSTEM_KEYS:
                raise self.error(f"unknown key {key!r} in [System]; expected one of "
                                 f"{list(_SYSTEM_KEYS)}", e.line)
        name = self.string(self.require(system, "Name"), "Name")
        type_e = self.require(system, "Type")
        system_type = self.string(type_e, "Type")
        if system_type not in ("mamdani", "sugeno", "tsukamoto", "hybrid"):
            raise self.error(f"Type {system_type!r} is not supported; expected 'mamdani', "
                             "'sugeno', 'tsukamoto' or 'hybrid'", type_e.line)
        n_in = self.integer(self.require(system, "NumInputs"), "NumInputs")
        n_out = self.integer(self.require(system, "NumOutputs"), "NumOutputs")
        methods = {key: self.choice(system, key) for key in _METHODS}
        defuzz_e = system.entries["DefuzzMethod"]
        sugeno_defuzz = methods["DefuzzMethod"] in ("wtaver", "wtsum")
        if (system_type in ("sugeno", "tsukamoto")) != sugeno_defuzz:
            allowed = "'wtaver' or 'wtsum'" if system_type in ("sugeno", "tsukamoto") else \
                "'centroid', 'bisector', 'mom', 'som' or 'lom'"
            raise self.error(f"DefuzzMethod {methods['DefuzzMethod']!r} does not suit a "
                             f"{system_type} system; expected {allowed}", defuzz_e.line)
        for prefix, count in (("Input", n_in), ("Output", n_out)):
            for key, sec in secs.items():
                if key.startswith(prefix) and not 1 <= int(key[len(prefix):]) <= count:
                    raise self.error(f"section [{key}] is beyond Num{prefix}s={count}",
                                     sec.line)
            for k in range(1, count + 1):
                if f"{prefix}{k}" not in secs:
                    raise self.error(f"Num{prefix}s={count} but there is no [{prefix}{k}] "
                                     "section", system.entries[f"Num{prefix}s"].line)
        inputs = [self.variable(secs[f"Input{k}"], "input", system_type, n_in)
                  for k in range(1, n_in + 1)]
        outputs = [cast(OutputVariable,
                        self.variable(secs[f"Output{k}"], "output", system_type, n_in))
                   for k in range(1, n_out + 1)]
        seen: dict[str, str] = {}
        for sec_name, var in [(f"Input{k + 1}", v) for k, v in enumerate(inputs)] + [
                (f"Output{k + 1}", v) for k, v in enumerate(outputs)]:
            if var.name in seen:
                raise self.error(f"variable name {var.name!r} is used by [{seen[var.name]}] "
                                 f"and [{sec_name}]", secs[sec_name].entries["Name"].line)
            seen[var.name] = sec_name
        rules_sec = secs.get("Rules")
        lines = rules_sec.rules if rules_sec else []
        rules = [self.rule(e, inputs, outputs, system_type) for e in lines if e.value]
        where = self.path or ".fis text"
        if self.not_consequents:
            self.warnings.append(
                f"{where}: NOT consequents in a sugeno system (rule lines "
                f"{', '.join(map(str, self.not_consequents))}); MATLAB's evalfis refuses "
                "these, this engine uses the output term |index| and ignores the NOT")
        if "NumRules" in system.entries:
            nr_e = system.entries["NumRules"]
            n_rules = self.integer(nr_e, "NumRules")
            if n_rules != len(rules):
                self.warnings.append(f"{where}, line {nr_e.line}: NumRules={n_rules} but "
                                     f"[Rules] has {len(rules)} rule lines; the rule lines "
                                     "are used")
        try:
            return Engine(
                inputs=tuple(inputs), outputs=tuple(outputs), rules=tuple(rules), name=name,
                type=cast(SystemType, system_type),
                and_method=cast(AndMethod, methods["AndMethod"]),
                or_method=cast(OrMethod, methods["OrMethod"]),
                implication=cast(AndMethod, methods["ImpMethod"]),
                aggregation=cast(OrMethod, methods["AggMethod"]),
                defuzzifier=cast(Defuzzifier, methods["DefuzzMethod"]),
            )
        except (TypeError, ValueError) as exc:  # checked above; kept as a safety net
            raise self.error(str(exc), system.line) from None


def loads_fis(text: str, *, path: str | PathLike[str] | None = None) -> Engine:
    """Read a type-1 fuzzy system from the text of a MATLAB ``.fis`` file.

    ``path`` only labels error messages.  Raises :class:`FisFormatError` (a
    ``ValueError``) naming the line and what was expected.
    """
    reader = _Reader(text, path)
    engine = reader.engine()
    for message in reader.warnings:
        warnings.warn(message, FisWarning, stacklevel=2)
    return engine


def read_system_text(path: str | PathLike[str]) -> str:
    """The text of a fuzzy-system file (``.fis``, ``.fll``, ``.fcl``): its bytes
    within the input size cap (:func:`fuzzycoupling.files.read_bytes`, which
    ``$FUZZYCOUPLING_MAX_INPUT_BYTES`` sets), decoded as UTF-8 (a BOM is dropped),
    else cp1252, else Latin-1, which decodes any bytes.

    Raises :class:`FisFormatError` naming the file when it cannot be read, is too
    large or holds NUL bytes.
    """
    data = read_bytes(path, FisFormatError, what="fuzzy-system file")
    if b"\x00" in data:
        raise FisFormatError("the file holds NUL bytes: it is not a text file", None, path)
    return _decode(data)


def read_fis(path: str | PathLike[str]) -> Engine:
    """Read a type-1 fuzzy system from a MATLAB ``.fis`` file (UTF-8, cp1252 or Latin-1).

    Raises :class:`FisFormatError` as :func:`loads_fis` does, and when the file cannot
    be read (:func:`read_system_text`).
    """
    reader = _Reader(read_system_text(path), path)
    engine = reader.engine()
    for message in reader.warnings:
        warnings.warn(message, FisWarning, stacklevel=2)
    return engine


# --------------------------------------------------------------------------- writing
def _num(x: float) -> str:
    return repr(float(x))


def _vector(values: Sequence[float]) -> str:
    return "[" + " ".join(_num(v) for v in values) + "]"


def _quoted(what: str, name: str) -> str:
    if "\n" in name or "\r" in name:
        raise ValueError(f"{what} {name!r} cannot be written to a .fis file: it has a line "
                         "break")
    return f"'{name}'"


def dumps_fis(engine: Engine) -> str:
    """The ``Version=2.0`` ``.fis`` text of ``engine``, with ``repr``-exact numbers."""
    for no, r in enumerate(engine.rules, start=1):
        if r.chained:
            raise ValueError(f"rule {no}: a condition on an output (a chained rule) has no "
                             ".fis form; write .fll or .fcl")
    lost = [f"{v.name!r}: {what}" for v in engine.inputs + engine.outputs
            for what, on in (("lock_range", v.lock_range),
                             ("lock_previous", getattr(v, "lock_previous", False)),
                             (f"resolution={getattr(v, 'resolution', None)}",
                              getattr(v, "resolution", None) is not None)) if on]
    if lost:
        warnings.warn(f"a .fis file cannot hold {', '.join(lost)} (evaluation options of "
                      "fuzzylite mode); they are not written", FisWarning, stacklevel=2)
    if any(r.hedges and any(h and h[0] == "not" for h in r.hedges[len(engine.inputs):])
           for r in engine.rules):
        raise ValueError("a consequent hedge 'not' (fuzzylite) has no .fis code: a negative "
                         ".fis consequent is MATLAB's complement of the output term")
    out = [
        "[System]",
        f"Name={_quoted('system name', engine.name)}",
        f"Type='{engine.type}'",
        "Version=2.0",
        f"NumInputs={len(engine.inputs)}",
        f"NumOutputs={len(engine.outputs)}",
        f"NumRules={len(engine.rules)}",
        f"AndMethod='{engine.and_method}'",
        f"OrMethod='{engine.or_method}'",
        f"ImpMethod='{engine.implication}'",
        f"AggMethod='{engine.aggregation}'",
        f"DefuzzMethod='{engine.defuzzifier}'",
    ]
    variables: list[tuple[str, InputVariable]] = [
        (f"Input{k + 1}", v) for k, v in enumerate(engine.inputs)] + [
        (f"Output{k + 1}", v) for k, v in enumerate(engine.outputs)]
    for header, var in variables:
        if isinstance(var, OutputVariable) and var.default is not None \
                and var.default != 0.5 * (var.range[0] + var.range[1]):
            warnings.warn(f"output {var.name!r}: default={var.default!r} cannot be stored in a "
                          ".fis file; a reader will use the middle of the range",
                          FisWarning, stacklevel=2)
        out += ["", f"[{header}]", f"Name={_quoted('variable name', var.name)}",
                f"Range={_vector(var.range)}", f"NumMFs={len(var.terms)}"]
        for j, t in enumerate(var.terms, start=1):
            out.append(f"MF{j}={_quoted('MF name', t.name)}:'{t.mf_type}',"
                       f"{_vector(_file_params(t))}")
    out += ["", "[Rules]"]
    n_in = len(engine.inputs)
    for no, r in enumerate(engine.rules):
        codes = [_index_code(i, r.hedges_of(p), no) for p, i in
                 enumerate(r.antecedent + r.consequent)]
        ante = " ".join(codes[:n_in])
        cons = " ".join(codes[n_in:])
        out.append(f"{ante}, {cons} ({_num(r.weight)}) : {1 if r.connective == 'and' else 2}")
    return "\n".join(out) + "\n"


def _index_code(index: int, hedges: tuple[str, ...], rule: int) -> str:
    if not hedges:
        return str(index)
    if hedges[0] == "not" and index == 0:
        index, hedges = -0, hedges[1:]
        sign = "-"
    else:
        sign = "-" if index < 0 else ""
    code = _CODE_OF_HEDGES.get(hedges)
    if code is None:
        raise ValueError(f"rule {rule + 1}: hedges {list(hedges)} have no .fis code; a .fis "
                         "file can hold one of seldom, somewhat, very, extremely, 'very very' "
                         "or any per index")
    return f"{sign}{abs(index)}.{code:02d}" if code != 99 else f"{sign}0.99"


def write_fis(engine: Engine, path: str | PathLike[str], *, encoding: str = "utf-8") -> None:
    """Write ``engine`` to ``path`` as a ``.fis`` file (LF line ends, ``encoding``),
    atomically (:func:`fuzzycoupling.files.write_text`)."""
    write_text(path, dumps_fis(engine), encoding=encoding)
