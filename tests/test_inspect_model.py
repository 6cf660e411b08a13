"""The inspector's backend (profeta_lang/inspect): state shapes, the timeline, controls, commands, breakpoints, a System.

Real engines on small .pfa programs written to tmp_path; no web server here.
"""

from __future__ import annotations

import json
import time

import pytest

from profeta_lang.inspect import Inspector
from profeta_lang.launch.build import build_engine
from profeta_lang.pfa import compile_file

COUNTER = """
belief c/1, done/1, pong/0
reactor ping/0
+c("N") / (lambda: N < LIMIT) >> [ "M = N + 1", -c("N"), +c("M") ]
+c("N") >> [ +done("N") ]
+ping() >> [ +pong() ]
"""


def _engine(tmp_path, text, name="agent", limit=5, clock=None):
    path = tmp_path / f"{name}.pfa"
    path.write_text(f"const LIMIT = {limit}\n" + text, encoding="utf-8")
    result = compile_file(str(path))
    assert result.program is not None, [str(d) for d in result.diagnostics]
    engine = build_engine(result.program, virtual=True, clock=clock, default=False, name=name,
                          reporter=lambda d: None)
    return engine, str(path)


def _until(predicate, timeout=10.0):
    """Poll until ``predicate()`` holds (a deadline, not a timing assertion)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()


def _texts(state):
    return [b["text"] for b in state["beliefs"]]


@pytest.fixture
def counter(tmp_path):
    def make(limit=5, **kw):
        engine, path = _engine(tmp_path, COUNTER + "believe c(0)\n", limit=limit)
        insp = Inspector(engine, programs={"agent": path}, speed=0, **kw)
        return engine, insp
    return make


def test_state_has_the_contract_shape_and_is_json(counter):
    engine, insp = counter()
    insp.start()
    assert insp.wait(10) == "idle"
    ov = insp.overview()
    json.dumps(ov)
    assert ov["mode"] == "live" and ov["ended"] == "idle" and ov["clock"] == "virtual"
    (agent,) = ov["agents"]
    assert agent["name"] == "agent" and agent["last_cycle"] == engine.cycle and agent["first_cycle"] == 0
    state = insp.state("agent")
    json.dumps(state)
    for key in ("agent", "cycle", "time", "stage", "halted", "beliefs", "removed", "events", "decision",
                "intentions", "timers", "sensors", "actions", "messages", "diagnostics"):
        assert key in state
    assert _texts(state) == ["c(5)", "done(5)"]
    static = insp.static("agent")
    json.dumps(static)
    assert [p["trigger"] for p in static["plans"]] == ["+c/1", "+c/1", "+ping/0"]
    first = static["plans"][0]
    assert static["files"][first["file"]][first["line"] - 1].startswith('+c("N")')
    assert static["graph"]["mermaid"].startswith("flowchart")
    insp.close()


def test_beliefs_changed_in_a_cycle_are_marked_and_removals_listed(counter):
    engine, insp = counter()
    insp.start()
    insp.wait(10)
    # the cycle that took +c(2): it removed c(2) and added c(3)
    for cycle in range(1, engine.cycle + 1):
        s = insp.state("agent", cycle)
        if s["decision"] and s["decision"]["event"] == "+c(2)":
            break
    else:
        pytest.fail("no cycle took +c(2)")
    assert s["removed"] == ["c(2)"]
    assert [(b["text"], b["changed"]) for b in s["beliefs"]] == [("c(3)", "added")]
    verdicts = [c["verdict"] for c in s["decision"]["candidates"]]
    assert verdicts == ["chosen", "applies"]
    last = insp.state("agent", s["cycle"] + 1)  # the -c(2) that nobody handles: nothing changed
    assert [b["changed"] for b in last["beliefs"]] == [None]
    insp.close()


def test_the_timeline_gives_an_earlier_cycle(counter):
    engine, insp = counter()
    insp.start()
    insp.wait(10)
    states = [insp.state("agent", c) for c in range(0, engine.cycle + 1)]
    with_done = [s["cycle"] for s in states if "done(5)" in _texts(s)]
    assert with_done and with_done[0] > 1  # absent at the start, present later
    assert _texts(states[0]) == []
    assert _texts(states[1]) == ["c(1)"]  # cycle 1 took c(0) (the start-up input) and ran its plan
    assert states[1]["removed"] == ["c(0)"]
    with pytest.raises(ValueError):
        insp.state("agent", engine.cycle + 1)
    insp.close()


def test_the_buffer_bound_holds_on_a_long_run(counter):
    engine, insp = counter(limit=2500, buffer=100)  # 5,001 cycles
    insp.start()
    assert insp.wait(60) == "idle"
    w = insp.watches["agent"]
    assert len(w.timeline) == 100
    ov = insp.overview()["agents"][0]
    assert ov["last_cycle"] - ov["first_cycle"] == 99 and ov["last_cycle"] == engine.cycle > 5000
    assert _texts(insp.state("agent")) == ["c(2500)", "done(2500)"]
    first = insp.state("agent", ov["first_cycle"])
    assert len(first["beliefs"]) in (1, 2) and first["beliefs"][0]["name"] == "c"
    with pytest.raises(ValueError):
        insp.state("agent", ov["first_cycle"] - 1)
    insp.close()


def test_pause_step_resume_and_a_command_that_runs_a_plan(tmp_path):
    engine, path = _engine(tmp_path, COUNTER)
    insp = Inspector(engine, programs={"agent": path}, speed=0, until_idle=False)  # idles, waiting for input
    insp.start()
    assert insp.command("agent", "+ping()")["ok"]
    assert _until(lambda: "pong()" in _texts(insp.state("agent")))
    assert insp.pause()["ok"]
    ov = insp.overview()
    assert ov["paused"] and not ov["running"]
    cycle = insp.state("agent")["cycle"]
    reply = insp.command("agent", "+c(4)")
    assert reply["ok"] and reply["said"]
    assert insp.state("agent")["cycle"] == cycle  # paused: queued, not taken
    assert insp.step()["ok"]
    s = insp.state("agent")
    # the cycle took +c(4) and ran its plan: c(4) went, c(5) came, their events wait
    assert s["cycle"] == cycle + 1 and _texts(s) == ["c(5)", "pong()"] and s["removed"] == ["c(4)"]
    assert s["events"] == [{"text": "-c(4)", "sender": None}, {"text": "+c(5)", "sender": None}]
    assert insp.step(2)["ok"] and insp.state("agent")["cycle"] == cycle + 3
    assert insp.resume()["ok"]
    assert _until(lambda: "done(5)" in _texts(insp.state("agent")))
    assert insp.overview()["running"]
    insp.close()
    assert not insp.running


def test_a_bad_command_gives_the_repls_message(counter):
    engine, insp = counter()
    insp.start()
    reply = insp.command("agent", "+pose(1,")
    assert reply["ok"] is False
    first, line, caret = reply["error"].splitlines()[:3]
    assert first.startswith("<inspector>:1:") and ": error: " in first
    assert line.strip() == "+pose(1," and caret.strip().startswith("^")
    unknown = insp.command("agent", "!nothing()")
    assert unknown["ok"] is False and "unknown goal `nothing`" in unknown["error"]
    assert insp.command("nobody", "+ping()")["ok"] is False
    insp.close()


def test_a_breakpoint_pauses_after_the_cycle_that_selected_its_plan(counter):
    engine, insp = counter(paused=True)
    insp.start()
    assert insp.set_breakpoint("agent", 1)["ok"]  # +c(N) >> [+done(N)]: selected once, for c(5)
    assert insp.breakpoints() == {"agent": [1]}
    assert insp.set_breakpoint("agent", 99)["ok"] is False
    insp.resume()
    assert _until(lambda: insp.overview()["paused_at"] is not None)
    insp.wait(10)
    ov = insp.overview()
    at = ov["paused_at"]
    assert at["agent"] == "agent" and at["plan"] == 1 and ov["paused"] and ov["ended"] is None
    s = insp.state("agent")
    assert s["cycle"] == at["cycle"] == engine.cycle
    assert s["decision"]["event"] == "+c(5)"
    assert [c["verdict"] for c in s["decision"]["candidates"]] == ["context false", "chosen"]
    assert "done(5)" in _texts(s) and s["events"] == [{"text": "+done(5)", "sender": None}]  # not taken yet
    assert insp.step()["ok"]
    assert insp.state("agent")["events"] == [] and insp.state("agent")["cycle"] == at["cycle"] + 1
    insp.close()


def test_a_system_of_two_agents(tmp_path):
    from profeta_lang.agents.system import System
    from profeta_lang.core.clock import VirtualClock

    clock = VirtualClock()
    a, pa = _engine(tmp_path, COUNTER + 'believe c(0)\n+done("N") >> [ send("b", "tell", "got", "N") ]\n', name="a",
                    clock=clock)
    b, pb = _engine(tmp_path, 'belief got/1, seen/1\naccept tell got / 1\n+got("N") >> [ +seen("N") ]\n', name="b", clock=clock)
    system = System(clock)
    system.add(a)
    system.add(b)
    insp = Inspector(system, programs={"a": pa, "b": pb}, speed=0)
    insp.start()
    assert insp.wait(10) in ("idle", "halted")
    names = [x["name"] for x in insp.overview()["agents"]]
    assert names == ["a", "b"]
    sb = insp.state("b")
    assert "seen(5)" in _texts(sb)
    got = [bl for bl in sb["beliefs"] if bl["name"] == "got"]
    assert got and got[0]["sender"] == "a"
    assert [m["dir"] for m in insp.state("a")["messages"]] == ["out"]
    assert sb["messages"][0]["peer"] == "a" and sb["messages"][0]["content"] == "got(5)"
    insp.close()


def test_many_beliefs_are_counted_by_name(tmp_path):
    lines = "belief item/1, other/1\n" + "".join(f"believe item({i})\n" for i in range(2500)) + "believe other(1)\n"
    engine, path = _engine(tmp_path, lines)
    insp = Inspector(engine, speed=0)
    insp.start()
    insp.wait(10)
    s = insp.state("agent")
    assert s["beliefs"] is None and s["belief_names"] == {"item": 2500, "other": 1}
    page = insp.beliefs("agent", name="other")
    assert page["total"] == 2501 and [b["text"] for b in page["items"]] == ["other(1)"]
    assert len(insp.beliefs("agent", limit=10)["items"]) == 10
    insp.close()


def test_an_engine_without_inspector_is_untouched(counter):
    engine, insp = counter()
    assert "_cycle" in engine.__dict__
    insp.close()
    assert "_cycle" not in engine.__dict__ and not engine._observers


def test_the_timeline_rebuilds_any_cycle_from_base_and_checkpoints():
    from profeta_lang.inspect.timeline import Frame, Timeline

    def frame(c, delta):
        return Frame(c, float(c), None, False, delta, {}, [], [], None, [])

    for limit in (None, 50):
        t = Timeline(limit, {("a", (0,)): ("a", (0,), "belief", None)})
        truth = {0: {("a", (0,))}}
        held = {("a", (0,))}
        for c in range(1, 2000):
            delta = {("a", (c,)): ("a", (c,), "belief", None)}
            if c % 3 == 0:
                delta[("a", (c - 2,))] = None
            t.append(frame(c, delta))
            held = (held | {("a", (c,))}) - ({("a", (c - 2,))} if c % 3 == 0 else set())
            truth[c] = set(held)
        assert t._checkpoints or limit is not None  # made on the way (a short buffer folds them into its base)
        first = t.first_cycle
        for c in (first, first + 1, (first + 1999) // 2, 1998, 1999):
            assert set(t.beliefs(c)) == truth[c], (limit, c)


PACED = """
belief rang/0
reactor ring/0
goal go/0
go() >> [ after(1000, "ring") ]
+ring() >> [ +rang() ]
achieve go()
"""


@pytest.mark.parametrize("speed", [1.0, 0])
def test_a_paced_run_lets_virtual_time_pass_at_its_speed(tmp_path, speed):
    engine, path = _engine(tmp_path, PACED)
    insp = Inspector(engine, programs={"agent": path}, speed=speed)
    insp.start()
    if speed == 0:  # unpaced: the virtual clock jumps to the timer at once
        assert insp.wait(10) == "idle"
        assert "rang()" in _texts(insp.state("agent")) and insp.state("agent")["time"] >= 1000
    else:  # real time: 1,000 virtual seconds are far away; a pause cuts the paced wait short
        assert _until(lambda: insp.state("agent")["cycle"] >= 1)
        assert insp.pause()["ok"] and not insp.running
        s = insp.state("agent")
        assert s["time"] < 1000 and "rang()" not in _texts(s)
        assert s["timers"] == [{"name": "ring", "due": 1000.0, "every": None}]
    insp.close()


def test_a_command_after_an_idle_end_runs_again_and_failures_are_listed(tmp_path):
    engine, path = _engine(tmp_path, COUNTER + 'reactor boom/0\n+boom() >> [ "X = 1 / 0" ]\n')
    insp = Inspector(engine, programs={"agent": path}, speed=0)
    insp.start()
    assert insp.wait(10) == "idle"
    assert insp.command("agent", "+ping()")["ok"]
    assert _until(lambda: "pong()" in _texts(insp.state("agent")) and insp.overview()["ended"] == "idle")
    assert insp.command("agent", "+boom()")["ok"]
    assert _until(lambda: insp.state("agent")["diagnostics"] and insp.overview()["ended"] == "idle")
    (diag,) = insp.state("agent")["diagnostics"]
    assert diag["severity"] == "error" and "ZeroDivisionError" in diag["message"]
    assert diag["file"] == path and diag["line"] == 9 and diag["plan"] == 3
    assert insp.state("agent", diag["cycle"] - 1)["diagnostics"] == []  # those up to that cycle only
    insp.close()


def test_readers_on_another_thread_never_fail_while_the_run_runs(counter):
    import threading

    engine, insp = counter(limit=1500, buffer=50)
    errors, reads = [], [0]

    def read():
        ended = None
        while ended is None:  # at least one read, even when the run is over first
            ended = insp.overview()["ended"]
            try:
                s = insp.state("agent")
                json.dumps(s)
                insp.beliefs("agent", name="c")
                json.dumps(insp.overview())
                reads[0] += 1
            except Exception as exc:  # noqa: BLE001 - what the test looks for
                errors.append(repr(exc))
                return

    reader = threading.Thread(target=read)
    insp.start()
    reader.start()
    assert insp.wait(60) == "idle"
    reader.join(10)
    assert errors == [] and reads[0] > 0
    assert _texts(insp.state("agent")) == ["c(1500)", "done(1500)"]
    insp.close()


def test_a_system_pauses_at_a_breakpoint_and_steps_by_rounds(tmp_path):
    from profeta_lang.agents.system import System
    from profeta_lang.core.clock import VirtualClock

    clock = VirtualClock()
    a, pa = _engine(tmp_path, COUNTER + 'believe c(0)\n+done("N") >> [ send("b", "tell", "got", "N") ]\n', name="a",
                    clock=clock)
    b, pb = _engine(tmp_path, 'belief got/1, seen/1\naccept tell got / 1\n+got("N") >> [ +seen("N") ]\n', name="b",
                    clock=clock)
    system = System(clock)
    system.add(a)
    system.add(b)
    insp = Inspector(system, programs={"a": pa, "b": pb}, speed=0, paused=True)
    insp.start()
    plan = next(p["id"] for p in insp.static("b")["plans"] if p["trigger"] == "+got/1")
    assert insp.set_breakpoint("b", plan)["ok"]
    assert insp.resume()["ok"]
    assert _until(lambda: insp.overview()["paused"])
    ov = insp.overview()
    assert ov["paused_at"]["agent"] == "b" and ov["ended"] is None
    assert "seen(5)" in _texts(insp.state("b"))
    cycles = [x["cycle"] for x in ov["agents"]]
    assert insp.step()["ok"]
    assert [x["cycle"] for x in insp.overview()["agents"]] == [c + 1 for c in cycles]  # one round: a cycle each
    insp.close()


def test_async_actions_in_flight_are_listed_while_they_run():
    import threading

    from profeta_lang import AsyncAction, Engine, Reactor, defining

    release = threading.Event()

    class slow(AsyncAction):
        def execute(self):
            release.wait(10)

    class go(Reactor):
        pass

    engine = Engine(name="agent", reporter=lambda d: None)  # real clock: the action runs on a worker
    with defining(engine):
        +go() >> [slow()]
    insp = Inspector(engine, speed=0, until_idle=False)
    try:
        insp.start()
        engine.assert_belief(go())
        assert _until(lambda: insp.state("agent")["actions"])
        [action] = insp.state("agent")["actions"]
        assert action["name"] == "slow" and action["awaited"] is False
        release.set()
        assert _until(lambda: not insp.state("agent")["actions"])
    finally:
        release.set()
        insp.close()
    assert engine._in_flight == {}  # what the engine kept while observed is gone with the action
