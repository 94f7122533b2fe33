"""The live view: clients connect while ``run --live`` runs a trial, subscribe, and decode
``/map``, ``/tf``, ``/scan`` and ``/plan`` with the schemas the server advertises.

Two clients, each offering either subprotocol name (``foxglove.sdk.v1``, the SDK's, or
``foxglove.websocket.v1``, the ws-protocol spec's): a hand-written Python ``websockets`` client,
and ``tests/clients/foxglove_client.js`` on Foxglove's published client library
(``@foxglove/ws-protocol`` 0.8.0's ``FoxgloveClient``, run with node; its tests skip unless
``npm ci --prefix tests/clients`` has installed it). Everything is on 127.0.0.1 and bounded
in time.
"""

from __future__ import annotations

import asyncio
import base64
import errno
import json
import shutil
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import foxglove
import pytest
from foxglove import channels as fch
from foxglove import messages as fm
from mcap.reader import make_reader
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

from lsp_aig_mj.logging import live
from lsp_aig_mj.logging.live import LEGACY_SUBPROTOCOL, SDK_SUBPROTOCOL, LiveServer
from lsp_aig_mj.logging.reader import read_run
from lsp_aig_mj.logging.writer import RunLogger

ROOT = Path(__file__).resolve().parents[1]
JINT = ROOT / "scenarios" / "jint.yaml"
CLIENTS = ROOT / "tests" / "clients"
NODE_CLIENT = CLIENTS / "foxglove_client.js"
NODE_LIBRARY = CLIENTS / "node_modules" / "@foxglove" / "ws-protocol" / "package.json"
NPM_INSTALL = "npm ci --prefix tests/clients --no-audit --no-fund"
SUBPROTOCOLS = [SDK_SUBPROTOCOL, LEGACY_SUBPROTOCOL]
TOPICS = {"/map", "/tf", "/scan", "/plan"}
MESSAGE_DATA = 0x01  # binary opcode: subscription id (u32), log time (u64), payload
CLIENT_TIMEOUT_S = 90.0  # a first run compiles numba kernels (~30-40 s) before the trial


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def node_missing() -> str | None:
    """Why the ws-protocol client cannot run here, or None when it can."""
    if shutil.which("node") is None:
        return "node is not installed (Node.js >= 18 runs tests/clients/foxglove_client.js)"
    if not NODE_LIBRARY.exists():
        return f"@foxglove/ws-protocol is not installed: run `{NPM_INSTALL}`"
    return None


def pinned_library_version() -> str:
    deps = json.loads((CLIENTS / "package.json").read_text())["dependencies"]
    return deps["@foxglove/ws-protocol"]


def protobuf_decoder(channel: dict[str, Any]) -> Any:
    """A decoder for an advertised protobuf channel (base64 FileDescriptorSet schema)."""
    schema = Schema(id=0, name=channel["schemaName"], encoding="protobuf",
                    data=base64.b64decode(channel["schema"]))
    return DecoderFactory().decoder_for("protobuf", schema)


# -- the Python client ----------------------------------------------------------------------------
async def connect(
    port: int, subprotocol: str, deadline: float, run: subprocess.Popen | None = None
) -> Any:
    """Open a connection offering only ``subprotocol``, retrying while the port is closed
    (and, given the ``run`` that serves it, while that process lives)."""
    import websockets

    while True:
        try:
            return await websockets.connect(
                f"ws://127.0.0.1:{port}", subprotocols=[subprotocol], open_timeout=10
            )
        except OSError:
            if run is not None and run.poll() is not None:
                msg = f"the run exited ({run.returncode}) before a client connected"
                raise RuntimeError(msg) from None
            if asyncio.get_running_loop().time() > deadline:
                raise
            await asyncio.sleep(0.2)


async def receive(ws: Any, topics: set[str], deadline: float) -> dict[str, Any]:
    """Subscribe to ``topics`` as they are advertised; decode the first message of each."""
    loop = asyncio.get_running_loop()
    decoded: dict[str, Any] = {}
    by_sub: dict[int, tuple[str, Any]] = {}
    while len(decoded) < len(topics):
        frame = await asyncio.wait_for(ws.recv(), deadline - loop.time())
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg.get("op") != "advertise":
                continue
            subs = []
            for ch in msg["channels"]:
                if ch["topic"] in topics and ch["encoding"] == "protobuf":
                    sub = len(by_sub) + 1
                    by_sub[sub] = (ch["topic"], protobuf_decoder(ch))
                    subs.append({"id": sub, "channelId": ch["id"]})
            if subs:
                await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        elif frame[0] == MESSAGE_DATA:
            sub, _time_ns = struct.unpack_from("<IQ", frame, 1)
            topic, decode = by_sub[sub]
            decoded.setdefault(topic, decode(frame[13:]))
    return decoded


async def until_closed(ws: Any, deadline: float) -> None:
    """Read (and drop) messages until the server closes the connection."""
    import websockets

    loop = asyncio.get_running_loop()
    while True:
        try:
            await asyncio.wait_for(ws.recv(), deadline - loop.time())
        except websockets.ConnectionClosed:
            return


async def watch(
    port: int,
    topics: set[str],
    subprotocol: str = SDK_SUBPROTOCOL,
    timeout_s: float = CLIENT_TIMEOUT_S,
    hold: bool = False,
    run: subprocess.Popen | None = None,
) -> tuple[str, dict[str, Any]]:
    """Connect, decode one message of each of ``topics``; return the negotiated subprotocol
    and the messages. ``hold``: then stay until the server closes the connection. ``run``:
    the process serving ``port``; its exit ends the attempts to connect."""
    deadline = asyncio.get_running_loop().time() + timeout_s
    ws = await connect(port, subprotocol, deadline, run)
    async with ws:
        decoded = await receive(ws, topics, deadline)
        if hold:
            await until_closed(ws, deadline)
    return ws.subprotocol, decoded


# -- the ws-protocol client -----------------------------------------------------------------------
def start_node_client(port: int, topics: set[str], subprotocol: str | None) -> subprocess.Popen:
    """``foxglove_client.js`` offering ``subprotocol`` (None: the library's own default)."""
    cmd = ["node", str(NODE_CLIENT), f"ws://127.0.0.1:{port}", ",".join(sorted(topics)),
           subprotocol or "", str(int(CLIENT_TIMEOUT_S))]
    return subprocess.Popen(cmd, cwd=CLIENTS, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def node_output(proc: subprocess.Popen) -> tuple[int, str, str]:
    """A node client's exit status, stdout and stderr (killed if it outlives its own timeout)."""
    try:
        stdout, stderr = proc.communicate(timeout=CLIENT_TIMEOUT_S + 15)
    finally:
        proc.kill()
    return proc.returncode, stdout, stderr


def node_result(output: tuple[int, str, str]) -> tuple[str, dict[str, Any], dict[str, Any]]:
    """A node client's negotiated subprotocol, decoded messages and whole report."""
    returncode, stdout, stderr = output
    assert returncode == 0, stderr
    report = json.loads(stdout)
    decoded = {}
    for topic, msg in report["topics"].items():
        assert msg["encoding"] == msg["schemaEncoding"] == "protobuf", (topic, msg)
        decoded[topic] = protobuf_decoder(msg)(base64.b64decode(msg["data"]))
    return report["subprotocol"], decoded, report


def check_node_report(report: dict[str, Any], negotiated: str, offered: str, name: str) -> None:
    """The pinned library, offering ``offered`` ("default": its own constant), got it, heard
    the server's name and reported no message it could not parse."""
    assert report["library"] == pinned_library_version()
    expected = LEGACY_SUBPROTOCOL if offered == "default" else offered
    assert report["offered"] == negotiated == expected
    assert report["serverInfo"]["name"] == name
    assert report["errors"] == []


def check_messages(got: dict[str, Any]) -> None:
    """The four topics a live viewer draws, decoded, each plausible."""
    assert set(got) == TOPICS
    grid, tf, scan, plan = got["/map"], got["/tf"], got["/scan"], got["/plan"]
    assert grid.frame_id == "map" and grid.column_count > 0 and len(grid.data) > 0
    assert {t.child_frame_id for t in tf.transforms} >= {"base_link", "lidar"}
    assert scan.frame_id == "lidar" and len(scan.ranges) > 0
    assert plan.frame_id == "map" and len(plan.poses) > 0


# -- the handshake translation and the relay, without a trial -----------------------------------
def request(*protocol_headers: str) -> bytes:
    lines = ["GET / HTTP/1.1", "Host: 127.0.0.1:8765", "Upgrade: websocket",
             "Connection: Upgrade", "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
             *protocol_headers, "Sec-WebSocket-Version: 13"]
    return ("\r\n".join(lines) + "\r\n\r\n").encode()


@pytest.mark.parametrize(
    ("headers", "translated"),
    [
        (["Sec-WebSocket-Protocol: foxglove.websocket.v1"], True),
        (["sec-websocket-protocol:foxglove.websocket.v1 , x.v2"], True),
        (["Sec-WebSocket-Protocol: x.v2", "Sec-WebSocket-Protocol: foxglove.websocket.v1"], True),
        (["Sec-WebSocket-Protocol: foxglove.sdk.v1"], False),
        (["Sec-WebSocket-Protocol: foxglove.websocket.v1, foxglove.sdk.v1"], False),
        (["Sec-WebSocket-Protocol: foxglove.websocket.v1, foxglove.sdk.v1.1"], False),
        (["Sec-WebSocket-Protocol: foxglove.websocket.v10"], False),
        ([], False),
    ],
)
def test_only_an_offer_of_the_legacy_name_alone_is_translated(headers, translated):
    head = request(*headers)
    forwarded, flag = live.translate_request(head)
    assert flag is translated
    if not translated:
        assert forwarded == head  # byte for byte: the SDK decides
        return
    assert live.offered_subprotocols(forwarded) == [SDK_SUBPROTOCOL]
    assert forwarded.endswith(b"\r\n\r\n") and forwarded.count(b"\r\n\r\n") == 1
    kept = [line for line in head.split(b"\r\n") if b"protocol" not in line.lower()]
    assert all(line in forwarded.split(b"\r\n") for line in kept)  # key, version, host ...


def test_the_sdks_answer_names_the_legacy_protocol_again():
    ok = (b"HTTP/1.1 101 Switching Protocols\r\nconnection: Upgrade\r\nupgrade: websocket\r\n"
          b"sec-websocket-accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=\r\n"
          b"sec-websocket-protocol: foxglove.sdk.v1\r\n\r\n")
    answer = live.translate_response(ok)
    assert live.offered_subprotocols(answer) == [LEGACY_SUBPROTOCOL]
    assert b"sec-websocket-accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo=\r\n" in answer
    refused = b"HTTP/1.1 400 Bad Request\r\ncontent-length: 46\r\n\r\n"
    assert live.translate_response(refused) == refused


@dataclass
class Relay:
    server: LiveServer
    stop_publishing: threading.Event


@pytest.fixture
def relay() -> Iterator[Relay]:
    """A LiveServer on a free port whose context logs ``/tf`` and ``/scan`` at 20 Hz."""
    ctx = foxglove.Context()
    server = LiveServer(ctx, name="relay-test", host="127.0.0.1", port=free_port())
    tf = fch.FrameTransformsChannel("/tf", context=ctx)
    scan = fch.LaserScanChannel("/scan", context=ctx)
    transforms = fm.FrameTransforms(transforms=[
        fm.FrameTransform(parent_frame_id="map", child_frame_id="base_link"),
        fm.FrameTransform(parent_frame_id="base_link", child_frame_id="lidar")])
    stop = threading.Event()

    def publish() -> None:
        while not stop.wait(0.05):
            tf.log(transforms)
            scan.log(fm.LaserScan(frame_id="lidar", ranges=[1.0, 2.0, float("inf")]))

    publisher = threading.Thread(target=publish, daemon=True)
    publisher.start()
    try:
        yield Relay(server, stop)
    finally:
        stop.set()
        publisher.join(timeout=5)
        server.stop()


@pytest.mark.parametrize("subprotocol", SUBPROTOCOLS)
def test_the_relay_serves_either_name(relay: Relay, subprotocol: str):
    negotiated, got = asyncio.run(watch(relay.server.port, {"/tf", "/scan"}, subprotocol, 20))
    assert negotiated == subprotocol
    assert {t.child_frame_id for t in got["/tf"].transforms} == {"base_link", "lidar"}
    assert got["/scan"].frame_id == "lidar" and len(got["/scan"].ranges) == 3


@pytest.mark.parametrize(
    ("offered", "negotiated"),
    [
        ([LEGACY_SUBPROTOCOL, SDK_SUBPROTOCOL], SDK_SUBPROTOCOL),
        (["foxglove.sdk.v1.1"], "foxglove.sdk.v1.1"),
        (["foxglove.websocket.v2"], None),
        ([], None),
    ],
)
def test_the_relay_leaves_every_other_offer_to_the_sdk(relay: Relay, offered, negotiated):
    """The SDK picks among its own names, and refuses others with its 400, as without the relay."""
    import websockets

    async def handshake() -> str | int:
        url = f"ws://127.0.0.1:{relay.server.port}"
        try:
            async with websockets.connect(url, subprotocols=offered, open_timeout=10) as ws:
                json.loads(await asyncio.wait_for(ws.recv(), 10))  # the serverInfo
                return ws.subprotocol
        except websockets.InvalidStatus as err:
            return err.response.status_code

    assert asyncio.run(handshake()) == (negotiated or 400)


@pytest.mark.parametrize("offered", ["default", SDK_SUBPROTOCOL])
def test_the_ws_protocol_client_reads_from_the_relay(relay: Relay, offered: str):
    if (why := node_missing()) is not None:
        pytest.skip(why)
    sub = None if offered == "default" else offered
    output = node_output(start_node_client(relay.server.port, {"/tf", "/scan"}, sub))
    negotiated, got, report = node_result(output)
    check_node_report(report, negotiated, offered, "relay-test")
    assert got["/scan"].frame_id == "lidar" and len(got["/tf"].transforms) == 2


def test_stopping_the_relay_closes_its_clients_and_frees_the_port(relay: Relay):
    """A client still connected when the run ends gets a Close frame; the port's connections
    are left in TIME_WAIT, and a new server takes the port at once (SO_REUSEADDR)."""
    port = relay.server.port

    async def stop_while_watching() -> tuple[str, dict[str, Any], float]:
        deadline = asyncio.get_running_loop().time() + 20
        async with await connect(port, LEGACY_SUBPROTOCOL, deadline) as ws:
            got = await receive(ws, {"/tf"}, deadline)
            started = time.monotonic()
            stopping = asyncio.to_thread(relay.server.stop)
            await asyncio.gather(stopping, until_closed(ws, deadline))
            return ws.subprotocol, got, time.monotonic() - started

    negotiated, got, stop_s = asyncio.run(stop_while_watching())
    assert negotiated == LEGACY_SUBPROTOCOL and "/tf" in got
    assert stop_s < live.STOP_GRACE_S  # the client answered the Close: no waiting out the grace
    assert_time_wait(port)
    relay.stop_publishing.set()
    again = LiveServer(foxglove.Context(), name="again", host="127.0.0.1", port=port)
    again.stop()
    relay.server.stop()  # a second stop does nothing


def test_a_logger_that_cannot_open_its_file_leaves_no_server(tmp_path: Path):
    existing = tmp_path / "run.mcap"
    existing.write_bytes(b"not an mcap")
    port = free_port()
    with pytest.raises(FileExistsError):
        RunLogger(existing, live_port=port)
    assert not [t for t in threading.enumerate() if t.name == "lsp_aig_mj-live"]
    with socket.socket() as s, pytest.raises(ConnectionRefusedError):
        s.connect(("127.0.0.1", port))


# -- a trial with --live --------------------------------------------------------------------------
def start_live_run(port: int, out: Path, sim_s: float) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "lsp_aig_mj.run", str(JINT), "--planner", "naive", "--live",
           "--live-port", str(port), "--realtime", "--quiet", "--out", str(out),
           "--set", f"limits.max_sim_time_s={sim_s}"]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def finish(proc: subprocess.Popen, timeout_s: float = 180.0) -> tuple[str, str]:
    """The run's stdout and stderr once it has ended (killed after ``timeout_s``)."""
    try:
        return proc.communicate(timeout=timeout_s)
    finally:
        proc.kill()


@dataclass
class WatchedRun:
    """One ``run --live`` trial and what each client connected to it got: the Python client's
    (negotiated, messages) or its exception per subprotocol; each node client's
    (exit status, stdout, stderr) per subprotocol offered ("default": the library's)."""

    port: int
    out: Path
    returncode: int
    stdout: str
    stderr: str
    python: dict[str, Any]
    node: dict[str, tuple[int, str, str]]


@pytest.fixture(scope="module")
def watched_run(tmp_path_factory: pytest.TempPathFactory) -> WatchedRun:
    """One 6 s trial watched at once by the Python client offering each subprotocol and,
    where node is there, by the ws-protocol client offering its default and the SDK's name."""
    port, out = free_port(), tmp_path_factory.mktemp("live") / "out"
    proc = start_live_run(port, out, sim_s=6)
    clients: dict[str, subprocess.Popen] = {}
    try:
        if node_missing() is None:
            for offered in ("default", SDK_SUBPROTOCOL):
                sub = None if offered == "default" else offered
                clients[offered] = start_node_client(port, TOPICS, sub)

        async def python_clients() -> list[Any]:
            watches = (watch(port, TOPICS, sub, run=proc) for sub in SUBPROTOCOLS)
            return await asyncio.gather(*watches, return_exceptions=True)

        python = dict(zip(SUBPROTOCOLS, asyncio.run(python_clients()), strict=True))
        node = {offered: node_output(client) for offered, client in clients.items()}
    finally:
        for client in clients.values():
            client.kill()
        stdout, stderr = finish(proc)
    return WatchedRun(port, out, proc.returncode, stdout, stderr, python, node)


@pytest.mark.e2e
def test_a_watched_trial_runs_to_its_end_and_writes_its_log(watched_run: WatchedRun) -> None:
    assert watched_run.returncode == 1, watched_run.stderr  # 6 s: a timeout, not the goal
    assert f"ws://localhost:{watched_run.port}" in watched_run.stdout
    run = read_run(watched_run.out / "jint" / "naive-seed0" / "run.mcap")
    assert run.outcome["termination"] == "timeout"


@pytest.mark.e2e
@pytest.mark.parametrize("subprotocol", SUBPROTOCOLS)
def test_a_python_client_watches_a_running_trial(watched_run: WatchedRun, subprotocol: str):
    result = watched_run.python[subprotocol]
    if isinstance(result, BaseException):
        raise result
    negotiated, got = result
    assert negotiated == subprotocol
    check_messages(got)


@pytest.mark.e2e
@pytest.mark.parametrize("offered", ["default", SDK_SUBPROTOCOL])
def test_the_ws_protocol_client_watches_a_running_trial(watched_run: WatchedRun, offered: str):
    """``@foxglove/ws-protocol``'s FoxgloveClient, offering its own default
    (``foxglove.websocket.v1``, which foxglove-sdk alone refuses) or the SDK's name."""
    if (why := node_missing()) is not None:
        pytest.skip(why)
    negotiated, got, report = node_result(watched_run.node[offered])
    check_node_report(report, negotiated, offered, "lsp_aig_mj")
    check_messages(got)


@pytest.mark.e2e
def test_back_to_back_live_runs_take_one_port(tmp_path: Path) -> None:
    """Each run has a client connected until the run ends, so the port's connections linger
    in TIME_WAIT; the second run must still take the port at once."""
    port = free_port()
    for run in (1, 2):
        proc = start_live_run(port, tmp_path / f"run{run}", sim_s=3)
        try:
            client = watch(port, {"/tf"}, LEGACY_SUBPROTOCOL, hold=True, run=proc)
            result: Any = asyncio.run(client)
        except (OSError, RuntimeError, TimeoutError) as err:
            result = err
        finally:
            stdout, stderr = finish(proc)
        assert proc.returncode == 1, f"run {run}: {stderr}"  # a timeout; 2: "port not free"
        if isinstance(result, BaseException):
            raise result
        negotiated, got = result
        assert negotiated == LEGACY_SUBPROTOCOL and "/tf" in got
        if run == 1:
            assert_time_wait(port)


def assert_time_wait(port: int) -> None:
    """The precondition: a bind without SO_REUSEADDR fails, as run.py's check once did."""
    with socket.socket() as s, pytest.raises(OSError) as err:
        s.bind(("127.0.0.1", port))
    assert err.value.errno == errno.EADDRINUSE


@pytest.mark.e2e
def test_a_taken_port_is_one_line_and_exit_2(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        res = subprocess.run([sys.executable, "-m", "lsp_aig_mj.run", str(JINT), "--live",
                              "--live-port", str(port), "--out", str(tmp_path)],
                             cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "logging.live_port" in res.stderr
    assert not any(tmp_path.iterdir())


@pytest.mark.e2e
def test_live_needs_the_log(tmp_path):
    res = subprocess.run([sys.executable, "-m", "lsp_aig_mj.run", str(JINT), "--live",
                          "--set", "logging.enabled=false", "--out", str(tmp_path)],
                         cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 2 and "logging" in res.stderr and "live" in res.stderr


def layout_topics(layout: dict) -> dict[str, list[str]]:
    """Every topic (and message path) the shipped Foxglove layout names, per panel."""
    named: dict[str, list[str]] = {}
    for panel, cfg in layout["configById"].items():
        kind = panel.split("!")[0]
        if kind == "3D":
            named[panel] = list(cfg["topics"])
        elif kind == "RosOut":
            named[panel] = [cfg["topicToRender"]]
        elif kind == "RawMessages":
            named[panel] = [cfg["topicPath"]]
        elif kind == "Plot":
            named[panel] = [p["value"] for p in cfg["paths"]]
    return named


@pytest.mark.e2e
def test_the_foxglove_layout_names_only_topics_the_log_writes(tmp_path):
    """docs/foxglove-layout.json: the panels the README promises, on topics a real run's
    MCAP holds, and the speed plot's message path exists in /odom's schema."""
    layout = json.loads((ROOT / "docs" / "foxglove-layout.json").read_text())
    named = layout_topics(layout)
    kinds = sorted(p.split("!")[0] for p in named)
    assert kinds == ["3D", "Plot", "RawMessages", "RosOut"]
    three_d = next(cfg for p, cfg in layout["configById"].items() if p.startswith("3D!"))
    assert three_d["followTf"] == "base_link"
    assert set(named[next(p for p in named if p.startswith("3D!"))]) == {
        "/map", "/scan", "/plan", "/trajectory", "/frontiers", "/goal"}
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "lsp_aig_mj.run", str(JINT), "--planner", "naive",
                          "--quiet", "--out", str(out), "--set", "limits.max_sim_time_s=15"],
                         cwd=ROOT, capture_output=True, text=True)
    assert res.returncode in (0, 1), res.stderr
    run = read_run(out / "jint" / "naive-seed0" / "run.mcap")
    written = set(run.topics)
    for panel, paths in named.items():
        for path in paths:
            assert path.split(".")[0] in written, (panel, path, sorted(written))
    plot = next(paths for p, paths in named.items() if p.startswith("Plot!"))
    topic, *fields = plot[0].split(".")
    with open(out / "jint" / "naive-seed0" / "run.mcap", "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        _, _, _, msg = next(iter(reader.iter_decoded_messages(topics=[topic])))
    for field in fields:
        msg = getattr(msg, field)
    assert isinstance(msg, float)
