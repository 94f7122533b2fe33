"""Procedural office layouts as grids (no MuJoCo, no planning).

``generate(env, seed, **params)`` is the one entry point: a pure function of its
arguments returning a checked :class:`World`. Environments: ``jint``
(J-Intersection), ``ring`` (Ring-Office) and ``parallel`` (Parallel-Hallway);
each module's docstring describes its layout.
"""

from __future__ import annotations

import numbers

from lsp_aig_mj.worlds import jint, parallel, ring
from lsp_aig_mj.worlds.world import (
    DEFAULT_INFLATION_M,
    ROOM_KINDS,
    Room,
    World,
    WorldGenerationError,
)

_GENERATORS = {"jint": jint.generate, "ring": ring.generate, "parallel": parallel.generate}
ENVIRONMENTS = tuple(_GENERATORS)
"""Names accepted by :func:`generate`."""

PARAMS = ("inflation_m", "max_attempts")
"""Keyword parameters every generator accepts."""
ENV_PARAMS = {"parallel": ("start", "block_margin_cells")}
"""Extra parameters of one environment (``start``: ``any`` or ``near_goal``;
``block_margin_cells``: the free ring round each red room's view block)."""


_PARAM_CHECKS = {"parallel": parallel.check_params}


def check_params(env: str, params: dict) -> None:
    """Raise ``ValueError`` naming the first unknown or bad parameter of ``env``,
    without building a world (what scenario validation calls)."""
    if env not in _GENERATORS:
        raise ValueError(f"unknown environment {env!r} (choose from {', '.join(ENVIRONMENTS)})")
    unknown = sorted(set(params) - set(PARAMS) - set(ENV_PARAMS.get(env, ())))
    if unknown:
        known = ", ".join(PARAMS + ENV_PARAMS.get(env, ()))
        raise ValueError(f"unknown {env} parameter(s) {unknown} (known: {known})")
    if env in _PARAM_CHECKS:
        _PARAM_CHECKS[env](**{k: v for k, v in params.items() if k in ENV_PARAMS[env]})


def generate(env: str, seed: int, **params) -> World:
    """The world of environment ``env`` for ``seed`` (a non-negative integer).

    Raises ``ValueError`` for an unknown environment, seed or parameter and
    :class:`WorldGenerationError` when the seed cannot satisfy the invariants.
    """
    check_params(env, params)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return _GENERATORS[env](int(seed), **params)


__all__ = [
    "DEFAULT_INFLATION_M",
    "ENVIRONMENTS",
    "ROOM_KINDS",
    "Room",
    "World",
    "WorldGenerationError",
    "check_params",
    "generate",
]
