"""Agents that talk (docs/messages.md, docs/semantics.md R23), in one process on one virtual clock."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import Diagnostics
from profeta_lang.agents.system import System

from profeta_lang import (
    Action,
    Belief,
    Engine,
    Goal,
    Reactor,
    RunResult,
    SingletonBelief,
    VirtualClock,
    after,
    broadcast,
    defining,
    halt,
    peer,
    send,
    source,
)
from profeta_lang.core.messages import Message, MessageError
from profeta_lang.views.trace import event_record

LOG: list = []


class log(Action):
    def execute(self):
        LOG.append((self.engine.name,) + tuple(self.args))


class ping(Reactor):
    pass


class pong(Reactor):
    pass


class pallet(Belief):
    pass


class status(SingletonBelief):
    pass


class fetch(Goal):
    pass


class start_asking(Goal):
    pass


class thing:
    """A value a message cannot hold."""


def setup_function():
    LOG.clear()


def _pair(diags=None):
    system = System()
    a = system.add(Engine(system.clock, name="a", reporter=diags if diags is not None else Diagnostics()))
    b = system.add(Engine(system.clock, name="b", reporter=diags if diags is not None else Diagnostics()))
    return system, a, b


def _ping_pong(n):
    system, a, b = _pair()
    a.accept("signal", "pong", 1)
    b.accept("signal", "ping", 1)
    with defining(a):
        +peer("P") >> [send("P", "signal", "ping", 1)]
        +pong("N") / (lambda: N >= n) >> [log("done", "N"), halt()]
        +pong("N") / source("S") >> ["M = N + 1", send("S", "signal", "ping", "M")]
    with defining(b):
        +ping("N") / source("S") >> [send("S", "signal", "pong", "N")]
    trace = []
    for agent in (a, b):
        agent.add_observer(lambda ev, who=agent.name: trace.append((who, json.dumps(event_record(ev), default=str))))
    return system, trace


def test_r23_a_thousand_round_trips_give_the_same_trace_every_run():
    system, first = _ping_pong(1000)
    assert system.run() is RunResult.IDLE  # a halted, b waits for what cannot come
    assert LOG == [("a", "done", 1000)]
    LOG.clear()
    system, second = _ping_pong(1000)
    system.run()
    assert first == second
    sends = [json.loads(r) for who, r in first if '"kind": "send"' in r]
    assert len(sends) == 2000
    assert {s["id"] for s in sends} == {f"a:{i}" for i in range(1, 1001)} | {f"b:{i}" for i in range(1, 1001)}


def test_r23_achieve_from_a_peer_runs_a_goal_plan_with_the_sender_bound():
    system, a, b = _pair()
    b.accept("achieve", "fetch", 1)
    a.accept("tell", "pallet", 2)
    with defining(a):
        +peer("P") >> [send("P", "achieve", "fetch", 7)]
        +pallet("X", "Y") / source("S") >> [log("told", "X", "Y", "by", "S"), halt()]
    with defining(b):
        fetch("P") / source("S") >> [log("fetching", "P", "for", "S"), send("S", "tell", "pallet", "P", 3), halt()]
    assert system.run() is RunResult.HALTED
    assert LOG == [("b", "fetching", 7, "for", "a"), ("a", "told", 7, 3, "by", "b")]


def test_r23_ask_is_answered_from_the_kb_without_a_plan_including_no_match():
    system, a, b = _pair()
    b.accept("ask", "pallet", 2)
    with defining(a):
        +peer("P") >> [send("P", "ask", "pallet", "X", "_")]
        +pallet("X", "Y") / source("S") >> [log("answer", "X", "Y", "from", "S"), send("S", "ask", "pallet", 9, "_")]
        -pallet("X", "Y") >> [log("forgot", "X", "Y"), halt()]
    with defining(b):
        +pallet("X", "Y") >> [log("b must not run plans for an ask")]
    b.kb.add("pallet", (1, 2))  # in the KB without an event
    b.kb.add("pallet", (4, 5))
    a.kb.add("pallet", (9, 0))  # a stale belief the no-match answer takes away
    assert system.run() is RunResult.IDLE
    # The first match answers; a pattern that matches nothing is answered with an untell.
    assert LOG == [("a", "answer", 1, 2, "from", "b"), ("a", "forgot", 9, 0)]


def test_r23_a_repeated_signal_raises_an_event_each_time_a_repeated_tell_once():
    system, a, b = _pair()
    b.accept("signal", "ping", 1)
    b.accept("tell", "pallet", 2)
    with defining(a):
        +peer("P") >> [send("P", "signal", "ping", 1), send("P", "signal", "ping", 1), send("P", "tell", "pallet", 1, 1),
                       send("P", "tell", "pallet", 1, 1)]
    with defining(b):
        +ping("N") >> [log("ping", "N")]
        +pallet("X", "Y") >> [log("pallet", "X", "Y")]
    assert system.run() is RunResult.IDLE
    assert LOG == [("b", "ping", 1), ("b", "ping", 1), ("b", "pallet", 1, 1)]


def test_r23_an_unaccepted_message_is_dropped_with_a_diagnostic_naming_sender_and_content():
    diags = Diagnostics()
    system, a, b = _pair(diags)
    b.accept("tell", "pallet", 2, senders=["dispatcher"])
    with defining(a):
        +peer("P") >> [send("P", "signal", "ping", 1), send("P", "tell", "pallet", 1, 2)]
    with defining(b):
        +ping("N") >> [log("ping")]
        +pallet("X", "Y") >> [log("pallet")]
    system.run()
    assert LOG == []
    dropped = [d for d in diags if d.message.startswith("[") is False and "dropped" in d.message]
    assert [d.message for d in dropped] == [
        "dropped a message from a: signal ping(1) (the program does not accept signal ping/1)",
        "dropped a message from a: tell pallet(1, 2) (the program does not accept tell pallet/2 from a)",
    ]
    assert dropped[0].hint == "to take it, declare: accept signal ping/1"


def test_r23_presence_a_peer_that_leaves_raises_minus_peer():
    system, a, b = _pair()
    class bye(Reactor):
        pass

    with defining(a):
        +peer("P") >> [log("sees", "P"), after(1.0, "bye")]
        +bye() >> [halt()]
    with defining(b):
        +peer("P") >> [log("sees", "P")]
        -peer("P") >> [log("lost", "P"), halt()]
    assert system.run() is RunResult.HALTED  # both halted
    assert LOG == [("a", "sees", "b"), ("b", "sees", "a"), ("b", "lost", "a")]
    assert system.clock.now() == 1.0


def test_r23_an_argument_a_message_cannot_hold_is_a_failure_naming_it():
    diags = Diagnostics()
    system, a, b = _pair(diags)
    with defining(a):
        +peer("P") >> ["T = thing()", send("P", "tell", "pallet", "T", 1)]
    system.run()
    assert any("argument 1 of pallet" in d.message and "cannot be sent" in d.message for d in diags)
    with pytest.raises(MessageError, match="only an ask may leave arguments open"):
        from profeta_lang.core.messages import ANY

        a.send_message("b", "tell", "pallet", (ANY, 1))


def test_r23_message_json_round_trip_and_bad_messages():
    msg = Message("a:1", "a", "b", "tell", "pose", (1, 2.5, "x", (3, [4]), None, True))
    assert Message.decode(msg.encode()) == msg
    for bad in (b"\xff", b"[]", b'{"id": "a:1"}', b'{"id":"a:1","from":"a","performative":"shout","name":"x"}'):
        with pytest.raises(MessageError):
            Message.decode(bad)


def test_r23_record_one_agent_of_a_system_and_replay_it_alone():
    from profeta_lang import PlanCollector
    from profeta_lang.replay import Recorder, load_recording, prepare_replay, replay

    def program_b(target):
        with defining(target):
            +ping("N") / source("S") >> [log("ping", "N", "S"), send("S", "signal", "pong", "N")]
            +ping("N") >> [log("unreachable")]

    system, a, b = _pair()
    a.accept("signal", "pong", 1)
    b.accept("signal", "ping", 1)
    with defining(a):
        +peer("P") >> [send("P", "signal", "ping", 1)]
        +pong("N") / (lambda: N < 5) >> ["M = N + 1", send("b", "signal", "ping", "M")]
        +pong("N") >> [halt()]
    program_b(b)
    out = io.StringIO()
    recorder = Recorder(out, b)
    b.add_observer(recorder)
    system.run()
    recorder.close()
    recorded = [e for e in LOG if e[0] == "b"]
    assert len(recorded) == 5
    LOG.clear()
    path = Path(__file__).parent / ".." / "build"
    collector = PlanCollector()
    program_b(collector)
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "b.jsonl"
        rec.write_text(out.getvalue())
        diags = Diagnostics()
        alone = Engine(VirtualClock(), name="b", reporter=diags)
        alone.accept("signal", "ping", 1)
        prepare_replay(alone, collector.program(), load_recording(str(rec)))
        replay(alone, load_recording(str(rec)))
    assert LOG == recorded  # the same decisions, without its peer
    assert not [d for d in diags if "diverges" in d.message]  # and the same sends, checked, not transmitted


def test_r23_a_pfa_fleet_runs_as_one_system_from_the_command_line(tmp_path):
    (tmp_path / "shared.pfa").write_text("reactor ping/1, pong/1\ngoal finish/0\n")
    (tmp_path / "pinger.pfa").write_text(
        'include "shared.pfa"\noption virtual_time = True\naccept signal pong/1\n'
        '+peer("P") / (lambda: P == "ponger") >> [ send("P", "signal", "ping", 1) ]\n'
        '+pong("N") / (lambda: N >= 10) >> [ show_line("done", "N"), broadcast("achieve", "finish"), halt() ]\n'
        '+pong("N") / source("S") >> [ "M = N + 1", send("S", "signal", "ping", "M") ]\n'
    )
    (tmp_path / "ponger.pfa").write_text(
        'include "shared.pfa"\naccept signal ping/1\naccept achieve finish/0\n'
        '+ping("N") / source("S") >> [ send("S", "signal", "pong", "N") ]\n'
        'finish() / source("S") >> [ show_line("finished, asked by", "S"), halt(3) ]\n'
    )
    out = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", str(tmp_path / "pinger.pfa"),
                          str(tmp_path / "ponger.pfa")], capture_output=True, text=True, timeout=60)
    assert out.stdout == "[pinger] done 10\n[ponger] finished, asked by pinger\n"
    assert out.returncode == 3, out.stderr  # the first non-zero halt(N) of the system
    assert out.stderr == ""
    # The same names twice are refused, in one line.
    out = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", f"x={tmp_path / 'pinger.pfa'}",
                          f"x={tmp_path / 'ponger.pfa'}"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "two agents are named 'x'" in out.stderr and "Traceback" not in out.stderr


def test_r23_check_verifies_accepts_and_sends(tmp_path):
    from profeta_lang.pfa import compile_file

    path = tmp_path / "bad.pfa"
    path.write_text(
        "goal go/0\nbelief pallet/2\n"
        "accept tell pallet/3\naccept achieve pallet/2\naccept tell nothere/1\n"
        'go() >> [ send("r2", "tel", "pallet", 1, 2), send("r2", "tell", "pallet", 1), send("r2", "tell", "other", 1) ]\n'
        "achieve go()\n"
    )
    messages = [(d.span.line, d.message) for d in compile_file(str(path)).diagnostics if d.span]
    assert (3, "`pallet` takes 2 arguments, but it is accepted with 3") in messages
    assert (4, "`accept achieve pallet`: `pallet` is a belief; achieve takes a goal") in messages
    assert (5, "`accept tell nothere/...`: `nothere` is not declared") in messages
    assert any(line == 6 and "`tel` is not a performative" in m for line, m in messages)
    assert (6, "`pallet` takes 2 arguments, but the message gives 1") in messages
    assert (6, "the message names `other`, which this program does not declare") in messages


def test_r23_a_test_script_feeds_messages_from_peers(profeta, tmp_path):
    program = tmp_path / "worker.pfa"
    program.write_text(
        "goal job/1\noption virtual_time = True\naccept achieve job/1 from \"dispatcher\"\n"
        'job("N") / source("S") >> [ show_line("job", "N", "from", "S") ]\n'
    )
    run = profeta.run(str(program), script=["at 1.5: from dispatcher achieve job(3)",
                                            "at 2.0: from stranger achieve job(4)"], until=5)
    assert run.output == "job 3 from dispatcher\n"
    assert any("dropped a message from stranger: achieve job(4)" in d.message for d in run.diagnostics)


def test_r23_in_a_system_what_python_actions_print_names_the_agent_as_show_line_does(tmp_path, capsys):
    from profeta_lang.cli import main

    (tmp_path / "talk.py").write_text(
        "import sys\nfrom profeta_lang import Action\n\n"
        "class say(Action):\n    def execute(self):\n"
        "        print('says', *self.args)\n        sys.stdout.write('two\\nlines\\n')\n"
        "        sys.stdout.write(self.engine.output_prefix + 'own\\n')\n",
        encoding="utf-8")
    program = ('from talk import say\ngoal go/0\noption virtual_time = True\n'
               'go() >> [ wait(WHEN), say("hello"), "T = now()", show_line("at", "T"), halt() ]\nachieve go()\n')
    (tmp_path / "a.pfa").write_text(program.replace("WHEN", "1"), encoding="utf-8")
    (tmp_path / "b.pfa").write_text(program.replace("WHEN", "2"), encoding="utf-8")
    sys.path.insert(0, str(tmp_path))
    try:
        assert main(["run", str(tmp_path / "a.pfa"), str(tmp_path / "b.pfa")]) == 0
    finally:
        sys.path.remove(str(tmp_path))
        sys.modules.pop("talk", None)
    assert capsys.readouterr().out.splitlines() == [
        "[a] says hello", "[a] two", "[a] lines", "[a] own", "[a] at 1.0",
        "[b] says hello", "[b] two", "[b] lines", "[b] own", "[b] at 2.0",
    ]
    print("after the run", flush=True)  # the process's stdout is its own again
    assert capsys.readouterr().out == "after the run\n"
