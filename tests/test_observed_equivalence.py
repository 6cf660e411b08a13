"""The engine's inlined fast paths (taken when nothing observes it) do what the named steps do.

With an observer attached the engine runs every step through the named,
rule-citing methods (``_choose``, ``_select``, ...); without one it takes the
inlined paths written for speed (bench/RESULTS.md). Random input over a plan
library that exercises R02-R12 must give the same log, KB, queue and cycle
count both ways.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from profeta_lang import Action, Belief, Engine, Goal, Reactor, SingletonBelief, VirtualClock, defining, fail


class b(Belief):
    pass


class s(SingletonBelief):
    pass


class r(Reactor):
    pass


class g(Goal):
    pass


class note(Action):
    def execute(self):
        self._engine.log.append(self.args)


def _engine(observed: bool) -> Engine:
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    engine.log = []
    if observed:
        engine.add_observer(lambda event: None)
    with defining(engine):
        +b("X") / (lambda: X % 3 == 0) >> [note("b3", "X"), -b("X")]  # noqa: F821
        +b("X") >> [note("b", "X")]
        -b("X") / s("Y") >> [note("-b with s", "X", "Y")]
        -b("X") >> [note("-b", "X")]
        +s("X") >> [note("s", "X")]
        +r("X") / (lambda: X > 2) >> [note("r", "X"), +b("X")]  # noqa: F821
        g("X") / (b("X") & (lambda: X != 4)) >> [note("g has", "X"), -b("X"), g("X")]  # noqa: F821
        g("X") / (lambda: X == 5) >> [note("g fails", "X"), fail()]  # noqa: F821
        g("X") >> [note("g none", "X"), +b("X"), -b("X"), "Y = X + 1", note("then", "Y")]
        -g("X") >> [note("g failed", "X")]
    return engine


_ops = st.lists(
    st.tuples(st.sampled_from(["+b", "-b", "+s", "+r", "g", "run"]), st.integers(0, 6)),
    max_size=30,
)


def _play(ops: list, observed: bool) -> tuple:
    engine = _engine(observed)
    for op, n in ops:
        if op == "+b":
            engine.assert_belief(b(n))
        elif op == "-b":
            engine.retract_belief(b(n))
        elif op == "+s":
            engine.assert_belief(s(n))
        elif op == "+r":
            engine.assert_belief(r(n))
        elif op == "g":
            engine.achieve(g(n))
        else:
            engine.run(max_cycles=n)
    engine.run(max_cycles=500)
    return (
        engine.log,
        sorted(str(f) for f in engine.kb),
        [str(e) for e in engine.events()],
        engine.cycle,
        engine.failures,
        engine.warnings,
    )


@settings(max_examples=150, deadline=None)
@given(_ops)
def test_observed_and_unobserved_runs_agree(ops):
    assert _play(ops, observed=True) == _play(ops, observed=False)


def test_observed_and_unobserved_runs_agree_on_a_known_mix():
    ops = [("+b", 3), ("+b", 1), ("-b", 1), ("+s", 2), ("+r", 4), ("g", 4), ("g", 5), ("run", 3), ("g", 1), ("-b", 3)]
    observed = _play(ops, observed=True)
    assert observed == _play(ops, observed=False)
    assert observed[0]  # the program did something
