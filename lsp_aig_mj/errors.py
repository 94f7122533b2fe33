"""The error every command turns into one line: kept free of heavy imports, so an
entry point can name it before it loads anything else."""

from __future__ import annotations


class ConfigError(ValueError):
    """Bad input; ``str()`` is the one line to show the user (it names the file and field)."""
