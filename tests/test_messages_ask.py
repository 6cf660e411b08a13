"""An ask's outcome (R35 in docs/semantics.md): answered, refused, timed out, nobody there; open arguments in .pfa.

In one process, on one virtual clock (System); over Zenoh: tests/test_zenoh.py.
Also ``--trace-json`` without ``{name}`` for a system: one joined file.
"""

from __future__ import annotations

import json
from pathlib import Path

from conftest import Diagnostics
from profeta_lang.agents.system import System

from profeta_lang import Action, Belief, Engine, RunResult, ask_failed, defining, halt, peer, send, source
from profeta_lang.cli import main
from profeta_lang.core.messages import Message
from profeta_lang.pfa import compile_text
from profeta_lang.views.trace import event_record

LOG: list = []


class log(Action):
    def execute(self):
        LOG.append((self.engine.name,) + tuple(self.args))


class stamp(Action):
    """Logs the engine's clock, to see when a timeout came (virtual time: exact)."""

    def execute(self):
        LOG.append((self.engine.name, "at", self.engine.clock.now()) + tuple(self.args))


class pallet(Belief):
    pass


class Sink:
    """A member of the bus that takes every message and never answers (a peer that is hung, or lost them)."""

    def __init__(self, name: str):
        self.name = name
        self.got: list[Message] = []

    def receive(self, msg: Message) -> None:
        self.got.append(msg)

    def wants_presence(self) -> bool:
        return False


def setup_function():
    LOG.clear()


def _asker(system: System, to: str, diags=None) -> Engine:
    a = system.add(Engine(system.clock, name="a", reporter=diags if diags is not None else Diagnostics()))
    a.accept("tell", "pallet", 2)
    with defining(a):
        +peer(to) >> [send(to, "ask", "pallet", "X", "_")]
        +pallet("X", "Y") / source("S") >> [log("answer", "X", "Y", "from", "S")]
        +ask_failed("P", "N", "R") / source("S") >> [stamp("failed", "P", "N", "R", "source", "S")]
        +ask_failed("P", "N", "R") >> [stamp("failed", "P", "N", "R")]
    return a


def test_r35_an_answered_ask_ends_there_and_its_timeout_never_fires():
    system = System()
    a = _asker(system, "b")
    b = system.add(Engine(system.clock, name="b", reporter=Diagnostics()))
    b.accept("ask", "pallet", 2)
    b.kb.add("pallet", (1, 2))
    assert system.run() is RunResult.IDLE
    assert LOG == [("a", "answer", 1, 2, "from", "b")]
    assert not a._asked and system.clock.now() == 0  # the timeout was cancelled: the clock never went to it


def test_r35_an_ask_the_receiver_does_not_accept_is_refused_and_the_asker_reacts():
    diags = Diagnostics()
    system = System()
    _asker(system, "b")
    b = system.add(Engine(system.clock, name="b", reporter=diags))
    sent = []
    b.add_observer(lambda ev: sent.append(event_record(ev)) if ev.kind.value == "send" else None)
    b.kb.add("pallet", (1, 2))  # not given away: b accepts no ask
    assert system.run() is RunResult.IDLE
    assert LOG == [("a", "at", 0, "failed", "b", "pallet", "refused", "source", "b")]  # at once, no timeout
    assert [(s["message"], s["to"], s["reply_to"]) for s in sent] == [("refuse pallet(_, _)", "a", "a:1")]
    assert any("dropped a message from a: ask pallet(_, _)" in d.message for d in diags)  # b still says so


def test_r35_an_ask_nobody_answers_times_out_on_the_virtual_clock():
    system = System()
    a = _asker(system, "c")
    a.ask_timeout = 3
    sink = Sink("c")
    system.bus.attach(sink)
    a.receive(Message("c:join", "c", "a", "join", "peer", ("c",)))  # the sink does not announce itself
    assert system.run() is RunResult.IDLE
    assert [m.describe() for m in sink.got] == ["ask pallet(_, _)"]
    assert LOG == [("a", "at", 3.0, "failed", "c", "pallet", "timeout")]  # exactly ask_timeout later
    LOG.clear()
    system = System()
    a = _asker(system, "c")
    a.ask_timeout = None  # no limit: the ask waits for ever, and the run ends with nothing more to do
    system.bus.attach(Sink("c"))
    a.receive(Message("c:join", "c", "a", "join", "peer", ("c",)))
    assert system.run() is RunResult.IDLE
    assert LOG == [] and len(a._asked) == 1


def test_r35_an_ask_to_nobody_is_unreachable_and_so_is_one_whose_peer_leaves():
    diags = Diagnostics()
    system = System()
    a = system.add(Engine(system.clock, name="a", reporter=diags))
    with defining(a):
        +peer("c") >> [send("nobody", "ask", "pallet", 1, 2), send("c", "ask", "pallet", 3, 4)]
        +ask_failed("P", "N", "R") >> [log("failed", "P", "N", "R")]
        -peer("P") >> [log("lost", "P")]
    sink = Sink("c")
    system.bus.attach(sink)
    a.receive(Message("c:join", "c", "a", "join", "peer", ("c",)))
    a.run(max_cycles=3)
    a.receive(Message("c:leave", "c", "a", "leave", "peer", ("c",)))
    system.run()
    assert LOG == [("a", "failed", "nobody", "pallet", "unreachable"),
                   ("a", "lost", "c"), ("a", "failed", "c", "pallet", "unreachable")]
    assert any("ask pallet(1, 2) reached no agent nobody" in d.message for d in diags)


def test_r35_a_pfa_fleet_asks_with_open_arguments_and_sees_each_outcome(tmp_path, capsys):
    (tmp_path / "a.pfa").write_text(ASKER, encoding="utf-8")
    (tmp_path / "b.pfa").write_text('belief pallet/2\naccept ask pallet/2\nbelieve pallet(3, 4)\n', encoding="utf-8")
    (tmp_path / "c.pfa").write_text('belief pallet/2\nbelieve pallet(5, 6)\n', encoding="utf-8")
    assert main(["check", str(tmp_path / "a.pfa")]) == 0  # the ask's "X" and "_" are no errors
    capsys.readouterr()
    files = [str(tmp_path / name) for name in ("a.pfa", "b.pfa", "c.pfa")]
    assert main(["run", "-q", "--virtual-time", *files]) == 0
    out = capsys.readouterr().out.splitlines()
    assert sorted(out) == sorted(["[a] b knows of pallet 3 4", "[a] ask of pallet to c failed: refused",
                                  "[a] ask of pallet to nobody failed: unreachable"])


ASKER = """
belief pallet/2
goal main/0
accept tell pallet/2
option ask_timeout = 2
main() >> [ send("b", "ask", "pallet", "X", "_"), send("c", "ask", "pallet", "X", "_"), send("nobody", "ask", "pallet", 1, 2) ]
+pallet("X", "Y") / source("S") >> [ show_line("S", "knows of pallet", "X", "Y") ]
+ask_failed("P", "N", "R") >> [ show_line("ask of", "N", "to", "P", "failed:", "R") ]
achieve main()
"""


def _errors(text: str) -> list:
    return [d for d in compile_text(text, "t.pfa").diagnostics if d.severity.value == "error"]


def test_r35_only_an_ask_may_leave_arguments_open_in_pfa():
    head = "belief pallet/2\nreactor go/0\n"
    assert _errors(head + '+go() >> [ send("b", "ask", "pallet", "X", "_"), broadcast("ask", "pallet", "_", 1) ]\n') == []
    told = _errors(head + '+go() >> [ send("b", "tell", "pallet", "X", "_") ]\n')
    assert [d.message for d in told] == [
        'variable "X" is used here, but nothing before it binds it; only an ask may leave arguments open (R23)',
        '`"_"` cannot be an argument of `send` in a body: a step needs values (R14); only an ask may leave '
        'arguments open (R23)']
    assert [(d.span.line, d.span.column) for d in told] == [(3, 40), (3, 45)]
    # The recipient and the name are never open; a variable an ask leaves open is not bound after it.
    later = _errors(head + '+go() >> [ send("To", "ask", "pallet", "X", 1), show_line("X") ]\n')
    assert [d.message for d in later] == ['variable "To" is used here, but nothing before it binds it',
                                         'variable "X" is used here, but nothing before it binds it']
    assert "the ask before this step leaves \"X\" open" in later[1].hint
    assert [d.message for d in _errors(head + 'option ask_timeout = "soon"\n')] == [
        "`option ask_timeout` is a number of seconds (0 or None: no limit), not 'soon'"]


def test_r35_a_jason_askone_that_a_pfa_agent_refuses_ends_as_false(tmp_path, capsys):
    (tmp_path / "asker.asl").write_text('!go.\n+!go <- .send(p, askOne, pallet(X, Y), A); .print("answer ", A).\n',
                                        encoding="utf-8")
    (tmp_path / "p.pfa").write_text("belief pallet/2\nbelieve pallet(1, 2)\n", encoding="utf-8")
    code = main(["run", "-q", "--virtual-time", str(tmp_path / "asker.asl"), str(tmp_path / "p.pfa")])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert out.splitlines() == ["[asker] answer false"]


def test_trace_json_without_name_joins_a_systems_agents_in_one_file(tmp_path, capsys):
    (tmp_path / "a.pfa").write_text(ASKER, encoding="utf-8")
    (tmp_path / "b.pfa").write_text('belief pallet/2\naccept ask pallet/2\nbelieve pallet(3, 4)\n', encoding="utf-8")
    files = [str(tmp_path / "a.pfa"), str(tmp_path / "b.pfa")]
    assert main(["run", "-q", "--virtual-time", "--trace-json", str(tmp_path / "all.jsonl"), *files]) == 0
    assert main(["run", "-q", "--virtual-time", "--trace-json", str(tmp_path / "t-{name}.jsonl"), *files]) == 0
    joined = [json.loads(line) for line in (tmp_path / "all.jsonl").read_text().splitlines()]
    assert {r["agent"] for r in joined} == {"a", "b"} and all(next(iter(r)) == "agent" for r in joined)
    for agent in ("a", "b"):  # each agent's part is its own file's, in order, with the agent named
        own = [json.loads(line) for line in (tmp_path / f"t-{agent}.jsonl").read_text().splitlines()]
        assert [{k: v for k, v in r.items() if k != "agent"} for r in joined if r["agent"] == agent] == own
    # In the order the system ran them: a's ask is sent before b receives it.
    kinds = [(r["agent"], r["kind"], r.get("message")) for r in joined]
    assert kinds.index(("a", "send", "ask pallet(_, _)")) < kinds.index(("b", "receive", "ask pallet(_, _)"))
    capsys.readouterr()
    code = main(["run", "-q", "--virtual-time", "--record", str(tmp_path / "all.rec"), *files])
    err = capsys.readouterr().err
    assert code == 2 and not Path(tmp_path / "all.rec").exists()
    assert err == ("profeta: with several programs, --record needs {name} in the path (run-{name}.jsonl): one file "
                   "an agent, asl for the .asl agents together (a recording is one agent's input, replayed alone)\n")


def test_r35_the_language_server_agrees_with_check_on_open_ask_arguments(tmp_path):
    from profeta_lang.lsp.session import Session

    path = str(tmp_path / "a.pfa")
    text = ('belief pallet/2\nreactor go/0\n'
            '+go() >> [ send("b", "ask", "pallet", "X", "_"), send("b", "tell", "pallet", "Y", 1) ]\n')
    session = Session()
    session.open(path, text)
    found = [d.message for d in session.check(path).diagnostics if d.severity.value == "error"]
    assert found == [d.message for d in _errors(text)] == [
        'variable "Y" is used here, but nothing before it binds it; only an ask may leave arguments open (R23)']
