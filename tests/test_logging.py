"""RunLogger / read_run / inspect: schemas, time base, map colours, truncation, CLI errors."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from lsp_aig_mj.grid import BLUE, CLASS_RGBA, FREE, HALLWAY, OCCUPIED, RED, UNKNOWN
from lsp_aig_mj.logging import LogReadError, RunLogger, read_run
from lsp_aig_mj.logging.conventions import OCCUPIED_RGBA, UNKNOWN_RGBA

REPO = Path(__file__).resolve().parents[1]
RES_M = 0.4
SCHEMAS = {
    "/tf": "foxglove.FrameTransforms",
    "/odom": "foxglove.Odometry",
    "/scan": "foxglove.LaserScan",
    "/map": "foxglove.Grid",
    "/plan": "foxglove.PosesInFrame",
    "/trajectory": "foxglove.PosesInFrame",
    "/frontiers": "foxglove.SceneUpdate",
    "/goal": "foxglove.SceneUpdate",
    "/events": "foxglove.Log",
    "/decisions": "lsp_aig_mj.Decision",
    "/camera/topdown": "foxglove.CompressedImage",
}
COUNTS = {"/tf": 5, "/odom": 5, "/scan": 5, "/map": 2, "/events": 3, "/decisions": 2}


def make_maps() -> tuple[np.ndarray, np.ndarray]:
    occ = np.full((30, 40), UNKNOWN, np.int8)
    sem = np.full((30, 40), -1, np.int8)
    occ[2:20, 3:30] = FREE
    sem[2:20, 3:30] = HALLWAY
    sem[5, 7] = RED
    sem[6, 8] = BLUE
    occ[0, :] = OCCUPIED
    return occ, sem


def write_run(path: Path) -> None:
    occ, sem = make_maps()
    angles = np.linspace(0.0, 2 * np.pi, 360, endpoint=False)
    meta = {"scenario": "box", "planner": "lsp_aig", "seed": 7}
    with RunLogger(path, meta) as log:
        log.log_goal(0.0, 10.0, 6.0)
        for k in range(5):
            t, yaw = 0.5 * k, 0.3 * k
            log.log_pose(t, 1.0 + 0.2 * k, 2.0, yaw, 0.4, 0.1)
            ranges = np.full(360, 5.0)
            ranges[::10] = np.inf
            log.log_scan(t, angles + yaw, ranges, 12.0, yaw)
        for t in (0.0, 2.0):
            log.log_map(t, occ, sem, RES_M)
        log.log_plan(1.0, np.array([[1.0, 2.0], [4.0, 2.0], [4.0, 5.0]]))
        log.log_trajectory(1.5, np.array([[1.0, 2.0], [1.2, 2.0], [1.4, 2.0], [1.6, 2.0]]))
        log.log_frontiers(1.0, [(3, 4.0, 5.0, "F3 P_S=0.40", True), (4, 8.0, 1.0, "F4", False)])
        log.log_decision(1.0, 3, 4.0, 5.0, {"P_S": 0.4, "V_I": 1.5})
        log.log_decision(2.0, 4, 8.0, 1.0, {"Q": np.inf})
        log.log_event(0.0, "start", kind="start")
        log.log_event(1.0, "replanned: 2 frontiers", kind="replan")
        log.log_event(2.0, "goal reached", kind="termination")
        log.log_image(2.0, b"\x89PNG\r\n\x1a\nfake", "png")
        log.finish({"success": True, "termination": "goal", "cost_m": 12.5, "cost_cells": 31.25})


@pytest.fixture(scope="module")
def run_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("log") / "run.mcap"
    write_run(path)
    return path


def strict_json(text: str | bytes):
    """json.loads that rejects NaN/Infinity, as Foxglove's JSON.parse does."""

    def reject(name: str):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=reject)


def decoded(path: Path) -> list:
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        out = []
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            body = strict_json(message.data) if channel.message_encoding == "json" else None
            if body is None:
                body = DecoderFactory().decoder_for(channel.message_encoding, schema)(message.data)
            out.append((schema.name, channel.topic, message.log_time, body))
        return out


@pytest.mark.e2e
def test_topics_schemas_counts_and_metadata(run_file):
    msgs = decoded(run_file)
    assert {topic: name for name, topic, _, _ in msgs} == SCHEMAS
    counts = {}
    for _, topic, _, _ in msgs:
        counts[topic] = counts.get(topic, 0) + 1
    assert {k: counts[k] for k in COUNTS} == COUNTS
    with open(run_file, "rb") as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    assert meta["run"] == {"scenario": "box", "planner": "lsp_aig", "seed": "7"}
    assert meta["outcome"]["success"] == "true" and meta["outcome"]["cost_m"] == "12.5"


@pytest.mark.e2e
def test_log_time_is_sim_time_and_message_timestamp(run_file):
    scans = [(t, m) for _, topic, t, m in decoded(run_file) if topic == "/scan"]
    assert [t for t, _ in scans] == [k * 500_000_000 for k in range(5)]
    for t, scan in scans:
        assert scan.timestamp.seconds * 10**9 + scan.timestamp.nanos == t
    tfs = [m for _, topic, _, m in decoded(run_file) if topic == "/tf"]
    frames = {(tr.parent_frame_id, tr.child_frame_id) for tr in tfs[0].transforms}
    assert frames == {("map", "base_link"), ("base_link", "lidar")}


@pytest.mark.e2e
def test_scan_is_robot_relative_with_inf_misses(run_file):
    scan = next(m for _, topic, _, m in decoded(run_file) if topic == "/scan")
    assert scan.frame_id == "lidar"
    assert scan.start_angle == pytest.approx(0.0, abs=1e-9)
    assert scan.end_angle == pytest.approx(2 * np.pi * 359 / 360)
    ranges = np.array(scan.ranges)
    assert np.isinf(ranges[::10]).all() and np.all(ranges[1::10] == 5.0)


@pytest.mark.e2e
def test_grid_places_and_colours_cells(run_file):
    grid = next(m for _, topic, _, m in decoded(run_file) if topic == "/map")
    assert (grid.frame_id, grid.column_count, grid.row_stride, grid.cell_stride) == (
        "map",
        40,
        160,
        4,
    )
    assert grid.cell_size.x == grid.cell_size.y == RES_M
    assert grid.pose.position.x == grid.pose.position.y == 0.0
    assert [f.name for f in grid.fields] == ["red", "green", "blue", "alpha"]
    data = np.frombuffer(grid.data, np.uint8).reshape(30, 40, 4)  # rows = y, cols = x

    def rgb(cls: int) -> list[int]:
        return list(np.round(CLASS_RGBA[cls, :3] * 255).astype(int))

    assert list(data[5, 7, :3]) == rgb(RED) and data[5, 7, 3] == 255
    assert list(data[6, 8, :3]) == rgb(BLUE)
    assert list(data[10, 10, :3]) == rgb(HALLWAY)
    assert tuple(data[0, 5]) == OCCUPIED_RGBA and tuple(data[25, 35]) == UNKNOWN_RGBA


@pytest.mark.e2e
def test_reader_round_trip(run_file):
    run = read_run(run_file)
    assert not run.truncated and run.read_error is None
    assert run.topics["/scan"].schema_name == "foxglove.LaserScan"
    assert run.topics["/scan"].count == 5 and run.message_count == sum(
        t.count for t in run.topics.values()
    )
    assert (run.start_time_s, run.end_time_s) == (0.0, 2.0)
    assert run.run["seed"] == "7"
    assert run.outcome == {
        "success": True,
        "termination": "goal",
        "cost_m": 12.5,
        "cost_cells": 31.25,
    }
    assert [(d.time_s, d.frontier_id, d.x_m, d.y_m) for d in run.decisions] == [
        (1.0, 3, 4.0, 5.0),
        (2.0, 4, 8.0, 1.0),
    ]
    assert run.decisions[0].values == {"P_S": 0.4, "V_I": 1.5}
    assert np.isnan(run.decisions[1].values["Q"])  # non-finite -> JSON null -> nan
    assert [e.kind for e in run.events] == ["start", "replan", "termination"]
    occ, sem = make_maps()
    assert run.map is not None and run.map.time_s == 2.0
    assert np.array_equal(run.map.occupancy, occ)
    free = occ == FREE
    assert np.array_equal(run.map.semantic[free], sem[free])
    assert run.map.extent_m == (0.0, 40 * RES_M, 0.0, 30 * RES_M)
    assert run.plan_xy_m.tolist() == [[1.0, 2.0], [4.0, 2.0], [4.0, 5.0]]
    # the /trajectory at 1.5 s, then the /odom poses logged after it (2.0 s)
    assert run.trajectory_xy_m.shape == (5, 2) and run.trajectory_xy_m[-1].tolist() == [1.8, 2.0]
    assert run.goal_xy_m == (10.0, 6.0)


def test_exception_inside_with_leaves_a_finished_file(tmp_path):
    path = tmp_path / "run.mcap"
    with pytest.raises(ZeroDivisionError), RunLogger(path, {"seed": "1"}) as log:
        log.log_pose(0.0, 1.0, 1.0, 0.0, 0.0, 0.0)
        _ = 1 / 0
    assert log.closed
    log.close()  # idempotent
    run = read_run(path)
    assert not run.truncated and run.topics["/tf"].count == 1
    assert run.outcome["termination"] == "exception" and "ZeroDivisionError" in run.outcome["error"]
    with pytest.raises(RuntimeError):
        log.log_event(1.0, "after close")


def test_several_loggers_in_one_process_and_no_overwrite(tmp_path):
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    with RunLogger(a, {"name": "a"}) as la, RunLogger(b, {"name": "b"}) as lb:
        la.log_event(1.0, "a only", kind="x")
        lb.log_decision(2.0, 9, 1.0, 1.0)
    ra, rb = read_run(a), read_run(b)
    assert set(ra.topics) == {"/events"} and set(rb.topics) == {"/decisions"}
    assert (ra.run, rb.run) == ({"name": "a"}, {"name": "b"})
    size = a.stat().st_size
    with pytest.raises(FileExistsError):
        RunLogger(a)
    assert a.stat().st_size == size
    with RunLogger(a, overwrite=True):
        pass
    assert read_run(a).message_count == 0


def test_bad_scan_and_level_are_rejected(tmp_path):
    with RunLogger(tmp_path / "run.mcap") as log:
        with pytest.raises(ValueError, match="uniformly"):
            log.log_scan(0.0, np.array([0.0, 0.1, 0.5]), np.ones(3), 12.0, 0.0)
        with pytest.raises(ValueError, match="level"):
            log.log_event(0.0, "x", level="loud")


def test_file_cut_in_half_reads_as_truncated(tmp_path):
    path = tmp_path / "run.mcap"
    occ, sem = make_maps()
    with RunLogger(path, {"seed": "3"}, flush_every_s=1.0) as log:
        for k in range(40):
            log.log_pose(0.5 * k, 0.1 * k, 0.0, 0.0, 0.2, 0.0)
            log.log_map(0.5 * k, occ, sem, RES_M)
    cut = tmp_path / "cut.mcap"
    data = path.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    run = read_run(cut)
    assert run.truncated and run.message_count > 0 and run.read_error
    assert run.run == {"seed": "3"} and run.outcome == {}
    assert run.map is not None and len(run.trajectory_xy_m) > 0


KILLED_WRITER = """
import sys, numpy as np
from lsp_aig_mj.logging import RunLogger
log = RunLogger(sys.argv[1], {"seed": "5"}, flush_every_s=0.5)
k = 0
while True:
    t = 0.05 * k
    log.log_pose(t, 0.01 * k, 0.0, 0.0, 0.2, 0.0)
    if k == 40:
        print("flushed", flush=True)
    k += 1
"""


@pytest.mark.e2e
def test_sigkilled_writer_leaves_a_readable_prefix(tmp_path):
    path = tmp_path / "run.mcap"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(KILLED_WRITER), str(path)],
        stdout=subprocess.PIPE,
        env=env,
        cwd=REPO,
    )
    try:
        assert proc.stdout.readline().strip() == b"flushed"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    run = read_run(path)
    assert run.truncated and run.topics["/tf"].count > 0 and run.run == {"seed": "5"}


def inspect_cli(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "lsp_aig_mj.inspect", *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=REPO, timeout=60)


@pytest.mark.e2e
def test_inspect_json_and_render(run_file, tmp_path):
    out = tmp_path / "map.png"
    res = inspect_cli(str(run_file), "--json", "--render", str(out))
    assert res.returncode == 0, res.stderr
    summary = strict_json(res.stdout.strip().splitlines()[-1])
    assert summary["truncated"] is False and summary["success"] is True
    assert summary["cost_m"] == 12.5 and summary["cost_cells"] == 31.25
    assert summary["num_decisions"] == 2 and summary["decisions"][1]["frontier_id"] == 4
    assert summary["topics"]["/map"] == {
        "schema": "foxglove.Grid",
        "encoding": "protobuf",
        "count": 2,
    }
    assert summary["duration_s"] == 2.0 and summary["event_counts"]["replan"] == 1
    assert "frontier 3" in res.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["map.png"]  # no temp file left


@pytest.mark.e2e
def test_inspect_truncated_log(run_file, tmp_path):
    cut = tmp_path / "cut.mcap"
    data = run_file.read_bytes()
    cut.write_bytes(data[: len(data) - 200])  # footer and summary gone, data intact
    res = inspect_cli(str(cut), "--json")
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout.strip().splitlines()[-1])
    assert summary["truncated"] is True and summary["message_count"] > 0


@pytest.mark.e2e
@pytest.mark.parametrize("case", ["random", "missing", "empty", "render_dir_unwritable"])
def test_inspect_bad_input_is_one_error_line(case, run_file, tmp_path):
    bad = tmp_path / "bad.mcap"
    args = [str(bad)]
    named = bad.name
    if case == "random":
        bad.write_bytes(np.random.default_rng(0).bytes(4096))
    elif case == "empty":
        bad.write_bytes(b"")
    elif case == "render_dir_unwritable":  # a missing folder is made; this one cannot be
        args = [str(run_file), "--render", "/proc/nowhere/out.png"]
        named = "out.png"
    res = inspect_cli(*args)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and named in lines[0]
    assert "Traceback" not in res.stderr


def test_read_run_raises_log_read_error(tmp_path):
    with pytest.raises(LogReadError, match="not an MCAP"):
        bad = tmp_path / "x.mcap"
        bad.write_bytes(b"not an mcap file at all")
        read_run(bad)
