"""fuzzycoupling: fuzzy virtual coupling for stable, high-performance haptic display.

``Engine`` and ``paper_engine`` are loaded on first use (PEP 562), so that importing
the package, as the command line does first, loads no numerical code.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from fuzzycoupling.fuzzy import Engine, paper_engine

__version__ = "0.1.0"

__all__ = ["Engine", "__version__", "paper_engine"]


def __getattr__(name: str) -> Any:
    if name in ("Engine", "paper_engine"):
        from fuzzycoupling import fuzzy

        return getattr(fuzzy, name)
    raise AttributeError(f"module 'fuzzycoupling' has no attribute {name!r}")
