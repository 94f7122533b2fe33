"""``python -m lsp_aig_mj.worlds ENV --seed N [--param K=V ...] [--json] [--mjcf OUT.xml]
[--png OUT.png]``.

Generates one map (``--param`` sets the world's parameters, e.g. ``map_file``'s
``--param map=PATH``) and prints its statistics (a summary line, or with ``--json``
one JSON object on the last line); optionally writes its MuJoCo arena as MJCF
and a picture. Bad input is one ``error: ...`` line on stderr and exit code 2;
outputs are written to a temporary file beside the target and renamed, so a
failure never leaves a partial file.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from collections.abc import Callable
from typing import BinaryIO

from lsp_aig_mj.cli import run_command
from lsp_aig_mj.files import write_atomic
from lsp_aig_mj.worlds import WORLDS, World, WorldGenerationError, generate


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad input as one ``error:`` line (exit 2), no usage dump."""

    def error(self, message: str):  # type: ignore[override]
        _fail(message)


class _UsageError(Exception):
    """Bad input found after parsing; the message names the argument."""


def _fail(message: str):
    sys.stderr.write(f"error: {message}\n")
    raise SystemExit(2)


def _seed(text: str) -> int:
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="python -m lsp_aig_mj.worlds",
        description="Generate one map of a registered world; print its statistics.",
    )
    p.add_argument("env", choices=tuple(WORLDS), help="environment")
    p.add_argument("--seed", type=_seed, default=0, help="non-negative integer (default 0)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="a world parameter (a YAML value), e.g. map=office.yaml")
    p.add_argument("--json", action="store_true", help="print one JSON object on the last line")
    p.add_argument("--mjcf", metavar="OUT.xml", help="write the MuJoCo arena as MJCF")
    p.add_argument("--png", metavar="OUT.png", help="draw the map")
    return p


def _check_writable(flag: str, path: str) -> None:
    """Fail early (before any work) when ``path`` cannot be written; make its folder."""
    if os.path.isdir(path):
        raise _UsageError(f"argument {flag}: {path!r} is a directory")
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)  # as run's --out: logs/x.png from any directory
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".probe-", delete=True):
            pass
    except OSError as err:
        raise _UsageError(f"argument {flag}: cannot write {path!r}: {err.strerror}") from None


def _write_atomic(flag: str, path: str, write: Callable[[BinaryIO], None]) -> None:
    try:
        write_atomic(path, write)
    except OSError as err:
        raise _UsageError(f"argument {flag}: cannot write {path!r}: {err.strerror}") from None


def stats(world: World, geoms: dict[str, int] | None) -> dict:
    """The JSON statistics of a world (``geoms`` from the sim layer)."""
    keep = ("goal_side", "goal_class", "cue_side", "map_room_end", "shortest_path_cells", "map",
            "map_resolution_m", "map_origin", "map_start_xy_m", "map_goal_xy_m",
            "dropped_floor_cells")
    return {
        "env": world.env,
        "seed": world.seed,
        "resolution_m": world.resolution_m,
        "shape_cells": list(world.shape_cells),
        "size_m": [round(v, 3) for v in world.size_m],
        "start_xy_m": list(world.start_xy_m),
        "start_yaw_rad": round(world.start_yaw_rad, 6),
        "goal_xy_m": list(world.goal_xy_m),
        "shortest_path_m": world.info["shortest_path_m"],
        **{k: world.info[k] for k in keep if k in world.info},
        "rooms": world.room_counts(),
        "doors": len(world.info.get("doors", [])),
        "geoms": geoms,
    }


def summary_line(world: World) -> str:
    counts = ", ".join(f"{n} {k}" for k, n in world.room_counts().items() if n)
    rows, cols = world.shape_cells
    return (
        f"{world.env} seed {world.seed}: {rows}x{cols} cells, start {world.start_xy_m} m, "
        f"goal {world.goal_xy_m} m, shortest path {world.info['shortest_path_m']:.1f} m"
        + (f"; {counts}" if counts else "")
    )


def draw_png(world: World, fh: BinaryIO) -> None:
    """Semantic map (grid colours), start (arrow = heading), goal, special regions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.patches import Rectangle

    from lsp_aig_mj.grid import CLASS_RGBA

    width_m, height_m = world.size_m
    fig, ax = plt.subplots(figsize=(7, 7 * height_m / width_m + 0.6), dpi=110)
    ax.imshow(CLASS_RGBA[world.semantic], origin="lower", extent=(0, width_m, 0, height_m))
    res = world.resolution_m
    for room, colour in ((world.map_room, "cyan"), (world.cue_region, "gold")):
        if room is not None:
            w_m, h_m = (room.col1 - room.col0) * res, (room.row1 - room.row0) * res
            corner = (room.col0 * res, room.row0 * res)
            ax.add_patch(Rectangle(corner, w_m, h_m, fill=False, ec=colour, lw=1.5, ls="--"))
    (sx, sy), yaw = world.start_xy_m, world.start_yaw_rad
    ax.plot(sx, sy, "o", color="limegreen", ms=9, mec="black", label="start")
    ax.arrow(sx, sy, 1.5 * np.cos(yaw), 1.5 * np.sin(yaw), width=0.15, color="black")
    ax.plot(*world.goal_xy_m, "*", color="yellow", ms=16, mec="black", label="goal")
    ax.set_title(
        f"{world.env} seed {world.seed}: shortest path {world.info['shortest_path_m']:.1f} m"
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
    fig.tight_layout()
    fig.savefig(fh, format="png")
    plt.close(fig)


def _params(items: list[str]) -> dict:
    import yaml

    params = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip():
            raise _UsageError(f"argument --param: {item!r}: expected KEY=VALUE")
        try:
            params[key.strip()] = yaml.safe_load(raw)
        except yaml.YAMLError:
            raise _UsageError(f"argument --param: {item!r}: the value is not YAML") from None
    return params


def run(args: argparse.Namespace) -> None:
    for flag, path in (("--mjcf", args.mjcf), ("--png", args.png)):
        if path:
            _check_writable(flag, path)
    params = _params(args.param)
    try:
        world = generate(args.env, args.seed, **params)
    except WorldGenerationError as err:
        raise _UsageError(f"argument --{'param' if params else 'seed'}: {err}") from None
    except ValueError as err:
        raise _UsageError(f"argument --param: {err}") from None
    if args.mjcf:
        from lsp_aig_mj.sim.arena import world_to_mjcf_xml

        xml = world_to_mjcf_xml(world)
        _write_atomic("--mjcf", args.mjcf, lambda fh: fh.write(xml.encode("utf-8")))
    if args.png:
        _write_atomic("--png", args.png, lambda fh: draw_png(world, fh))
    if args.json:
        from lsp_aig_mj.sim.arena import arena_geom_counts

        print(json.dumps(stats(world, arena_geom_counts(world))))
    else:
        print(summary_line(world))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        run(args)
    except _UsageError as err:
        _fail(str(err))
    return 0


if __name__ == "__main__":
    sys.exit(run_command(main))
