"""The inspector's web server: the page, its JSON routes and the push of changes.

The only module of the package that imports starlette and uvicorn (the ``inspect``
extra). :func:`serve` starts uvicorn in a daemon thread and returns once it listens;
:func:`make_app` is the ASGI application alone (what the tests drive). Every route
asks the :class:`~profeta_lang.inspect.control.Inspector`, which copies state under
its lock: nothing here reads a live engine.

Security: without a token only clients on the loopback (127.0.0.0/8, ::1) are served,
and a non-loopback ``host`` is refused; with a token every request and the WebSocket
must carry it (``?token=`` or the ``X-Inspect-Token`` header), else 403. A request
that another site's page makes (an ``Origin`` other than the page's own) is refused
in any case, and without a token so is one whose ``Host`` is not a loopback name or
address (a DNS name rebound to 127.0.0.1).
"""
from __future__ import annotations

import asyncio
import contextlib
import hmac
import json
import socket
import threading
import time
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, quote

import uvicorn
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from .address import is_loopback

__all__ = ["serve", "make_app", "Served", "InspectError", "STATIC"]

#: The page's files, shipped in the wheel beside this module.
STATIC = Path(__file__).parent / "static"

# The push loop looks at overview()["seq"] this often: at most 10 messages a second.
_PUSH_PERIOD = 0.1


class InspectError(Exception):
    """The server cannot start (port taken, a non-loopback host without a token): a one-line message."""


class _Guard:
    """ASGI middleware: loopback clients only without a token, the token on every request with one."""

    def __init__(self, app: Any, token: str | None) -> None:
        self.app = app
        self.token = token

    def _allowed(self, scope: dict) -> bool:
        headers = dict(scope.get("headers") or ())
        host = headers.get(b"host", b"").decode("latin-1")
        origin = headers.get(b"origin")
        if origin is not None and origin.decode("latin-1").partition("://")[2].rstrip("/") != host:
            return False  # another site's page in the user's browser (a cross-site POST or WebSocket)
        if self.token is None:
            client = scope.get("client")
            name = host.rpartition(":")[0] if host.count(":") == 1 or host.endswith("]") else host
            # the Host a loopback name or address too: a DNS name rebound to 127.0.0.1 gets nothing
            return is_loopback(client[0] if client else None) and (not host or is_loopback(name.strip("[]")))
        given = None
        for key, value in scope.get("headers") or ():
            if key == b"x-inspect-token":
                given = value.decode("latin-1")
        if given is None:
            values = parse_qs(scope.get("query_string", b"").decode("latin-1")).get("token")
            given = values[0] if values else None
        # compare_digest: the time taken says nothing about how much of a guess was right
        return given is not None and hmac.compare_digest(given.encode(), self.token.encode())

    async def __call__(self, scope: dict, receive: Any, send: Any) -> None:
        if scope["type"] in ("http", "websocket") and not self._allowed(scope):
            if scope["type"] == "websocket":
                # closing before accepting makes the server answer the handshake with 403
                await send({"type": "websocket.close", "code": 1008})
                return
            await PlainTextResponse("forbidden: the inspector needs its token (?token=...)",
                                    status_code=403)(scope, receive, send)
            return
        await self.app(scope, receive, send)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"ok": False, "error": message}, status_code=status)


def _int(request: Request, key: str) -> int | None:
    raw = request.query_params.get(key)
    if raw is None or raw == "":
        return None
    try:
        return int(raw)
    except ValueError:
        raise _BadRequest(f"{key} must be an integer, not {raw!r}") from None


class _BadRequest(Exception):
    pass


def make_app(inspector: Any, token: str | None = None) -> Any:
    """The ASGI application serving ``inspector`` (the page, ``/api/...``, ``/ws``), guarded as above."""
    query = "?token=" + quote(token, safe="") if token else ""

    def agents() -> set[str]:
        return {a["name"] for a in inspector.overview()["agents"]}

    def guarded(fn):
        # sync endpoints: starlette runs them in its thread pool, so the Inspector's
        # lock never blocks the event loop that serves the WebSocket
        def endpoint(request: Request) -> Response:
            agent = request.path_params.get("agent")
            if agent is not None and agent not in agents():
                return _error(404, f"no agent named {agent!r}")
            try:
                return JSONResponse(fn(request, agent))
            except _BadRequest as e:
                return _error(400, str(e))
            except ValueError as e:  # a cycle outside the timeline
                return _error(400, str(e))
        return endpoint

    def index(request: Request) -> Response:
        # the page's own links carry the token, so that its script and style pass the guard
        html = (STATIC / "index.html").read_text(encoding="utf-8")
        return HTMLResponse(html.replace("%QUERY%", query.replace("&", "&amp;")))

    def overview(request: Request, agent: None) -> dict:
        return inspector.overview()

    def breakpoints(request: Request, agent: None) -> dict:
        # not in the contract's routes: the page needs it to tick the plans' boxes
        return inspector.breakpoints()

    def static(request: Request, agent: str) -> dict:
        return inspector.static(agent)

    def state(request: Request, agent: str) -> dict:
        return inspector.state(agent, _int(request, "cycle"))

    def beliefs(request: Request, agent: str) -> dict:
        return inspector.beliefs(agent, _int(request, "cycle"), request.query_params.get("name") or None,
                                 _int(request, "limit"))

    async def control(request: Request) -> Response:
        # the body is read on the event loop, the Inspector asked off it
        try:
            body = await request.json()
        except Exception:
            return _error(400, "the body must be a JSON object")
        if not isinstance(body, dict):
            return _error(400, "the body must be a JSON object")
        result, status = await run_in_threadpool(_control, inspector, body, agents)
        return JSONResponse(result, status_code=status)

    async def ws(websocket: WebSocket) -> None:
        await websocket.accept()
        closed = asyncio.Event()

        async def listen() -> None:
            # the page sends nothing; receiving is how a closed tab is noticed
            with contextlib.suppress(Exception):
                while True:
                    message = await websocket.receive()
                    if message["type"] == "websocket.disconnect":
                        break
            closed.set()

        listener = asyncio.ensure_future(listen())
        last = None
        try:
            while not closed.is_set():
                view = await run_in_threadpool(inspector.overview)
                if view.get("seq") != last:
                    last = view.get("seq")
                    await websocket.send_text(json.dumps({"type": "overview", **view}))
                with contextlib.suppress(asyncio.TimeoutError):
                    await asyncio.wait_for(closed.wait(), _PUSH_PERIOD)
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass
        finally:
            listener.cancel()

    routes = [
        Route("/", index),
        Route("/api/overview", guarded(overview)),
        Route("/api/breakpoints", guarded(breakpoints)),
        Route("/api/static/{agent}", guarded(static)),
        Route("/api/state/{agent}", guarded(state)),
        Route("/api/beliefs/{agent}", guarded(beliefs)),
        Route("/api/control", control, methods=["POST"]),
        WebSocketRoute("/ws", ws),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    return _Guard(Starlette(routes=routes), token)


def _control(inspector: Any, body: dict, agents) -> tuple[dict, int]:
    """What ``POST /api/control`` does with ``body``: the Inspector's answer and the HTTP status."""
    do = body.get("do")
    agent = body.get("agent")
    if do in ("command", "breakpoint"):
        if not isinstance(agent, str) or agent not in agents():
            return {"ok": False, "error": f"no agent named {agent!r}"}, 404
    try:
        if do == "pause":
            return inspector.pause(), 200
        if do == "resume":
            return inspector.resume(), 200
        if do == "step":
            cycles = body.get("cycles", 1)
            if not isinstance(cycles, int) or isinstance(cycles, bool) or cycles < 1:
                return {"ok": False, "error": "cycles must be a positive integer"}, 400
            return inspector.step(cycles), 200
        if do == "command":
            line = body.get("line")
            if not isinstance(line, str):
                return {"ok": False, "error": "a command needs its line, e.g. +b(1)"}, 400
            return inspector.command(agent, line), 200
        if do == "breakpoint":
            plan = body.get("plan")
            if not isinstance(plan, int) or isinstance(plan, bool):
                return {"ok": False, "error": "a breakpoint needs the plan's id (an integer)"}, 400
            return inspector.set_breakpoint(agent, plan, bool(body.get("on", True))), 200
    except ValueError as e:
        return {"ok": False, "error": str(e)}, 400
    return {"ok": False, "error": f"unknown control {do!r}: pause, resume, step, command or breakpoint"}, 400


class Served:
    """A running server: ``url`` (with ``?token=`` when there is one); :meth:`close` stops it."""

    def __init__(self, server: Any, thread: threading.Thread, url: str) -> None:
        self._server = server
        self._thread = thread
        self.url = url

    def close(self) -> None:
        """Stop serving and join the server's thread (open WebSockets are closed)."""
        self._server.should_exit = True
        self._thread.join(timeout=5)


def _bind(host: str, port: int) -> socket.socket:
    try:
        family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except socket.gaierror as e:
        raise InspectError(f"cannot serve the inspector on {host}: {e.strerror}") from None
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
    except OSError as e:
        sock.close()
        if e.errno in (98, 48, 10048):  # EADDRINUSE on Linux, macOS, Windows
            raise InspectError(f"port {port} on {host} is taken (another inspector?): pick another port "
                               "(0 takes a free one)") from None
        raise InspectError(f"cannot serve the inspector on {host}:{port}: {e.strerror}") from None
    sock.listen(64)
    return sock


def serve(inspector: Any, host: str = "127.0.0.1", port: int = 8765, token: str | None = None) -> Served:
    """Serve ``inspector`` on ``host:port`` (0: a free port) from a daemon thread; ready when it returns.

    Raises:
        InspectError: a non-loopback ``host`` without a ``token``, the port taken, or
            the server not started within 10 seconds.
    """
    if not token and not is_loopback(host):
        raise InspectError(f"the inspector on {host} (not the loopback) needs a token: "
                           "anyone who reaches the port could drive the robot")
    sock = _bind(host, port)
    config = uvicorn.Config(make_app(inspector, token or None), log_level="warning", lifespan="off",
                            timeout_graceful_shutdown=1, ws_ping_interval=None)
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, name="profeta-inspect-web",
                              daemon=True)
    thread.start()
    deadline = time.monotonic() + 10
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            server.should_exit = True
            raise InspectError(f"the inspector's server did not start on {host}:{port}")
        time.sleep(0.01)
    real_port = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{real_port}/"
    if token:
        url += "?token=" + quote(token, safe="")
    return Served(server, thread, url)
