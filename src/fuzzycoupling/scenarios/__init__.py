"""The scenario files shipped with the package (TOML) and their catalogue: names, text,
description and calibration mark, read without building a scenario, so that listing
or showing them loads no numerical code.  Load one as a scenario with
:func:`fuzzycoupling.sim.load_scenario`."""

from fuzzycoupling.scenarios.catalogue import (
    ShippedScenario,
    catalogue,
    shipped_files,
    shipped_text,
    unknown_name,
)

__all__ = ["ShippedScenario", "catalogue", "shipped_files", "shipped_text", "unknown_name"]
