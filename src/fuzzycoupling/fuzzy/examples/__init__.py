"""Example fuzzy systems shipped with the package, as MATLAB ``.fis`` files, and the
lookup every command that reads a fuzzy system uses (:func:`load_system`).

=================  ===================================================================
name               system
=================  ===================================================================
paper_positive     the paper's f(Δx, Δẋ) (eq. 4, Fig. 3 upper table, x_r > 0; dead zone
                   d = 0.1): :func:`~fuzzycoupling.fuzzy.paper_engine`
paper_negative     the same with Fig. 3's lower table (x_r < 0)
tipper             MATLAB's classic tipper: service (0-10) and food (0-10) -> tip (0-30 %)
=================  ===================================================================

Each file is the text :func:`~fuzzycoupling.fuzzy.dumps_fis` writes of
:func:`build_example` (a test checks that they are equal, so a file cannot drift from
the code that defines it).  The tipper is written from MATLAB's published definition
(the Fuzzy Logic Toolbox's ``tipper.fis``): service ``gaussmf`` poor [1.5 0], good
[1.5 5], excellent [1.5 10]; food ``trapmf`` rancid [0 0 1 3], delicious [7 9 10 10];
tip ``trimf`` cheap [0 5 10], average [10 15 20], generous [20 25 30]; rules: poor or
rancid -> cheap, good -> average, excellent or delicious -> generous.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from os import PathLike
from pathlib import Path

from fuzzycoupling.fuzzy.engine import Engine
from fuzzycoupling.fuzzy.fis import FisFormatError
from fuzzycoupling.fuzzy.formats import read_system
from fuzzycoupling.fuzzy.membership import Gaussian, Trapezoid, Triangle
from fuzzycoupling.fuzzy.paper import paper_engine
from fuzzycoupling.fuzzy.rule import Rule
from fuzzycoupling.fuzzy.variable import InputVariable, OutputVariable
from fuzzycoupling.validate import did_you_mean

__all__ = ["EXAMPLES", "Example", "build_example", "example_path", "load_system",
           "system_path", "tipper_engine"]


def tipper_engine() -> Engine:
    """MATLAB's tipper (see the module docstring)."""
    service = InputVariable("service", (0.0, 10.0), (
        Gaussian("poor", 1.5, 0.0), Gaussian("good", 1.5, 5.0),
        Gaussian("excellent", 1.5, 10.0)))
    food = InputVariable("food", (0.0, 10.0), (
        Trapezoid("rancid", 0.0, 0.0, 1.0, 3.0),
        Trapezoid("delicious", 7.0, 9.0, 10.0, 10.0)))
    tip = OutputVariable("tip", (0.0, 30.0), (
        Triangle("cheap", 0.0, 5.0, 10.0), Triangle("average", 10.0, 15.0, 20.0),
        Triangle("generous", 20.0, 25.0, 30.0)))
    rules = (Rule((1, 1), (1,), connective="or"), Rule((2, 0), (2,)),
             Rule((3, 2), (3,), connective="or"))
    return Engine(inputs=(service, food), outputs=(tip,), rules=rules, name="tipper",
                  type="mamdani", and_method="min", or_method="max", implication="min",
                  aggregation="max", defuzzifier="centroid")


@dataclass(frozen=True)
class Example:
    """A shipped example: its name, file name, a one-line description, and the
    function that builds it."""

    name: str
    file: str
    description: str
    build: Callable[[], Engine]


EXAMPLES: dict[str, Example] = {e.name: e for e in (
    Example("paper_positive", "paper_positive.fis",
            "the paper's f(Δx, Δẋ), Fig. 3 upper table (x_r > 0), dead zone d = 0.1",
            lambda: paper_engine(0.1, reference_sign=1)),
    Example("paper_negative", "paper_negative.fis",
            "the paper's f(Δx, Δẋ), Fig. 3 lower table (x_r < 0), dead zone d = 0.1",
            lambda: paper_engine(0.1, reference_sign=-1)),
    Example("tipper", "tipper.fis",
            "MATLAB's classic tipper: the tip (%) for the service and the food (0-10)",
            tipper_engine),
)}
"""The shipped examples, by name."""


def build_example(name: str) -> Engine:
    """The engine the shipped example ``name`` is written from."""
    return EXAMPLES[_known(name)].build()


def example_path(name: str) -> Path:
    """The shipped file of the example ``name`` (or of its file name, ``tipper.fis``)."""
    root = resources.files("fuzzycoupling.fuzzy.examples")
    return Path(str(root.joinpath(EXAMPLES[_known(name)].file)))


def _by_file(name: str) -> str | None:
    for e in EXAMPLES.values():
        if name in (e.name, e.file):
            return e.name
    return None


def _hint(name: str) -> str:
    """The did-you-mean of ``name`` among the examples, on its stem (``tiper.fis``
    suggests ``'tipper.fis'``, ``tiper`` suggests ``'tipper'``)."""
    path = Path(name)
    files = {e.name: e.file for e in EXAMPLES.values()}
    return did_you_mean(path.stem, files,
                        show=lambda n: repr(files[n] if path.suffix else n))


def _unknown(name: str) -> FisFormatError:
    """The error for a name that is neither a file nor a shipped example."""
    return FisFormatError(f"no such file or shipped example: {name}; "
                          + (_hint(name) or f"the shipped examples: {', '.join(EXAMPLES)}")
                          + " (`fuzzycoupling fis examples` lists them)")


def _known(name: str) -> str:
    found = _by_file(name)
    if found is None:
        raise _unknown(name)
    return found


def system_path(source: str | PathLike[str]) -> Path:
    """The file ``source`` names: a path when a file (or folder) of that name exists,
    else a shipped example's name or file name (``tipper``, ``tipper.fis``).  A name
    that is neither is a :class:`~fuzzycoupling.fuzzy.FisFormatError` with the close
    example names; a path without a close example name is returned as it is (reading
    it says ``no such file``)."""
    path = Path(source)
    if path.exists():
        return path
    found = _by_file(str(source))
    if found is not None:
        return example_path(found)
    if path.parent != Path() or (path.suffix and not _hint(str(source))):
        return path
    raise _unknown(str(source))


def load_system(source: str | PathLike[str]) -> Engine:
    """:func:`~fuzzycoupling.fuzzy.read_system` of :func:`system_path`: a ``.fis``,
    ``.fll`` or ``.fcl`` file, or a shipped example by name."""
    return read_system(system_path(source))
