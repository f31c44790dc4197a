"""The plain-language names of the experiments, couplings and plants: one home, so
that ``report.md`` and every figure write the same words (identifiers such as
``feedback_delay_0.1s`` or ``spring_damper`` stay in the files and the JSON)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fuzzycoupling.experiments.protocol import Experiment

__all__ = ["COUPLING_NAMES", "EXPERIMENT_NAMES", "PLANT_NAMES", "TABLE2_ROWS",
           "experiment_label"]

#: the rows of the paper's Table 2, as the paper titles them
TABLE2_ROWS = {"no_delay": "Haptic display with no time delay",
               "feedback_delay_0.1s": "Haptic display with 0.1s delay (feedback signal)",
               "computation_delay": "Haptic display with 0.1s computational delay"}

#: what sets each experiment apart, short enough for a panel title
EXPERIMENT_NAMES = {"no_delay": "no delay",
                    "feedback_delay_0.1s": "0.1 s feedback delay",
                    "computation_delay": "0.1 s computational delay"}

#: every coupling the reproduction runs (the paper's two and the baselines)
COUPLING_NAMES = {"adaptive": "adaptive", "constant": "constant",
                  "spring_damper": "spring-damper (Colgate)",
                  "adams_hannaford": "Adams–Hannaford",
                  "passivity": "PO/PC (passivity observer)",
                  "tuned": "tuned constant"}

#: the two exact solutions of the plant equations the robustness maps compare
PLANT_NAMES = {"committed": "committed plant", "second": "second plant solution"}


def experiment_label(e: Experiment) -> str:
    """``"Experiment 2: 0.1 s feedback delay"``."""
    return f"Experiment {e.number}: {EXPERIMENT_NAMES[e.key]}"
