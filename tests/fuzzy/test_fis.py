"""MATLAB ``.fis`` files: reading the real-world corpus, MATLAB reference outputs,
round trips and error messages.

The corpus (``fis_dir``) is read in place.  Reference values are quoted from its
SOURCES.md: MATLAB's own ``evalfis`` outputs (sections A-D) and the exact integrals.
"""

from __future__ import annotations

import pickle
import re
import warnings
from pathlib import Path
from typing import cast

import numpy as np
import pytest
from hypothesis import given, settings

import fuzzycoupling.fuzzy as fz
from fuzzycoupling.fuzzy import (
    Constant,
    DeadZone,
    Engine,
    FisFormatError,
    FisWarning,
    InputVariable,
    OutputVariable,
    Rule,
    Trapezoid,
    Triangle,
    dumps_fis,
    loads_fis,
    read_fis,
    write_fis,
)
from strategies import fis_engines

TYPE1_FILES = [
    "01_tipper_mathworks_old.fis", "02_washing_machine_ref.fis",
    "03_livestock_sugeno_3out.fis", "04_washing_no_rule_fired.fis",
    "05_shower_mathworks_old.fis", "06_activity_gauss2mf_mom.fis",
    "07_color_comment_gauss2mf.fis", "08_color_dsigmf_sigmf.fis",
    "09_washing_pimf_or_neg.fis", "10_dosimetria_8in_latin1.fis",
    "11_turncommand_5in3out.fis", "12_fls_lom_2out.fis", "13_rl_prod_probor_agg.fis",
    "14_mpc_sum_mom_gauss2mf.fis", "15_activity_gbellmf_bisector.fis",
    "16_ep2_bisector_or.fis", "17_robot_neg_consequent.fis",
    "18_flc_4in2out_weights.fis", "19_sci_4in2out_weights.fis",
    "20_one_input_mixed_mfs.fis", "21_fsmc_one_input_lom.fis",
    "22_sugeno_neg_singletons.fis", "23_sugeno_linear_const.fis",
]
TYPE2_FILE = "24_type2_version3.fis"
# files read with a documented leniency, which the reader reports as a FisWarning
LENIENT = {"19_sci_4in2out_weights.fis": "NumRules=54", "22_sugeno_neg_singletons.fis": "NOT"}


def load(path: Path, expected: str | None = "corpus") -> Engine:
    """Read a file, expecting exactly the warnings it deserves (corpus: see LENIENT)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        engine = read_fis(path)
    messages = [str(w.message) for w in caught if issubclass(w.category, FisWarning)]
    if expected == "corpus":
        expected = LENIENT.get(path.name)
    if expected is None:
        assert messages == []
    else:
        assert len(messages) == 1 and expected in messages[0]
    return engine


def points_inside(engine: Engine, n: int = 7, seed: int = 0) -> np.ndarray:
    """``n`` rows: the middle of every input range, then seeded random points inside."""
    rng = np.random.default_rng(seed)
    lo = np.array([v.range[0] for v in engine.inputs])
    hi = np.array([v.range[1] for v in engine.inputs])
    return np.vstack([0.5 * (lo + hi), lo + (hi - lo) * rng.random((n - 1, lo.size))])


# --------------------------------------------------------------------------- the corpus
def test_corpus_list_is_complete(fis_dir: Path) -> None:
    assert sorted(p.name for p in fis_dir.glob("*.fis")) == sorted([*TYPE1_FILES, TYPE2_FILE])


@pytest.mark.parametrize("name", TYPE1_FILES)
@pytest.mark.parametrize("matlab", [False, True], ids=["exact", "matlab"])
def test_every_type1_file_loads_and_evaluates(fis_dir: Path, name: str, matlab: bool) -> None:
    engine = load(fis_dir / name).with_options(compat="matlab" if matlab else "exact")
    X = points_inside(engine)
    Y = engine.evaluate_rows(X)
    assert Y.shape == (X.shape[0], len(engine.outputs))
    assert np.isfinite(Y).all()
    if engine.type == "mamdani":  # a defuzzified value lies in the output range
        lo = np.array([v.range[0] for v in engine.outputs])
        hi = np.array([v.range[1] for v in engine.outputs])
        assert ((Y >= lo) & (Y <= hi)).all()
    for row, y in zip(X, Y, strict=True):  # scalar calls agree with the batch, bit for bit
        got = engine.evaluate(*(float(v) for v in row))
        assert np.array_equal(np.atleast_1d(np.asarray(got)), y)


def test_type2_file_is_refused(fis_dir: Path) -> None:
    with pytest.raises(FisFormatError, match="type-2 fuzzy systems are not supported") as info:
        read_fis(fis_dir / TYPE2_FILE)
    assert info.value.line == 4  # the Version=3.0 line
    assert TYPE2_FILE in str(info.value) and "Version=3.0" in str(info.value)


def test_structure_of_quirky_files(fis_dir: Path) -> None:
    tipper = load(fis_dir / "01_tipper_mathworks_old.fis")
    assert (tipper.name, tipper.type, len(tipper.rules)) == ("tipper", "mamdani", 3)
    assert tipper.rules[0] == Rule((1, 1), (1,), 1.0, "or")
    assert tipper.rules[1] == Rule((2, 0), (2,), 1.0, "and")
    shower = load(fis_dir / "05_shower_mathworks_old.fis")  # 'Key = value', 4-param trimf
    good = shower.inputs[0].terms[1]
    assert isinstance(good, Triangle) and good.params == (-10.0, 0.0, 10.0)
    assert good.extra_params == (0.0,)  # type: ignore[attr-defined]
    color = load(fis_dir / "07_color_comment_gauss2mf.fis")  # comment line, 3-param smf
    sat = color.inputs[1].terms[0]
    assert (sat.mf_type, sat.params) == ("smf", (40.0, 85.0))
    assert sat.extra_params == (100.0,)  # type: ignore[attr-defined]
    assert color.outputs[0].name == "Color difference"
    latin1 = load(fis_dir / "10_dosimetria_8in_latin1.fis")  # 0xE9 bytes, not UTF-8
    assert latin1.inputs[0].terms[1].name == "médio-grau"
    assert latin1.inputs[5].name == "CONSEQUÊNCIAS"
    turn = load(fis_dir / "11_turncommand_5in3out.fis")
    assert turn.inputs[2].terms[4].name == "+ve_{hard}"
    assert turn.rules[40].consequent == (5, 4, 0)
    hand = load(fis_dir / "19_sci_4in2out_weights.fis")  # NumRules=54, 42 lines, a blank
    assert len(hand.rules) == 42 and hand.rules[36].weight == 0.4
    one = load(fis_dir / "20_one_input_mixed_mfs.fis")
    assert one.rules[1] == Rule((2,), (2,))
    sugeno = load(fis_dir / "23_sugeno_linear_const.fis")
    assert sugeno.outputs[0].terms[0].name == "y=2x1+2x2+1;"
    assert sugeno.outputs[0].terms[0].params == (2.0, 2.0, 1.0)


# --------------------------------------------------------------------------- MATLAB's outputs
# SOURCES.md section A: evalfis on the tipper, printed to 4 decimals (rounded), so the
# engine must be within half a unit of the 4th decimal.
TIPPER_MATLAB = [((2.0, 1.0), 7.0169), ((4.0, 5.0), 14.4585), ((7.0, 8.0), 20.3414),
                 ((1.0, 2.0), 5.5586)]
# Section B: printed with %.2f.
WASHING_MATLAB = [((2.0, 2.0), 7.62), ((5.0, 5.0), 30.00), ((8.0, 9.0), 52.38)]
# The exact-integral column: 4 decimals, not all rounded the same way (7.77777... is
# given as 7.7777), so the tolerance is one unit of the 4th decimal.
EXACT_4DP = [("01_tipper_mathworks_old.fis", (2.0, 1.0), 7.0151),
             ("01_tipper_mathworks_old.fis", (7.0, 8.0), 20.3445),
             ("02_washing_machine_ref.fis", (2.0, 2.0), 7.7777),
             ("02_washing_machine_ref.fis", (8.0, 9.0), 52.2223)]


@pytest.mark.parametrize(("x", "expected"), TIPPER_MATLAB)
def test_matlab_mode_reproduces_tipper(fis_dir: Path, x: tuple[float, float],
                                       expected: float) -> None:
    engine = load(fis_dir / "01_tipper_mathworks_old.fis").with_options(compat="matlab")
    assert abs(cast(float, engine.evaluate(*x)) - expected) <= 0.5e-4


@pytest.mark.parametrize(("x", "expected"), WASHING_MATLAB)
def test_matlab_mode_reproduces_washing_machine(fis_dir: Path, x: tuple[float, float],
                                                expected: float) -> None:
    engine = load(fis_dir / "02_washing_machine_ref.fis").with_options(compat="matlab")
    assert abs(cast(float, engine.evaluate(*x)) - expected) <= 0.5e-2


@pytest.mark.parametrize(("name", "x", "expected"), EXACT_4DP)
def test_exact_mode_gives_the_exact_integral(fis_dir: Path, name: str,
                                             x: tuple[float, float], expected: float) -> None:
    assert abs(cast(float, load(fis_dir / name).evaluate(*x)) - expected) <= 1e-4


def test_matlab_mode_reproduces_livestock_outputs(fis_dir: Path) -> None:
    # Section C: 20,874 rows written by MATLAB's evalfis; 2 of them have a NaN input.
    engine = load(fis_dir / "03_livestock_sugeno_3out.fis").with_options(compat="matlab")
    X = np.genfromtxt(fis_dir / "03_livestock_inputs.csv", delimiter=",", skip_header=1)[:, 1:4]
    ref = np.genfromtxt(fis_dir / "03_livestock_matlab_outputs.csv", delimiter=",")[:, :3]
    assert X.shape == ref.shape == (20874, 3)
    finite = np.isfinite(X).all(axis=1)
    assert finite.sum() == 20872
    Y = engine.evaluate_rows(X)
    np.testing.assert_allclose(Y[finite], ref[finite], rtol=0, atol=1e-12)
    assert (Y[~finite] == 0.5).all() and (ref[~finite] == 0.5).all()


@pytest.mark.parametrize("x", [(0.0, 100.0), (100.0, 0.0), (50.0, 100.0)])
def test_no_rule_fired_gives_mid_range(fis_dir: Path, x: tuple[float, float]) -> None:
    # Section D: "No rules fired for Output 1. ... set to its mean range value 30."
    engine = load(fis_dir / "04_washing_no_rule_fired.fis")
    assert engine.with_options(compat="matlab").evaluate(*x) == 30.0
    assert engine.evaluate(*x) == 30.0  # exact mode: default=None, i.e. mid-range too


def _two_rule_sugeno(matlab: bool) -> Engine:
    x = InputVariable("x", (0.0, 1.0), (Triangle("lo", 0.0, 0.0, 1.0),
                                        Triangle("hi", 0.0, 1.0, 1.0)))
    y = OutputVariable("y", (0.0, 1.0), (Constant("one", 1.0),))
    z = OutputVariable("z", (0.0, 1.0), (Constant("two", 2.0),))
    rules = (Rule((1,), (1, 1)), Rule((2,), (1, 0)), Rule((2,), (0, 1)))
    return Engine((x,), (y, z), rules, type="sugeno", and_method="prod", or_method="probor",
                  implication="prod", aggregation="sum", defuzzifier="wtaver",
                  compat="matlab" if matlab else "exact")


def test_sugeno_zero_consequent() -> None:
    # MathWorks' fis.c (fisEvaluate): a 0 consequent gives that rule an output of 0 and
    # its firing strength stays in the weighted average's denominator, the sum of all
    # firing strengths.  At x = 0.25 the strengths are 0.75, 0.25, 0.25.
    matlab = _two_rule_sugeno(matlab=True).evaluate(0.25)
    assert matlab == pytest.approx(((0.75 + 0.25) / 1.25, 2.0 * (0.75 + 0.25) / 1.25),
                                   rel=1e-15)
    # exact mode: the rule does not drive that output at all
    assert _two_rule_sugeno(matlab=False).evaluate(0.25) == (1.0, 2.0)


def test_or_rule_dont_care_is_the_or_identity(fis_dir: Path) -> None:
    # fis.c: in an OR rule a 0 entry counts as membership 0 (1 in an AND rule), so a
    # rule with one real entry fires with that entry's membership either way.
    engine = load(fis_dir / "16_ep2_bisector_or.fis")
    as_and = engine.with_options(rules=tuple(
        Rule(r.antecedent, r.consequent, r.weight, "and") if 0 in r.antecedent else r
        for r in engine.rules))
    X = points_inside(engine, n=25)
    for compat in ("exact", "matlab"):
        a = engine.with_options(compat=compat).evaluate_rows(X)
        b = as_and.with_options(compat=compat).evaluate_rows(X)
        assert np.array_equal(a, b)


def test_matlab_mode_does_not_clamp_inputs(fis_dir: Path) -> None:
    # evalfis warns about an out-of-range input and evaluates the MFs at it unchanged.
    engine = load(fis_dir / "01_tipper_mathworks_old.fis")
    m = engine.with_options(compat="matlab")
    assert m.evaluate(12.0, 5.0) != m.evaluate(10.0, 5.0)
    assert engine.evaluate(12.0, 5.0) == engine.evaluate(10.0, 5.0)  # exact mode clamps


# --------------------------------------------------------------------------- round trips
def same_engine(a: Engine, b: Engine) -> None:
    assert a == b
    # dumps writes repr(float): equal text means bit-identical parameters (-0.0 included)
    assert dumps_fis(a) == dumps_fis(b)


@pytest.mark.parametrize("name", TYPE1_FILES)
def test_corpus_round_trip(fis_dir: Path, name: str, tmp_path: Path) -> None:
    engine = load(fis_dir / name)
    path = tmp_path / name
    write_fis(engine, path)
    back = load(path, "NOT" if engine.type == "sugeno" and name.startswith("22") else None)
    same_engine(engine, back)
    X = points_inside(engine, n=20, seed=1)
    for compat in ("exact", "matlab"):
        assert np.array_equal(engine.with_options(compat=compat).evaluate_rows(X),
                              back.with_options(compat=compat).evaluate_rows(X))


@pytest.mark.parametrize("name", ["01_tipper_mathworks_old.fis", "05_shower_mathworks_old.fis",
                                  "10_dosimetria_8in_latin1.fis", "23_sugeno_linear_const.fis"])
@pytest.mark.parametrize("eol", ["\r\n", "\r"], ids=["crlf", "cr"])
def test_windows_and_old_mac_line_ends_read_the_same(fis_dir: Path, name: str,
                                                     eol: str) -> None:
    text = (fis_dir / name).read_bytes().decode("cp1252")
    assert "\r" not in text
    same_engine(loads_fis(text.replace("\n", eol)), load(fis_dir / name))


def test_written_file_keeps_full_precision() -> None:
    x = InputVariable("x", (0.1, 0.7), (Triangle("t", 0.1, 1 / 3, 0.7),))
    y = OutputVariable("y", (-0.0, 1e-300), (Trapezoid("u", -0.0, 5e-324, 1e-310, 1e-300),))
    engine = Engine((x,), (y,), (Rule((1,), (1,), 0.1 + 0.2),))
    text = dumps_fis(engine)
    assert "MF1='t':'trimf',[0.1 0.3333333333333333 0.7]" in text
    assert "Range=[-0.0 1e-300]" in text and "5e-324" in text
    assert "1, 1 (0.30000000000000004) : 1" in text
    same_engine(loads_fis(text), engine)


@settings(max_examples=150, deadline=None)
@given(fis_engines())
def test_random_engines_round_trip_exactly(engine: Engine) -> None:
    same_engine(loads_fis(dumps_fis(engine)), engine)


def test_dead_zone_is_written_as_trapmf() -> None:
    dz = DeadZone("Z", dead_zone=0.1, half_support=0.25)
    x = InputVariable("e", (-1.0, 1.0), (dz,))
    y = OutputVariable("f", (-1.0, 1.0), (Triangle("z", -0.25, 0.0, 0.25),))
    text = dumps_fis(Engine((x,), (y,), (Rule((1,), (1,)),)))
    assert "MF1='Z':'trapmf',[-0.25 -0.05 0.05 0.25]" in text
    back = loads_fis(text).inputs[0].terms[0]
    assert type(back) is Trapezoid and back.params == dz.params


def test_output_default_that_a_file_cannot_hold_warns() -> None:
    x = InputVariable("x", (0.0, 1.0), (Triangle("t", 0.0, 0.5, 1.0),))
    y = OutputVariable("y", (0.0, 1.0), (Triangle("u", 0.0, 0.5, 1.0),), default=0.2)
    with pytest.warns(FisWarning, match="default=0.2"):
        dumps_fis(Engine((x,), (y,), ()))


def test_terms_with_extra_params_pickle(fis_dir: Path) -> None:
    engine = load(fis_dir / "05_shower_mathworks_old.fis")
    assert pickle.loads(pickle.dumps(engine)) == engine


# --------------------------------------------------------------------------- errors
BASE = """\
% a comment
[System]
Name='t'
Type='mamdani'
Version=2.0
NumInputs=1
NumOutputs=1
NumRules=1
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='x'
Range=[0 1]
NumMFs=2
MF1='lo':'trimf',[0 0 1]
MF2='hi':'trimf',[0 1 1]

[Output1]
Name='y'
Range=[0 1]
NumMFs=1
MF1='mid':'trimf',[0 0.5 1]

[Rules]
1, 1 (1) : 1
"""


def test_base_snippet_is_valid() -> None:
    assert loads_fis(BASE).evaluate(0.25) == pytest.approx(0.5)


MALFORMED = [
    # (old line, new line, line number of the error, what the message says)
    ("Name='t'", "Name=t", 3, "expected a quoted string"),
    ("Type='mamdani'", "Type='tsk'", 4, "Type 'tsk' is not supported"),
    ("Version=2.0", "Version=3.0", 5, "type-2 fuzzy systems are not supported"),
    ("Version=2.0", "TypeReductionMethod='karnikmendel'", 5, "type-2"),
    ("NumInputs=1", "NumInputs=x", 6, "expected a non-negative integer"),
    ("NumInputs=1", "NumInputs=2", 6, "no [Input2] section"),
    ("AndMethod='min'", "AndMethod='myand'", 9, "AndMethod 'myand' is not supported"),
    ("DefuzzMethod='centroid'", "DefuzzMethod='wtaver'", 13, "does not suit a mamdani"),
    ("NumMFs=2", "NumMFs=3", 18, "NumMFs=3 but no MF3= line"),
    ("Range=[0 1]\nNumMFs=2", "Range=[1 0]\nNumMFs=2", 17, "expected finite lo < hi"),
    ("MF1='lo':'trimf',[0 0 1]", "MF1='lo':'funkce',[0 0 1]", 19,
     "MF type 'funkce' is not supported for an input"),
    ("MF1='lo':'trimf',[0 0 1]", "MF1='lo':'trimf',[0 1]", 19, "trimf needs 3 parameters"),
    ("MF1='lo':'trimf',[0 0 1]", "MF1='lo':'trimf',[0 2 1]", 19, "b <= c"),
    ("MF1='lo':'trimf',[0 0 1]", "MF1='lo':'trimf',[0 x 1]", 19, "'x' is not a number"),
    ("MF1='lo':'trimf',[0 0 1]", "MF1='lo':'trimf',[0 0 1],[0.2],[0 0]", 19, "type-2"),
    ("MF1='lo':'trimf',[0 0 1]", "MF1='lo' 'trimf' [0 0 1]", 19, "expected MF<k>="),
    ("MF1='mid':'trimf',[0 0.5 1]", "MF1='mid':'constant',[0.5]", 26,
     "cannot be used for a mamdani output"),
    ("Name='y'", "Name='x'", 23, "variable name 'x' is used by [Input1] and [Output1]"),
    ("1, 1 (1) : 1", "1 1, 1 (1) : 1", 29, "with 1 input and 1 output indices"),
    ("1, 1 (1) : 1", "3, 1 (1) : 1", 29, "refers to MF 3 of input 'x', which has 2 MFs"),
    ("1, 1 (1) : 1", "1, -2 (1) : 1", 29, "refers to MF 2 of output 'y'"),
    ("1, 1 (1) : 1", "1, 1 (1.5) : 1", 29, "must lie in [0, 1]"),
    ("1, 1 (1) : 1", "1, 1 (1) : 3", 29, "expected 1 (AND) or 2 (OR)"),
    ("1, 1 (1) : 1", "1, 1.5 (1) : 1", 29, "is not an integer"),
    ("1, 1 (1) : 1", "1, 1 1 : 1", 29, "(weight) : connective"),
    ("[Rules]", "[Rulez]", 28, "unknown section '[Rulez]'"),
    ("Range=[0 1]\nNumMFs=2", "Range=[0 1]\nNumMFs=2\nColor='red'", 19, "unknown key 'Color'"),
    ("NumRules=1", "NumRules=1\nNumRules=1", 9, "duplicate key 'NumRules'"),
    ("% a comment", "hello", 1, "expected the [System] section"),
    ("ImpMethod='min'", "ImpMethod min", 11, "expected 'Key=value'"),
]


@pytest.mark.parametrize(("old", "new", "line", "message"), MALFORMED,
                         ids=[f"{m[2]}-{m[3][:24]}" for m in MALFORMED])
def test_malformed_snippets_name_the_line(old: str, new: str, line: int, message: str) -> None:
    assert old in BASE
    with pytest.raises(FisFormatError) as info:
        loads_fis(BASE.replace(old, new, 1), path="bad.fis")
    err = info.value
    assert isinstance(err, ValueError)
    assert err.line == line, str(err)
    assert message in err.message, str(err)
    assert str(err).startswith(f"bad.fis, line {line}: ")


def test_missing_system_section() -> None:
    with pytest.raises(FisFormatError, match="no \\[System\\] section"):
        loads_fis("% nothing here\n")


def test_num_rules_is_not_trusted() -> None:
    text = BASE.replace("NumRules=1", "NumRules=5").replace(
        "1, 1 (1) : 1\n", "1, 1 (1) : 1\n\n2, 1 (0.5) : 1 % the second rule\n\n")
    with pytest.warns(FisWarning, match=re.escape("NumRules=5 but [Rules] has 2 rule lines")):
        engine = loads_fis(text)
    assert engine.rules == (Rule((1,), (1,)), Rule((2,), (1,), 0.5))


def test_read_fis_decodes_utf8_and_bom(tmp_path: Path) -> None:
    text = BASE.replace("Name='x'", "Name='Ü-ω'")
    (tmp_path / "u.fis").write_bytes(text.encode("utf-8"))
    (tmp_path / "bom.fis").write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    assert read_fis(tmp_path / "u.fis").inputs[0].name == "Ü-ω"
    assert read_fis(tmp_path / "bom.fis").inputs[0].name == "Ü-ω"


def test_public_names_are_exported() -> None:
    for name in ("read_fis", "loads_fis", "write_fis", "dumps_fis", "FisFormatError",
                 "FisWarning"):
        assert name in fz.__all__ and hasattr(fz, name)
    assert sorted(fz.__all__) == sorted(set(fz.__all__))


def test_lenient_dialects_of_octave_and_fuzzylite() -> None:
    text = ("#Code generated by a tool\n" + BASE.replace("Version=2.0", "Version=6.0")
            .replace("Range=[0 1]\nNumMFs=2", "#Range = [0 2]\nRange=[0 1]\nNumMFs=2")
            .replace("1, 1 (1) : 1", "% a rule\n1.000 , 1.000 (1.000) : 1"))
    engine = loads_fis(text)
    assert engine.rules == (Rule((1,), (1,)),)
    hedged = loads_fis(BASE.replace("1, 1 (1) : 1", "-2.3, 1.2 (1) : 1"))
    assert hedged.rules[0] == Rule((-2,), (1,), hedges=(("extremely",), ("very",)))
    with pytest.warns(FisWarning, match="Version=1.5 is unknown"):
        loads_fis(BASE.replace("Version=2.0", "Version=1.5"))


def test_degenerate_sugeno_output_range_is_accepted() -> None:
    text = BASE.replace("Type='mamdani'", "Type='sugeno'").replace(
        "DefuzzMethod='centroid'", "DefuzzMethod='wtaver'").replace(
        "Range=[0 1]\nNumMFs=1\nMF1='mid':'trimf',[0 0.5 1]",
        "Range=[0 0]\nNumMFs=1\nMF1='mid':'constant',[0.5]")
    assert loads_fis(text).evaluate(0.25) == 0.5


def test_fuzzylite_terms_and_norms_in_a_fis() -> None:
    text = BASE.replace("AndMethod='min'", "AndMethod='einstein_product'").replace(
        "MF1='mid':'trimf',[0 0.5 1]", "MF1='mid':'rampmf',[0 1]")
    engine = loads_fis(text)
    assert engine.and_method == "einstein_product" and not engine.compiled
    assert loads_fis(dumps_fis(engine)) == engine
