"""Seconds numba spends compiling each kernel of one warm-up part, inclusive and exclusive of
the kernels (and numba's own overloads) it compiles inside it.

    python experiments/first_run/compile_profile.py planning|graph   # on an empty cache

Empty the cache first: find lsp_aig_mj -name '*.nb[ic]' -delete
"""

from __future__ import annotations

import sys
import time

from numba.core import event

from lsp_aig_mj import warmup


class _Timer(event.Listener):
    """Per compile event: nesting depth, inclusive and exclusive seconds."""

    def __init__(self) -> None:
        self.stack: list[list[float]] = []
        self.rows: list[tuple[int, float, float, str]] = []

    def on_start(self, ev) -> None:
        self.stack.append([time.perf_counter(), 0.0])

    def on_end(self, ev) -> None:
        t0, inner = self.stack.pop()
        took = time.perf_counter() - t0
        func = ev.data["dispatcher"].py_func
        name = f"{func.__module__.rsplit('.', 1)[-1]}.{func.__qualname__}"
        self.rows.append((len(self.stack), took, took - inner, name))
        if self.stack:
            self.stack[-1][1] += took


def main(part: str) -> None:
    timer = _Timer()
    event.register("numba:compile", timer)
    t0 = time.perf_counter()
    warmup.PARTS[part]()
    print(f"{part}: {time.perf_counter() - t0:.1f} s")
    for depth, took, own, name in timer.rows:
        if depth <= 1 and took > 0.3:
            print(f"{'  ' * depth}{took:6.2f} s (own {own:5.2f}) {name}")


if __name__ == "__main__":
    main(sys.argv[1])
