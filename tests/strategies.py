"""Hypothesis strategies shared by the tests (one clearly named function per family)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from hypothesis import strategies as st

from fuzzycoupling.coupling import SafetyLimits
from fuzzycoupling.fuzzy import (
    Bell,
    Binary,
    Concave,
    Constant,
    Cosine,
    DeadZone,
    DiffSigmoid,
    Discrete,
    Engine,
    Gaussian,
    Gaussian2,
    InputVariable,
    Linear,
    OutputVariable,
    PiShape,
    ProdSigmoid,
    Ramp,
    Rectangle,
    Rule,
    SemiEllipse,
    Sigmoid,
    Spike,
    SShape,
    Term,
    Trapezoid,
    Triangle,
    ZShape,
)
from fuzzycoupling.models import (
    CAUSALITIES,
    ENCODER_LOCATIONS,
    FORCE_SHAPES,
    DelayedWall,
    Delays,
    Device,
    ForceProfile,
    FreeMass,
    Hand,
    NoOperator,
    PointMass,
    Sensors,
    Step,
    Wall,
)
from fuzzycoupling.sim import (
    COUPLING_TYPES,
    PASSIVITY_WRAPS,
    CouplingSpec,
    Scenario,
    ScenarioError,
    SimSettings,
    coupling_keys,
    designed_gains,
)

if TYPE_CHECKING:
    from fuzzycoupling.runtime.packet import Command, Sample

# --------------------------------------------------------------------------- .fis engines
# Names as real files have them: spaces, TeX braces, '=', '+', ';', non-ASCII.  A single
# quote is left out: MATLAB's own format has no escape for it.
FIS_NAME_ALPHABET = "abcXYZ019 _-.{}=+;()éü"

_FIS_FLOAT = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


def fis_names() -> st.SearchStrategy[str]:
    """Non-empty names built from :data:`FIS_NAME_ALPHABET`."""
    return st.text(FIS_NAME_ALPHABET, min_size=1, max_size=12)


def _sorted_floats(n: int) -> st.SearchStrategy[list[float]]:
    return st.lists(_FIS_FLOAT, min_size=n, max_size=n).map(sorted)


@st.composite
def fis_membership_terms(draw: st.DrawFn, name: str) -> Term:
    """A triangle, trapezoid or Gaussian with random (valid) parameters."""
    kind = draw(st.sampled_from(["trimf", "trapmf", "gaussmf"]))
    if kind == "trimf":
        return Triangle(name, *draw(_sorted_floats(3)))
    if kind == "trapmf":
        return Trapezoid(name, *draw(_sorted_floats(4)))
    sigma = draw(st.floats(min_value=1e-9, max_value=1e6))
    return Gaussian(name, sigma, draw(_FIS_FLOAT))


@st.composite
def fis_ranges(draw: st.DrawFn) -> tuple[float, float]:
    lo, hi = draw(_sorted_floats(2).filter(lambda p: p[0] < p[1]))
    return lo, hi


@st.composite
def fis_engines(draw: st.DrawFn, max_inputs: int = 3, max_outputs: int = 2,
                max_terms: int = 4, max_rules: int = 6) -> Engine:
    """Random Mamdani or Sugeno engines that a ``.fis`` file can hold exactly."""
    sugeno = draw(st.booleans())
    n_in = draw(st.integers(1, max_inputs))
    n_out = draw(st.integers(1, max_outputs))
    var_names = draw(st.lists(fis_names(), min_size=n_in + n_out, max_size=n_in + n_out,
                              unique=True))

    def term_names() -> list[str]:
        return draw(st.lists(fis_names(), min_size=1, max_size=max_terms, unique=True))

    inputs = tuple(
        InputVariable(var_names[i], draw(fis_ranges()),
                      tuple(draw(fis_membership_terms(n)) for n in term_names()))
        for i in range(n_in))
    outputs = []
    for o in range(n_out):
        names = term_names()
        terms: list[Term] = []
        for n in names:
            if not sugeno:
                terms.append(draw(fis_membership_terms(n)))
            elif draw(st.booleans()):
                terms.append(Constant(n, draw(_FIS_FLOAT)))
            else:
                coeffs = draw(st.lists(_FIS_FLOAT, min_size=n_in + 1, max_size=n_in + 1))
                terms.append(Linear(n, tuple(coeffs)))
        outputs.append(OutputVariable(var_names[n_in + o], draw(fis_ranges()), tuple(terms)))

    def index(var: InputVariable) -> int:
        k = len(var.terms)
        return draw(st.integers(-k, k))

    rules = []
    for _ in range(draw(st.integers(0, max_rules))):
        ante = tuple(index(v) for v in inputs)
        cons = tuple(abs(index(v)) if sugeno else index(v) for v in outputs)
        rules.append(Rule(ante, cons, draw(st.floats(0.0, 1.0)),
                          draw(st.sampled_from(["and", "or"]))))
    if sugeno:
        methods = dict(type="sugeno", defuzzifier=draw(st.sampled_from(["wtaver", "wtsum"])))
    else:
        methods = dict(type="mamdani", defuzzifier=draw(st.sampled_from(
            ["centroid", "bisector", "mom", "som", "lom"])))
    return Engine(
        inputs, tuple(outputs), tuple(rules), name=draw(fis_names()),
        and_method=draw(st.sampled_from(["min", "prod"])),
        or_method=draw(st.sampled_from(["max", "probor"])),
        implication=draw(st.sampled_from(["min", "prod"])),
        aggregation=draw(st.sampled_from(["max", "sum", "probor"])),
        **methods,  # type: ignore[arg-type]
    )


# --------------------------------------------------------------------------- fuzzy properties
_UNIT = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)
_WIDTH = st.floats(min_value=1e-3, max_value=10.0, allow_nan=False, allow_infinity=False)


@st.composite
def membership_terms(draw: st.DrawFn, name: str = "t") -> Term:
    """Any membership shape (including degenerate triangles/trapezoids) with moderate
    parameters, for shape properties such as ``0 <= mu <= 1``."""
    kind = draw(st.sampled_from(["tri", "trap", "dz", "gauss", "gauss2", "bell", "sig",
                                 "dsig", "psig", "z", "s", "pi"]))
    if kind == "tri":
        return Triangle(name, *sorted(draw(st.lists(_UNIT, min_size=3, max_size=3))))
    if kind == "trap":
        return Trapezoid(name, *sorted(draw(st.lists(_UNIT, min_size=4, max_size=4))))
    if kind == "dz":
        h = draw(_WIDTH)
        return DeadZone(name, draw(st.floats(0.0, 1.999)) * h, h, draw(_UNIT))
    if kind == "gauss":
        return Gaussian(name, draw(_WIDTH), draw(_UNIT))
    if kind == "gauss2":
        return Gaussian2(name, draw(_WIDTH), draw(_UNIT), draw(_WIDTH), draw(_UNIT))
    if kind == "bell":
        return Bell(name, draw(_WIDTH), draw(st.floats(0.1, 5.0)), draw(_UNIT))
    if kind in ("sig", "dsig", "psig"):
        args = [draw(_UNIT) for _ in range(4)]
        if kind == "sig":
            return Sigmoid(name, args[0], args[1])
        return (DiffSigmoid if kind == "dsig" else ProdSigmoid)(name, *args)
    a, b, c, d = sorted(draw(st.lists(_UNIT, min_size=4, max_size=4)))
    if kind == "z":
        return ZShape(name, a, b)
    if kind == "s":
        return SShape(name, a, b)
    return PiShape(name, a, b, c, d)


def paper_inputs(margin: float = 0.2) -> st.SearchStrategy[float]:
    """A normalized input of the paper system, up to ``margin`` beyond [-1, 1]."""
    return st.floats(min_value=-1.0 - margin, max_value=1.0 + margin, allow_nan=False)


def paper_dead_zones() -> st.SearchStrategy[float]:
    """Dead-zone widths d, 0 <= d < 1 (Fig. 4)."""
    return st.floats(min_value=0.0, max_value=0.95)


@st.composite
def piecewise_linear_mamdani_engines(draw: st.DrawFn) -> Engine:
    """Two-input Mamdani engines of random triangles/trapezoids and random operators."""

    def pl_term(name: str, lo: float, hi: float) -> Term:
        xs = sorted(draw(st.lists(st.floats(lo - 0.5, hi + 0.5), min_size=4, max_size=4)))
        if draw(st.booleans()):
            return Triangle(name, xs[0], xs[1], xs[3])
        return Trapezoid(name, *xs)

    def variable(cls: type[InputVariable], name: str, lo: float, hi: float) -> InputVariable:
        n = draw(st.integers(1, 4))
        return cls(name, (lo, hi), tuple(pl_term(f"{name}{i}", lo, hi) for i in range(n)))

    lo, hi = draw(st.tuples(_UNIT, _WIDTH).map(lambda p: (p[0], p[0] + p[1])))
    inputs = (variable(InputVariable, "x", -1.0, 1.0), variable(InputVariable, "y", 0.0, 2.0))
    out_var = variable(OutputVariable, "z", lo, hi)
    out = OutputVariable(out_var.name, out_var.range, out_var.terms)
    rules = []
    for _ in range(draw(st.integers(1, 8))):
        ante = tuple(draw(st.integers(-len(v.terms), len(v.terms))) for v in inputs)
        cons = (draw(st.integers(1, len(out.terms))),)
        rules.append(Rule(ante, cons, draw(st.floats(0.0, 1.0)),
                          draw(st.sampled_from(["and", "or"]))))
    return Engine(
        inputs, (out,), tuple(rules),
        and_method=draw(st.sampled_from(["min", "prod"])),
        or_method=draw(st.sampled_from(["max", "probor"])),
        implication=draw(st.sampled_from(["min", "prod"])),
        aggregation=draw(st.sampled_from(["max", "sum", "probor"])),
        defuzzifier=draw(st.sampled_from(["centroid", "bisector", "mom", "som", "lom"])),
    )


# --------------------------------------------------------------------------- .fll / .fcl engines
_KEYWORDS = {"if", "then", "and", "or", "with", "is", "not", "very", "somewhat", "extremely",
             "seldom", "any", "nan", "inf", "none"}
_FL_FLOAT = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


def fuzzylite_names() -> st.SearchStrategy[str]:
    """Identifiers that FLL and FCL both hold and that are no rule keyword or hedge."""
    return st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,7}", fullmatch=True).filter(
        lambda n: n.lower() not in _KEYWORDS and not n.upper().startswith(
            ("END_", "RULE", "TERM", "RANGE", "FUZZIFY", "DEFUZZIFY", "VAR_", "FUNCTION")))


@st.composite
def fuzzylite_terms(draw: st.DrawFn, name: str) -> Term:
    """Any membership term of fuzzylite's vocabulary, with valid parameters."""
    kind = draw(st.sampled_from(["tri", "trap", "gauss", "gauss2", "bell", "sig", "dsig",
                                 "psig", "s", "z", "pi", "ramp", "rect", "binary", "cos",
                                 "spike", "concave", "ellipse", "discrete"]))
    xs = sorted(draw(st.lists(_FL_FLOAT, min_size=4, max_size=4)))
    w = draw(st.floats(1e-3, 1e3))
    simple = {"tri": lambda: Triangle(name, xs[0], xs[1], xs[2]),
              "trap": lambda: Trapezoid(name, *xs),
              "gauss": lambda: Gaussian(name, w, xs[0]),
              "gauss2": lambda: Gaussian2(name, w, xs[0], w * 2, xs[1]),
              "bell": lambda: Bell(name, w, 2.0, xs[0]),
              "sig": lambda: Sigmoid(name, xs[0] / 1e3, xs[1]),
              "dsig": lambda: DiffSigmoid(name, 1.0, xs[0], 2.0, xs[1]),
              "psig": lambda: ProdSigmoid(name, 1.0, xs[0], -2.0, xs[1]),
              "s": lambda: SShape(name, xs[0], xs[1]),
              "z": lambda: ZShape(name, xs[0], xs[1]),
              "pi": lambda: PiShape(name, *xs),
              "ramp": lambda: Ramp(name, xs[1], xs[0]),
              "rect": lambda: Rectangle(name, xs[0], xs[2]),
              "cos": lambda: Cosine(name, xs[0], w),
              "spike": lambda: Spike(name, xs[0], w),
              "ellipse": lambda: SemiEllipse(name, xs[0], xs[0] + w)}
    if kind in simple:
        return simple[kind]()
    if kind == "binary":
        return Binary(name, xs[0], draw(st.sampled_from([xs[0] + w, xs[0] - w])))
    if kind == "concave":
        return Concave(name, xs[0], xs[0] + draw(st.sampled_from([w, -w])))
    n = draw(st.integers(1, 4))
    pts = sorted(draw(st.lists(_FL_FLOAT, min_size=n, max_size=n)))
    ys = draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n))
    return Discrete(name, tuple(v for xy in zip(pts, ys, strict=True) for v in xy))


@st.composite
def fuzzylite_engines(draw: st.DrawFn, resolution: bool = True) -> Engine:
    """Random engines of fuzzylite's vocabulary that ``.fll`` (and, without a
    ``resolution``, ``.fcl``) hold exactly: Mamdani, Sugeno or hybrid; any T-/S-norm;
    hedges; weights; ``default`` nan or a number; lock flags."""
    kind = draw(st.sampled_from(["mamdani", "sugeno", "hybrid"]))
    n_in, n_out = draw(st.integers(1, 3)), draw(st.integers(1, 2))
    names = draw(st.lists(fuzzylite_names(), min_size=n_in + n_out, max_size=n_in + n_out,
                          unique_by=str.lower))

    def term_names() -> list[str]:
        return draw(st.lists(fuzzylite_names(), min_size=1, max_size=3, unique=True))

    inputs = tuple(InputVariable(names[i], draw(fis_ranges()),
                                 tuple(draw(fuzzylite_terms(n)) for n in term_names()),
                                 lock_range=draw(st.booleans())) for i in range(n_in))
    outputs = []
    for o in range(n_out):
        sugeno = kind == "sugeno" or (kind == "hybrid" and o == 0)
        terms: list[Term] = [
            (Constant(n, draw(_FL_FLOAT)) if draw(st.booleans()) else
             Linear(n, tuple(draw(st.lists(_FL_FLOAT, min_size=n_in + 1, max_size=n_in + 1)))))
            if sugeno else draw(fuzzylite_terms(n)) for n in term_names()]
        default = draw(st.sampled_from([math.nan, None, 0.5]))
        outputs.append(OutputVariable(
            names[n_in + o], draw(fis_ranges()), tuple(terms), default=default,
            lock_range=draw(st.booleans()), lock_previous=draw(st.booleans()),
            resolution=draw(st.sampled_from([None, 200])) if resolution and not sugeno
            else None))
    hedge_lists = st.lists(st.sampled_from(["very", "somewhat", "extremely", "seldom"]),
                           max_size=2).map(tuple)
    rules = []
    for _ in range(draw(st.integers(1, 5))):
        ante = [draw(st.integers(-len(v.terms), len(v.terms))) for v in inputs]
        ante[0] = ante[0] or 1
        cons = [draw(st.integers(0, len(v.terms))) for v in outputs]
        cons[-1] = cons[-1] or 1
        hedges = [draw(hedge_lists) if i else () for i in ante] + [
            draw(hedge_lists) if c else () for c in cons]
        rules.append(Rule(tuple(ante), tuple(cons), draw(st.floats(0.0, 1.0)),
                          draw(st.sampled_from(["and", "or"])), tuple(hedges)))
    from fuzzycoupling.fuzzy.engine import SNORMS, TNORMS

    return Engine(
        inputs, tuple(outputs), tuple(rules), name=draw(fuzzylite_names()), type=kind,
        and_method=draw(st.sampled_from(TNORMS)), or_method=draw(st.sampled_from(SNORMS)),
        implication=draw(st.sampled_from(TNORMS)),
        aggregation=draw(st.sampled_from(SNORMS)),
        defuzzifier="wtaver" if kind == "sugeno" else draw(st.sampled_from(
            ["centroid", "bisector", "mom", "som", "lom"])),
    )


# --------------------------------------------------------------------------- runtime packets
# (the runtime package loads only for the tests that draw packets)
_F32 = st.floats(width=32, allow_nan=False)


def packet_samples() -> st.SearchStrategy[Sample]:
    """Device samples: any sequence number and timestamp, f32 position and force, no
    flag (every sample flag bit is reserved)."""
    from fuzzycoupling.runtime.packet import Sample

    return st.builds(Sample, seq=st.integers(0, 2**32 - 1),
                     timestamp_ns=st.integers(0, 2**64 - 1), position=_F32, force=_F32,
                     flags=st.just(0))


def packet_commands() -> st.SearchStrategy[Command]:
    """Torque commands: any sequence number and timestamp, f32 torque, E-stop or not."""
    from fuzzycoupling.runtime.packet import FLAG_ESTOP, Command

    return st.builds(Command, seq=st.integers(0, 2**32 - 1),
                     timestamp_ns=st.integers(0, 2**64 - 1), torque=_F32,
                     flags=st.sampled_from([0, FLAG_ESTOP]))


# --------------------------------------------------------------------------- hostile inputs
#: The largest finite float and its neighbours: sums and products of these overflow.
HUGE = (1.7976931348623157e308, 1e308, 1e300, 1e200, 5e-324, 2.2250738585072014e-308)


def huge_finite_floats() -> st.SearchStrategy[float]:
    """Finite floats weighted towards the overflow edge (±1e300 .. ±1.8e308) and the
    subnormal end, beside ordinary values."""
    edge = st.sampled_from(HUGE + tuple(-h for h in HUGE))
    big = st.floats(min_value=1e250, max_value=1.7976931348623157e308)
    return st.one_of(edge, big, big.map(lambda v: -v),
                     st.floats(allow_nan=False, allow_infinity=False))


def huge_numbers() -> st.SearchStrategy[float | int]:
    """:func:`huge_finite_floats` and Python ints too large for a float (``10**400``)."""
    return st.one_of(huge_finite_floats(),
                     st.integers(min_value=309, max_value=2000).map(lambda e: 10**e),
                     st.integers(min_value=309, max_value=2000).map(lambda e: -(10**e)))


@st.composite
def damaged_bytes(draw: st.DrawFn, good: bytes) -> bytes:
    """``good`` after one or more typical damages: cut short, emptied, bytes flipped,
    garbage or NUL bytes inserted, a line repeated or dropped, re-encoded as UTF-16,
    or a huge number written into it."""
    data = bytearray(good)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["cut", "empty", "flip", "insert", "nul", "line",
                                     "utf16", "huge"]))
        n = len(data)
        if kind == "cut":
            del data[draw(st.integers(0, n)):]
        elif kind == "empty":
            data.clear()
        elif kind == "flip" and n:
            i = draw(st.integers(0, n - 1))
            data[i] ^= draw(st.integers(1, 255))
        elif kind in ("insert", "nul"):
            blob = draw(st.binary(min_size=1, max_size=16)) if kind == "insert" else b"\0"
            i = draw(st.integers(0, n))
            data[i:i] = blob
        elif kind == "line":
            lines = bytes(data).split(b"\n")
            i = draw(st.integers(0, len(lines) - 1))
            if draw(st.booleans()):
                lines.insert(i, lines[i])
            else:
                del lines[i]
            data = bytearray(b"\n".join(lines))
        elif kind == "utf16":
            data = bytearray(bytes(data).decode("utf-8", "replace").encode("utf-16"))
        elif kind == "huge":
            i = draw(st.integers(0, n))
            data[i:i] = draw(st.sampled_from([b"1e309", b"1e308", b"5e-324", b"9" * 400,
                                              b"-1.8e308", b"nan", b"inf"]))
    return bytes(data)


# --------------------------------------------------------------------------- scenarios
#: What a TOML writer must escape, or may get wrong: quotes, backslashes, control
#: characters (NUL, BS, tab, LF, FF, CR, US, DEL), non-ASCII and an astral-plane one.
TOML_HARD_CHARACTERS = '"\\\x00\b\t\n\f\r\x1f\x7f·é\U0001f600'


def scenario_strings() -> st.SearchStrategy[str]:
    """Names and descriptions: any text a UTF-8 file can hold (no lone surrogates),
    weighted towards :data:`TOML_HARD_CHARACTERS`."""
    return st.text(st.one_of(st.sampled_from(TOML_HARD_CHARACTERS),
                             st.characters(codec="utf-8")), max_size=24)


def _real(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats in [lo, hi] with arbitrary mantissas (what ``repr`` must keep exact)."""
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


@st.composite
def scenarios(draw: st.DrawFn) -> Scenario:
    """A valid scenario of any operator, environment and coupling type, with or
    without a ``[safety]`` table; the coupling sets only the keys its type reads (the
    rest at their defaults), delays are whole periods, and the run stays small."""
    period = draw(_real(1e-4, 1e-2))
    sim = SimSettings(period=period, duration=draw(st.integers(1, 500)) * period,
                      seed=draw(st.integers(0, 2**31)))
    device = Device(inertia=draw(_real(1e-3, 1.0)), gear_ratio=draw(_real(1.0, 200.0)),
                    torque_constant=draw(_real(1e-3, 1.0)),
                    amplifier_gain=draw(_real(0.1, 10.0)),
                    rotor_inertia=draw(_real(0.0, 1e-5)),
                    viscous_friction=draw(_real(0.0, 1.0)),
                    coulomb_friction=draw(_real(0.0, 0.5)),
                    torque_limit=draw(st.one_of(_real(0.1, 10.0), st.just(math.inf))),
                    actuator_gain=draw(_real(0.1, 10.0)))
    sensors = Sensors(encoder_ppr=draw(st.integers(0, 5000)),
                      encoder_location=draw(st.sampled_from(ENCODER_LOCATIONS)),
                      quadrature=draw(st.booleans()), gear_ratio=device.gear_ratio,
                      force_resolution=draw(_real(0.0, 0.1)),
                      force_noise=draw(_real(0.0, 0.1)),
                      velocity_cutoff=draw(_real(0.0, 200.0)))
    radius = _real(0.01, 0.5)
    operator = draw(st.one_of(
        st.builds(NoOperator, radius=radius),
        st.builds(PointMass, mass=_real(0.0, 2.0), radius=radius),
        st.builds(Hand, mass=_real(0.0, 2.0), damping=_real(0.0, 10.0),
                  stiffness=_real(0.0, 500.0), radius=radius,
                  force=st.builds(ForceProfile, shape=st.sampled_from(FORCE_SHAPES),
                                  amplitude=_real(-5.0, 5.0), start=_real(0.0, 1.0),
                                  duration=_real(0.0, 1.0), frequency=_real(0.0, 20.0)))))
    causality = st.sampled_from(CAUSALITIES)
    wall = {"position": _real(-3.0, 3.0), "stiffness": _real(0.0, 100.0),
            "damping": _real(0.0, 1.0), "mass": _real(1e-3, 1.0),
            "initial_velocity": _real(-5.0, 5.0), "causality": causality}
    environment = draw(st.one_of(
        st.builds(Step, amplitude=_real(-3.0, 3.0), step_time=_real(0.0, 1.0),
                  causality=causality),
        st.builds(Wall, **wall),
        st.builds(FreeMass, mass=_real(1e-3, 1.0), damping=_real(0.0, 1.0),
                  initial_velocity=_real(-5.0, 5.0), causality=causality),
        st.builds(DelayedWall, delay=st.integers(0, 20).map(lambda k: k * period), **wall)))
    ctype = draw(st.sampled_from(COUPLING_TYPES))
    wraps = draw(st.sampled_from(PASSIVITY_WRAPS)) if ctype == "passivity" else "fuzzy"
    gains = {"K": _real(0.0, 10.0), "B": _real(0.0, 1.0), "Ki": _real(0.0, 2.0),
             "dead_zone": _real(0.0, 0.95), "error_scale": _real(0.01, 10.0),
             "rate_scale": _real(0.01, 50.0), "weight_gain": _real(0.0, 2.0),
             "alpha_max": st.one_of(_real(1e-3, 10.0), st.just(math.inf)),
             "v2_floor": _real(1e-9, 1e-3)}
    probe = CouplingSpec(type=ctype, wraps=wraps)
    values = {k: draw(gains[k]) for k in coupling_keys(probe) if k != "wraps"}
    coupling = CouplingSpec(type=ctype, wraps=wraps, **values)
    if ctype == "adams_hannaford" and draw(st.booleans()):
        try:  # gains left to the rule, as a file without K and B has them
            K, B = designed_gains("adams_hannaford", device, operator, period)
            coupling = CouplingSpec(type=ctype, K=K, B=B, design="adams_hannaford")
        except ScenarioError:
            pass
    safety = draw(st.one_of(st.none(), st.builds(
        SafetyLimits, torque_limit=st.one_of(st.none(), _real(0.01, 10.0)),
        ramp_time=_real(0.0, 1.0), velocity_limit=st.one_of(_real(0.1, 100.0),
                                                            st.just(math.inf)),
        brake_damping=_real(0.0, 1.0), watchdog_periods=st.integers(1, 100),
        device_timeout=_real(1e-3, 10.0))))
    delay = Delays(feedback=draw(st.integers(0, 20)) * period,
                   computation=draw(st.integers(0, 20)) * period)
    return Scenario(name=draw(scenario_strings()), description=draw(scenario_strings()),
                    sim=sim, device=device, sensors=sensors, operator=operator,
                    environment=environment, coupling=coupling, delay=delay, safety=safety)
