"""Every argument or value error in the library reads ``{field} = {value!r}: must be
{rule}`` (:mod:`fuzzycoupling.validate`), whatever package raises it.

A sweep of bad arguments across the packages; each case also names the exception
type it must keep (callers and the CLI's exit codes rely on the types).  A check
written with another message format ("X must be finite, got v", "unknown key k")
fails here.  The field may hold spaces (``[sim] period``, ``input 'e'``) but no
``=``; the value and the rule are not empty.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable

import pytest

from fuzzycoupling.analysis import SweepError, check_workers, parse_sweep
from fuzzycoupling.coupling import (
    FuzzyCoupling,
    PIDCoupling,
    SafetyLimits,
    SpringDamperCoupling,
)
from fuzzycoupling.fuzzy import (
    Engine,
    Gaussian,
    InputVariable,
    OutputVariable,
    Rule,
    Trapezoid,
    Triangle,
    paper_engine,
)
from fuzzycoupling.models import delay_samples
from fuzzycoupling.runtime import (
    Command,
    DevicePhysics,
    FixedRateScheduler,
    Impairments,
    encode_command,
    open_device,
)
from fuzzycoupling.sim import ScenarioError, load_scenario, parse_scenario, simulate_signals
from fuzzycoupling.validate import check_int, check_limits, check_real, invalid, must_be

FORMAT = re.compile(r"[^=\n]+ = .+: must be \S.*", re.S)
T = 0.001
X = InputVariable("x", (0.0, 1.0), (Triangle("lo", -1.0, 0.0, 1.0),))
Y = OutputVariable("y", (0.0, 1.0), (Triangle("t", 0.0, 0.5, 1.0),))
SWEEP = {"scenario": "paper_exp1_pid", "parameters": {"coupling.K": [1.0, 2.0]}}


def _scenario(text: str) -> object:
    return parse_scenario(tomllib.loads(text))


CASES: list[tuple[str, Callable[[], object], type[Exception], str]] = [
    # validate itself
    ("check_real", lambda: check_real("a", math.nan), ValueError, "a = nan: must be finite"),
    ("check_int", lambda: check_int("n", 1.5), TypeError, "n = 1.5: must be an integer"),
    ("check_limits", lambda: check_limits("lim", (1.0, 0.0)), ValueError, "lim = (1.0, 0.0)"),
    ("invalid", lambda: (_ for _ in ()).throw(invalid("f", 3, "odd")), ValueError, "f = 3"),
    # fuzzy: membership functions
    ("Triangle order", lambda: Triangle("t", 0.0, 2.0, 1.0), ValueError,
     "Triangle.c = 1.0: must be >= b = 2.0 (a <= b <= c)"),
    ("Triangle text", lambda: Triangle("t", 0.0, "x", 1.0), TypeError,  # type: ignore[arg-type]
     "Triangle.b = 'x': must be a real number"),
    ("Trapezoid inf", lambda: Trapezoid("t", 0.0, 1.0, math.inf, 2.0), ValueError,
     "Trapezoid.c = inf: must be finite"),
    ("Triangle huge int", lambda: Triangle("t", 0.0, 10**5000, 1.0), ValueError,
     "Triangle.b = an integer of 5001 digits: must be finite"),
    ("Gaussian sigma", lambda: Gaussian("g", 0.0, 1.0), ValueError,
     "Gaussian.sigma = 0.0: must be > 0"),
    ("Term name", lambda: Triangle("", 0.0, 0.5, 1.0), ValueError,
     "Triangle.name = '': must be a non-empty string"),
    # fuzzy: variables, rules, engine
    ("range", lambda: InputVariable("x", (1.0, 0.0)), ValueError,
     "InputVariable 'x'.range = (1.0, 0.0): must be finite, with lo < hi"),
    ("Rule.weight", lambda: Rule((1,), (1,), weight=2.0), ValueError,
     "Rule.weight = 2.0: must be in [0, 1]"),
    ("Engine.and_method", lambda: Engine((X,), (Y,), (), and_method="median"),  # type: ignore[arg-type]
     ValueError, "Engine.and_method = 'median': must be one of"),
    ("Engine.num_samples", lambda: Engine((X,), (Y,), (), num_samples=1), ValueError,
     "Engine.num_samples = 1: must be an integer >= 2"),
    ("Engine.inputs", lambda: Engine((Y,), (Y,), ()), TypeError,
     "Engine.inputs[0] = OutputVariable("),
    ("rule term index", lambda: Engine((X,), (Y,), (Rule((2,), (1,)),)), ValueError,
     "Engine.rules[0] term index of 'x' = 2: must be in -1..1"),
    ("Rule.parse", lambda: Rule.parse("if z is lo then y is t", (X,), (Y,)), ValueError,
     "rule 'if z is lo then y is t': variable = 'z': must be an input, one of ['x']"),
    ("evaluate nan", lambda: Engine((X,), (Y,), ()).evaluate(math.nan), ValueError,
     "input 'x' = nan: must be finite"),
    ("evaluate count", lambda: Engine((X,), (Y,), ()).evaluate(0.1, 0.2), TypeError,
     "evaluate() number of inputs = 2: must be 1 ['x']"),
    ("paper dead_zone", lambda: paper_engine(1.5), ValueError,
     "dead_zone (error) = 1.5: must be in [0, 1)"),
    ("paper reference_sign", lambda: paper_engine(reference_sign=0), ValueError,
     "reference_sign = 0: must be +1 or -1"),
    # couplings
    ("PIDCoupling.K", lambda: PIDCoupling(-1.0, 0.0, 0.0, T), ValueError,
     "PIDCoupling.K = -1.0: must be >= 0"),
    ("admittance", lambda: SpringDamperCoupling(0.0, 0.0, T, causality="admittance"),
     ValueError, "SpringDamperCoupling.causality = 'admittance': must be 'impedance' when"),
    ("FuzzyCoupling engine", lambda: FuzzyCoupling(3.5, 0.12, 0.1, T, engine=3),  # type: ignore[arg-type]
     TypeError, "FuzzyCoupling.engine = 3: must be a fuzzycoupling.fuzzy.Engine"),
    ("SafetyLimits", lambda: SafetyLimits(watchdog_periods=0), ValueError,
     "watchdog_periods = 0: must be >= 1"),
    # models and sim
    ("delay_samples", lambda: delay_samples("feedback", 0.0015, T), ValueError,
     "feedback = 0.0015: must be a whole number of sampling periods"),
    ("scenario value", lambda: _scenario("[sim]\nperiod = -1.0"), ScenarioError,
     "[sim] period = -1.0: must be"),
    ("scenario key", lambda: _scenario("[sim]\nspeed = 2"), ScenarioError,
     "[sim] unknown key 'speed' = 2: must be left out; allowed keys:"),
    ("scenario budget", lambda: _scenario("[sim]\nduration = 1e9"), ScenarioError,
     "[sim] duration = 1000000000.0: must be shorter"),
    ("scenario name", lambda: load_scenario("no_such_scenario"), ScenarioError,
     "scenario = 'no_such_scenario': must be a file or a shipped scenario"),
    ("simulate_signals", lambda: simulate_signals([load_scenario("paper_exp1_pid")], ["x_q"]),
     ValueError, "signals entry = 'x_q': must be one of ["),
    # runtime
    ("DevicePhysics rate", lambda: DevicePhysics(load_scenario("paper_exp1_pid"), 10.0),
     ValueError, "physics_rate = 10.0: must be a number >= 1000 (Hz)"),
    ("DevicePhysics period", lambda: DevicePhysics(load_scenario("paper_exp1_pid"),
                                                   period=math.inf),
     ValueError, "period = inf: must be a finite number > 0 (s)"),
    ("scheduler rate", lambda: FixedRateScheduler(0.0), ValueError,
     "rate = 0.0: must be a finite number > 0 (Hz)"),
    ("scheduler spin", lambda: FixedRateScheduler(1000.0, spin=-1.0), ValueError,
     "spin = -1.0: must be a number >= 0 (s)"),
    ("Impairments", lambda: Impairments(loss=1.0), ValueError, "loss = 1.0: must be in [0, 1)"),
    ("device url", lambda: open_device("tcp://x"), ValueError,
     "device = 'tcp://x': must be a udp://, serial:// or sim:// address"),
    ("command flags", lambda: encode_command(Command(1, 0, 0.0, 0x0002)), ValueError,
     "Command.flags = 0x0002: must be within the allowed bits"),
    # analysis
    ("sweep chunk_size", lambda: parse_sweep({**SWEEP, "chunk_size": 0}), SweepError,
     "chunk_size = 0: must be an integer >= 1"),
    ("sweep method", lambda: parse_sweep({**SWEEP, "method": "random"}), SweepError,
     "method = 'random': must be one of ['grid', 'monte_carlo']"),
    ("sweep value", lambda: parse_sweep({**SWEEP, "parameters": {"coupling.K": [math.nan]}}),
     SweepError, "[parameters] 'coupling.K' value 0 = nan: must be finite"),
    ("sweep key", lambda: parse_sweep({**SWEEP, "parameters": {"coupling.nope": [1.0]}}),
     ScenarioError, "sweep key = 'coupling.nope': must be a scenario value"),
    ("workers", lambda: check_workers(0), ValueError, "workers = 0: must be an integer >= 1"),
]


@pytest.mark.parametrize(("make", "error", "start"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_arguments_read_field_value_rule(make: Callable[[], object],
                                             error: type[Exception], start: str) -> None:
    with pytest.raises(error) as info:
        make()
    text = str(info.value)
    assert FORMAT.fullmatch(text), f"not '{{field}} = {{value!r}}: must be {{rule}}': {text!r}"
    assert text.startswith(start), text


def test_the_format_refuses_the_old_styles() -> None:
    """The pattern above is not a test that cannot fail: the old formats miss it."""
    for old in ("Triangle.b must be finite, got nan",
                "input 'x1' = 1.7 lies outside its range [0.0, 1.0]",
                "[sim] unknown key 'speed' = 2; allowed keys: period, duration",
                "Sample.flags = 0x0001: reserved bits set"):
        assert not FORMAT.fullmatch(old), old
    assert FORMAT.fullmatch(must_be("[sim] period", "fast", "a number > 0"))


@pytest.mark.parametrize("weight, start", [
    (10**400, "Rule.weight = an integer of 401 digits: must be finite"),
    (2.0, "Rule.weight = 2.0: must be in [0, 1]"),
    (math.nan, "Rule.weight = nan: must be finite"),
])
def test_a_rule_weight_too_large_for_a_float_is_refused_not_overflowed(
        weight: object, start: str) -> None:
    from fuzzycoupling.fuzzy import Rule

    with pytest.raises(ValueError) as info:
        Rule((1,), (1,), weight)  # type: ignore[arg-type]
    assert str(info.value).startswith(start)
    assert FORMAT.fullmatch(str(info.value))
