"""Agents nobody can reach run private cycles ahead of their turns (engine/asl/ahead.py), and nothing seen changes.

Each system runs twice, with ``ahead.ENABLED`` and without: the lines printed
(their order is the order of the rounds: sends, prints, failures told), each
agent's cycle count, belief base, events and intentions must be the same.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import asl_states

from profeta_lang.asl import load_system
from profeta_lang.engine.asl import ahead

# Counters of different lengths report to a monitor, which prints each report as it takes it: the order of the
# lines is the order of the rounds in which the sends were made. Some counters print on their way. Each waits for
# its own `+started` and `+reported` events (no plan takes them): the first is taken ahead, the second ends it.
_MONITOR = """
    +!counted(C)[source(A)] <- .print(A, " counted ", C).
"""
_COUNTER = """
    n(0).
    !go.
    +!go <- +started(1); !count.
    +!count : n(X) & top(T) & X < T <- Y = X + 1; -+n(Y); !count.
    +!count : n(X) & X == 7 <- .print(seven); -+n(8); !count.
    +!count : n(X) <- .send(monitor, achieve, counted(X)); +reported(X).
"""
_LOUD = """
    k(0).
    !loud.
    +!loud : k(X) & X < 30 <- Y = X + 1; -+k(Y); if (Y mod 6 == 0) { .print(loud, Y) }; !loud.
    +!loud <- .print(loud_done).
"""


def _system(tmp_path: Path, files: dict[str, str], lines: list):
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    system, diagnostics = load_system([(None, str(tmp_path / "s.mas2j"))], virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    return system


def _run(tmp_path: Path, files: dict[str, str], enabled: bool, monkeypatch) -> tuple[list, list, str, int]:
    ran = []
    real = ahead.run_ahead

    def spy(agent, system):
        did = real(agent, system)
        ran.append(did)
        return did

    monkeypatch.setattr(ahead, "ENABLED", enabled)
    monkeypatch.setattr(ahead, "run_ahead", spy)
    lines: list[str] = []
    system = _system(tmp_path, files, lines)
    why = system.run()
    return lines, asl_states(system), why, sum(ran)


def _counters(tops: list[int], extra: str = "") -> dict[str, str]:
    agents = "".join(f"c{i} counter.asl [beliefs=\"top({t})\"]; " for i, t in enumerate(tops))
    return {"s.mas2j": f"MAS s {{ agents: monitor monitor.asl; {agents}{extra} }}",
            "monitor.asl": _MONITOR, "counter.asl": _COUNTER, "loud.asl": _LOUD}


@pytest.mark.parametrize("tops,loud", [([5, 3, 9, 1, 12], True), ([40, 2, 40, 7, 0, 33, 6], True),
                                       ([5, 3, 8, 7], False)], ids=["short", "long", "quiet"])
def test_r29_agents_nobody_can_reach_run_ahead_and_what_is_seen_keeps_the_order_of_rounds(tmp_path, monkeypatch,
                                                                                          tops, loud):
    files = _counters(tops, "loud loud.asl;" if loud else "marker marker.asl;")
    files["marker.asl"] = "!mark.\n+!mark <- +marked(1).\n"  # (its +marked, taken ahead, is its last cycle)
    on = _run(tmp_path, files, True, monkeypatch)
    off = _run(tmp_path, files, False, monkeypatch)
    assert on[:3] == off[:3]
    assert on[3] > 0 and off[3] == 0, (on[3], off[3])  # (the path under test is taken)
    lines = on[0]
    reports = [line for line in lines if " counted " in line]
    assert sorted(reports) == sorted(f"[monitor] c{i} counted {8 if t == 7 else t}" for i, t in enumerate(tops)), lines
    assert ("[loud] loud_done" in lines) == loud, lines
    assert ("[c3] seven" in lines) == (tops[3] == 7), lines


def test_r29_a_private_step_that_fails_ahead_is_told_at_its_own_turn(tmp_path, monkeypatch):
    # c1's `Z = X + 2` fails in a cycle run ahead; its failure plan prints, between the other agents' lines, at the
    # round of that cycle. c2 has no failure plan: the agent's warning comes at that round too.
    failing = """
        n(0).
        !count.
        +!count : n(X) & X < 9 <- Y = X + 1; -+n(Y); !count.
        +!count : n(X) <- Z = X + 1; Z = X + 2; .print(never).
    """
    files = {"s.mas2j": "MAS s { agents: loud loud.asl; c1 f1.asl; c2 f2.asl; loud2 loud.asl; }",
             "loud.asl": _LOUD, "f1.asl": failing + "-!count <- .print(c1_recovered).\n", "f2.asl": failing}
    told = []
    settle = ahead.settle

    def spy(agent):
        told.append((agent.name, agent._ahead[1] is not None))
        settle(agent)

    monkeypatch.setattr(ahead, "settle", spy)
    on = _run(tmp_path, files, True, monkeypatch)
    assert ("c1", True) in told and ("c2", True) in told, told  # (each failed in a cycle run ahead)
    off = _run(tmp_path, files, False, monkeypatch)
    assert on[:3] == off[:3]
    lines = on[0]
    assert "[c1] c1_recovered" in lines and "[c1] never" not in lines, lines
    assert any(line.startswith("[c2] ") for line in lines), lines  # (the warning of the intention c2 drops)
    # (both fail in one round, c1 first: its failure plan prints a cycle later, after c2's warning of that round)
    assert lines.index("[c1] c1_recovered") > min(i for i, line in enumerate(lines) if line.startswith("[c2] "))


def test_r29_an_agent_in_an_endless_private_loop_does_not_hold_up_the_others(tmp_path, monkeypatch):
    files = {"s.mas2j": "MAS s { agents: spin spin.asl; loud loud.asl; }",
             "spin.asl": "n(0).\n!spin.\n+!spin : n(X) <- Y = X + 1; -+n(Y); !spin.\n",
             "loud.asl": _LOUD + "+!loud <- .stopMAS.\n"}
    files["loud.asl"] = files["loud.asl"].replace("+!loud <- .print(loud_done).", "+!loud <- .print(loud_done); .stopMAS.")
    on = _run(tmp_path, files, True, monkeypatch)
    off = _run(tmp_path, files, False, monkeypatch)
    assert on[0] == off[0] and on[2] == off[2] == "stopped"
    assert on[0][-1] == "[loud] loud_done"
    spin_on, spin_off = on[1][0][1], off[1][0][1]
    assert 0 <= spin_on - spin_off <= ahead.LIMIT, (spin_on, spin_off)  # (at most LIMIT cycles ahead at the stop)


def test_r29_an_agent_sent_to_takes_each_cycle_at_its_turn_and_reads_the_message_when_it_comes(tmp_path,
                                                                                                  monkeypatch):
    # b counts on its own; a tells it `hi` at a round of a's. b's plan for it reads b's count then: a b run
    # ahead would have counted further by the time it took the message.
    files = {"s.mas2j": "MAS s { agents: a a.asl; b b.asl; }",
             "a.asl": "k(0).\n!w.\n+!w : k(X) & X < 7 <- Y = X + 1; -+k(Y); !w.\n+!w <- .send(b, tell, hi).\n",
             "b.asl": "n(0).\n!c.\n+!c : n(X) & X < 60 <- Y = X + 1; -+n(Y); !c.\n+!c <- .print(b_done).\n"
                      "+hi : n(N) <- .print(hi_at, N).\n"}
    on = _run(tmp_path, files, True, monkeypatch)
    off = _run(tmp_path, files, False, monkeypatch)
    assert on[:3] == off[:3]
    assert on[0][0].startswith("[b] hi_at") and on[0][-1] == "[b] b_done", on[0]
    assert on[3] > 0  # (a runs ahead: nobody sends to it)


def test_r29_an_agent_run_ahead_and_poked_before_its_round_comes_back_at_its_round(tmp_path, monkeypatch):
    # Every agent is poked before each round (as a timer that fires, or a driver from outside, pokes them):
    # a counter away till a later round takes no turn before it, and all do what they do without running ahead.
    from profeta_lang.engine.asl.mas import AslSystem

    real = AslSystem._round

    def poking(self, rounds):
        rounds.poke_all()
        return real(self, rounds)

    monkeypatch.setattr(AslSystem, "_round", poking)
    files = _counters([30, 12, 45], "waiter waiter.asl;")
    files["waiter.asl"] = "!w.\n+!w <- .print(w0); .wait(5); .print(w1).\n"
    on = _run(tmp_path, files, True, monkeypatch)
    off = _run(tmp_path, files, False, monkeypatch)
    assert on[:3] == off[:3]
    assert on[3] > 0 and "[waiter] w1" in on[0], on


def _sealed(tmp_path: Path, files: dict[str, str]) -> set[str] | None:
    system = _system(tmp_path, files, [])
    agents = list(system.agents.values())
    places = ahead.sealed(agents)
    return None if places is None else {agents[i].name for i in places}


def test_r29_who_can_be_reached_is_read_from_every_program_of_the_system(tmp_path):
    two = "MAS s { agents: a a.asl; b b.asl; c c.asl; }"
    quiet = "!g.\n+!g <- X = 1.\n"
    # b is sent to by name: a and c are not.
    assert _sealed(tmp_path, {"s.mas2j": two, "a.asl": "!g.\n+!g <- .send(b, tell, hi).\n", "b.asl": quiet,
                              "c.asl": quiet}) == {"a", "c"}
    # A list of names, a string.
    assert _sealed(tmp_path, {"s.mas2j": two, "a.asl": "!g.\n+!g <- .send([b, \"c\"], tell, hi).\n", "b.asl": quiet,
                              "c.asl": quiet}) == {"a"}
    # A receiver in a variable, a broadcast, a body in a variable, a plan added: anyone may be reached.
    for body in (".my_name(N); .send(N, tell, hi)", ".broadcast(tell, hi)", "B = {.print(x)}; B",
                 ".add_plan({+!h <- .print(h)})"):
        assert _sealed(tmp_path, {"s.mas2j": two, "a.asl": f"!g.\n+!g <- {body}.\n", "b.asl": quiet,
                                  "c.asl": quiet}) is None, body
    # An ask brings an answer back: the asker is reached too. A reading of the clock keeps an agent at its turns.
    assert _sealed(tmp_path, {"s.mas2j": two, "a.asl": "!g.\n+!g <- .send(b, askOne, v(X), A).\n", "b.asl": quiet,
                              "c.asl": "!g.\n+!g <- T = system.time.\n"}) is None
    assert _sealed(tmp_path, {"s.mas2j": two, "a.asl": "!g.\n+!g <- .send(b, askOne, v(X), A).\n", "b.asl": quiet,
                              "c.asl": quiet}) == {"c"}
    assert _sealed(tmp_path, {"s.mas2j": two, "a.asl": quiet, "b.asl": quiet,
                              "c.asl": "!g.\n+!g <- T = system.time.\n"}) == {"a", "b"}


def test_a_run_with_a_cycle_budget_runs_every_cycle_at_its_turn(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(ahead, "run_ahead", lambda agent, system: calls.append(agent.name) or False)
    system = _system(tmp_path, _counters([5, 9]), [])
    assert system.run(max_cycles=1000) in ("quiet", "stopped")
    assert calls == []
