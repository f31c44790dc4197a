"""Fuzzy inference: membership functions, variables, rules, an exact Mamdani/Sugeno/
Tsukamoto/hybrid engine, MATLAB ``.fis``, fuzzylite ``.fll`` and IEC 61131-7 ``.fcl``
files, the paper's rule base (Fig. 3, Fig. 4), and example systems shipped as ``.fis``
files (:mod:`.examples`; :func:`load_system` reads a file or a shipped example by
name)."""

from fuzzycoupling.fuzzy.engine import Engine

# last: the examples are built from the modules above
from fuzzycoupling.fuzzy.examples import load_system, system_path
from fuzzycoupling.fuzzy.fcl import dumps_fcl, loads_fcl, read_fcl, write_fcl
from fuzzycoupling.fuzzy.fis import (
    FisFormatError,
    FisWarning,
    dumps_fis,
    loads_fis,
    read_fis,
    write_fis,
)
from fuzzycoupling.fuzzy.fll import dumps_fll, loads_fll, read_fll, write_fll
from fuzzycoupling.fuzzy.formats import FORMATS, dumps_fld, read_system, write_system
from fuzzycoupling.fuzzy.membership import (
    Bell,
    Binary,
    Concave,
    Constant,
    Cosine,
    DeadZone,
    DiffSigmoid,
    Discrete,
    Gaussian,
    Gaussian2,
    Linear,
    PiShape,
    ProdSigmoid,
    Ramp,
    Rectangle,
    SemiEllipse,
    Sigmoid,
    Spike,
    SShape,
    Term,
    Trapezoid,
    Triangle,
    ZShape,
)
from fuzzycoupling.fuzzy.paper import (
    RULES_NEGATIVE_REFERENCE,
    RULES_POSITIVE_REFERENCE,
    paper_engine,
)
from fuzzycoupling.fuzzy.rule import Rule, rule_table
from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable

__all__ = [
    "FORMATS",
    "RULES_NEGATIVE_REFERENCE",
    "RULES_POSITIVE_REFERENCE",
    "Bell",
    "Binary",
    "Concave",
    "Constant",
    "Cosine",
    "DeadZone",
    "DiffSigmoid",
    "Discrete",
    "Engine",
    "FisFormatError",
    "FisWarning",
    "Gaussian",
    "Gaussian2",
    "InputVariable",
    "Linear",
    "OutputVariable",
    "PiShape",
    "ProdSigmoid",
    "Ramp",
    "Rectangle",
    "Rule",
    "SShape",
    "SemiEllipse",
    "Sigmoid",
    "Spike",
    "Term",
    "Trapezoid",
    "Triangle",
    "ZShape",
    "dumps_fcl",
    "dumps_fis",
    "dumps_fld",
    "dumps_fll",
    "load_system",
    "loads_fcl",
    "loads_fis",
    "loads_fll",
    "paper_engine",
    "read_fcl",
    "read_fis",
    "read_fll",
    "read_system",
    "rule_table",
    "system_path",
    "write_fcl",
    "write_fis",
    "write_fll",
    "write_system",
]
