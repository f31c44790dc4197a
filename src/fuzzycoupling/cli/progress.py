"""A notice while numba compiles: the first run of a command, before numba's cache
holds its compiled code, spends most of its time there and would otherwise be silent.

:func:`compiles` wraps a command: a transient status line on stderr appears at once,
says "compiling … (first run only)" when numba starts compiling, and a closing line
gives the time it took.  A warm run prints nothing.  Without a terminal (a pipe, a
log) the two lines are plain text and there is no spinner.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])

COMPILING = "compiling {what} (first run only: numba caches it for the next runs)"


class _Notice:
    """Counts nested compilations and shows the notice while any runs."""

    def __init__(self, what: str, console: Any) -> None:
        self.what = what
        self.console = console
        self.status: Any = None
        self.depth = 0
        self.started: float | None = None
        self.compiled = 0.0
        self._since = 0.0

    def start(self) -> None:
        if self.depth == 0:
            self._since = time.perf_counter()
            text = COMPILING.format(what=self.what)
            if self.started is None:
                self.started = self._since
                if not self.console.is_terminal:
                    self.console.print(text, highlight=False)
            if self.console.is_terminal:
                self.status = self.console.status(text)
                self.status.start()
        self.depth += 1

    def end(self) -> None:
        self.depth -= 1
        if self.depth == 0:
            self.compiled += time.perf_counter() - self._since
            if self.status is not None:
                self.status.stop()
                self.status = None

    def close(self) -> None:
        if self.status is not None:
            self.status.stop()
        if self.started is not None:
            self.console.print(f"compiled {self.what} in {self.compiled:.0f} s; the next "
                               "runs load it from the cache", highlight=False)


@contextmanager
def compile_notice(what: str = "the simulator") -> Iterator[None]:
    """Show the compile notice while numba compiles inside this block."""
    from numba.core import event
    from rich.console import Console

    notice = _Notice(what, Console(stderr=True))

    class _Listener(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            notice.start()

        def on_end(self, ev: event.Event) -> None:
            notice.end()

    listener = _Listener()
    # numba.core.event has no annotations on these two: a stub gap
    event.register("numba:compile", listener)  # type: ignore[no-untyped-call]
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)  # type: ignore[no-untyped-call]
        notice.close()


def compiles(what: str = "the simulator") -> Callable[[F], F]:
    """Decorate a command that may compile: :func:`compile_notice` around its body."""

    def wrap(command: F) -> F:
        @functools.wraps(command)
        def run(*args: Any, **kwargs: Any) -> Any:
            with compile_notice(what):
                return command(*args, **kwargs)

        setattr(run, "compile_notice", what)  # noqa: B010  # a mark the tests read
        return cast(F, run)  # functools.wraps keeps the signature typer reads

    return wrap
