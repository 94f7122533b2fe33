"""The world registry: each environment's generator by name, with its parameters.

A world declares its ``environment.params`` either as names (``params=(...)`` and an
optional ``check_params``) or as a pydantic model, a subclass of :class:`WorldParams`
(``params_model=``): the model is checked when the scenario loads, unknown keys are
refused, and fields typed :data:`PathParam` are file paths that a scenario file names
relative to its own folder (``config.load_scenario`` resolves them).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from lsp_aig_mj.worlds.world import DEFAULT_INFLATION_M, World

COMMON_PARAMS = ("inflation_m", "max_attempts")
"""Keyword parameters every generator accepts."""

PATH_MARK = "path"
PathParam = Annotated[str, Field(min_length=1, json_schema_extra={PATH_MARK: True})]
"""A parameter that names a file or folder (relative: to the scenario file's folder)."""


class WorldParams(BaseModel):
    """Base of a world's parameter model: the common parameters, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    inflation_m: float = Field(DEFAULT_INFLATION_M, ge=0)
    max_attempts: int = Field(1, ge=1)


@dataclass(frozen=True)
class WorldKind:
    """A registered environment.

    ``generate(seed, **params)`` must be a pure function of its arguments that
    returns a checked :class:`World`; ``params`` names the keyword parameters it
    takes beyond :data:`COMMON_PARAMS`, and ``check_params(**params)`` (optional)
    raises ``ValueError`` for a bad value without building a world. With a
    ``params_model`` the names come from the model, which checks the values first,
    and ``check_params`` then receives every parameter (the common ones too).
    """

    name: str
    generate: Callable[..., World]
    params: tuple[str, ...] = ()
    check_params: Callable[..., None] | None = None
    params_model: type[WorldParams] | None = None

    @property
    def path_params(self) -> tuple[str, ...]:
        """The parameters that name files (:data:`PathParam` fields of the model)."""
        if self.params_model is None:
            return ()
        return tuple(name for name, f in self.params_model.model_fields.items()
                     if isinstance(f.json_schema_extra, dict)
                     and f.json_schema_extra.get(PATH_MARK))

    @property
    def required_params(self) -> tuple[str, ...]:
        """Parameters without a default (a world that cannot be built from a seed alone)."""
        if self.params_model is None:
            return ()
        return tuple(n for n, f in self.params_model.model_fields.items() if f.is_required())


WORLDS: dict[str, WorldKind] = {}
"""Registered environments by name (filled by :func:`register_world`)."""


def register_world(
    name: str,
    generate: Callable[..., World],
    params: tuple[str, ...] = (),
    check_params: Callable[..., None] | None = None,
    params_model: type[WorldParams] | None = None,
) -> WorldKind:
    """Make ``generate`` available to scenarios as ``environment.name: <name>``."""
    if params_model is not None:
        params = tuple(n for n in params_model.model_fields if n not in COMMON_PARAMS)
    kind = WorldKind(name, generate, tuple(params), check_params, params_model)
    WORLDS[name] = kind
    return kind


def _model_error(env: str, kind: WorldKind, err: ValidationError) -> str:
    e = err.errors()[0]
    field = ".".join(str(p) for p in e["loc"])
    if e["type"] == "extra_forbidden":
        known = ", ".join(kind.params_model.model_fields)
        return f"unknown {env} parameter(s) [{field!r}] (known: {known})"
    if e["type"] == "missing":
        return f"{field}: required (see the {env} world's parameters)"
    return f"{field}: {e['msg'].removeprefix('Value error, ')}"


def known_world(env: str) -> str:
    """``env`` when it is registered; ``ValueError`` naming the choices otherwise."""
    if env not in WORLDS:
        raise ValueError(f"unknown environment {env!r} (choose from {', '.join(WORLDS)})")
    return env


def check_params(env: str, params: dict) -> None:
    """Raise ``ValueError`` naming the first unknown or bad parameter of ``env``,
    without building a world (what scenario validation calls)."""
    kind = WORLDS[known_world(env)]
    if kind.params_model is not None:
        try:
            kind.params_model.model_validate(params)
        except ValidationError as err:
            raise ValueError(_model_error(env, kind, err)) from None
    unknown = sorted(set(params) - set(COMMON_PARAMS) - set(kind.params))
    if unknown:
        known = ", ".join(COMMON_PARAMS + kind.params)
        raise ValueError(f"unknown {env} parameter(s) {unknown} (known: {known})")
    if kind.check_params is not None and kind.params_model is not None:
        kind.check_params(**params)  # a model's world checks with every parameter
    elif kind.check_params is not None:
        kind.check_params(**{k: v for k, v in params.items() if k in kind.params})


def generate(env: str, seed: int, **params) -> World:
    """The world of environment ``env`` for ``seed`` (a non-negative integer).

    Raises ``ValueError`` for an unknown environment, seed or parameter and
    :class:`~lsp_aig_mj.worlds.world.WorldGenerationError` when the seed cannot
    satisfy the invariants.
    """
    check_params(env, params)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return WORLDS[env].generate(int(seed), **params)
