"""The server's reading of its input: LSP frames (``Content-Length`` headers, a JSON body), resynchronised after a bad one.

pygls's own reader trusts every frame: one bad ``Content-Length`` (``abc``,
missing, negative, too short, too long) left it reading the rest of the
stream out of step, answering nothing more, and ``Content-Length:
99999999999`` made it allocate that much. :class:`Framer` reads the stream
as bytes come (sans I/O: it is fed, it holds at most one body of
:data:`MAX_BODY` bytes and a header's worth more) and says, for each frame,
either its body or what was wrong with it; :func:`serve_stdio` answers a
bad frame, a body that is not JSON and a message pygls cannot read (a
request whose params have the wrong types) with a JSON-RPC error, and
goes on with the next frame.

A frame's end is found again after a bad one by its next ``Content-Length:``
header: such a header (with its raw CR LF) cannot be inside a JSON body,
whose strings escape control characters, so finding one inside a body also
tells a ``Content-Length`` that was too long.
"""

from __future__ import annotations

import asyncio
import json
import re
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, BinaryIO

__all__ = ["Framer", "Frame", "MAX_BODY", "serve_stdio"]

#: The largest body a frame may have (bytes); a frame announcing more is refused without reading it.
MAX_BODY = 64 * 1024 * 1024
#: The most header bytes looked through for a frame's end before they are dropped as noise.
MAX_HEADER = 8 * 1024
_LENGTH = b"Content-Length:"
_HEADER_LINE = re.compile(rb"[!-9;-~]+:[^\r\n]*\r\n")  # a field name, a colon, a value
_NEXT_FRAME = re.compile(rb"Content-Length:[ \t]*\d+\r\n")
_PARSE_ERROR, _INVALID_REQUEST, _INVALID_PARAMS = -32700, -32600, -32602


@dataclass(frozen=True, slots=True)
class Frame:
    """One frame read: its ``body``, or ``error`` (what was wrong with it) and no body."""

    body: bytes | None = None
    error: str | None = None


class Framer:
    """Frames out of a byte stream, fed as it comes; a bad frame is said once and skipped."""

    def __init__(self, max_body: int = MAX_BODY):
        self.max_body = max_body
        self._buf = bytearray()
        self._need: int | None = None  # the body length of the frame being read, None between frames
        self._searched = 0  # how far into the body being read a next frame's header was looked for
        self._noise = False  # bytes are being dropped after a bad frame (said once, with it)
        self._after_body = False  # a body was just read: bytes before the next header are its rest

    @property
    def held(self) -> int:
        """How many bytes are held, waiting for the rest of their frame."""
        return len(self._buf)

    def feed(self, data: bytes) -> list[Frame]:
        """Take ``data`` (the next bytes of the stream); the frames it completed, in order."""
        self._buf += data
        out: list[Frame] = []
        while True:
            frame = self._body() if self._need is not None else self._header()
            if frame is None:
                return out
            out.append(frame)

    def _bad(self, reason: str) -> Frame | None:
        said, self._noise = self._noise, True
        return None if said else Frame(error=reason)

    def _header(self) -> Frame | None:
        while True:
            end = self._buf.find(b"\r\n\r\n")
            if end < 0:
                if len(self._buf) > MAX_HEADER:  # no frame's end in sight: keep only what may start the next one
                    start = self._buf.rfind(_LENGTH)
                    keep = self._buf[start:] if start >= 0 and len(self._buf) - start <= MAX_HEADER else self._buf[-16:]
                    self._buf = bytearray(keep)
                    return self._bad("bytes that are no LSP frame (no Content-Length header)")
                return None
            block = bytes(self._buf[: end + 2])
            start = block.find(_LENGTH)
            if start > 0 and not _headers(block[:start]):
                del self._buf[:start]  # noise before a frame's header (the rest of a bad frame)
                if self._after_body:  # the rest of a body cut short (Content-Length too small): its answer said it
                    self._after_body = False
                    continue
                bad = self._bad("bytes that are no LSP frame before a Content-Length header")
                if bad is not None:
                    return bad
                continue
            del self._buf[: end + 4]
            self._after_body = False
            if start < 0:
                bad = self._bad("an LSP frame without a Content-Length header")
                if bad is not None:
                    return bad
                continue
            value = block[start + len(_LENGTH):].split(b"\r\n", 1)[0].strip()
            if not value.isdigit():
                self._noise = False
                return self._bad(f"Content-Length `{value.decode('latin-1')[:40]}` is not a number of bytes")
            length = int(value)
            if length > self.max_body:
                self._noise = False
                return self._bad(f"Content-Length {length} is more than the {self.max_body} bytes a frame may have")
            self._noise, self._need, self._searched = False, length, 0
            return self._body()

    def _body(self) -> Frame | None:
        need = self._need
        assert need is not None
        # Look for the next frame's header in what came of this body: only in the part not yet looked through.
        found = _NEXT_FRAME.search(self._buf, max(0, self._searched - 32), min(len(self._buf), need + 32))
        if found is not None and found.start() < need:
            del self._buf[: found.start()]
            self._need = None
            return Frame(error=f"an LSP frame shorter than its Content-Length of {need} bytes")
        if len(self._buf) < need:
            self._searched = len(self._buf)
            return None
        body = bytes(self._buf[:need])
        del self._buf[:need]
        self._need, self._after_body = None, True
        return Frame(body=body)


def _headers(block: bytes) -> bool:
    """True when ``block`` is whole header lines (``Name: value`` CR LF each)."""
    pos = 0
    while pos < len(block):
        m = _HEADER_LINE.match(block, pos)
        if m is None:
            return False
        pos = m.end()
    return True


def _error(msg_id: Any, code: int, message: str) -> dict:
    return {"jsonrpc": "2.0", "id": msg_id, "error": {"code": code, "message": message}}


def _answer(server: Any, body: bytes) -> None:
    """Hand one frame's body to pygls, or answer it with the JSON-RPC error it deserves."""
    protocol = server.protocol
    try:
        raw = json.loads(body)
    except (ValueError, RecursionError) as exc:
        protocol._send_data(_error(None, _PARSE_ERROR, f"the frame's body is not JSON: {exc}"))
        return
    if not isinstance(raw, dict) or raw.get("jsonrpc") != "2.0":
        protocol._send_data(_error(raw.get("id") if isinstance(raw, dict) else None, _INVALID_REQUEST,
                                   "a JSON-RPC 2.0 message is a JSON object with `\"jsonrpc\": \"2.0\"`"))
        return
    msg_id = raw.get("id")
    try:
        message = protocol.structure_message(raw)
    except Exception as exc:  # noqa: BLE001 - wrong types in params (`"textDocument": 5`), a bad id, ...
        if "method" in raw and isinstance(msg_id, (int, str)):  # a request: its sender waits for this answer
            protocol._send_data(_error(msg_id, _INVALID_PARAMS, f"{raw.get('method')}: the params are not "
                                       f"what the method takes ({type(exc).__name__})"))
        elif "method" not in raw:
            protocol._send_data(_error(None, _INVALID_REQUEST, "not a JSON-RPC request, notification or response"))
        _log(f"a message pygls cannot read: {type(exc).__name__}")  # a notification has nobody to answer
        return
    try:
        protocol.handle_message(message)
    except Exception as exc:  # noqa: BLE001 - pygls's handling of one message failed: the next one is served
        _log(f"handling a message failed: {type(exc).__name__}: {exc}")


def _log(text: str) -> None:
    print(f"profeta lsp: {text}", file=sys.stderr, flush=True)


async def serve_stdio(server: Any, stdin: BinaryIO, stop: threading.Event) -> None:
    """Read frames from ``stdin`` and serve them until it ends or ``stop`` is set."""
    loop = asyncio.get_running_loop()
    framer = Framer()
    read = getattr(stdin, "read1", stdin.read)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="profeta-lsp-read") as reader:
        while not stop.is_set():
            data = await loop.run_in_executor(reader, read, 65536)
            if not data:
                return
            for frame in framer.feed(data):
                if frame.error is not None:
                    server.protocol._send_data(_error(None, _PARSE_ERROR, frame.error))
                    _log(frame.error)
                else:
                    _answer(server, frame.body)
                await asyncio.sleep(0)  # let the handlers just scheduled run between frames
