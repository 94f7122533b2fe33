"""Run logs: MCAP files of Foxglove protobuf messages, written by RunLogger, read by read_run.

Inside ``lsp_aig_mj`` always import this package by its absolute name
(``lsp_aig_mj.logging``); a plain ``import logging`` still gets the standard library.
"""

from lsp_aig_mj.logging.reader import (
    Decision,
    Event,
    LogReadError,
    MapImage,
    RunLog,
    TopicStats,
    read_run,
)
from lsp_aig_mj.logging.writer import RunLogger

__all__ = [
    "Decision",
    "Event",
    "LogReadError",
    "MapImage",
    "RunLog",
    "RunLogger",
    "TopicStats",
    "read_run",
]
