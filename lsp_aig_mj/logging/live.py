"""The live view's server: foxglove-sdk's WebSocket server behind a small accepting relay.

foxglove-sdk 0.30.x negotiates only ``foxglove.sdk.v1`` and ``foxglove.sdk.v1.1``
(``rust/foxglove/src/websocket/handshake.rs``) and answers a client that offers only the older
name ``foxglove.websocket.v1`` with HTTP 400 ("Missing expected sec-websocket-protocol
header"). The older name is the default of Foxglove's published client library
``@foxglove/ws-protocol`` (``FoxgloveClient.SUPPORTED_SUBPROTOCOL``), of Foxglove releases
before the SDK and of Lichtblick; its spec (foxglove/ws-protocol ``docs/spec.md``) describes the
same messages the SDK sends under ``foxglove.sdk.v1``.

:class:`LiveServer` listens on the public port and hands every connection, byte for byte, to the
SDK's server on an ephemeral loopback port. It reads only the opening handshake: a request
offering ``foxglove.websocket.v1`` and none of the SDK's names is forwarded offering
``foxglove.sdk.v1``, and the SDK's ``101`` answer names ``foxglove.websocket.v1`` again.
``Sec-WebSocket-Accept`` depends on the key alone (RFC 6455, 4.2.2), so both ends see a valid
handshake. Any other request (``foxglove.sdk.v1``, ``foxglove.sdk.v1.1``, or a name nobody
speaks) passes unchanged, and the SDK decides. Frames, pings and the closing handshake are
copied unchanged, and a slow client slows its own connection only: the SDK drops its oldest
messages for it as it would without the relay.

The relay runs on an asyncio loop in one daemon thread; with no client connected it does
nothing. Its listening socket sets ``SO_REUSEADDR``, as the SDK's own does, so a run can take
a port whose previous run's connections are still in TIME_WAIT.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Coroutine, Iterable
from typing import Any, TypeVar

import foxglove
from foxglove.websocket import WebSocketServer

LEGACY_SUBPROTOCOL = "foxglove.websocket.v1"
"""The ws-protocol spec's name; the SDK does not negotiate it."""
SDK_SUBPROTOCOL = "foxglove.sdk.v1"
"""The SDK's name for the same protocol; a legacy request is forwarded offering this."""
SDK_SUBPROTOCOLS = frozenset({SDK_SUBPROTOCOL, "foxglove.sdk.v1.1"})
"""Every name foxglove-sdk 0.30 negotiates itself."""

HANDSHAKE_TIMEOUT_S = 10.0
"""How long either side may take to send its handshake head."""
STOP_GRACE_S = 2.0
"""How long :meth:`LiveServer.stop` lets open connections finish their closing handshake."""

_HEAD_END = b"\r\n\r\n"
_PROTOCOL_HEADER = b"sec-websocket-protocol"
_CHUNK = 1 << 16

T = TypeVar("T")


# -- the handshake, as bytes ----------------------------------------------------------------------
def _header_name(line: bytes) -> bytes:
    return line.partition(b":")[0].strip().lower()


def offered_subprotocols(head: bytes) -> list[str]:
    """The subprotocols named in ``head``'s ``Sec-WebSocket-Protocol`` headers, in order.

    ``head`` is an HTTP request or response head (start line, headers, blank line).
    """
    names: list[str] = []
    for line in head.split(b"\r\n")[1:]:
        if b":" in line and _header_name(line) == _PROTOCOL_HEADER:
            value = line.partition(b":")[2].decode("latin-1")
            names += [name.strip() for name in value.split(",") if name.strip()]
    return names


def needs_translation(offered: Iterable[str]) -> bool:
    """True when a client offers the legacy name and none the SDK negotiates itself."""
    offered = set(offered)
    return LEGACY_SUBPROTOCOL in offered and not offered & SDK_SUBPROTOCOLS


def with_subprotocol(head: bytes, name: str) -> bytes:
    """``head`` with its ``Sec-WebSocket-Protocol`` headers replaced by one naming ``name``."""
    lines = head.removesuffix(_HEAD_END).split(b"\r\n")
    kept = [line for line in lines[1:] if _header_name(line) != _PROTOCOL_HEADER]
    header = b"Sec-WebSocket-Protocol: " + name.encode("latin-1")
    return b"\r\n".join([lines[0], *kept, header]) + _HEAD_END


def translate_request(head: bytes) -> tuple[bytes, bool]:
    """The request head to forward to the SDK, and whether its answer must be translated."""
    if needs_translation(offered_subprotocols(head)):
        return with_subprotocol(head, SDK_SUBPROTOCOL), True
    return head, False


def translate_response(head: bytes) -> bytes:
    """The SDK's answer to a translated request: a ``101`` naming the legacy name again."""
    status = head.split(b"\r\n", 1)[0].split(b" ")
    if status[1:2] == [b"101"] and offered_subprotocols(head) == [SDK_SUBPROTOCOL]:
        return with_subprotocol(head, LEGACY_SUBPROTOCOL)
    return head


# -- the relay ------------------------------------------------------------------------------------
async def _pump(src: asyncio.StreamReader, dst: asyncio.StreamWriter) -> None:
    """Copy ``src`` to ``dst`` until end of stream, then half-close ``dst``; on an error,
    close ``dst`` (which ends the other direction too)."""
    try:
        while data := await src.read(_CHUNK):
            dst.write(data)
            await dst.drain()
        if dst.can_write_eof() and not dst.is_closing():
            dst.write_eof()
    except OSError:
        dst.close()


async def _close(writer: asyncio.StreamWriter | None) -> None:
    if writer is not None:
        writer.close()
        with contextlib.suppress(OSError):
            await writer.wait_closed()


class LiveServer:
    """foxglove-sdk's WebSocket server for ``context`` behind the relay on ``host:port``.

    Starting raises OSError when ``host:port`` cannot be bound (nothing is left running then).
    :meth:`stop` ends every connection and both servers; calling it again does nothing.
    """

    def __init__(self, context: foxglove.Context, *, name: str, host: str, port: int) -> None:
        self.host = host
        self._stopped = False
        self._sdk: WebSocketServer = foxglove.start_server(
            name=name, host=host, port=0, context=context
        )
        self._connections: set[asyncio.Task[Any]] = set()
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(
            target=self._loop.run_forever, name="lsp_aig_mj-live", daemon=True
        )
        self._thread.start()
        try:
            self._listener = self._call(
                asyncio.start_server(self._serve, host, port, reuse_address=True)
            )
        except BaseException:
            self._end_loop()
            self._sdk.stop()
            raise
        self.port: int = self._listener.sockets[0].getsockname()[1]

    @property
    def sdk_port(self) -> int:
        """The SDK server's own (ephemeral, loopback) port; clients use :attr:`port`."""
        return int(self._sdk.port)

    def stop(self) -> None:
        """Stop listening, stop the SDK's server (it sends each client a Close frame), let the
        connections drain for up to :data:`STOP_GRACE_S`, then end the relay's thread."""
        if self._stopped:
            return
        self._stopped = True
        try:
            self._call(self._stop_listening())
            self._sdk.stop()
            self._call(self._drain(STOP_GRACE_S), timeout_s=STOP_GRACE_S + 5.0)
        finally:
            self._end_loop()

    # -- on the loop's thread ----------------------------------------------------------------
    def _call(self, coro: Coroutine[Any, Any, T], timeout_s: float = 10.0) -> T:
        return asyncio.run_coroutine_threadsafe(coro, self._loop).result(timeout_s)

    def _end_loop(self) -> None:
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=5.0)
        if not self._thread.is_alive():
            self._loop.close()

    async def _stop_listening(self) -> None:
        self._listener.close()

    async def _drain(self, grace_s: float) -> None:
        if self._connections:
            _, pending = await asyncio.wait(set(self._connections), timeout=grace_s)
            for task in pending:
                task.cancel()
            if pending:
                await asyncio.wait(pending, timeout=1.0)

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        if task is not None:
            self._connections.add(task)
        upstream: asyncio.StreamWriter | None = None
        try:
            head = await asyncio.wait_for(reader.readuntil(_HEAD_END), HANDSHAKE_TIMEOUT_S)
            head, translate = translate_request(head)
            up_reader, upstream = await asyncio.open_connection(self.host, self.sdk_port)
            upstream.write(head)
            answer = await asyncio.wait_for(up_reader.readuntil(_HEAD_END), HANDSHAKE_TIMEOUT_S)
            writer.write(translate_response(answer) if translate else answer)
            await asyncio.gather(_pump(reader, upstream), _pump(up_reader, writer))
        except (OSError, EOFError, asyncio.LimitOverrunError, TimeoutError):
            pass  # a client that left or never spoke WebSocket; the SDK logs its own refusals
        finally:
            await _close(upstream)
            await _close(writer)
            if task is not None:
                self._connections.discard(task)
