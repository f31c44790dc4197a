"""Virtual couplings: the paper's PID (eq. 3) and fuzzy (eq. 4) couplings, baselines,
the passivity observer/controller, and the safety layer between any of them and the
motor (:mod:`.safety`).

Every coupling follows :class:`Coupling`: constructed with its sampling period
``T``, ``reset()``, ``step(a, b) -> float``, ``components`` and ``fault``.  The
per-tick update of each is one compiled kernel in :mod:`.kernels`.
"""

from fuzzycoupling.coupling.fuzzy import FuzzyComponents, FuzzyCoupling
from fuzzycoupling.coupling.null import NullCoupling
from fuzzycoupling.coupling.passivity import PassivityComponents, PassivityController
from fuzzycoupling.coupling.pid import (
    ZIEGLER_NICHOLS_RULES,
    PIDComponents,
    PIDCoupling,
    PIDGains,
    ziegler_nichols,
)
from fuzzycoupling.coupling.protocol import Coupling
from fuzzycoupling.coupling.safety import Fault, SafetyError, SafetyLimits, parse_safety
from fuzzycoupling.coupling.spring_damper import (
    AdamsHannafordCoupling,
    SpringDamperComponents,
    SpringDamperCoupling,
    VirtualCouplingDesign,
    adams_hannaford_design,
    colgate_design,
)

__all__ = [
    "ZIEGLER_NICHOLS_RULES",
    "AdamsHannafordCoupling",
    "Coupling",
    "Fault",
    "FuzzyComponents",
    "FuzzyCoupling",
    "NullCoupling",
    "PIDComponents",
    "PIDCoupling",
    "PIDGains",
    "PassivityComponents",
    "PassivityController",
    "SafetyError",
    "SafetyLimits",
    "SpringDamperComponents",
    "SpringDamperCoupling",
    "VirtualCouplingDesign",
    "adams_hannaford_design",
    "colgate_design",
    "parse_safety",
    "ziegler_nichols",
]
