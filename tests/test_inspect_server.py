"""The inspector's web server (profeta_lang/inspect/server.py): routes, control, push, security.

Driven with starlette's TestClient on a real Inspector of a small program; the last tests
start uvicorn itself on 127.0.0.1.
"""
from __future__ import annotations

import socket
import warnings

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")

with warnings.catch_warnings():  # starlette's note that it would rather have httpx2: not ours to fix
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient  # noqa: E402
from starlette.websockets import WebSocketDisconnect  # noqa: E402

from profeta_lang.inspect.control import Inspector  # noqa: E402
from profeta_lang.inspect.server import InspectError, make_app, serve  # noqa: E402
from profeta_lang.launch import build_engine  # noqa: E402
from profeta_lang.pfa import load_program  # noqa: E402

PROGRAM = """\
option virtual_time = True
belief go/0, done/1, pose/2

+go() >> [ +done(1), set_stage("busy") ]

stage("busy")
+go() >> [ +done(2) ]
"""

LOCAL = ("127.0.0.1", 50000)
BASE = "http://127.0.0.1:8765"  # a loopback Host, as a browser on this machine sends it


@pytest.fixture
def inspector(tmp_path):
    path = tmp_path / "small.pfa"
    path.write_text(PROGRAM)
    engine = build_engine(load_program(str(path)), default=False, name="small")
    inspector = Inspector(engine, programs={"small": str(path)}, paused=True, speed=0)
    inspector.start()
    yield inspector
    inspector.close()


@pytest.fixture
def client(inspector):
    with TestClient(make_app(inspector), client=LOCAL, base_url=BASE) as c:
        yield c


def test_the_page_and_its_files_are_served(client):
    page = client.get("/")
    assert page.status_code == 200 and "PROFETA inspector" in page.text
    assert 'src="static/app.js"' in page.text  # no token: the links carry none
    assert client.get("/static/app.js").status_code == 200
    assert "text/css" in client.get("/static/style.css").headers["content-type"]
    assert client.get("/static/nothing.js").status_code == 404


def test_the_api_answers_with_the_inspectors_json(client):
    overview = client.get("/api/overview").json()
    assert [a["name"] for a in overview["agents"]] == ["small"]
    assert overview["paused"] is True and isinstance(overview["seq"], int)
    static = client.get("/api/static/small").json()
    assert any(p["text"].startswith("+go()") for p in static["plans"])
    assert "busy" in static["graph"]["stages"]
    assert any(path.endswith("small.pfa") for path in static["files"])
    state = client.get("/api/state/small").json()
    assert state["agent"] == "small" and isinstance(state["beliefs"], list)
    beliefs = client.get("/api/beliefs/small", params={"limit": 5}).json()
    assert set(beliefs) >= {"total", "names", "items"}


def test_an_unknown_agent_is_404_and_a_bad_cycle_400(client):
    for path in ("/api/state/nobody", "/api/static/nobody", "/api/beliefs/nobody"):
        r = client.get(path)
        assert r.status_code == 404 and "nobody" in r.json()["error"]
    r = client.get("/api/state/small", params={"cycle": "abc"})
    assert r.status_code == 400 and "cycle must be an integer" in r.json()["error"]
    r = client.get("/api/state/small", params={"cycle": 999_999})
    assert r.status_code == 400 and r.json()["error"]  # outside the timeline: the Inspector says why
    r = client.post("/api/control", json={"do": "command", "agent": "nobody", "line": "+go()"})
    assert r.status_code == 404


def test_control_steps_a_paused_run_and_queues_a_command(client):
    before = client.get("/api/overview").json()["agents"][0]["cycle"]
    r = client.post("/api/control", json={"do": "command", "agent": "small", "line": "+go()"})
    assert r.json()["ok"] is True
    assert client.post("/api/control", json={"do": "step", "cycles": 2}).json()["ok"] is True
    overview = client.get("/api/overview").json()
    assert overview["agents"][0]["cycle"] >= before + 2
    texts = [b["text"] for b in client.get("/api/state/small").json()["beliefs"]]
    assert "done(1)" in texts  # the command's +go() ran its plan
    assert client.get("/api/overview").json()["agents"][0]["stage"] == "busy"


def test_a_bad_command_answers_the_repls_message_not_an_error_page(client):
    r = client.post("/api/control", json={"do": "command", "agent": "small", "line": "+pose(1,"})
    assert r.status_code == 200
    body = r.json()
    assert body["ok"] is False
    assert body["error"].startswith("<inspector>:1:") and "^" in body["error"]
    assert "Traceback" not in body["error"]


def test_control_refuses_what_it_does_not_know(client):
    assert client.post("/api/control", json={"do": "fly"}).status_code == 400
    assert client.post("/api/control", content=b"not json").status_code == 400
    assert client.post("/api/control", json={"do": "step", "cycles": 0}).status_code == 400
    assert client.post("/api/control", json={"do": "breakpoint", "agent": "small"}).status_code == 400


def test_a_breakpoint_set_from_the_page_is_listed(client):
    plan = client.get("/api/static/small").json()["plans"][0]["id"]
    r = client.post("/api/control", json={"do": "breakpoint", "agent": "small", "plan": plan, "on": True})
    assert r.json()["ok"] is True
    assert client.get("/api/breakpoints").json() == {"small": [plan]}
    client.post("/api/control", json={"do": "breakpoint", "agent": "small", "plan": plan, "on": False})
    assert client.get("/api/breakpoints").json().get("small", []) == []


def test_the_websocket_pushes_the_overview_when_it_moves(client):
    with client.websocket_connect("/ws", headers={"host": "127.0.0.1:8765"}) as ws:
        first = ws.receive_json()
        assert first["type"] == "overview" and first["agents"][0]["name"] == "small"
        client.post("/api/control", json={"do": "step"})
        second = ws.receive_json()
        assert second["seq"] != first["seq"]


def test_without_a_token_only_the_loopback_is_served(inspector):
    app = make_app(inspector)
    for host in ("127.0.0.1", "127.8.9.10", "::1"):
        with TestClient(app, client=(host, 1), base_url=BASE) as c:
            assert c.get("/api/overview").status_code == 200, host
    for host in ("10.0.0.5", "192.168.1.2", "testclient"):
        with TestClient(app, client=(host, 1), base_url=BASE) as c:
            assert c.get("/api/overview").status_code == 403, host
            assert c.get("/").status_code == 403
            with pytest.raises(WebSocketDisconnect):
                with c.websocket_connect("/ws") as ws:
                    ws.receive_json()


def test_with_a_token_every_request_needs_it(inspector):
    app = make_app(inspector, token="s3cret")
    with TestClient(app, client=("10.0.0.5", 1)) as c:  # a token lets other hosts in
        assert c.get("/api/overview").status_code == 403
        assert c.get("/api/overview", params={"token": "wrong"}).status_code == 403
        assert c.get("/api/overview", params={"token": "s3cret"}).status_code == 200
        assert c.get("/api/overview", headers={"X-Inspect-Token": "s3cret"}).status_code == 200
        page = c.get("/", params={"token": "s3cret"})
        assert 'src="static/app.js?token=s3cret"' in page.text  # its script passes the guard too
        assert c.get("/static/app.js", params={"token": "s3cret"}).status_code == 200
        assert c.get("/static/app.js").status_code == 403
        with pytest.raises(WebSocketDisconnect):
            with c.websocket_connect("/ws") as ws:
                ws.receive_json()
        with c.websocket_connect("/ws?token=s3cret") as ws:
            assert ws.receive_json()["type"] == "overview"


def test_serve_refuses_a_public_host_without_a_token(inspector):
    with pytest.raises(InspectError, match="0.0.0.0 .*needs a token"):
        serve(inspector, host="0.0.0.0", port=0)


def test_serve_says_when_the_port_is_taken(inspector):
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen(1)
    try:
        port = taken.getsockname()[1]
        with pytest.raises(InspectError, match=f"port {port} on 127.0.0.1 is taken"):
            serve(inspector, port=port)
    finally:
        taken.close()


def test_serve_listens_before_it_returns(inspector):
    import httpx

    served = serve(inspector, port=0, token="tok")
    try:
        assert served.url.startswith("http://127.0.0.1:") and served.url.endswith("/?token=tok")
        base = served.url.split("?")[0]
        assert httpx.get(base + "api/overview", params={"token": "tok"}).json()["agents"][0]["name"] == "small"
        assert httpx.get(base + "api/overview").status_code == 403
    finally:
        served.close()


def test_a_page_of_another_site_or_a_rebound_name_gets_nothing():
    # A web page elsewhere in the user's browser may post to 127.0.0.1: its Origin gives it away;
    # a DNS name rebound to 127.0.0.1 arrives with its own Host.
    from profeta_lang.core.clock import VirtualClock
    from profeta_lang.engine import Engine
    from profeta_lang.inspect import Inspector
    from profeta_lang.inspect.server import serve

    inspector = Inspector(Engine(VirtualClock(), name="a"), paused=True)
    served = serve(inspector, port=0)
    try:
        import http.client
        from urllib.parse import urlsplit

        where = urlsplit(served.url)

        def ask(method: str, headers: dict) -> int:
            conn = http.client.HTTPConnection(where.hostname, where.port, timeout=10)
            body = b'{"do": "resume"}' if method == "POST" else None
            conn.request(method, "/api/control" if method == "POST" else "/api/overview", body=body,
                         headers={"Content-Type": "application/json", **headers})
            status = conn.getresponse().status
            conn.close()
            return status

        own = f"{where.hostname}:{where.port}"
        assert ask("GET", {}) == 200
        assert ask("GET", {"Origin": f"http://{own}"}) == 200  # the page itself
        assert ask("POST", {"Origin": "http://evil.example"}) == 403
        assert ask("GET", {"Host": f"rebound.example:{where.port}"}) == 403
        assert inspector.overview()["paused"] is True  # nothing of that reached the run
    finally:
        served.close()
        inspector.close()
