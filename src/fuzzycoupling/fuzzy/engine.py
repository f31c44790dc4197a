"""The fuzzy inference system: :class:`Engine`.

An engine holds input and output variables (:mod:`~fuzzycoupling.fuzzy.variable`),
rules (:mod:`~fuzzycoupling.fuzzy.rule`) and the operators that combine them.  The
vocabulary is fuzzylite's (``Engine``, ``InputVariable``, ``OutputVariable``,
``Term``, ``Rule``); the systems are type-1 Mamdani, Sugeno, Tsukamoto or hybrid
(Mamdani and Sugeno outputs in one system).  ``compat`` picks one of three
evaluation modes:

* ``"exact"`` (default): inputs outside their range are clamped to it (or refused,
  with ``on_out_of_range="error"``); NaN or inf inputs raise :class:`ValueError`
  naming the input; Mamdani outputs are defuzzified exactly over the output
  range (see :mod:`fuzzycoupling.fuzzy.kernel`); when no rule fires, an output
  takes its declared ``default``.
* ``"matlab"``: reproduces MATLAB's ``evalfis``: Mamdani defuzzification over
  ``num_samples`` (101) points of the output range; a NaN input, or no rule
  firing, gives the middle of each output range; inputs are not clamped.
* ``"fuzzylite"``: reproduces fuzzylite 6: integral defuzzifiers sampled at each
  output's ``resolution`` midpoints, ``default: nan``, ``lock_previous``.

The compiled kernel evaluates the systems it implements (:attr:`Engine.compiled`);
the rest take the numpy path (:mod:`fuzzycoupling.fuzzy._general`).  Evaluation
accepts scalars or arrays (broadcast against each other); a scalar call returns a
Python ``float`` (or a tuple of floats for several outputs) and gives bit-for-bit
the same numbers as the same point inside a batch.

``str(engine)`` is the system as file text; the file formats build on the engine,
so they give it that text (:func:`set_text_format`) rather than the engine
importing them.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import ModuleType
from typing import Any, Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzycoupling.fuzzy import _general
from fuzzycoupling.fuzzy import layout as L
from fuzzycoupling.fuzzy.membership import Constant, Linear
from fuzzycoupling.fuzzy.rule import Rule
from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable
from fuzzycoupling.validate import invalid

__all__ = ["Engine", "set_text_format"]

TNORMS = ("min", "prod", "bounded_difference", "drastic_product", "einstein_product",
          "hamacher_product", "nilpotent_minimum")
SNORMS = ("max", "probor", "sum", "bounded_sum", "normalized_sum", "drastic_sum", "einstein_sum",
          "hamacher_sum", "nilpotent_maximum")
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
_AND = {"min": L.AND_MIN, "prod": L.AND_PROD}
_OR = {"max": L.OR_MAX, "probor": L.OR_PROBOR}
_IMP = {"min": L.IMP_MIN, "prod": L.IMP_PROD}
_AGG = {"max": L.AGG_MAX, "sum": L.AGG_SUM, "probor": L.AGG_PROBOR}
_DEFUZZ = {
    "centroid": L.DEF_CENTROID, "bisector": L.DEF_BISECTOR, "mom": L.DEF_MOM,
    "som": L.DEF_SOM, "lom": L.DEF_LOM, "wtaver": L.DEF_WTAVER, "wtsum": L.DEF_WTSUM,
}
_TYPES = {"mamdani": L.TYPE_MAMDANI, "sugeno": L.TYPE_SUGENO}
_ALL_TYPES = ("mamdani", "sugeno", "tsukamoto", "hybrid")
_NUMBER_TYPES = frozenset({float, int})
_FLOAT_TYPE = frozenset({float})
_TSUKAMOTO = ("rampmf", "sigmf", "smf", "zmf", "concavemf")


def _choice(field_name: str, value: object, allowed: Mapping[str, int] | Sequence[str]) -> None:
    if value not in allowed:
        raise invalid(field_name, value, f"one of {sorted(allowed)}")


def _duplicates(names: Sequence[str]) -> list[str]:
    return sorted(n for n, c in Counter(names).items() if c > 1)


@dataclass(frozen=True)
class CompiledSpec:
    """A system compiled for the kernel: two flat arrays (see ``kernel.pack``).

    Compiled code evaluates row ``n`` of ``X`` into ``Y`` with
    ``kernel.infer_row(X, Y, n, spec.fspec, spec.ispec, fwork, iwork)``, where
    ``fwork, iwork = kernel.make_work(spec.ispec)`` is scratch space reused across calls.
    """

    fspec: NDArray[np.float64]
    ispec: NDArray[np.int64]


_KERNEL: ModuleType | None = None


def _kernel() -> ModuleType:
    """The compiled kernel, imported on first use: reading, writing or converting a
    system compiles nothing.  Kept in :data:`_KERNEL`, so that a hot call pays no
    import statement."""
    global _KERNEL
    if _KERNEL is None:
        from fuzzycoupling.fuzzy import kernel

        _KERNEL = kernel
    return _KERNEL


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
    num_samples: int = 101
    compat: Compat = "exact"
    _spec: CompiledSpec | None = field(init=False, repr=False, compare=False)
    _kernel: bool = field(init=False, repr=False, compare=False)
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
        # packed on first use (:meth:`_packed`): packing compiles numba code, which
        # reading, writing or converting a file does not need
        object.__setattr__(self, "_spec", None)
        object.__setattr__(self, "_kernel", self.compiled)
        object.__setattr__(self, "_locked", any(o.lock_range for o in self.outputs))
        # a scalar call of a one-output system of <= 4 inputs goes straight to the kernel
        object.__setattr__(self, "_scalar_kernel", self._kernel and not self._locked
                           and len(self.outputs) == 1 and len(self.inputs) <= 4)

    def _packed(self) -> CompiledSpec | None:
        """The compiled spec, packed on first use, or None when the numpy path evaluates
        this system."""
        spec = self._spec
        if spec is None and self._kernel:
            spec = self._compile()
            object.__setattr__(self, "_spec", spec)
        return spec

    def _check_options(self) -> None:
        _choice("Engine.type", self.type, _ALL_TYPES)
        _choice("Engine.and_method", self.and_method, TNORMS)
        _choice("Engine.or_method", self.or_method, SNORMS)
        _choice("Engine.implication", self.implication, TNORMS)
        _choice("Engine.aggregation", self.aggregation, SNORMS)
        _choice("Engine.defuzzifier", self.defuzzifier, _DEFUZZ)
        _choice("Engine.compat", self.compat, ("exact", "matlab", "fuzzylite"))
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
        matlab = self.compat == "matlab"
        k = _kernel()
        fspec, ispec = k.pack(var_f, var_nterm, kinds, pars, rule_idx, rule_w, rule_or, n_in,
                              n_out, methods, matlab, self.num_samples, not matlab, kmax)
        fspec.setflags(write=False)
        ispec.setflags(write=False)
        return CompiledSpec(fspec, ispec)

    @property
    def spec(self) -> CompiledSpec:
        """The compiled arrays, for calling :func:`~fuzzycoupling.fuzzy.kernel.infer_row`
        from other compiled code (only for systems the kernel evaluates: :attr:`compiled`)."""
        spec = self._packed()
        if spec is None:
            raise ValueError(f"engine {self.name!r} is evaluated by the numpy path (it uses "
                             "fuzzylite terms, norms, hedges, a Tsukamoto or hybrid type, or "
                             "compat='fuzzylite'); it has no compiled spec")
        return spec

    def _with_general_kernel(self) -> Engine:
        """Internal, for the benchmark and the tests that compare the kernel's paths: a
        copy whose compiled spec never takes the one-pass or the Ruspini centroid (see
        :func:`~fuzzycoupling.fuzzy.kernel.general_path_spec`).  The same results as the
        one-pass path; within a few ulps of the Ruspini path."""
        k = _kernel()
        new = replace(self)
        spec = self._packed()
        if spec is not None:
            object.__setattr__(new, "_spec", CompiledSpec(*k.general_path_spec(
                spec.fspec, spec.ispec)))
        return new

    def with_options(self, **changes: Any) -> Engine:
        """A copy with some fields changed, e.g. ``engine.with_options(compat="matlab")``
        (:func:`dataclasses.replace`: the copy is checked as a new engine is)."""
        return replace(self, **changes)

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
        spec = self._packed()
        if spec is not None:
            k = _KERNEL or _kernel()
            Y = np.empty((X.shape[0], len(self.outputs)))
            k.evaluate_into(X, Y, spec.fspec, spec.ispec)
        else:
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
            scalars = cast("tuple[float, ...]", inputs)  # every input is an int or a float
            xs = list(scalars) if kinds == _FLOAT_TYPE else [float(v) for v in scalars]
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
            spec = self._spec if self._spec is not None else self._packed()
            if spec is not None:
                k = _KERNEL or _kernel()
            if self._scalar_kernel and spec is not None:
                xs += [0.0] * (4 - n_in)
                return float(k.evaluate_scalars(xs[0], xs[1], xs[2], xs[3], spec.fspec,
                                                spec.ispec))
            X = np.array([xs], dtype=np.float64)
            if spec is not None and not self._locked:
                Y = np.empty((1, len(self.outputs)))
                k.evaluate_into(X, Y, spec.fspec, spec.ispec)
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
        """The system as file text: MATLAB ``.fis``, or ``.fll`` when a ``.fis`` file
        cannot hold it (the format :func:`set_text_format` registered)."""
        if _text_format is None:  # only while fuzzycoupling.fuzzy is being imported
            return repr(self)
        return _text_format(self)


_text_format: Callable[[Engine], str] | None = None


def set_text_format(dumps: Callable[[Engine], str]) -> None:
    """Make ``str(engine)`` return ``dumps(engine)``.

    :mod:`fuzzycoupling.fuzzy.formats` registers the ``.fis``/``.fll`` text when the
    package is imported: the formats build on the engine, so the engine does not
    import them.
    """
    global _text_format
    _text_format = dumps
