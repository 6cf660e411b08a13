"""The language server's input, read frame by frame: a bad frame is answered with a JSON-RPC error and the
server goes on with the next one (issue 30, item 9). Unit tests of the Framer, then the server itself in a
subprocess, fed raw bytes.

Needs the `lsp` extra; skipped without it, except in CI (CI=true), where it must run.
"""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading

import pytest

if os.environ.get("CI") != "true":
    pytest.importorskip("pygls")

from profeta_lang.lsp.framing import MAX_BODY, Framer  # noqa: E402


def _frame(body: bytes, length: bytes | None = None, extra: bytes = b"") -> bytes:
    header = b"" if length is False else b"Content-Length: " + (str(len(body)).encode() if length is None else length) + b"\r\n"
    return header + extra + b"\r\n" + body


def _message(msg_id, method, params=None) -> bytes:
    return json.dumps({"jsonrpc": "2.0", "id": msg_id, "method": method, "params": params or {}}).encode()


GOOD = _message(9, "shutdown")
_BAD_FRAMES = {
    "not a number": _frame(b'{"jsonrpc": "2.0"}', b"abc"),
    "missing": _frame(b'{"jsonrpc": "2.0", "method": "x"}', False, b"Content-Type: application/json\r\n"),
    "negative": _frame(b'{"jsonrpc": "2.0"}', b"-5"),
    "too short": _frame(b'{"jsonrpc": "2.0", "id": 1, "method": "x"}', b"10"),
    "too long": _frame(b'{"jsonrpc": "2.0", "id": 1, "method": "x"}', b"100"),
    "huge": _frame(b'{"jsonrpc": "2.0"}', b"99999999999"),
}


@pytest.mark.parametrize("kind", sorted(_BAD_FRAMES))
def test_a_bad_frame_is_said_once_and_the_next_frame_is_read(kind):
    framer = Framer()
    frames = framer.feed(_BAD_FRAMES[kind] + _frame(GOOD))
    bodies = [f.body for f in frames if f.body is not None]
    errors = [f.error for f in frames if f.error is not None]
    if kind == "too short":  # its first 10 bytes are a body (not JSON: the server says so); the rest is skipped
        assert bodies.pop(0) == _BAD_FRAMES[kind].split(b"\r\n\r\n")[1][:10] and errors == []
    else:
        assert len(errors) == 1, frames
    assert bodies == [GOOD]
    assert framer.held == 0


def test_frames_fed_byte_by_byte_come_out_whole():
    framer = Framer()
    stream = _frame(GOOD) + _BAD_FRAMES["not a number"] + _frame(GOOD)
    frames = [f for i in range(len(stream)) for f in framer.feed(stream[i:i + 1])]
    assert [f.body for f in frames if f.body] == [GOOD, GOOD] and len([f for f in frames if f.error]) == 1


def test_a_huge_content_length_is_refused_and_its_body_never_held():
    framer = Framer()
    assert [f.error for f in framer.feed(b"Content-Length: 99999999999\r\n\r\n")] == [
        f"Content-Length 99999999999 is more than the {MAX_BODY} bytes a frame may have"]
    for _ in range(2000):  # 20 MB of the refused body: dropped as it comes
        assert framer.feed(b"x" * 10_000) == []
        assert framer.held <= 10_000 + 16
    assert [f.body for f in framer.feed(_frame(GOOD))] == [GOOD]


class _Server:
    """The server in a subprocess, fed raw bytes; what it sends read into a queue, message by message."""

    def __init__(self):
        self.proc = subprocess.Popen([sys.executable, "-m", "profeta_lang.lsp"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.out: queue.Queue = queue.Queue()
        self.id_less: list[dict] = []  # errors answering a frame whose request is unknown (id null)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        framer = Framer()
        while True:
            data = self.proc.stdout.read1(65536)
            if not data:
                self.out.put(None)
                return
            for frame in framer.feed(data):
                self.out.put(json.loads(frame.body))

    def send(self, data: bytes) -> None:
        self.proc.stdin.write(data)
        self.proc.stdin.flush()

    def answer(self, msg_id) -> dict:
        """The response to ``msg_id`` (notifications and log messages in between skipped)."""
        while True:
            message = self.out.get(timeout=60)  # a bound for a dead server, not a timing assertion
            assert message is not None, "the server ended: " + self.proc.stderr.read().decode()[-2000:]
            if message.get("id") is None and "error" in message:
                self.id_less.append(message)
            if message.get("id") == msg_id and "method" not in message:
                return message

    def close(self):
        self.proc.kill()
        self.proc.wait()


@pytest.fixture
def server(tmp_path):
    s = _Server()
    s.send(_frame(_message(1, "initialize", {"capabilities": {}, "rootUri": tmp_path.as_uri()})))
    assert "result" in s.answer(1)
    yield s
    s.close()


def test_the_server_answers_each_bad_frame_and_then_the_next_request(server):
    for n, kind in enumerate(sorted(_BAD_FRAMES)):
        server.send(_BAD_FRAMES[kind])
        msg_id = 100 + n
        server.send(_frame(_message(msg_id, "workspace/executeCommand", {"command": "profeta.reloadModules"})))
        assert server.answer(msg_id)["result"] == 0, kind
    # One error each (too short: its 10 bytes are no JSON), every one a parse error.
    assert [e["error"]["code"] for e in server.id_less] == [-32700] * len(_BAD_FRAMES)


def test_a_request_with_ill_typed_params_is_answered_with_an_error(server):
    server.send(_frame(_message(2, "textDocument/hover", {"textDocument": 5, "position": {"line": 0}})))
    assert server.answer(2)["error"]["code"] == -32602
    server.send(_frame(b"[1, 2]") + _frame(b"{not json"))
    server.send(_frame(_message(3, "workspace/executeCommand", {"command": "profeta.reloadModules"})))
    assert server.answer(3)["result"] == 0
    assert [e["error"]["code"] for e in server.id_less] == [-32600, -32700]
    assert server.proc.poll() is None
