"""The catalogue of the shipped scenario files (see :mod:`fuzzycoupling.scenarios`)."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

from fuzzycoupling.files import parse_toml, read_text
from fuzzycoupling.validate import did_you_mean, invalid


def shipped_files() -> dict[str, Traversable]:
    """The shipped scenario files by name (the file name without ``.toml``)."""
    root = resources.files("fuzzycoupling.scenarios")
    return {p.name[:-5]: p for p in root.iterdir() if p.name.endswith(".toml")}


def unknown_name(name: str) -> str:
    """What to say of a name that is no shipped scenario: the close names, or all of
    them when none is close."""
    names = shipped_files()
    return "a file or a shipped scenario; " + (
        did_you_mean(name, names) or f"the shipped ones: {', '.join(sorted(names))}")


def shipped_text(name: str, error: type[Exception] = ValueError) -> str:
    """The TOML text of the scenario shipped as ``name``, as the file holds it; an
    unknown name raises ``error`` with :func:`unknown_name`'s advice."""
    files = shipped_files()
    if name not in files:
        raise invalid("scenario", name, unknown_name(name), error)
    return read_text(Path(str(files[name])), error, what="shipped scenario")


@dataclass(frozen=True)
class ShippedScenario:
    """A shipped scenario as ``fuzzycoupling scenarios list`` shows it: its name, its
    description, and whether it is calibrated to Table 2 (the file's ``calibrated``
    key) or an uncalibrated sketch."""

    name: str
    description: str
    calibrated: bool


def catalogue() -> list[ShippedScenario]:
    """Every shipped scenario, by name, with its description and ``calibrated`` mark."""
    out = []
    for name in sorted(shipped_files()):
        data = parse_toml(shipped_text(name), name, ValueError)
        out.append(ShippedScenario(name, str(data.get("description", "")),
                                   data.get("calibrated") is True))
    return out
