"""Shared command-line plumbing: one-line errors, exit codes, interrupts, seed ranges.

Every entry point is ``python -m lsp_aig_mj.<command>``, its ``__main__`` ending in
``sys.exit(run_command(main))``. Exit codes: 0 done, 1 a trial did not reach the
goal (``run``, ``eval``), 2 bad input (one line on stderr naming the file and field;
nothing already written is touched), 130 interrupted (SIGINT or SIGTERM: one line on
stderr), 141 standard output closed early (``... | head``: nothing more is printed).
This module imports nothing heavy, so a command takes over its signals at once.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from typing import NoReturn

from lsp_aig_mj.errors import ConfigError

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
EXIT_PIPE_CLOSED = 141


_ROLE = re.compile(r":[a-z]+:`~?(?:[\w.]*\.)?([^`<]+?)`")
_LITERAL = re.compile(r"``([^`]+)``")


def plain_text(doc: str | None) -> str | None:
    """A docstring as a terminal shows it: ``x`` -> x, :func:`~a.b` -> b."""
    if doc is None:
        return None
    return _LITERAL.sub(r"\1", _ROLE.sub(r"\1", doc))


class OneLineParser(argparse.ArgumentParser):
    """``argparse`` that reports a bad argument as one ``error:`` line (no usage block) and
    shows its description and epilog as plain text (docstrings lose their markup)."""

    def __init__(self, *args, **kwargs) -> None:
        for key in ("description", "epilog"):
            if key in kwargs:
                kwargs[key] = plain_text(kwargs[key])
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"error: {message} (see --help)\n")


def bad_input(err: Exception | str) -> int:
    """Print the one-line error and return the bad-input exit code."""
    print(f"error: {err}", file=sys.stderr)
    return EXIT_BAD_INPUT


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived while a command was starting or between its trials."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signal_name = signal.Signals(signum).name


def _raise_interrupted(signum: int, frame: object) -> None:  # noqa: ARG001
    raise Interrupted(signum)


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block ends, then raise :class:`Interrupted`.

    For imports and model loads: torch and torch-geometric run TorchScript while they
    load, and an exception raised inside its callbacks aborts the process (SIGABRT)
    instead of unwinding. Outside the main thread this does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    saved = {s: signal.signal(s, lambda signum, frame: pending.append(signum))
             for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for signum, handler in saved.items():
            signal.signal(signum, handler)
    if pending:
        raise Interrupted(pending[0])


def run_command(main: Callable[[list[str] | None], int], argv: list[str] | None = None) -> int:
    """Run an entry point's ``main``: SIGINT and SIGTERM, whenever they come before the
    command installs handlers of its own, end it with one line and exit 130; a closed
    standard output ends it quietly with exit 141."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _raise_interrupted)
    try:
        return main(argv)
    except KeyboardInterrupt as err:
        name = err.signal_name if isinstance(err, Interrupted) else "SIGINT"
        print(f"interrupted ({name}): stopped before finishing; completed outputs are kept",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_PIPE_CLOSED


def _quiet_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's exit flush does not fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


def parse_seed_range(text: str, flag: str = "--seeds") -> range:
    """``"A:B"`` -> ``range(A, B)``; :class:`ConfigError` naming ``flag`` otherwise."""
    try:
        a, b = (int(v) for v in text.split(":"))
    except ValueError:
        raise ConfigError(f"{flag} {text!r}: expected A:B (integers)") from None
    if a < 0 or b <= a:
        raise ConfigError(f"{flag} {text!r}: expected 0 <= A < B")
    return range(a, b)
