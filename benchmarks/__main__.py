"""Run the benchmarks: ``python -m benchmarks`` (all) or ``python -m benchmarks fis coupling``.

Each benchmark is a module ``benchmarks/<name>.py`` with a ``main() -> None`` that
measures our code and a peer in the same run and prints one table.
"""

from __future__ import annotations

import importlib
import sys

SUITES = ("fis", "coupling", "sim", "runtime", "zwidth", "sweep", "export", "cli",
          "coldstart")


def main(argv: list[str]) -> int:
    names = argv or list(SUITES)
    unknown = [n for n in names if n not in SUITES]
    if unknown:
        print(f"unknown benchmark {unknown}; choose from {list(SUITES)}", file=sys.stderr)
        return 2
    for name in names:
        try:
            mod = importlib.import_module(f"benchmarks.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"benchmarks.{name}":
                print(f"benchmark {name!r} is not written yet", file=sys.stderr)
                continue
            raise
        mod.main()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
